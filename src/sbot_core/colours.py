"""LED and camera colour codes, and the periodic chain-colour sequence (source 3.2, 3.4.1).

The integer values equal the constants of swarm_interfaces/msg/LedColour.msg, so the core can
work on the raw bytes of a CameraScan without importing ROS.
"""

NONE = 0
BLUE = 1
GREEN = 2
RED = 3
WHITE = 4
NEST = 5
PREY = 6

NAMES = {NONE: 'none', BLUE: 'blue', GREEN: 'green', RED: 'red', WHITE: 'white',
         NEST: 'nest', PREY: 'prey'}

#: Colours shown by chain-members; the nest counts as a chain-member too (source 3.4.1).
CHAIN_COLOURS = (BLUE, GREEN, RED)
MEMBER_COLOURS = (NEST, BLUE, GREEN, RED)
#: Colours of bodies that are robots (a robot shows WHITE unless it is a chain-member).
ROBOT_COLOURS = (BLUE, GREEN, RED, WHITE)

_SUCCESSOR = {NEST: BLUE, BLUE: GREEN, GREEN: RED, RED: BLUE}


def successor(colour: int) -> int:
    """Next chain colour: NEST -> BLUE -> GREEN -> RED -> BLUE -> ..."""
    try:
        return _SUCCESSOR[colour]
    except KeyError:
        raise ValueError(f'colour {colour} is not a chain-member colour') from None


def is_successor(first: int, second: int) -> bool:
    """True when `second` follows `first` in the chain sequence."""
    return _SUCCESSOR.get(first) == second


def is_member_colour(colour: int) -> bool:
    return colour in MEMBER_COLOURS
