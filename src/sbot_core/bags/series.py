"""A trial's record from its bag, as arrays: /sim/swarm_state (SwarmSeries), the robots'
/status (states and conditions), and both together as an inspection Timeline."""

from dataclasses import dataclass, field
from pathlib import Path
import re

import numpy as np

from sbot_core.bags import typestore as bag_types
from sbot_core.bags.errors import BagError, describe, translated
from sbot_core.bags.reader import bag_spec, bag_typestore, open_bag, require_swarm_bag
from sbot_core.bags.swarm_state_cdr import CdrError, decode_objects, decode_swarm_states
from sbot_core.bags.typestore import SWARM_STATE, SWARM_STATE_TOPIC
from sbot_core.experiments.scoring import ScoringParams


@dataclass(frozen=True)
class SwarmSeries:
    """A trial's /sim/swarm_state as arrays over T messages (in log-time order) and N robots."""

    path: Path
    names: tuple[str, ...]     # robot names; column order of the (T, N) arrays
    steps: np.ndarray          # int64 (T,) control step index; state at t = step * t_control
    stamps_ns: np.ndarray      # int64 (T,) header stamps [ns] (sim time)
    log_times_ns: np.ndarray   # int64 (T,) bag log times [ns]
    positions: np.ndarray      # float64 (T, N, 2) [m]
    yaws: np.ndarray           # float64 (T, N) [rad]
    colours: np.ndarray        # uint8 (T, N) LedColour codes
    faults: np.ndarray         # bool (T, N) command missed its deadline
    nest: np.ndarray           # float64 (T, 2) [m]
    prey: np.ndarray           # float64 (T, 2) [m], meaningless where has_prey is False
    has_prey: np.ndarray       # bool (T,)
    spec: dict = field(default_factory=dict)  # the stored trial specification

    def __len__(self) -> int:
        return len(self.steps)

    @property
    def robot_count(self) -> int:
        return len(self.names)

    @property
    def trial_has_prey(self) -> bool:
        return bool(np.any(self.has_prey))


def _assemble(path: Path, groups, count: int, log_times: np.ndarray, spec: dict) -> SwarmSeries:
    """Put decoded groups back into message order, robots in the first message's order."""
    first = min(groups, key=lambda g: g[0][0])
    names = first[1].names
    n_robots = len(names)
    steps = np.zeros(count, dtype=np.int64)
    stamps = np.zeros(count, dtype=np.int64)
    xyyaw = np.zeros((count, n_robots, 3))
    colour = np.zeros((count, n_robots), dtype=np.uint8)
    fault = np.zeros((count, n_robots), dtype=bool)
    nest = np.zeros((count, 2))
    prey = np.zeros((count, 2))
    has_prey = np.zeros(count, dtype=bool)
    for indices, dec in groups:
        if dec.names == names:
            order: slice | np.ndarray = slice(None)
        elif sorted(dec.names) == sorted(names) and len(set(names)) == n_robots:
            where = {name: i for i, name in enumerate(dec.names)}
            order = np.array([where[name] for name in names])
        else:
            raise BagError(path, f'the robots change within the bag: step {dec.step[0]} has '
                           f'{list(dec.names)}, the first message {list(names)}')
        steps[indices] = dec.step
        stamps[indices] = dec.stamp_ns
        xyyaw[indices] = dec.xyyaw[:, order]
        colour[indices] = dec.colour[:, order]
        fault[indices] = dec.fault[:, order]
        nest[indices] = dec.nest
        prey[indices] = dec.prey
        has_prey[indices] = dec.has_prey
    return SwarmSeries(path=path, names=names, steps=steps, stamps_ns=stamps,
                       log_times_ns=np.asarray(log_times, dtype=np.int64),
                       positions=np.ascontiguousarray(xyyaw[:, :, :2]),
                       yaws=np.ascontiguousarray(xyyaw[:, :, 2]), colours=colour, faults=fault,
                       nest=nest, prey=prey, has_prey=has_prey, spec=spec)


