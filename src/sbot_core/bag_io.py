"""rosbag2 (MCAP) recording and reading of trials, with the rosbags library and without ROS.

Recording (`BagRecorder`): the ROS recorder hands over the serialized CDR bytes of raw
subscriptions, so nothing is deserialized on the recording path. Every topic's schema record
carries the message definition (bag_types.msg_definition_text), so a bag is self-describing.
The trial specification is stored twice: as `trial.yaml` in the bag folder, written at open so
it survives a killed recorder, and in metadata.yaml's custom_data under `trial_spec`.

Reading (`read_swarm_states`, `score_bag`): /sim/swarm_state is decoded by a dedicated numpy
parser of the SwarmState CDR layout (about 30 times faster than rosbags' generic deserializer),
used only when the bag's own SwarmState definition is the one this parser knows; otherwise the
bag's embedded definition and rosbags decode it. `iter_messages` yields deserialized messages of
any topic for replay and animation.

Interrupted recordings (SPEC section 8: a bag must stay readable): `BagRecorder` closes the bag
on any exception, KeyboardInterrupt and interpreter exit. A SIGKILL cannot be caught; it leaves
the .mcap without summary and footer and no metadata.yaml. The rosbags writer keeps up to 1 MiB
of messages in memory before writing a chunk, so the recorder also writes out the pending chunk
every `flush_interval_s` of wall time. `recover_bag` rebuilds a complete bag from every whole
chunk of a truncated file. Every failure to read a bag raises `BagError` naming bag and reason.
"""

import atexit
from collections.abc import Iterator, Mapping
import contextlib
from dataclasses import dataclass, field, fields, is_dataclass
import math
import os
from pathlib import Path
import re
import shutil
import struct
import time
import zlib

import numpy as np
import yaml

from rosbags.rosbag2 import Reader, StoragePlugin, Writer
from rosbags.typesys import Stores, get_types_from_idl, get_types_from_msg, get_typestore

from . import bag_types
from .bag_types import SWARM_STATE, SWARM_STATE_TOPIC
from .scoring import ScoringParams, TrialScore, score_trial

TRIAL_SPEC_FILE = 'trial.yaml'       # sidecar in the bag folder
CUSTOM_DATA_KEY = 'trial_spec'       # metadata.yaml custom_data key, YAML text of the spec
RECOVERY_KEY = 'recovered'           # custom_data key a recovered bag gets
BAG_VERSION = 9                      # rosbag2 metadata version written by Jazzy
TRUNCATED_SUFFIX = '.truncated'      # recover_bag keeps the damaged original under this suffix


class BagError(ValueError):
    """A bag that cannot be read or written; the message names the bag and the reason."""

    def __init__(self, path, reason: str) -> None:
        super().__init__(f'bag {path}: {reason}')
        self.path = Path(path)
        self.reason = reason


# ----------------------------------------------------------------------------------------------
# the trial specification


