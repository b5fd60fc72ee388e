"""The swarm_interfaces message types for the rosbags library, read from the package's own files.

Bags are written and read with `rosbags` (pure Python, no rclpy; docs/design.md#bags). rosbags
knows the standard Jazzy types but not ours, so this module parses swarm_interfaces/msg/*.msg and
srv/*.srv — the same files rosidl builds from, so there is no second copy of a definition to
drift — and registers them in a Jazzy typestore.

`msg_definition_text` gives the text stored in each MCAP schema record, so a bag describes its
own types: the type's .msg file verbatim (comments and units included), then every type it
uses, separated the way rosbag2 does (a line of 80 '=' and 'MSG: pkg/Type').
"""

from functools import lru_cache
import os
from pathlib import Path
from typing import Any

from rosbags.typesys import Stores, get_typestore, get_types_from_msg
from rosbags.typesys.store import Typestore

PACKAGE = 'swarm_interfaces'
#: Environment variable naming the interface package directory (the one holding msg/ and srv/).
ENV_DIR = 'SWARM_INTERFACES_DIR'
#: Bag topic of the simulator's ground truth, and its type (docs/design.md#topics).
SWARM_STATE_TOPIC = '/sim/swarm_state'
SWARM_STATE = f'{PACKAGE}/msg/SwarmState'
ROBOT_STATE = f'{PACKAGE}/msg/RobotState'

_REPO_ROOT = Path(__file__).resolve().parents[3]
_SEPARATOR = '=' * 80


class InterfaceError(RuntimeError):
    """The swarm_interfaces definitions cannot be found or parsed."""


def _package_dir(candidate: Path) -> Path | None:
    """The package directory for `candidate`, which may name the package or its msg/ folder."""
    candidate = Path(candidate)
    if candidate.name == 'msg' and any(candidate.glob('*.msg')):
        return candidate.parent
    if (candidate / 'msg').is_dir() and any((candidate / 'msg').glob('*.msg')):
        return candidate
    return None


def interface_dir_candidates() -> list[Path]:
    """Where the definitions are looked for, in order: $SWARM_INTERFACES_DIR, this repository's
    source tree, its colcon install space, then every ament prefix on $AMENT_PREFIX_PATH."""
    candidates = []
    if os.environ.get(ENV_DIR):
        candidates.append(Path(os.environ[ENV_DIR]))
    candidates.append(_REPO_ROOT / PACKAGE)
    candidates.append(_REPO_ROOT / 'install' / PACKAGE / 'share' / PACKAGE)
    for prefix in os.environ.get('AMENT_PREFIX_PATH', '').split(os.pathsep):
        if prefix:
            candidates.append(Path(prefix) / 'share' / PACKAGE)
    return candidates


def find_interface_dir(explicit: str | os.PathLike | None = None) -> Path:
    """The swarm_interfaces package directory (holding msg/ and srv/).

    An explicit directory wins and must be valid; otherwise the first valid entry of
    `interface_dir_candidates()`. Raises InterfaceError listing every place tried.
    """
    if explicit is not None:
        found = _package_dir(Path(explicit))
        if found is None:
            raise InterfaceError(f'{explicit} holds no {PACKAGE} msg/*.msg files')
        return found
    tried = interface_dir_candidates()
    for candidate in tried:
        found = _package_dir(candidate)
        if found is not None:
            return found
    raise InterfaceError(f'cannot find the {PACKAGE} message definitions; tried '
                         + ', '.join(str(p) for p in tried) + f' (set {ENV_DIR})')


def read_definitions(interface_dir: Path) -> dict[str, str]:
    """Type name -> definition text of every .msg, and of every .srv's request and response."""
    texts = {}
    for path in sorted((interface_dir / 'msg').glob('*.msg')):
        texts[f'{PACKAGE}/msg/{path.stem}'] = path.read_text(encoding='utf-8')
    for path in sorted((interface_dir / 'srv').glob('*.srv')):
        parts = path.read_text(encoding='utf-8').split('\n---')
        if len(parts) != 2:
            raise InterfaceError(f'{path}: a service needs exactly one --- separator')
        texts[f'{PACKAGE}/srv/{path.stem}_Request'] = parts[0]
        texts[f'{PACKAGE}/srv/{path.stem}_Response'] = parts[1].lstrip('-').lstrip('\n')
    return texts