def read_swarm_states(bag_path, topic: str = SWARM_STATE_TOPIC) -> SwarmSeries:
    """The bag's SwarmState messages as arrays, plus the stored trial specification."""
    path = Path(bag_path)
    with open_bag(path) as reader:
        require_swarm_bag(reader, path)
        connections = [c for c in reader.connections if c.topic == topic]
        if not connections:
            raise BagError(path, f'has no {topic} topic (topics: '
                           f'{", ".join(sorted({c.topic for c in reader.connections}))})')
        if wrong := [c.msgtype for c in connections if c.msgtype != SWARM_STATE]:
            raise BagError(path, f'{topic} has type {wrong[0]}, not {SWARM_STATE}')
        spec = bag_spec(reader, path)
        with translated(path, f'cannot read {topic}'):
            records = list(reader.messages(connections=connections))
        if not records:
            raise BagError(path, f'has no {topic} messages')
        log_times = np.fromiter((r[1] for r in records), dtype=np.int64, count=len(records))
        raws = [r[2] for r in records]
        del records
        typestore = bag_typestore(reader)
        local_hash = bag_types.swarm_typestore().hash_rihs01(SWARM_STATE)
        bag_hash = typestore.hash_rihs01(SWARM_STATE)
        recorded = {c.digest for c in connections if c.digest}
        if not connections[0].msgdef.data and recorded and recorded != {local_hash}:
            raise BagError(path, f'{topic} was recorded with another SwarmState definition '
                           f'({recorded.pop()}) and the bag does not carry it')
    try:
        if bag_hash == local_hash:
            groups = decode_swarm_states(raws)
        else:
            groups = decode_objects([typestore.deserialize_cdr(r, SWARM_STATE) for r in raws])
    except CdrError:
        groups = None
    except Exception as exc:
        raise BagError(path, f'cannot decode {topic}: {describe(exc)}') from exc
    if groups is None:
        # e.g. big-endian CDR from another middleware: rosbags decodes what we do not
        with translated(path, f'cannot decode {topic}'):
            groups = decode_objects([typestore.deserialize_cdr(r, SWARM_STATE) for r in raws])
    return _assemble(path, groups, len(raws), log_times, spec)


_STATUS_TOPIC = re.compile(r'^/(sbot_\d+)/status$')
STATUS_TYPE = f'{bag_types.PACKAGE}/msg/ControllerStatus'


def read_statuses(bag_path, series: SwarmSeries
                  ) -> tuple[np.ndarray, np.ndarray | None] | None:
    """(states, conditions): uint8 (T, N) from the robots' /status topics, aligned with the
    series' steps and robots; None when the bag has no /status topic.

    A step without a status keeps the robot's previous state (UNKNOWN = 255 before its first)
    and has condition 0. Conditions are None for a bag recorded before statuses carried one.
    """
    path = Path(bag_path)
    column = {name: j for j, name in enumerate(series.names)}
    with open_bag(path) as reader:
        connections = [c for c in reader.connections if _STATUS_TOPIC.match(c.topic)
                       and c.msgtype == STATUS_TYPE and c.topic[1:-7] in column]
        if not connections:
            return None
        typestore = bag_typestore(reader)
        index = {int(step): i for i, step in enumerate(series.steps.tolist())}
        states = np.full((len(series), series.robot_count), 255, dtype=np.uint8)
        conditions = np.zeros((len(series), series.robot_count), dtype=np.uint8)
        has_condition = 'condition' in {name for name, _ in typestore.fielddefs[STATUS_TYPE][1]}
        with translated(path, 'cannot read the /status topics'):
            for connection, _, raw in reader.messages(connections=connections):
                msg = typestore.deserialize_cdr(raw, STATUS_TYPE)
                i = index.get(int(msg.step))
                if i is not None:
                    j = column[connection.topic[1:-7]]
                    states[i, j] = msg.state
                    if has_condition:
                        conditions[i, j] = msg.condition
    for i in range(1, len(states)):          # forward fill the steps without a status
        unknown = states[i] == 255
        states[i, unknown] = states[i - 1, unknown]
    return states, (conditions if has_condition else None)


def read_timeline(bag_path):
    """A bag's trial as an inspection.Timeline: /sim/swarm_state, and /status if recorded."""
    from sbot_core.experiments.inspection import Timeline
    series = read_swarm_states(bag_path)
    found = read_statuses(bag_path, series)
    states, conditions = (None, None) if found is None else found
    params = ScoringParams.from_mapping(series.spec)
    prey = tuple(series.prey[np.argmax(series.has_prey)]) if series.trial_has_prey else None
    return Timeline(series.steps, series.positions, series.colours, series.names,
                    tuple(series.nest[0]), states, conditions, params.t_control,
                    dict(series.spec), prey)
