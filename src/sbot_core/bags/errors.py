"""Every failure to read or write a bag is a BagError that names the bag and the reason."""

import contextlib
from pathlib import Path


class BagError(ValueError):
    """A bag that cannot be read or written; the message names the bag and the reason."""

    def __init__(self, path, reason: str) -> None:
        super().__init__(f'bag {path}: {reason}')
        self.path = Path(path)
        self.reason = reason


def describe(exc: BaseException) -> str:
    text = str(exc).strip() or type(exc).__name__
    return text if text.endswith('.') else text + '.'


@contextlib.contextmanager
def translated(path: Path, action: str):
    """Turn anything rosbags raises into a BagError that says what went wrong where."""
    try:
        yield
    except BagError:
        raise
    except Exception as exc:
        reason = describe(exc)
        hint = ''
        if any(word in reason.lower() for word in ('magic', 'truncated', 'footer', 'summary',
                                                   'chunk', 'record')):
            hint = (' The MCAP file is truncated or corrupt; `experiment score --recover` '
                    'rebuilds a bag from its complete chunks.')
        raise BagError(path, f'{action}: {reason}{hint}') from exc
