"""From raw camera and proximity readings to the objects the controller reasons about.

A perceived object is a maximal run of adjacent camera bearings showing the same colour
(SPEC section 4): its distance is the run's smallest range (centre of this robot to the
object's surface), its bearing the run's centre. The scan is a ring, so a run may wrap from the
last bearing to the first. This runs 10 robots x 10,000 steps per trial, hence numpy for the
run boundaries and plain Python floats afterwards.
"""

from dataclasses import dataclass, field
import math
from typing import Iterable, NamedTuple

import numpy as np

from sbot_core import colours
from sbot_core.readings import CameraReading, ProximityReading

_TWO_PI = 2.0 * math.pi


class PerceivedObject(NamedTuple):
    """One object seen by the camera (a NamedTuple: cheap to build, immutable)."""

    colour: int       # LedColour constant
    distance: float   # [m] smallest range of the run: this robot's centre to the surface
    bearing: float    # [rad] in (-pi, pi], counter-clockwise from the heading
    width: int        # [bearings] length of the run


def normalise_angle(angle: float) -> float:
    """Wrap an angle [rad] into (-pi, pi] (math.remainder is exact, unlike %)."""
    wrapped = math.remainder(angle, _TWO_PI)
    return math.pi if wrapped <= -math.pi else wrapped


def perceive(camera: CameraReading) -> list[PerceivedObject]:
    """Split a scan into perceived objects, in order of their first bearing index.

    The scan is assumed valid (CameraReading.validate); runs of NONE are not objects.
    """
    col = np.asarray(camera.colours)
    rng = np.asarray(camera.ranges)
    n = col.size
    if n == 0:
        return []
    # A run starts wherever the colour differs from the bearing before it (ring order).
    change = np.empty(n, dtype=bool)
    change[0] = col[0] != col[-1]
    np.not_equal(col[1:], col[:-1], out=change[1:])
    starts = np.flatnonzero(change)
    if starts.size == 0:
        # One colour all around: one object (or nothing), its bearing that of its nearest point.
        if col[0] == colours.NONE:
            return []
        k = int(np.argmin(rng))
        k = k - n if k > 0.5 * n else k
        bearing = camera.angle_min + k * camera.angle_increment
        return [PerceivedObject(int(col[0]), float(rng[k]), normalise_angle(bearing), n)]
    lengths = np.empty_like(starts)
    lengths[:-1] = starts[1:] - starts[:-1]
    lengths[-1] = starts[0] + n - starts[-1]
    mins = np.minimum.reduceat(rng, starts)
    if starts[0] > 0:
        # The last run wraps around through index 0 up to the first start.
        mins[-1] = min(mins[-1], rng[:starts[0]].min())
    run_colours = col[starts]
    keep = run_colours != colours.NONE
    centres = starts[keep] + 0.5 * (lengths[keep] - 1)   # [bearing index], may exceed n - 1
    # Signed ring index in (-n/2, n/2]: bearings just right of index 0 come out as small
    # negative angles without the rounding of (n - k) * a float32 increment.
    centres[centres > 0.5 * n] -= n   # centres < 1.5 n, so once is enough
    bearings = camera.angle_min + centres * camera.angle_increment  # [rad]
    outside = (bearings > math.pi) | (bearings <= -math.pi)
    if outside.any():
        bearings[outside] = [normalise_angle(b) for b in bearings[outside].tolist()]
    return [PerceivedObject(c, d, b, w) for c, d, b, w in zip(
        run_colours[keep].tolist(), mins[keep].tolist(), bearings.tolist(),
        lengths[keep].tolist())]


@dataclass(frozen=True)
class Perception:
    """Everything the controller knows in one control step: camera objects and proximity."""

    objects: tuple[PerceivedObject, ...] = ()
    prox_angles: np.ndarray = field(default_factory=lambda: np.zeros(0))       # [rad]
    prox_activations: np.ndarray = field(default_factory=lambda: np.zeros(0))  # [1]

    @staticmethod
    def from_readings(camera: CameraReading, proximity: ProximityReading) -> 'Perception':
        """Perceive a (validated) camera scan and keep the proximity readings as float64."""
        return Perception(tuple(perceive(camera)),
                          np.asarray(proximity.angles, dtype=np.float64),
                          np.asarray(proximity.activations, dtype=np.float64))

    def of_colour(self, *wanted: int) -> list[PerceivedObject]:
        return [o for o in self.objects if o.colour in wanted]

    def members(self) -> list[PerceivedObject]:
        """Chain-members, the nest included (source 3.4.1, SPEC section 5)."""
        return self.of_colour(*colours.MEMBER_COLOURS)

    def robots(self) -> list[PerceivedObject]:
        """Objects that are robots: chain colours and WHITE (not the nest, not the prey)."""
        return self.of_colour(*colours.ROBOT_COLOURS)

    def sees(self, colour: int) -> bool:
        return any(o.colour == colour for o in self.objects)

    def closest(self, colour: int) -> PerceivedObject | None:
        """The nearest object of a colour; the first in scan order on equal distances."""
        return closest(self.of_colour(colour))

    def colours_seen(self) -> set[int]:
        return {o.colour for o in self.objects}


def closest(objects: Iterable[PerceivedObject]) -> PerceivedObject | None:
    """The nearest of some objects (the first one on equal distances), None if there are none."""
    return min(objects, key=lambda o: o.distance, default=None)
