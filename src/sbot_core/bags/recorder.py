"""Recording a trial's bag: rosbag2 version 9, MCAP storage, with the rosbags writer.

The ROS recorder hands over the serialized CDR bytes of raw subscriptions, so nothing is
deserialized on the recording path. Every topic's schema record carries the message definition
(typestore.msg_definition_text), so a bag is self-describing. The trial specification is stored
twice: as trial.yaml in the bag folder, written at open, and in metadata.yaml's custom_data.
The bag is closed on any exception, KeyboardInterrupt and interpreter exit; the pending chunk is
written out every flush_interval_s, so a SIGKILL loses at most that much (bags.recovery).

A topic's offered QoS (what `ros2 bag play` offers again) is known only once its publishers are:
given `qos_of`, a topic's connection is made at its first message with the QoS that callback
reports then (topics without messages get theirs at close). metadata.yaml names the ROS
distribution the bag was recorded from (`ros_distro`; the rosbags writer puts its own name).
"""

import atexit
from collections.abc import Callable, Mapping, Sequence
import contextlib
from pathlib import Path
import time
from typing import Literal

from rosbags.rosbag2 import StoragePlugin, Writer

from sbot_core.bags import typestore as bag_types
from sbot_core.bags.errors import BagError
from sbot_core.bags.folder import BAG_VERSION, CUSTOM_DATA_KEY, TRIAL_SPEC_FILE, \
    write_text_atomic
from sbot_core.experiments.trial_spec import dump_spec


class BagRecorder:
    """Writes one trial's bag: rosbag2 version 9, MCAP storage, raw CDR in.

    Usage: `with BagRecorder().open(path, {'/sim/swarm_state': SWARM_STATE}, spec) as bag:
    bag.write_raw('/sim/swarm_state', stamp_ns, cdr)`. The bag is finished (summary, footer,
    metadata.yaml) by close(), which the context manager, an exception and interpreter exit all
    call. Not thread-safe: call it from one thread (an rclpy callback group, for instance).
    """

    def __init__(self, typestore=None, flush_interval_s: float | None = 1.0,
                 ros_distro: str = 'jazzy') -> None:
        """flush_interval_s [s]: write the pending chunk to disk at least this often (wall
        time), bounding what a SIGKILL loses; None leaves it to rosbags (every 1 MiB)."""
        self._typestore = typestore
        self.ros_distro = ros_distro
        self._declared: dict[str, str] = {}
        self._qos_of: Callable[[str], Sequence] | None = None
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
             qos: Mapping[str, list] | None = None,
             qos_of: Callable[[str], Sequence] | None = None) -> 'BagRecorder':
        """Create the bag folder `path` (it must not exist) with these topic -> type names.

        metadata: the trial specification, stored as trial.yaml now and in custom_data at
        close. qos: optional topic -> list of rosbags.interfaces.Qos offered by the publisher;
        qos_of: or a callback giving that list when the topic's first message comes.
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
        self._qos_of = qos_of
        self._declared = dict(topics) if qos_of is not None else {}
        atexit.register(self.close)
        try:
            write_text_atomic(path / TRIAL_SPEC_FILE, spec_text)
            if qos_of is None:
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

    def write_raw(self, topic: str, timestamp_ns: int, cdr: bytes | memoryview) -> None:
        """Record one serialized message (CDR with its 4-byte encapsulation header) received
        at timestamp_ns [ns] (the bag's log time; sim time in lock-stepped trials)."""
        writer = self._require_open()
        connection = self._connections.get(topic)
        if connection is None:
            connection = self._declared_connection(topic)
        if timestamp_ns < 0:
            raise BagError(self.path, f'negative timestamp {timestamp_ns} ns on {topic}')
        writer.write(connection, int(timestamp_ns), cdr)
        self.message_count += 1
        self._pending += 1
        if self.flush_interval_s is not None \
                and time.monotonic() - self._last_flush >= self.flush_interval_s:
            self.flush()

    @property
    def typestore(self):
        """The rosbags typestore the bag's messages are serialized with (once open)."""
        return self._typestore

    def write(self, topic: str, timestamp_ns: int, message) -> None:
        """Serialize a rosbags message object and record it (tests, headless runs)."""
        msgtype = self._connections[topic].msgtype if topic in self._connections \
            else self._declared.get(topic)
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
                and storage is not None and hasattr(storage, 'close_chunk'):
            storage.close_chunk()
        bio = getattr(storage, 'bio', None)
        if bio is not None:
            bio.flush()
        self._pending = 0
        self._last_flush = time.monotonic()

    def _declared_connection(self, topic: str):
        """The connection of a topic declared at open, made now with its publishers' QoS."""
        msgtype = self._declared.pop(topic, None)
        if msgtype is None:
            raise BagError(self.path, f'topic {topic} was not opened for recording')
        qos = ()
        if self._qos_of is not None:
            with contextlib.suppress(Exception):    # a QoS unknown is no reason to lose data
                qos = tuple(self._qos_of(topic))
        self.add_topic(topic, msgtype, qos)
        return self._connections[topic]

    def close(self) -> None:
        """Finish the bag (summary, footer, metadata.yaml). Safe to call more than once."""
        if self._writer is not None:
            for topic in list(self._declared):      # no message came: the topic all the same
                with contextlib.suppress(BagError):
                    self._declared_connection(topic)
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
        assert self.path is not None        # set by open, with the writer
        set_ros_distro(self.path, self.ros_distro)

    def _require_open(self) -> Writer:
        if self._writer is None:
            raise BagError(self.path or '<none>', 'recorder is not open')
        return self._writer

    def __enter__(self) -> 'BagRecorder':
        return self

    def __exit__(self, exc_type, exc, traceback) -> Literal[False]:
        # finish the bag even when the trial failed or was interrupted (docs/design.md#bags)
        self.close()
        return False


def set_ros_distro(bag: Path, distro: str) -> None:
    """Put `distro` in a closed bag's metadata.yaml (the rosbags writer puts 'rosbags')."""
    metadata = Path(bag) / 'metadata.yaml'
    text = metadata.read_text(encoding='utf-8')
    fixed = text.replace('ros_distro: rosbags', f'ros_distro: {distro}')
    if fixed != text:
        write_text_atomic(metadata, fixed)
