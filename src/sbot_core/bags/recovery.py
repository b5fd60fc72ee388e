"""Rebuilding a bag whose recorder was killed (SIGKILL leaves the .mcap without summary and
footer, and no metadata.yaml): every whole chunk of the truncated file goes into a new, complete
bag; the damaged original is kept beside it."""

import contextlib
from dataclasses import dataclass, field
import os
from pathlib import Path
import shutil
import struct
import zlib

from rosbags.rosbag2 import StoragePlugin, Writer
from rosbags.typesys import Stores, get_typestore
import yaml

from sbot_core.bags import typestore as bag_types
from sbot_core.bags.errors import BagError, describe
from sbot_core.bags.folder import BAG_VERSION, CUSTOM_DATA_KEY, mcap_files, RECOVERY_KEY, \
    TRIAL_SPEC_FILE, TRUNCATED_SUFFIX
from sbot_core.bags.reader import open_bag, types_from_definition
from sbot_core.bags.recorder import set_ros_distro

_U32 = struct.Struct('<I')
_U64 = struct.Struct('<Q')


class McapError(ValueError):
    """An MCAP record that does not fit its layout."""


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
        raise McapError('string beyond record')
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
    raise McapError(f'unknown chunk compression {compression!r}')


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
                raise McapError(f'chunk record at {position} is cut or invalid')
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
            scan.stopped = f'the record at byte {position} is damaged ({describe(exc)})'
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
        raise McapError('chunk data cut')
    inner = _decompress(data, compression, uncompressed_size)
    if len(inner) != uncompressed_size:
        raise McapError('chunk size mismatch')
    if crc and zlib.crc32(inner) != crc:
        raise McapError('chunk checksum mismatch')
    return inner


def scan_mcap(mcap_path) -> _Scan:
    """Every schema, channel and message in the whole records of an MCAP file, read in file
    order without its summary (which an interrupted writer never wrote)."""
    path = Path(mcap_path)
    scan = _Scan()
    try:
        data = path.read_bytes()
    except OSError as exc:
        raise BagError(path, f'cannot read: {describe(exc)}') from exc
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
    mcaps = [p for p in mcap_files(path)]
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
        new_mcap = mcap_files(rebuilt)[0]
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
        set_ros_distro(target, 'jazzy')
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
        types = types_from_definition(msgtype, text, fmt)
        typestore.register({k: v for k, v in types.items() if k not in typestore.fielddefs})
        return typestore.hash_rihs01(msgtype)
    if msgtype in local.fielddefs:
        return local.hash_rihs01(msgtype)
    return 'RIHS01_' + '0' * 64
