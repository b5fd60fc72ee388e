"""The SwarmState CDR layout, decoded with numpy: about 30 times faster than rosbags' generic
deserializer for a 10,000-step bag. It is used only when the bag's own SwarmState definition
is the one it knows; otherwise rosbags decodes the message from the bag's embedded definition.
The recorder node reads a message's step and a /clock's time with it, without deserializing.
"""

from dataclasses import dataclass
import struct

import numpy as np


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


def decode_objects(messages: list) -> list[tuple[np.ndarray, _Decoded]]:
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


def swarm_state_step(cdr: bytes) -> int | None:
    """The `step` field of a serialized SwarmState, read without deserializing the message:
    CDR header (4 bytes), stamp (2 x uint32), frame_id (uint32 length + bytes), then uint64
    step aligned to 8 bytes relative to the end of the CDR header."""
    try:
        little = cdr[1] == 1
        order = '<' if little else '>'
        (length,) = struct.unpack_from(order + 'I', cdr, 12)
        offset = 12 + 4 + length - 4          # relative to the end of the 4-byte CDR header
        offset = (offset + 7) & ~7
        (step,) = struct.unpack_from(order + 'Q', cdr, 4 + offset)
        return step
    except (struct.error, IndexError):
        return None


def clock_ns(cdr: bytes) -> int | None:
    """The time of a serialized rosgraph_msgs/Clock: int32 sec, uint32 nanosec after the
    4-byte CDR header."""
    try:
        order = '<' if cdr[1] == 1 else '>'
        sec, nanosec = struct.unpack_from(order + 'iI', cdr, 4)
        return sec * 1_000_000_000 + nanosec
    except (struct.error, IndexError):
        return None
