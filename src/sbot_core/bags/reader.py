"""Reading bags with rosbags: opening one (every failure a BagError), its typestore (the
definitions the bag carries, then ours), its stored trial specification, and any topic's
messages deserialized, for replay, animation and inspection."""

from collections.abc import Iterator
import contextlib
from pathlib import Path

from rosbags.rosbag2 import Reader
from rosbags.typesys import Stores, get_types_from_idl, get_types_from_msg, get_typestore
import yaml

from sbot_core.bags import typestore as bag_types
from sbot_core.bags.errors import BagError, translated
from sbot_core.bags.folder import CUSTOM_DATA_KEY, check_bag_folder, read_spec_file
from sbot_core.experiments.trial_spec import load_spec


@contextlib.contextmanager
def open_bag(bag_path) -> Iterator[Reader]:
    """An open rosbags Reader, or a BagError for a missing, unfinished or corrupt bag."""
    path = Path(bag_path)
    check_bag_folder(path)
    with translated(path, 'cannot open'):
        reader = Reader(path)
        reader.open()
    try:
        yield reader
    finally:
        with contextlib.suppress(Exception):
            reader.close()


def types_from_definition(msgtype: str, text: str, fmt_name: str) -> dict:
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
                types = types_from_definition(connection.msgtype, connection.msgdef.data,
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


def require_swarm_bag(reader: Reader, path: Path) -> None:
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
            require_swarm_bag(reader, path)
        present = {c.topic for c in reader.connections}
        if wanted is not None and (missing := [t for t in wanted if t not in present]):
            raise BagError(path, f'has no topic {", ".join(missing)} '
                           f'(topics: {", ".join(sorted(present))})')

    def generate():
        with open_bag(path) as reader:
            typestore = bag_typestore(reader)
            connections = [c for c in reader.connections if wanted is None or c.topic in wanted]
            with translated(path, 'cannot read messages'):
                for connection, timestamp, raw in reader.messages(connections=connections):
                    yield connection.topic, timestamp, typestore.deserialize_cdr(
                        raw, connection.msgtype)

    return generate()