@lru_cache(maxsize=8)
def _cached(interface_dir: Path) -> tuple[Typestore, dict[str, str]]:
    texts = read_definitions(interface_dir)
    types = {}
    for typename, text in texts.items():
        try:
            parsed = get_types_from_msg(text, typename)
        except Exception as exc:  # rosbags raises its own parser errors
            raise InterfaceError(f'{interface_dir}: cannot parse {typename}: {exc}') from exc
        # rosbags' msg parser files every type under pkg/msg/; services keep their pkg/srv/ name
        types.update({typename if name.endswith('/' + typename.split('/')[-1]) else name: value
                      for name, value in parsed.items()})
    typestore = get_typestore(Stores.ROS2_JAZZY)
    typestore.register(types)
    return typestore, texts


def swarm_typestore(interface_dir: str | os.PathLike | None = None) -> Typestore:
    """A Jazzy typestore with every swarm_interfaces type registered (cached per directory).

    Treat it as read-only: it is shared by every caller of the same directory.
    """
    return _cached(find_interface_dir(interface_dir))[0]


def swarm_type_names(interface_dir: str | os.PathLike | None = None) -> tuple[str, ...]:
    """The registered swarm_interfaces type names, e.g. 'swarm_interfaces/msg/SwarmState'."""
    return tuple(_cached(find_interface_dir(interface_dir))[1])


def is_swarm_type(typename: str) -> bool:
    return typename.startswith(f'{PACKAGE}/')


def _short_name(typename: str) -> str:
    """'pkg/msg/Type' -> 'pkg/Type', the spelling of rosbag2's 'MSG:' lines."""
    parts = typename.split('/')
    return f'{parts[0]}/{parts[-1]}' if len(parts) == 3 else typename


def _dependencies(typestore: Typestore, typename: str) -> list[str]:
    """Every message type `typename` uses, depth first, each once."""
    order: list[str] = []

    def visit(name: str) -> None:
        # rosbags' field descriptions, read by their node type's name (Any: a union of tuples)
        fields: list[tuple[str, Any]] = typestore.fielddefs[name][1]
        for _, (nodetype, desc) in fields:
            sub = desc if nodetype.name == 'NAME' else None
            if nodetype.name in ('ARRAY', 'SEQUENCE') and desc[0][0].name == 'NAME':
                sub = desc[0][1]
            if sub is not None and sub not in order:
                order.append(sub)
                visit(sub)

    visit(typename)
    return order


def msg_definition_text(typename: str, interface_dir: str | os.PathLike | None = None) -> str:
    """The self-describing definition of `typename` for a bag's schema record.

    Our own types appear verbatim from their files; standard types as rosbags generates them.
    Parsing the text with rosbags' get_types_from_msg gives back the same types.
    """
    typestore, texts = _cached(find_interface_dir(interface_dir))
    if typename not in typestore.fielddefs:
        raise InterfaceError(f'unknown message type {typename!r}')

    def own_text(name: str) -> str:
        if name in texts:
            return texts[name].rstrip('\n') + '\n'
        # a standard type: rosbags' generated text of the type alone (without its dependencies)
        return typestore.generate_msgdef(name, ros_version=2)[0].split(_SEPARATOR)[0]

    sections = [own_text(typename)]
    for dependency in _dependencies(typestore, typename):
        sections.append(f'{_SEPARATOR}\nMSG: {_short_name(dependency)}\n{own_text(dependency)}')
    return ''.join(sections)


def type_hash(typename: str, interface_dir: str | os.PathLike | None = None) -> str:
    """The RIHS01 type hash rosbag2 stores per topic (REP 2016)."""
    return swarm_typestore(interface_dir).hash_rihs01(typename)
