"""What a real s-bot driver must do for the controller (README, the controller and a real s-bot
driver), checked against what it sends: the contract as checks on plain values, so they are
tested without ROS. `experiment check-driver` feeds them from a running driver.

A driver publishes, in the robot's namespace, a CameraScan and a Proximity every control step
(t_control = 0.1 s): 360 bearings from angle_min 0 counter-clockwise by 2*pi/360, ranges in metres
from the robot's centre (+inf beyond range_max = d_camera = 0.5 m), LedColour codes; 16 proximity
sensors, their directions in radians from the heading, activations in [0, 1]; a frame id; stamps
that advance with the steps; the same step in a scan and its proximity (0 from a free-running
driver). The controller answers each scan with WheelSpeeds of the scan's step and stamp.
"""

from dataclasses import dataclass, field
import math

T_CONTROL = 0.1                      # [s]
BEARINGS = 360
RANGE_MAX = 0.5                      # [m] d_camera
SENSORS = 16
V_MAX = 0.075                        # [m/s]
MAX_COLOUR = 6                       # LedColour.PREY
#: Rate within this fraction of 1 / t_control passes.
RATE_TOLERANCE = 0.2


@dataclass
class Scan:
    """The fields of one CameraScan that the contract speaks of."""

    time: float                      # [s] receipt (wall or the checker's clock)
    stamp: float                     # [s] header stamp
    frame: str
    step: int
    angle_min: float
    angle_increment: float
    range_max: float
    ranges: list
    colours: list


@dataclass
class Reading:
    """The fields of one Proximity."""

    time: float
    stamp: float
    frame: str
    step: int
    angles: list
    activations: list


@dataclass
class Answer:
    """One WheelSpeeds of the controller."""

    time: float
    stamp: float
    step: int
    left: float
    right: float


@dataclass
class Check:
    name: str
    ok: bool
    detail: str


@dataclass
class Observation:
    """Everything seen of one robot's topics during the check."""

    duration: float                  # [s]
    scans: list[Scan] = field(default_factory=list)
    proximity: list[Reading] = field(default_factory=list)
    answers: list[Answer] = field(default_factory=list)


def _rate(times: list[float]) -> float:
    if len(times) < 2 or times[-1] <= times[0]:
        return 0.0
    return (len(times) - 1) / (times[-1] - times[0])


def _first_bad(items, test):
    for k, item in enumerate(items):
        problem = test(item)
        if problem:
            return f'message {k}: {problem}'
    return None


def check(obs: Observation) -> list[Check]:
    """Every check of the contract on what was observed, passed or failed, with its figures."""
    out: list[Check] = []

    def add(name: str, problem: str | None, good: str) -> None:
        out.append(Check(name, problem is None, problem or good))

    want = 1.0 / T_CONTROL
    for label, items in (('camera_scan', obs.scans), ('proximity', obs.proximity)):
        rate = _rate([m.time for m in items])
        add(f'{label} rate', None if abs(rate - want) <= RATE_TOLERANCE * want else
            f'{rate:.1f} Hz ({len(items)} messages in {obs.duration:.1f} s), want '
            f'{want:.0f} Hz', f'{rate:.1f} Hz')
    if not obs.scans or not obs.proximity:
        return out
    add('camera_scan size', _first_bad(obs.scans, _size_problem), f'{BEARINGS} bearings')
    add('camera_scan angles', _first_bad(obs.scans, _angles_problem),
        'angle_min 0, angle_increment 2*pi/360 rad (counter-clockwise from the heading)')
    add('camera_scan units', _first_bad(obs.scans, _range_problem),
        f'range_max {RANGE_MAX} m; ranges in [0, range_max] m or +inf')
    add('camera_scan colours', _first_bad(obs.scans, lambda s: next(
        (f'colour code {c} (LedColour codes are 0-{MAX_COLOUR})' for c in s.colours
         if not 0 <= c <= MAX_COLOUR), None)), 'LedColour codes')
    add('proximity sensors', _first_bad(obs.proximity, _sensor_problem),
        f'{SENSORS} sensors, directions in radians from the heading')
    add('proximity activations', _first_bad(obs.proximity, lambda p: next(
        (f'activation {a} outside [0, 1]' for a in p.activations
         if not (math.isfinite(a) and 0.0 <= a <= 1.0)), None)), 'normed to [0, 1]')
    for label, items in (('camera_scan', obs.scans), ('proximity', obs.proximity)):
        add(f'{label} frame', _first_bad(items, lambda m: None if m.frame else
                                         'empty header.frame_id'), f'frame {items[-1].frame!r}')
        add(f'{label} stamps', _stamp_problem(items), 'stamps advance, about one step apart')
    add('step pairing', _pairing_problem(obs), 'scans and proximity carry the same steps')
    if obs.answers:
        add('controller answers', _answer_problem(obs), 'each scan answered with its step, '
            f'within +-v_max ({V_MAX} m/s)')
    else:
        out.append(Check('controller answers', True, 'no controller running: not checked'))
    return out


