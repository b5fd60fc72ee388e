"""The types of the compiled control step (_control.c) and the constants it exports."""

from typing import Any

PackedState = tuple[int, int, int, int, int, int]

def step(state: PackedState, ranges: Any, colours: Any, angle_min: Any, angle_increment: Any,
         range_max: Any, expected_increment: float, prox_angles: Any, prox_activations: Any,
         u: float, params: bytes) -> tuple[PackedState, float, float, int] | None: ...

PARAMETERS: tuple[str, ...]
JOIN_MARGIN: float
FOLD_ANGLE: float
SIGHTING_WIDTH: int
NO_COLOUR: int
STATE_FIELDS: int
FORWARD_EXPLORER: int
BACKWARD_EXPLORER: int
CHAIN_MEMBER_LAST: int
CHAIN_MEMBER_NOT_LAST: int
LOST_CHAIN: int
LOST_ROBOTS: int
COND_NONE: int
COND_JOINED: int
COND_LEFT: int
COND_MERGED: int
COND_CHAIN_SEEN: int
COND_LOST_CHAIN: int
COND_LOST_ROBOTS: int
COND_NEXT_SEEN: int
COND_NEXT_NOT_SEEN: int
COND_NEST_SEEN: int
COND_LINK_LOST: int
NONE: int
BLUE: int
GREEN: int
RED: int
WHITE: int
NEST: int
PREY: int
