"""Who may command a robot: the one expected publisher of each robot's command topics, and
the intruders, anything else that publishes on them.

Robot i's commands (`/sbot_<i>/wheel_speeds`, `/sbot_<i>/led`) come from its controller: a
node named `controller` in the namespace `/sbot_<i>` (one process per robot, or all of them in
one process, the same names). Loopback-only discovery keeps other machines out, but any process
of this host that joins the trial's domain can publish there (docs/design.md#threat-model).
The sim and the recorder ask the ROS graph for every command topic's publishers now and then
and give them to `CommandWatch`, which says which are intruders: a publisher with another name
or namespace, or one with the right name whose endpoint (its GID) is not the one first seen
there, a second node posing as the controller.

The graph can list an endpoint before the node that owns it (Fast DDS announces endpoints and
a participant's ROS nodes separately): for a moment its node name and namespace are
`_NODE_NAME_UNKNOWN_` and `_NODE_NAMESPACE_UNKNOWN_`. Such a publisher is judged once its node
is known, or reported as unknown when it stays so for `unknown_grace` looks in a row (a bare
DDS participant never announces a node).

Pure logic on plain values, so it is tested without ROS; the nodes do the graph queries.
"""

from dataclasses import dataclass
import json

COMMAND_TOPICS = ('wheel_speeds', 'led')
CONTROLLER_NAME = 'controller'
#: What the ROS graph says of an endpoint whose node it does not know (yet).
UNKNOWN_NAME = '_NODE_NAME_UNKNOWN_'
UNKNOWN_NAMESPACE = '_NODE_NAMESPACE_UNKNOWN_'
#: Looks in a row (the nodes look every 0.5 s) before a publisher of a node still unknown is
#: reported; discovery completes within a few seconds even on a loaded host.
UNKNOWN_GRACE = 20


@dataclass(frozen=True)
class Endpoint:
    """A publisher as the ROS graph reports it (rclpy's TopicEndpointInfo, as plain values)."""

    node_name: str
    node_namespace: str
    gid: str                          # hex of the endpoint's GID


@dataclass(frozen=True)
class Intruder:
    topic: str
    endpoint: Endpoint
    reason: str
    step: int                         # the sim step (or recorder message count) it was seen at

    def to_json(self) -> str:
        return json.dumps({'topic': self.topic, 'node': self.endpoint.node_name,
                           'namespace': self.endpoint.node_namespace,
                           'gid': self.endpoint.gid, 'reason': self.reason,
                           'step': self.step}, sort_keys=True)


def command_topics(robot_count: int) -> list[tuple[str, str]]:
    """(topic, the namespace of the controller that may publish it) of every robot."""
    return [(f'/sbot_{i}/{name}', f'/sbot_{i}') for i in range(robot_count)
            for name in COMMAND_TOPICS]


class CommandWatch:
    """The publishers seen on every command topic; each intruder reported once."""

    def __init__(self, robot_count: int, unknown_grace: int = UNKNOWN_GRACE) -> None:
        self._expected = dict(command_topics(robot_count))
        self._pinned: dict[str, str] = {}          # topic -> GID of its controller
        self._reported: set[tuple[str, str]] = set()
        self._unknown: dict[tuple[str, str], int] = {}   # (topic, GID) -> looks in a row
        self._unknown_grace = unknown_grace
        self.intruders: list[Intruder] = []

    @property
    def topics(self) -> list[str]:
        return list(self._expected)

    def update(self, topic: str, publishers: list[Endpoint], step: int) -> list[Intruder]:
        """Look at a topic's publishers now; the intruders seen for the first time."""
        namespace = self._expected[topic]
        found = []
        legitimate = [p for p in publishers
                      if p.node_name == CONTROLLER_NAME and p.node_namespace == namespace]
        if topic not in self._pinned and len(legitimate) == 1:
            self._pinned[topic] = legitimate[0].gid
        unknown = {(topic, p.gid) for p in publishers if _unknown(p)}
        for key in [k for k in self._unknown if k[0] == topic and k not in unknown]:
            del self._unknown[key]
        for p in publishers:
            if _unknown(p):
                looks = self._unknown[(topic, p.gid)] = self._unknown.get((topic, p.gid), 0) + 1
                if looks < self._unknown_grace:
                    continue
                reason = (f'a publisher whose node stays unknown after {looks} looks (no ROS '
                          f'node announced) is not {namespace}/{CONTROLLER_NAME}')
            elif p.node_name != CONTROLLER_NAME or p.node_namespace != namespace:
                reason = (f'{p.node_namespace.rstrip("/")}/{p.node_name} is not '
                          f'{namespace}/{CONTROLLER_NAME}')
            elif topic in self._pinned and p.gid != self._pinned[topic]:
                reason = f'a second publisher posing as {namespace}/{CONTROLLER_NAME}'
            else:
                continue
            key = (topic, p.gid)
            if key not in self._reported:
                self._reported.add(key)
                found.append(Intruder(topic, p, reason, step))
        self.intruders.extend(found)
        return found


def _unknown(endpoint: Endpoint) -> bool:
    """Whether the graph does not know (yet) which node owns the endpoint."""
    return endpoint.node_name == UNKNOWN_NAME or endpoint.node_namespace == UNKNOWN_NAMESPACE