def _size_problem(s: Scan) -> str | None:
    if len(s.ranges) == BEARINGS and len(s.colours) == BEARINGS:
        return None
    return f'{len(s.ranges)} ranges, {len(s.colours)} colours; want {BEARINGS} of each'


def _angles_problem(s: Scan) -> str | None:
    if not math.isclose(s.angle_min, 0.0, abs_tol=1e-6):
        return f'angle_min {s.angle_min} (want 0: bearing 0 straight ahead)'
    if not math.isclose(s.angle_increment, 2 * math.pi / BEARINGS, rel_tol=1e-4):
        degrees = ' (degrees, not radians?)' if math.isclose(s.angle_increment, 1.0,
                                                             rel_tol=1e-3) else ''
        sign = ' (clockwise? bearings go counter-clockwise, REP 103)' \
            if s.angle_increment < 0 else ''
        return f'angle_increment {s.angle_increment}{degrees}{sign}; want {2 * math.pi / 360}'
    return None


def _range_problem(s: Scan) -> str | None:
    if not math.isclose(s.range_max, RANGE_MAX, rel_tol=1e-3):
        cm = ' (centimetres, not metres?)' if math.isclose(s.range_max, 50.0, rel_tol=1e-3) \
            else ''
        return f'range_max {s.range_max}{cm}; want {RANGE_MAX} m'
    for r in s.ranges:
        if math.isnan(r) or r < 0.0 or (math.isfinite(r) and r > s.range_max + 1e-6):
            return f'range {r} (want [0, {s.range_max}] m, or +inf where nothing is seen)'
    return None


def _sensor_problem(p: Reading) -> str | None:
    if len(p.angles) != SENSORS or len(p.activations) != SENSORS:
        return f'{len(p.angles)} directions, {len(p.activations)} activations; want {SENSORS}'
    if any(not math.isfinite(a) or abs(a) > 2 * math.pi + 1e-6 for a in p.angles):
        return 'a direction beyond 2*pi (degrees, not radians?)'
    return None


def _stamp_problem(items) -> str | None:
    stamps = [m.stamp for m in items]
    if all(s == 0.0 for s in stamps):
        return 'every header.stamp is 0'
    steps = [b - a for a, b in zip(stamps, stamps[1:])]
    if any(d <= 0.0 for d in steps):
        return 'a stamp that does not advance'
    if steps:
        mean = sum(steps) / len(steps)
        if not 0.5 * T_CONTROL <= mean <= 2.0 * T_CONTROL:
            return f'stamps {mean:.3f} s apart on average; want about {T_CONTROL} s'
    return None


def _pairing_problem(obs: Observation) -> str | None:
    scan_steps = {s.step for s in obs.scans}
    prox_steps = {p.step for p in obs.proximity}
    if scan_steps == {0} and prox_steps == {0}:
        return None                  # a free-running driver: the latest proximity is used
    if 0 in scan_steps ^ prox_steps:
        return 'step 0 (free-running) in one of the topics, numbered steps in the other'
    unpaired = sorted(scan_steps - prox_steps)
    if len(unpaired) > 2:            # the check may start or stop between the two messages
        return f'{len(unpaired)} scans without the proximity of their step (e.g. {unpaired[0]})'
    return None


def _answer_problem(obs: Observation) -> str | None:
    scan_steps = {s.step for s in obs.scans}
    first = min(scan_steps)
    for a in obs.answers:
        if a.step < first:
            continue                 # it answers a scan sent before the check listened
        if a.step not in scan_steps and a.step != 0:
            return f'an answer for step {a.step}, which no scan had'
        if not (abs(a.left) <= V_MAX + 1e-6 and abs(a.right) <= V_MAX + 1e-6):
            return f'wheel speeds ({a.left}, {a.right}) beyond v_max {V_MAX} m/s'
    return None


def report(checks: list[Check]) -> str:
    width = max(len(c.name) for c in checks)
    return '\n'.join(f'{"ok  " if c.ok else "FAIL"}  {c.name:<{width}}  {c.detail}'
                     for c in checks)
