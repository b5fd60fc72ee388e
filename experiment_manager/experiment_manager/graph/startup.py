"""Start-up: step 0 only once everything that must hear it is connected, and the restart of a
controller process that hangs while it joins the graph.

Connected as the receiving ends see it: the recorder on every topic it records (its own matched
counts), this manager on /sim/swarm_state, and /sim/start served; the sim then waits for its own
links to the controllers. The sim is paused until then, so no robot has stepped and a restarted
controller (same command, same seed) gives the same trial.
"""

from dataclasses import dataclass
import time

from sbot_core.experiments.trial_spec import TrialSpec

from experiment_manager.graph.errors import TrialFailed
from experiment_manager.graph.files import TrialFiles
from experiment_manager.graph.launcher import Launcher
from experiment_manager.graph.monitor import TrialMonitor
from experiment_manager.graph.processes import ProcessSpec

#: The endpoints a robot's controller creates: (topic under /sbot_i, published by it).
CONTROLLER_ENDPOINTS = (('camera_scan', False), ('proximity', False), ('wheel_speeds', True),
                        ('led', True), ('status', True))


@dataclass(frozen=True)
class HungControllerPolicy:
    """From `after` (a fraction of the start-up timeout) on, every `check_every_s` a controller
    process whose endpoints are not all in the ROS graph and that used less than `idle_cpu_s`
    of CPU since the last check is restarted, at most `max_restarts` times. One that is merely
    slow (50 processes importing on 2 cores) is busy, so it is left alone.

    Why: a Fast DDS 2.14 participant can block for good on a shared-memory port mutex while it
    creates its endpoints, when another process holds the port it picked (docs/performance.md,
    50 controller processes)."""

    after: float = 1.0 / 3.0
    check_every_s: float = 10.0     # [s]
    idle_cpu_s: float = 0.1         # [s]
    max_restarts: int = 2


@dataclass
class _Watch:
    """One controller process under the policy."""

    restarts: int = 0
    checked_at: float | None = None     # [s] monotonic time of the last check
    cpu: float | None = None            # [s] its CPU time then


def silent_robots(node, robots: int) -> list[int]:
    """Robots whose controller endpoints are not all in the ROS graph yet."""
    silent = []
    for i in range(robots):
        for topic, published in CONTROLLER_ENDPOINTS:
            name = f'/sbot_{i}/{topic}'
            infos = (node.get_publishers_info_by_topic(name) if published
                     else node.get_subscriptions_info_by_topic(name))
            if not any(info.node_name == 'controller' for info in infos):
                silent.append(i)
                break
    return silent


class HungControllers:
    """The restart policy applied to a trial's controller processes."""

    def __init__(self, controllers: list[ProcessSpec], robots: int, launcher: Launcher,
                 monitor: TrialMonitor, policy: HungControllerPolicy = HungControllerPolicy(),
                 clock=time.monotonic) -> None:
        self.controllers = controllers
        self.robots = robots
        self.launcher = launcher
        self.monitor = monitor
        self.policy = policy
        self.clock = clock
        self._watch = {p.name: _Watch() for p in controllers}

    def check(self) -> list[str]:
        """Restart the controller processes that are silent in the graph and idle; their
        names."""
        silent = set(silent_robots(self.monitor.node, self.robots))
        now = self.clock()
        hung = []
        for process in self.controllers:
            if not silent & set(process.robots):
                continue
            watch = self._watch[process.name]
            cpu = self.launcher.cpu_seconds(process.name)
            before_at, before_cpu = watch.checked_at, watch.cpu
            watch.checked_at, watch.cpu = now, cpu
            if cpu is None or before_at is None or before_cpu is None \
                    or watch.restarts >= self.policy.max_restarts:
                continue
            if now - before_at >= 0.9 * self.policy.check_every_s \
                    and cpu - before_cpu < self.policy.idle_cpu_s:
                hung.append(process)
        if hung:
            self.launcher.stop([p.name for p in hung], timeout=2.0)
        for process in hung:
            watch = self._watch[process.name]
            watch.restarts += 1
            reason = (f'its ROS endpoints had not appeared and it used no CPU for '
                      f'{self.policy.check_every_s:.0f} s (restart {watch.restarts} of '
                      f'{self.policy.max_restarts})')
            self.monitor.warning(f'{process.name}: {reason}; restarting it')
            self.launcher.start(process, reason=reason)
            watch.checked_at = watch.cpu = None
        return [p.name for p in hung]


def unconnected(node, recorded: dict) -> list[str]:
    """What is not yet in the ROS graph: a recorder subscription or its topic's publisher."""
    from experiment_manager.recorder_node import OPTIONAL_TOPICS
    missing = []
    for topic in recorded:
        if topic in OPTIONAL_TOPICS:
            continue   # published only on a fault
        subs = node.get_subscriptions_info_by_topic(topic)
        if not any(info.node_name == 'recorder' for info in subs):
            missing.append(f'recorder <- {topic}')
        elif not node.get_publishers_info_by_topic(topic):
            missing.append(f'publisher of {topic}')
    return missing


def wait_until_connected(spec: TrialSpec, files: TrialFiles, monitor: TrialMonitor,
                         launcher: Launcher, hung: HungControllers, timeout: float) -> None:
    """Spin until nothing is missing; TrialFailed when a process dies or after `timeout`."""
    deadline = time.monotonic() + timeout
    restart_at = time.monotonic() + timeout * hung.policy.after
    while True:
        missing = monitor.gaps()
        if not missing:
            return
        dead = launcher.dead()
        if dead:
            name = sorted(dead)[0]
            raise TrialFailed(f'{name} exited with {dead[name]} during start-up '
                              f'(log: {files.log(name)})')
        if time.monotonic() > restart_at:
            restart_at = time.monotonic() + hung.policy.check_every_s
            hung.check()
        if time.monotonic() > deadline:
            from experiment_manager.recorder_node import trial_topics
            # Which topics, as far as the graph shows (names for the message only).
            missing += unconnected(monitor.node, trial_topics(spec.robots, spec.record_sensors))
            raise TrialFailed(f'start-up incomplete after {timeout} s: '
                              f'{", ".join(missing[:5])}{" ..." if len(missing) > 5 else ""}'
                              f' (logs: {files.log_dir})')
        monitor.spin_once(0.1)
