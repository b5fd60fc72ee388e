"""Rebuilding a bag whose recorder was killed (SIGKILL leaves the .mcap without summary and
footer, and no metadata.yaml): every whole chunk of the truncated file goes into a new, complete
bag; the damaged original is kept beside it (docs/design.md#bags)."""

import contextlib
from dataclasses import dataclass, field
import os
from pathlib import Path
import shutil

from mcap.records import Channel, DataEnd, Message, Schema
from mcap.stream_reader import StreamReader
from rosbags.rosbag2 import StoragePlugin, Writer
from rosbags.typesys import Stores, get_typestore
import yaml

from sbot_core.bags import typestore as bag_types
from sbot_core.bags.errors import BagError, describe
from sbot_core.bags.folder import BAG_VERSION, CUSTOM_DATA_KEY, mcap_files, RECOVERY_KEY, \
    TRIAL_SPEC_FILE, TRUNCATED_SUFFIX
from sbot_core.bags.reader import open_bag, types_from_definition
from sbot_core.bags.recorder import set_ros_distro

_MAGIC = b'\x89MCAP0\r\n'


@dataclass
class _Scan:
    schemas: dict = field(default_factory=dict)     # id -> (name, encoding, text)
    channels: dict = field(default_factory=dict)    # id -> (schema id, topic, encoding, qos)
    messages: list = field(default_factory=list)    # (channel id, log time [ns], data)
    good_end: int = 0                               # bytes up to the last whole record
    stopped: str = ''                               # why the scan ended before the data end


def scan_mcap(mcap_path) -> _Scan:
    """Every schema, channel and message in the whole records of an MCAP file, read in file
    order without its summary (which an interrupted writer never wrote).

    The mcap library's stream reader walks the records (chunks decompressed and their CRCs
    checked); the first record that is cut off or damaged ends the scan, and what came before
    it is kept. Measured against the hand-written scanner this replaced, on the same truncated
    bags, it recovers as many messages (bench/bench_recovery.py).
    """
    path = Path(mcap_path)
    scan = _Scan()
    try:
        size = path.stat().st_size
        f = open(path, 'rb')
    except OSError as exc:
        raise BagError(path, f'cannot read: {describe(exc)}') from exc
    with f:
        if size < len(_MAGIC):
            scan.stopped = 'the file is shorter than the MCAP magic'
            return scan
        if f.read(len(_MAGIC)) != _MAGIC:
            raise BagError(path, 'is not an MCAP file (bad magic)')
        f.seek(0)
        reader = StreamReader(f, validate_crcs=True)
        records = reader.records
        while True:
            try:
                record = next(records)
            except StopIteration:
                break
            except Exception as exc:  # noqa: BLE001 - the damage ends the scan, whatever it is
                scan.stopped = f'the record after byte {scan.good_end} is cut off or damaged ' \
                               f'({describe(exc)})'
                break
            if isinstance(record, Schema):
                scan.schemas[record.id] = (record.name, record.encoding,
                                           record.data.decode('utf-8'))
            elif isinstance(record, Channel):
                scan.channels[record.id] = (record.schema_id, record.topic,
                                            record.message_encoding,
                                            record.metadata.get('offered_qos_profiles', ''))
            elif isinstance(record, Message):
                scan.messages.append((record.channel_id, record.log_time, bytes(record.data)))
            elif isinstance(record, DataEnd):
                scan.good_end = f.tell()
                break
            scan.good_end = reader._stream.count      # the end of the last whole record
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
