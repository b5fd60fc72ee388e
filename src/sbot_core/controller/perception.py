"""From raw camera and proximity readings to the objects the controller reasons about.

A perceived object is a maximal run of adjacent camera bearings showing the same colour
(docs/design.md#geometry): its distance is the run's smallest range (centre of this robot to the
object's surface), its bearing the run's centre. The scan is a ring, so a run may wrap from the
last bearing to the first. This runs 10 robots x 10,000 steps per trial, hence numpy for the
run boundaries and plain Python floats afterwards.
"""

from dataclasses import dataclass, field
import math
from typing import Iterable, NamedTuple, TYPE_CHECKING

import numpy as np

from sbot_core import colours
from sbot_core.controller import _perception
from sbot_core.controller.readings import CameraReading, kernel_scan_arrays, ProximityReading

_TWO_PI = 2.0 * math.pi
#: [bearings] A sighting (Perception.closest_sighted) is an object at least this wide.
SIGHTING_WIDTH = 2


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

    The scan is assumed valid (CameraReading.validate); runs of NONE are not objects. The
    compiled `_perception.runs` finds the runs and their smallest ranges for the message's own
    element types (uint8 colours, float32 or float64 ranges); `perceive_reference` is its
    definition in numpy and handles every other input. The few runs are then walked in Python
    floats.
    """
    col, rng = camera.colours, camera.ranges
    if not kernel_scan_arrays(rng, col):
        return perceive_reference(camera)
    runs = _perception.runs(col, rng, colours.NONE)
    if runs is None:     # one colour all around: the reference's special case
        return perceive_reference(camera)
    return _objects(runs, col.size, float(camera.angle_min), float(camera.angle_increment))


def _objects(runs: list, n: int, angle_min: float, increment: float) -> list[PerceivedObject]:
    """PerceivedObjects of (colour, start, end, distance) runs (end may exceed n: the run
    wrapping through index 0), none of them NONE."""
    half_n = 0.5 * n
    objects = []
    for colour, start, end, distance in runs:
        length = end - start
        centre = start + 0.5 * (length - 1)   # [bearing index], may exceed n - 1
        # Signed ring index in (-n/2, n/2]: bearings just right of index 0 come out as small
        # negative angles without the rounding of (n - k) * a float32 increment.
        if centre > half_n:
            centre -= n                        # centre < 1.5 n, so once is enough
        bearing = angle_min + centre * increment   # [rad]
        if bearing > math.pi or bearing <= -math.pi:
            bearing = normalise_angle(bearing)
        objects.append(PerceivedObject(colour, distance, bearing, length))
    return objects


def perceive_reference(camera: CameraReading) -> list[PerceivedObject]:
    """`perceive` in numpy, for any array types: the definition `_perception.runs` follows.

    numpy finds the run boundaries and each run's smallest range; the few runs are then
    walked in Python floats (the same IEEE operations numpy would do element by element).
    """
    col = np.asarray(camera.colours)
    rng = np.asarray(camera.ranges)
    n = col.size
    if n == 0:
        return []
    angle_min, increment = float(camera.angle_min), float(camera.angle_increment)
    # A run starts wherever the colour differs from the bearing before it; index 0 is always
    # taken as a start here and merged into the last run below when the ring continues there.
    change = np.empty(n, dtype=bool)
    change[0] = True
    np.not_equal(col[1:], col[:-1], out=change[1:])
    start_index = change.nonzero()[0]
    run_colours = col[start_index].tolist()
    mins = np.minimum.reduceat(rng, start_index).tolist()
    starts = start_index.tolist()
    if run_colours[0] == run_colours[-1]:       # col[0] == col[-1]
        if len(starts) == 1:
            # One colour all around: one object (or nothing), its bearing that of its nearest
            # point.
            if run_colours[0] == colours.NONE:
                return []
            k = int(np.argmin(rng))
            k = k - n if k > 0.5 * n else k
            bearing = angle_min + k * increment
            return [PerceivedObject(run_colours[0], float(rng[k]), normalise_angle(bearing), n)]
        # The last run wraps around through index 0 up to the next start: the first segment
        # is its head.
        mins[-1] = min(mins[-1], mins[0])
        del run_colours[0], mins[0], starts[0]
    first = starts[0]
    ends = starts[1:]
    ends.append(first + n)
    runs = [(colour, start, end, distance)
            for colour, start, end, distance in zip(run_colours, starts, ends, mins)
            if colour != colours.NONE]
    return _objects(runs, n, angle_min, increment)


#: float64 copies of the proximity sensor directions seen so far, by their float32 bytes: every
#: robot reports the same 16 directions every step (bounded in case of odd callers).
_DIRECTIONS: dict[tuple, np.ndarray] = {}


def sensor_directions(angles) -> np.ndarray:
    """np.asarray(angles, dtype=np.float64), read-only, converted once per set of directions."""
    angles = np.asarray(angles)
    key = (angles.dtype.str, angles.shape, angles.tobytes())
    found = _DIRECTIONS.get(key)
    if found is None:
        if len(_DIRECTIONS) >= 64:
            _DIRECTIONS.clear()
        found = np.array(angles, dtype=np.float64)
        found.flags.writeable = False
        _DIRECTIONS[key] = found
    return found


@dataclass(frozen=True)
class Perception:
    """Everything the controller knows in one control step: camera objects and proximity."""

    objects: tuple[PerceivedObject, ...] = ()
    prox_angles: np.ndarray = field(default_factory=lambda: np.zeros(0))       # [rad]
    prox_activations: np.ndarray = field(default_factory=lambda: np.zeros(0))  # [1]
    if TYPE_CHECKING:      # set by __post_init__, not fields at run time (keys: None finds none)
        _nearest: dict[int | None, PerceivedObject] = field(init=False)
        _nearest_sighted: dict[int | None, PerceivedObject] = field(init=False)
        _members: list[PerceivedObject] = field(init=False)

    @staticmethod
    def from_readings(camera: CameraReading, proximity: ProximityReading) -> 'Perception':
        """Perceive a (validated) camera scan and keep the proximity readings as float64."""
        return Perception(tuple(perceive(camera)), sensor_directions(proximity.angles),
                          np.asarray(proximity.activations, dtype=np.float64))

    def __post_init__(self) -> None:
        # The controller asks several questions of every perception: the nearest object of
        # each colour seen (the first in scan order on equal distances, what closest() over
        # that colour's objects gives) and the members are found once, here.
        nearest: dict[int | None, PerceivedObject] = {}
        nearest_sighted: dict[int | None, PerceivedObject] = {}
        members: list[PerceivedObject] = []
        for o in self.objects:
            best = nearest.get(o.colour)
            if best is None or o.distance < best.distance:
                nearest[o.colour] = o
            if o.width >= SIGHTING_WIDTH:
                best = nearest_sighted.get(o.colour)
                if best is None or o.distance < best.distance:
                    nearest_sighted[o.colour] = o
            if o.colour in colours.MEMBER_COLOURS:
                members.append(o)
        object.__setattr__(self, '_nearest', nearest)
        object.__setattr__(self, '_nearest_sighted', nearest_sighted)
        object.__setattr__(self, '_members', members)

    def of_colour(self, *wanted: int) -> list[PerceivedObject]:
        return [o for o in self.objects if o.colour in wanted]

    def members(self) -> list[PerceivedObject]:
        """Chain-members, the nest included (source 3.4.1, docs/design.md#geometry), in scan order.

        The list is computed once per perception and shared: do not modify it."""
        return self._members

    def robots(self) -> list[PerceivedObject]:
        """Objects that are robots: chain colours and WHITE (not the nest, not the prey)."""
        return self.of_colour(*colours.ROBOT_COLOURS)

    def sees(self, colour: int) -> bool:
        return colour in self._nearest

    def closest_sighted(self, colour: int | None) -> PerceivedObject | None:
        """The nearest object of a colour at least SIGHTING_WIDTH bearings wide.

        The camera misreads single bearings (its colour noise): a one-bearing object of a
        colour may be nothing of that colour. The decisions that take a member out of its
        chain (conditions 3 and 10) go by sightings, so one misread bearing cannot make them.
        """
        return self._nearest_sighted.get(colour)

    def closest(self, colour: int | None) -> PerceivedObject | None:
        """The nearest object of a colour; the first in scan order on equal distances. None
        for colour None (a member's predecessor colour it has not got)."""
        return self._nearest.get(colour)

    def colours_seen(self) -> set[int | None]:
        return set(self._nearest)


def closest(objects: Iterable[PerceivedObject]) -> PerceivedObject | None:
    """The nearest of some objects (the first one on equal distances), None if there are none."""
    return min(objects, key=lambda o: o.distance, default=None)