def _plain(value):
    """`value` as plain YAML-safe Python (numpy scalars, tuples, paths, dataclasses)."""
    if is_dataclass(value) and not isinstance(value, type):
        return {f.name: _plain(getattr(value, f.name)) for f in fields(value)}
    if isinstance(value, Mapping):
        return {str(k): _plain(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_plain(v) for v in value]
    if isinstance(value, np.ndarray):
        return _plain(value.tolist())
    if isinstance(value, np.generic):
        return value.item()
    if isinstance(value, os.PathLike):
        return os.fspath(value)
    if value is None or isinstance(value, (bool, int, float, str)):
        return value
    return str(value)


def dump_spec(spec: Mapping | None) -> str:
    return yaml.safe_dump(_plain(dict(spec or {})), sort_keys=False, allow_unicode=True)


def load_spec(text: str | None) -> dict:
    loaded = yaml.safe_load(text) if text else None
    return loaded if isinstance(loaded, dict) else {}


def _spec_value(spec: Mapping, name: str):
    """A value from the spec's top level, or from its 'trial', 'controller' or 'world' part."""
    for part in (spec, spec.get('trial'), spec.get('controller'), spec.get('world')):
        if isinstance(part, Mapping) and part.get(name) is not None:
            return part[name]
    return None


# ----------------------------------------------------------------------------------------------
# recording


class BagRecorder:
    """Writes one trial's bag: rosbag2 version 9, MCAP storage, raw CDR in.

    Usage: `with BagRecorder().open(path, {'/sim/swarm_state': SWARM_STATE}, spec) as bag:
    bag.write_raw('/sim/swarm_state', stamp_ns, cdr)`. The bag is finished (summary, footer,
    metadata.yaml) by close(), which the context manager, an exception and interpreter exit all
    call. Not thread-safe: call it from one thread (an rclpy callback group, for instance).
    """

    def __init__(self, typestore=None, flush_interval_s: float | None = 1.0) -> None:
        """flush_interval_s [s]: write the pending chunk to disk at least this often (wall
        time), bounding what a SIGKILL loses; None leaves it to rosbags (every 1 MiB)."""
        self._typestore = typestore
        self.flush_interval_s = flush_interval_s
        self._writer: Writer | None = None
        self._connections: dict = {}
        self._last_flush = 0.0
        self._pending = 0
        self.path: Path | None = None
        self.message_count = 0

    @property
    def is_open(self) -> bool:
        return self._writer is not None

    def open(self, path, topics: Mapping[str, str], metadata: Mapping | None = None,
             qos: Mapping[str, list] | None = None) -> 'BagRecorder':
        """Create the bag folder `path` (it must not exist) with these topic -> type names.

        metadata: the trial specification, stored as trial.yaml now and in custom_data at
        close. qos: optional topic -> list of rosbags.interfaces.Qos offered by the publisher.
        """
        if self._writer is not None:
            raise BagError(path, f'recorder is already writing {self.path}')
        path = Path(path)
        if path.exists():
            raise BagError(path, 'already exists; a bag is never overwritten')
        if self._typestore is None:
            self._typestore = bag_types.swarm_typestore()
        for topic, msgtype in topics.items():
            if msgtype not in self._typestore.fielddefs:
                raise BagError(path, f'unknown message type {msgtype!r} for topic {topic}')
        spec_text = dump_spec(metadata)
        writer = Writer(path, version=BAG_VERSION, storage_plugin=StoragePlugin.MCAP)
        try:
            writer.set_custom_data(CUSTOM_DATA_KEY, spec_text)
            writer.open()
        except Exception as exc:
            raise BagError(path, f'cannot create: {exc}') from exc
        self._writer = writer
        self.path = path
        self.message_count = 0
        self._connections = {}
        atexit.register(self.close)
        try:
            _write_text_atomic(path / TRIAL_SPEC_FILE, spec_text)
            for topic, msgtype in topics.items():
                self.add_topic(topic, msgtype, (qos or {}).get(topic, ()))
        except BaseException:
            self.close()
            raise
        self._last_flush = time.monotonic()
        return self

    def add_topic(self, topic: str, msgtype: str, qos=()) -> None:
        """Add a topic after open (e.g. one discovered late); its schema carries the
        definition text of `msgtype`."""
        writer = self._require_open()
        if topic in self._connections:
            raise BagError(self.path, f'topic {topic} is already recorded')
        if bag_types.is_swarm_type(msgtype):
            msgdef = bag_types.msg_definition_text(msgtype)
            rihs01 = self._typestore.hash_rihs01(msgtype)
            self._connections[topic] = writer.add_connection(
                topic, msgtype, msgdef=msgdef, rihs01=rihs01, serialization_format='cdr',
                offered_qos_profiles=list(qos))
        else:
            self._connections[topic] = writer.add_connection(
                topic, msgtype, typestore=self._typestore, serialization_format='cdr',
                offered_qos_profiles=list(qos))

    def write_raw(self, topic: str, timestamp_ns: int, cdr: bytes | bytearray | memoryview
                  ) -> None:
        """Record one serialized message (CDR with its 4-byte encapsulation header) received
        at timestamp_ns [ns] (the bag's log time; sim time in lock-stepped trials)."""
        writer = self._require_open()
        connection = self._connections.get(topic)
        if connection is None:
            raise BagError(self.path, f'topic {topic} was not opened for recording')
        if timestamp_ns < 0:
            raise BagError(self.path, f'negative timestamp {timestamp_ns} ns on {topic}')
        writer.write(connection, int(timestamp_ns), cdr)
        self.message_count += 1
        self._pending += 1
        if self.flush_interval_s is not None \
                and time.monotonic() - self._last_flush >= self.flush_interval_s:
            self.flush()

    def write(self, topic: str, timestamp_ns: int, message) -> None:
        """Serialize a rosbags message object and record it (tests, headless runs)."""
        msgtype = self._connections[topic].msgtype if topic in self._connections else None
        if msgtype is None:
            raise BagError(self.path, f'topic {topic} was not opened for recording')
        self.write_raw(topic, timestamp_ns, self._typestore.serialize_cdr(message, msgtype))

    def flush(self) -> None:
        """Write the messages held in memory to the file as a complete chunk, so a recorder
        killed afterwards loses none of them (recover_bag reads every complete chunk).

        This closes the rosbags MCAP writer's pending chunk, which rosbags 0.11 otherwise only
        does at 1 MiB; with another rosbags layout it is a no-op beyond flushing the file.
        """
        writer = self._require_open()
        storage = writer.storage
        chunk = getattr(storage, 'chunk', None)
        if self._pending and chunk is not None and getattr(chunk, 'msgs', None) \
                and hasattr(storage, 'close_chunk'):
            storage.close_chunk()
        bio = getattr(storage, 'bio', None)
        if bio is not None:
            bio.flush()
        self._pending = 0
        self._last_flush = time.monotonic()

    def close(self) -> None:
        """Finish the bag (summary, footer, metadata.yaml). Safe to call more than once."""
        writer, self._writer = self._writer, None
        if writer is None:
            return
        atexit.unregister(self.close)
        try:
            writer.close()
        except Exception as exc:
            with contextlib.suppress(Exception):
                writer.abort()
            raise BagError(self.path, f'cannot finish the bag: {exc}') from exc

    def _require_open(self) -> Writer:
        if self._writer is None:
            raise BagError(self.path or '<none>', 'recorder is not open')
        return self._writer

    def __enter__(self) -> 'BagRecorder':
        return self

    def __exit__(self, exc_type, exc, traceback) -> bool:
        # finish the bag even when the trial failed or was interrupted (SPEC section 8)
        self.close()
        return False


def _write_text_atomic(path: Path, text: str) -> None:
    tmp = path.with_name(path.name + '.tmp')
    tmp.write_text(text, encoding='utf-8')
    os.replace(tmp, path)


# ----------------------------------------------------------------------------------------------
# opening bags


def _describe(exc: BaseException) -> str:
    text = str(exc).strip() or type(exc).__name__
    return text if text.endswith('.') else text + '.'


def _check_bag_folder(path: Path) -> None:
    """Raise BagError for the cases rosbags reports only obscurely."""
    if not path.exists():
        raise BagError(path, 'no such bag folder or file')
    if path.is_dir() and not (path / 'metadata.yaml').exists():
        if any(_mcap_files(path)):
            raise BagError(path, 'has no metadata.yaml: the recording was interrupted before '
                           'the bag was closed; recover_bag() rebuilds it from the .mcap')
        raise BagError(path, 'not a rosbag2 bag folder (no metadata.yaml)')


def _mcap_files(path: Path) -> list[Path]:
    return sorted(p for p in path.glob('*.mcap') if p.is_file())


@contextlib.contextmanager
def _translated(path: Path, action: str):
    """Turn anything rosbags raises into a BagError that says what went wrong where."""
    try:
        yield
    except BagError:
        raise
    except Exception as exc:
        reason = _describe(exc)
        hint = ''
        if any(word in reason.lower() for word in ('magic', 'truncated', 'footer', 'summary',
                                                   'chunk', 'record')):
            hint = ' The MCAP file is truncated or corrupt; recover_bag() rebuilds a bag ' \
                   'from its complete chunks.'
        raise BagError(path, f'{action}: {reason}{hint}') from exc


@contextlib.contextmanager
def open_bag(bag_path) -> Iterator[Reader]:
    """An open rosbags Reader, or a BagError for a missing, unfinished or corrupt bag."""
    path = Path(bag_path)
    _check_bag_folder(path)
    with _translated(path, 'cannot open'):
        reader = Reader(path)
        reader.open()
    try:
        yield reader
    finally:
        with contextlib.suppress(Exception):
            reader.close()


def _types_from_definition(msgtype: str, text: str, fmt_name: str) -> dict:
    if fmt_name == 'IDL':
        return get_types_from_idl(text)
    return get_types_from_msg(text, msgtype)


def bag_typestore(reader: Reader):
    """A typestore for this bag: Jazzy's standard types, the definitions the bag carries (they
    describe its data, so they win over ours), then our swarm_interfaces types it lacks."""
    typestore = get_typestore(Stores.ROS2_JAZZY)
    done = set()
    for connection in reader.connections:
        if connection.msgtype in done or connection.msgtype in typestore.fielddefs:
            continue
        done.add(connection.msgtype)
        if connection.msgdef.data:
            with contextlib.suppress(Exception):
                types = _types_from_definition(connection.msgtype, connection.msgdef.data,
                                               connection.msgdef.format.name)
                typestore.register({k: v for k, v in types.items()
                                    if k not in typestore.fielddefs})
    local = bag_types.swarm_typestore()
    missing = {name: local.fielddefs[name] for name in bag_types.swarm_type_names()
               if name not in typestore.fielddefs}
    if missing:
        typestore.register(missing)
    return typestore


def bag_spec(reader: Reader, path: Path) -> dict:
    """The trial specification: metadata custom_data first, else the trial.yaml sidecar."""
    custom = getattr(getattr(reader, 'storage', None), 'metadata', None)
    custom = getattr(custom, 'custom', None) or {}
    if custom.get(CUSTOM_DATA_KEY):
        with contextlib.suppress(yaml.YAMLError):
            return load_spec(custom[CUSTOM_DATA_KEY])
    return read_spec_file(path)


def read_spec_file(bag_path) -> dict:
    """The sidecar trial.yaml of a bag folder ({} when there is none)."""
    path = Path(bag_path)
    sidecar = (path if path.is_dir() else path.parent) / TRIAL_SPEC_FILE
    if not sidecar.exists():
        return {}
    try:
        return load_spec(sidecar.read_text(encoding='utf-8'))
    except (OSError, yaml.YAMLError) as exc:
        raise BagError(path, f'unreadable {TRIAL_SPEC_FILE}: {_describe(exc)}') from exc


def _require_swarm_bag(reader: Reader, path: Path) -> None:
    found = sorted({c.msgtype for c in reader.connections})
    if not any(bag_types.is_swarm_type(t) for t in found):
        raise BagError(path, 'not a swarm bag: it holds no swarm_interfaces messages '
                       f'(types: {", ".join(found) or "none"})')


def iter_messages(bag_path, topics=None, *, require_swarm: bool = True
                  ) -> Iterator[tuple[str, int, object]]:
    """(topic, log time [ns], deserialized message) of `topics` (None: all), in time order.

    The bag is checked before this returns, so a bad bag or a missing topic raises BagError
    at the call, not at the first next().
    """
    path = Path(bag_path)
    wanted = None if topics is None else ([topics] if isinstance(topics, str) else list(topics))
    with open_bag(path) as reader:
        if require_swarm:
            _require_swarm_bag(reader, path)
        present = {c.topic for c in reader.connections}
        if wanted is not None and (missing := [t for t in wanted if t not in present]):
            raise BagError(path, f'has no topic {", ".join(missing)} '
                           f'(topics: {", ".join(sorted(present))})')

    def generate():
        with open_bag(path) as reader:
            typestore = bag_typestore(reader)
            connections = [c for c in reader.connections if wanted is None or c.topic in wanted]
            with _translated(path, 'cannot read messages'):
                for connection, timestamp, raw in reader.messages(connections=connections):
                    yield connection.topic, timestamp, typestore.deserialize_cdr(
                        raw, connection.msgtype)

    return generate()


# ----------------------------------------------------------------------------------------------
# the SwarmState CDR layout


class CdrError(ValueError):
    """A serialized SwarmState that does not fit the layout."""


_U32 = struct.Struct('<I')
_I32_U32 = struct.Struct('<iI')
_U64 = struct.Struct('<Q')
_F64X3 = struct.Struct('<3d')
_CDR_LE = b'\x00\x01'
_ENCAPSULATION = 4       # bytes before the CDR body; alignment is relative to its end
_MIN_ROBOT_BYTES = 4 + 24 + 2


@dataclass(frozen=True)
class _Layout:
    """Byte offsets (into the whole message, header included) of one SwarmState's fields."""

    size: int
    step: int
    names: tuple[str, ...]
    robot_x: tuple[int, ...]           # x at o, y at o+8, yaw at o+16, colour o+24, fault o+25
    nest: int
    has_prey: int
    prey: int
    structural: np.ndarray             # byte positions that fix this layout (lengths, names)


def _align(position: int, alignment: int) -> int:
    """Align a body position (relative to after the encapsulation header)."""
    return position + (-position) % alignment


def _layout(raw: bytes) -> _Layout:
    """Walk one message and record where every field sits. Raises CdrError."""
    size = len(raw)
    if size < _ENCAPSULATION or raw[:2] != _CDR_LE:
        raise CdrError('not little-endian plain CDR')
    body = memoryview(raw)[_ENCAPSULATION:]
    end = len(body)
    structural = [0, 1]

    def need(position: int, count: int) -> None:
        if position + count > end:
            raise CdrError(f'message ends at byte {end} inside a field at {position}')

    def string(position: int) -> tuple[int, str]:
        position = _align(position, 4)
        need(position, 4)
        (length,) = _U32.unpack_from(body, position)
        structural.extend(range(_ENCAPSULATION + position,
                                _ENCAPSULATION + position + 4 + length))
        need(position + 4, length)
        if length == 0 or body[position + 3 + length] != 0:
            raise CdrError(f'string at byte {position} is not NUL-terminated')
        text = bytes(body[position + 4:position + 3 + length]).decode('utf-8')
        return position + 4 + length, text

    need(0, 8)
    position, _ = string(8)                          # header: stamp (8 bytes), frame_id
    step = _align(position, 8)
    need(step, 8)
    position = _align(step + 8, 4)
    need(position, 4)
    (count,) = _U32.unpack_from(body, position)
    structural.extend(range(_ENCAPSULATION + position, _ENCAPSULATION + position + 4))
    position += 4
    if count * _MIN_ROBOT_BYTES > end - position:
        raise CdrError(f'{count} robots cannot fit in {end} bytes')
    names, robot_x = [], []
    for _ in range(count):
        position, name = string(position)
        position = _align(position, 8)
        need(position, 26)
        names.append(name)
        robot_x.append(_ENCAPSULATION + position)
        position += 26
    nest = _align(position, 8)
    need(nest, 24)
    has_prey = nest + 24
    need(has_prey, 1)
    prey = _align(has_prey + 1, 8)
    need(prey, 24)
    if prey + 24 + 3 < end:
        raise CdrError(f'{end - prey - 24} bytes left after the last field')
    return _Layout(size, _ENCAPSULATION + step, tuple(names), tuple(robot_x),
                   _ENCAPSULATION + nest, _ENCAPSULATION + has_prey, _ENCAPSULATION + prey,
                   np.array(structural, dtype=np.intp))


@dataclass
class _Decoded:
    """Columns of decoded SwarmState messages (rows = messages)."""

    names: tuple[str, ...]
    stamp_ns: np.ndarray
    step: np.ndarray
    xyyaw: np.ndarray      # (n, N, 3)
    colour: np.ndarray     # (n, N)
    fault: np.ndarray      # (n, N)
    nest: np.ndarray       # (n, 2)
    has_prey: np.ndarray   # (n,)
    prey: np.ndarray       # (n, 2)


def _gather(rows: np.ndarray, starts: np.ndarray, dtype: str) -> np.ndarray:
    """(n, len(starts)) values of `dtype` read at byte offsets `starts` of every row."""
    width = np.dtype(dtype).itemsize
    picked = np.ascontiguousarray(rows[:, starts[:, None] + np.arange(width)])
    return picked.view(dtype).reshape(len(rows), len(starts))


def _decode_rows(rows: np.ndarray, layout: _Layout) -> _Decoded:
    """Decode messages of identical layout, given as a (n, size) uint8 array, in bulk."""
    n_rows = len(rows)
    n_robots = len(layout.robot_x)
    robot_x = np.asarray(layout.robot_x, dtype=np.intp).reshape(n_robots)
    # float64 fields: each robot's x, y, yaw, then nest x, y and prey x, y
    starts = np.concatenate([(robot_x[:, None] + 8 * np.arange(3)).ravel(),
                             [layout.nest, layout.nest + 8, layout.prey, layout.prey + 8]])
    floats = _gather(rows, starts, '<f8')
    stamp = _gather(rows, np.array([_ENCAPSULATION, _ENCAPSULATION + 4]), '<i4')
    step = _gather(rows, np.array([layout.step]), '<u8')[:, 0]
    stamp_ns = stamp[:, 0].astype(np.int64) * 1_000_000_000 \
        + stamp[:, 1].view(np.uint32).astype(np.int64)
    return _Decoded(
        names=layout.names, stamp_ns=stamp_ns, step=step.astype(np.int64),
        xyyaw=floats[:, :3 * n_robots].reshape(n_rows, n_robots, 3),
        colour=rows[:, robot_x + 24].reshape(n_rows, n_robots),
        fault=rows[:, robot_x + 25].reshape(n_rows, n_robots) != 0,
        nest=floats[:, 3 * n_robots:3 * n_robots + 2],
        has_prey=rows[:, layout.has_prey] != 0,
        prey=floats[:, 3 * n_robots + 2:3 * n_robots + 4])


#: After this many layouts within one message size, the remaining messages are walked one by one
_MAX_LAYOUTS_PER_SIZE = 16


def decode_swarm_states(raws: list[bytes]) -> list[tuple[np.ndarray, _Decoded]]:
    """Decode serialized SwarmState messages: [(message indices, columns), ...].

    Messages are grouped by size; within a size, the first undecoded message is walked field by
    field and every message with the same structural bytes (string lengths, names, sequence
    length) shares its layout and is decoded in one numpy gather. Raises CdrError naming the
    index of a message that fits no layout.
    """
    sizes = np.fromiter((len(r) for r in raws), dtype=np.int64, count=len(raws))
    groups = []
    for size in np.unique(sizes):
        indices = np.flatnonzero(sizes == size)
        rows = np.frombuffer(b''.join([raws[i] for i in indices]), dtype=np.uint8)
        rows = rows.reshape(len(indices), int(size))
        remaining = np.arange(len(indices))
        layouts = 0
        while len(remaining):
            first = int(remaining[0])
            try:
                layout = _layout(raws[indices[first]])
            except CdrError as exc:
                raise CdrError(f'message {indices[first]}: {exc}') from None
            layouts += 1
            if layouts > _MAX_LAYOUTS_PER_SIZE:
                match = np.zeros(len(remaining), dtype=bool)
                match[0] = True
            else:
                cols = layout.structural
                match = (rows[remaining][:, cols] == rows[first, cols]).all(axis=1)
            chosen = remaining[match]
            groups.append((indices[chosen], _decode_rows(rows[chosen], layout)))
            remaining = remaining[~match]
    return groups


def _decode_objects(messages: list) -> list[tuple[np.ndarray, _Decoded]]:
    """Columns from deserialized SwarmState objects (bags with another SwarmState definition or
    big-endian data); slower, one message at a time."""
    groups = []
    for index, msg in enumerate(messages):
        robots = list(msg.robots)
        xyyaw = np.array([[[r.x, r.y, getattr(r, 'yaw', 0.0)] for r in robots]],
                         dtype=np.float64).reshape(1, len(robots), 3)
        stamp = msg.header.stamp
        groups.append((np.array([index]), _Decoded(
            names=tuple(r.name for r in robots),
            stamp_ns=np.array([stamp.sec * 1_000_000_000 + stamp.nanosec], dtype=np.int64),
            step=np.array([getattr(msg, 'step', index)], dtype=np.int64),
            xyyaw=xyyaw,
            colour=np.array([[r.colour for r in robots]], dtype=np.uint8).reshape(1, -1),
            fault=np.array([[bool(getattr(r, 'fault', False)) for r in robots]],
                           dtype=bool).reshape(1, -1),
            nest=np.array([[msg.nest.x, msg.nest.y]]),
            has_prey=np.array([bool(msg.has_prey)]),
            prey=np.array([[msg.prey.x, msg.prey.y]]))))
    return groups


# ----------------------------------------------------------------------------------------------
# reading the swarm state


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
            order = slice(None)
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
        _require_swarm_bag(reader, path)
        connections = [c for c in reader.connections if c.topic == topic]
        if not connections:
            raise BagError(path, f'has no {topic} topic (topics: '
                           f'{", ".join(sorted({c.topic for c in reader.connections}))})')
        if wrong := [c.msgtype for c in connections if c.msgtype != SWARM_STATE]:
            raise BagError(path, f'{topic} has type {wrong[0]}, not {SWARM_STATE}')
        spec = bag_spec(reader, path)
        with _translated(path, f'cannot read {topic}'):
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
            groups = _decode_objects([typestore.deserialize_cdr(r, SWARM_STATE) for r in raws])
    except CdrError:
        groups = None
    except Exception as exc:
        raise BagError(path, f'cannot decode {topic}: {_describe(exc)}') from exc
    if groups is None:
        # e.g. big-endian CDR from another middleware: rosbags decodes what we do not
        with _translated(path, f'cannot decode {topic}'):
            groups = _decode_objects([typestore.deserialize_cdr(r, SWARM_STATE) for r in raws])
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
        with _translated(path, 'cannot read the /status topics'):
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
    from sbot_core.inspection import Timeline
    series = read_swarm_states(bag_path)
    found = read_statuses(bag_path, series)
    states, conditions = (None, None) if found is None else found
    params = ScoringParams.from_mapping(series.spec)
    return Timeline(series.steps, series.positions, series.colours, series.names,
                    tuple(series.nest[0]), states, conditions, params.t_control,
                    dict(series.spec))


def score_series(series: SwarmSeries, params: ScoringParams | None = None,
                 t_exp: float | None = None, seed: int | None = None,
                 strategy: str | None = None) -> TrialScore:
    """Score a read series. Unset arguments come from the stored spec: scoring geometry and
    t_control, `duration` or `t_exp` [s], `seed`, `strategy`; t_exp falls back to the time of
    the last recorded step."""
    spec = series.spec
    if params is None:
        params = ScoringParams.from_mapping(spec)
    if t_exp is None:
        for name in ('duration', 't_exp'):
            value = _spec_value(spec, name)
            if isinstance(value, (int, float)) and not isinstance(value, bool) \
                    and math.isfinite(value) and value > 0:
                t_exp = float(value)
                break
    seed = _spec_value(spec, 'seed') if seed is None else seed
    strategy = _spec_value(spec, 'strategy') if strategy is None else strategy
    prey = series.prey if series.trial_has_prey else None
    return score_trial(series.steps, series.positions, series.colours, series.nest, prey,
                       series.has_prey, params, t_exp,
                       None if seed is None else int(seed),
                       None if strategy is None else str(strategy))


def score_bag(bag_path, params: ScoringParams | None = None, t_exp: float | None = None,
              seed: int | None = None, strategy: str | None = None) -> TrialScore:
    """Read a bag's /sim/swarm_state and score the trial (SPEC section 7)."""
    return score_series(read_swarm_states(bag_path), params, t_exp, seed, strategy)


# ----------------------------------------------------------------------------------------------
# recovering interrupted recordings

_MAGIC = b'\x89MCAP0\r\n'
_OP_HEADER, _OP_FOOTER, _OP_SCHEMA, _OP_CHANNEL, _OP_MESSAGE, _OP_CHUNK = 1, 2, 3, 4, 5, 6
_OP_DATA_END = 0x0F


@dataclass
class _Scan:
    schemas: dict = field(default_factory=dict)     # id -> (name, encoding, text)
    channels: dict = field(default_factory=dict)    # id -> (schema id, topic, encoding, qos)
    messages: list = field(default_factory=list)    # (channel id, log time [ns], data)
    chunks: int = 0
    good_end: int = 0                               # bytes up to the last whole record
    stopped: str = ''                               # why the scan ended before the data end


def _read_string(buf, position: int) -> tuple[str, int]:
    (length,) = _U32.unpack_from(buf, position)
    end = position + 4 + length
    if end > len(buf):
        raise CdrError('string beyond record')
    return bytes(buf[position + 4:end]).decode('utf-8'), end


def _channel_qos(metadata: bytes) -> str:
    position = 0
    while position < len(metadata):
        key, position = _read_string(metadata, position)
        value, position = _read_string(metadata, position)
        if key == 'offered_qos_profiles':
            return value
    return ''


def _decompress(data: bytes, compression: str, size: int) -> bytes:
    if compression == '':
        return bytes(data)
    if compression == 'zstd':
        try:
            from compression import zstd
        except ImportError:
            from backports import zstd
        return zstd.decompress(data)
    if compression == 'lz4':
        from lz4.frame import decompress
        return decompress(data)
    raise CdrError(f'unknown chunk compression {compression!r}')


def _scan_records(buf, scan: _Scan, top_level: bool) -> None:
    """Read MCAP records from `buf` into `scan`; at top level, stop at the first damaged one
    (inside a chunk, any damage raises and the caller drops the whole chunk)."""
    position = len(_MAGIC) if top_level else 0
    size = len(buf)
    while position < size:
        if position + 9 > size:
            scan.stopped = f'a record header is cut at byte {position}'
            break
        opcode = buf[position]
        (length,) = _U64.unpack_from(buf, position + 1)
        end = position + 9 + length
        if end > size or opcode == 0:
            if not top_level:
                raise CdrError(f'chunk record at {position} is cut or invalid')
            scan.stopped = f'the record at byte {position} is cut off'
            break
        if opcode == _OP_DATA_END and top_level:
            scan.good_end = end
            return
        try:
            _take_record(opcode, buf[position + 9:end], scan, top_level)
        except Exception as exc:
            if not top_level:
                raise
            scan.stopped = f'the record at byte {position} is damaged ({_describe(exc)})'
            break
        position = end
        if top_level:
            scan.good_end = end


def _take_record(opcode: int, record, scan: _Scan, top_level: bool) -> None:
    """Add one schema, channel, message or (top level only) chunk record to `scan`."""
    if opcode == _OP_SCHEMA:
        (key,) = struct.unpack_from('<H', record, 0)
        name, at = _read_string(record, 2)
        encoding, at = _read_string(record, at)
        text, _ = _read_string(record, at)
        scan.schemas[key] = (name, encoding, text)
    elif opcode == _OP_CHANNEL:
        key, schema = struct.unpack_from('<HH', record, 0)
        topic, at = _read_string(record, 4)
        encoding, at = _read_string(record, at)
        (meta_length,) = _U32.unpack_from(record, at)
        qos = _channel_qos(bytes(record[at + 4:at + 4 + meta_length]))
        scan.channels[key] = (schema, topic, encoding, qos)
    elif opcode == _OP_MESSAGE:
        channel, _, log_time = struct.unpack_from('<HIQ', record, 0)
        scan.messages.append((channel, log_time, bytes(record[22:])))
    elif opcode == _OP_CHUNK and top_level:
        sub = _Scan()
        _scan_records(memoryview(_chunk_records(record)), sub, top_level=False)
        scan.schemas.update(sub.schemas)
        scan.channels.update(sub.channels)
        scan.messages.extend(sub.messages)
        scan.chunks += 1


def _chunk_records(record) -> bytes:
    _, _, uncompressed_size, crc = struct.unpack_from('<QQQI', record, 0)
    compression, at = _read_string(record, 28)
    (compressed_size,) = _U64.unpack_from(record, at)
    data = record[at + 8:at + 8 + compressed_size]
    if len(data) != compressed_size:
        raise CdrError('chunk data cut')
    inner = _decompress(data, compression, uncompressed_size)
    if len(inner) != uncompressed_size:
        raise CdrError('chunk size mismatch')
    if crc and zlib.crc32(inner) != crc:
        raise CdrError('chunk checksum mismatch')
    return inner


def scan_mcap(mcap_path) -> _Scan:
    """Every schema, channel and message in the whole records of an MCAP file, read in file
    order without its summary (which an interrupted writer never wrote)."""
    path = Path(mcap_path)
    scan = _Scan()
    try:
        data = path.read_bytes()
    except OSError as exc:
        raise BagError(path, f'cannot read: {_describe(exc)}') from exc
    if len(data) < len(_MAGIC):
        scan.stopped = 'the file is shorter than the MCAP magic'
        return scan
    if data[:len(_MAGIC)] != _MAGIC:
        raise BagError(path, 'is not an MCAP file (bad magic)')
    _scan_records(memoryview(data), scan, top_level=True)
    return scan


@dataclass(frozen=True)
class RecoveryReport:
    path: Path
    recovered: bool                # False: the bag was already complete, nothing changed
    messages: int = 0              # messages in the (rebuilt) bag
    topics: dict = field(default_factory=dict)   # topic -> messages
    dropped_bytes: int = 0         # bytes of the damaged file after its last whole record
    reason: str = ''               # what was wrong
    original: Path | None = None   # where the damaged file was kept


def _bag_is_complete(path: Path) -> bool:
    try:
        with open_bag(path) as reader:
            for _ in reader.messages():
                pass
        return True
    except BagError:
        return False


def _old_metadata(path: Path) -> dict:
    with contextlib.suppress(Exception):
        loaded = yaml.safe_load((path / 'metadata.yaml').read_text(encoding='utf-8'))
        return loaded['rosbag2_bagfile_information'] or {}
    return {}


def recover_bag(bag_path, keep_original: bool = True) -> RecoveryReport:
    """Rebuild a complete bag from an interrupted or truncated MCAP recording, in place.

    Keeps every message of every whole record before the damage (with rosbags-written files:
    every chunk written before the recorder died), writes a fresh indexed .mcap and
    metadata.yaml, restores the trial spec from the old metadata or trial.yaml, and marks the
    bag with custom_data 'recovered'. The damaged file is kept as <name>.mcap.truncated unless
    keep_original is False. A complete bag is left alone.
    """
    path = Path(bag_path)
    if not path.is_dir():
        raise BagError(path, 'no such bag folder')
    if (path / 'metadata.yaml').exists() and _bag_is_complete(path):
        return RecoveryReport(path, recovered=False, reason='the bag is complete')
    mcaps = [p for p in _mcap_files(path)]
    if len(mcaps) != 1:
        raise BagError(path, f'expected one .mcap file to recover, found {len(mcaps)}')
    mcap = mcaps[0]
    scan = scan_mcap(mcap)
    file_size = mcap.stat().st_size
    reason = scan.stopped or 'the file has no summary or footer'
    usable = [m for m in scan.messages if m[0] in scan.channels
              and scan.channels[m[0]][0] in scan.schemas]
    if not scan.channels:
        raise BagError(path, f'nothing to recover from {mcap.name}: no complete chunk with the '
                       f'topic definitions was written ({reason})')

    old = _old_metadata(path)
    custom = dict(old.get('custom_data') or {})
    if CUSTOM_DATA_KEY not in custom and (path / TRIAL_SPEC_FILE).exists():
        custom[CUSTOM_DATA_KEY] = (path / TRIAL_SPEC_FILE).read_text(encoding='utf-8')
    hashes = {t['topic_metadata']['name']: t['topic_metadata'].get('type_description_hash')
              for t in old.get('topics_with_message_count') or [] if 'topic_metadata' in t}
    custom[RECOVERY_KEY] = (f'{len(usable)} messages from {mcap.name} '
                            f'({file_size - scan.good_end} damaged bytes dropped: {reason})')

    staging = path.parent / f'.{path.name}.recovering-{os.getpid()}'
    shutil.rmtree(staging, ignore_errors=True)
    staging.mkdir()
    try:
        rebuilt = staging / path.name
        counts = _write_recovered(rebuilt, scan, usable, custom, hashes)
        original = None
        if keep_original:
            original = mcap.with_name(mcap.name + TRUNCATED_SUFFIX)
            os.replace(mcap, original)
        else:
            mcap.unlink()
        new_mcap = _mcap_files(rebuilt)[0]
        os.replace(new_mcap, path / new_mcap.name)
        os.replace(rebuilt / 'metadata.yaml', path / 'metadata.yaml')
    finally:
        shutil.rmtree(staging, ignore_errors=True)
    return RecoveryReport(path, recovered=True, messages=len(usable), topics=counts,
                          dropped_bytes=file_size - scan.good_end, reason=reason,
                          original=original)


def _write_recovered(target: Path, scan: _Scan, usable: list, custom: dict,
                     hashes: dict) -> dict:
    from rosbags.rosbag2.metadata import parse_qos

    local = bag_types.swarm_typestore()
    writer = Writer(target, version=BAG_VERSION, storage_plugin=StoragePlugin.MCAP)
    for key, value in custom.items():
        writer.set_custom_data(str(key), str(value))
    writer.open()
    connections, counts = {}, {}
    try:
        for key, (schema_id, topic, encoding, qos_text) in sorted(scan.channels.items()):
            if schema_id not in scan.schemas:
                continue
            msgtype, schema_encoding, text = scan.schemas[schema_id]
            rihs01 = hashes.get(topic) or _hash_from_definition(msgtype, text, schema_encoding,
                                                                local)
            qos = []
            with contextlib.suppress(Exception):
                qos = parse_qos(qos_text) if qos_text else []
            connections[key] = writer.add_connection(
                topic, msgtype, msgdef=text, rihs01=rihs01, serialization_format=encoding,
                offered_qos_profiles=qos)
            counts[topic] = 0
        for channel, log_time, data in usable:
            writer.write(connections[channel], log_time, data)
            counts[scan.channels[channel][1]] += 1
        writer.close()
    except BaseException:
        with contextlib.suppress(Exception):
            writer.abort()
        raise
    return counts


def _hash_from_definition(msgtype: str, text: str, encoding: str, local) -> str:
    """RIHS01 of a type from the definition the bag carries; ours, or a zero hash, if that
    definition cannot be parsed (the hash is informational for players)."""
    with contextlib.suppress(Exception):
        typestore = get_typestore(Stores.ROS2_JAZZY)
        fmt = 'IDL' if encoding == 'ros2idl' else 'MSG'
        types = _types_from_definition(msgtype, text, fmt)
        typestore.register({k: v for k, v in types.items() if k not in typestore.fielddefs})
        return typestore.hash_rihs01(msgtype)
    if msgtype in local.fielddefs:
        return local.hash_rihs01(msgtype)
    return 'RIHS01_' + '0' * 64


__all__ = ['BagError', 'BagRecorder', 'CdrError', 'CUSTOM_DATA_KEY', 'RecoveryReport',
           'SwarmSeries', 'TRIAL_SPEC_FILE', 'bag_spec', 'bag_typestore', 'decode_swarm_states',
           'dump_spec', 'iter_messages', 'load_spec', 'open_bag', 'read_spec_file',
           'read_swarm_states', 'recover_bag', 'scan_mcap', 'score_bag', 'score_series',
           'SWARM_STATE', 'SWARM_STATE_TOPIC']
