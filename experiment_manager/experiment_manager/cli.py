"""Placeholder CLI."""


def main(argv=None) -> int:
    print('experiment: ready')
    return 0
