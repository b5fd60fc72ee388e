"""The manager's own node in the trial's domain: it follows /sim/swarm_state (the live score,
progress, the trial's end), the sim's intruder reports and the recorder's reports, and starts
the paused sim."""

from dataclasses import dataclass, field
import json
import os
from typing import Any

import numpy as np
from sbot_core.experiments.scoring import ScoreAccumulator, TrialScore
from sbot_core.experiments.trial_spec import TrialSpec


@dataclass
class TrialProgress:
    """What the manager has heard of the trial so far."""

    step: int = -1                  # the last /sim/swarm_state step
    recorded: int = -1              # the last step the recorder reports written
    unmatched: int | None = None    # recorded topics still without a matched publisher
    faults: int = 0                 # robot-steps whose command timed out
    done: bool = False              # the last step, or success under stop_on_success
    #: publishers of robots' commands that are not their controllers, as the sim reports them
    #: on /sim/intruders (sbot_core.command_watch): topic, node, namespace, gid, reason, step
    intruders: list[dict] = field(default_factory=list)


class TrialMonitor:
    """Nothing of ROS until `open()`, so that `close()` can always be called."""

    def __init__(self, spec: TrialSpec, progress=None) -> None:
        self.spec = spec
        self.progress = progress
        self.state = TrialProgress()
        # rclpy's objects, made in open() (rclpy is not type-checked: mypy.ini)
        self.node: Any = None
        self._context: Any = None
        self._executor: Any = None
        self._accumulator = ScoreAccumulator(seed=spec.seed, strategy=spec.strategy)

    def open(self, domain_id: int) -> None:
        import rclpy
        from rclpy.executors import SingleThreadedExecutor
        from rclpy.qos import QoSProfile, ReliabilityPolicy
        from std_msgs.msg import String, UInt64
        from std_srvs.srv import Trigger
        from swarm_interfaces.msg import SwarmState

        self._context = rclpy.Context()
        # Same domain as the trial, discovery on loopback (read by rclpy.init); no signal
        # handlers of rclpy's: Ctrl-C is the manager's to handle.
        os.environ['ROS_AUTOMATIC_DISCOVERY_RANGE'] = 'LOCALHOST'
        rclpy.init(context=self._context, domain_id=domain_id,
                   signal_handler_options=rclpy.signals.SignalHandlerOptions.NO)
        node = self.node = rclpy.create_node('experiment_manager', context=self._context)
        self._executor = SingleThreadedExecutor(context=self._context)
        self._executor.add_node(node)
        reliable = QoSProfile(depth=10, reliability=ReliabilityPolicy.RELIABLE)
        self._state_sub = node.create_subscription(
            SwarmState, '/sim/swarm_state', self._on_state,
            QoSProfile(depth=1000, reliability=ReliabilityPolicy.RELIABLE))
        node.create_subscription(String, '/sim/faults',
                                 lambda m: node.get_logger().warning(m.data), 10)
        node.create_subscription(String, '/sim/intruders', self._on_intruder,
                                 QoSProfile(depth=100, reliability=ReliabilityPolicy.RELIABLE))
        self._start_client = node.create_client(Trigger, '/sim/start')
        node.create_subscription(UInt64, '/recorder/swarm_state_step',
                                 lambda m: setattr(self.state, 'recorded', m.data), reliable)
        node.create_subscription(UInt64, '/recorder/unmatched',
                                 lambda m: setattr(self.state, 'unmatched', m.data), reliable)

    def _on_state(self, msg) -> None:
        positions = np.array([(r.x, r.y) for r in msg.robots])
        colours = np.array([r.colour for r in msg.robots], dtype=np.uint8)
        prey = (msg.prey.x, msg.prey.y) if msg.has_prey else None
        score = self._accumulator.add(msg.step, positions, colours, (msg.nest.x, msg.nest.y),
                                      prey)
        self.state.step = msg.step
        self.state.faults += sum(1 for r in msg.robots if r.fault)
        if self.progress is not None:
            self.progress(msg.step, self.spec.steps, score)
        if msg.step >= self.spec.steps or (self.spec.stop_on_success and score.prey_reached):
            self.state.done = True

    def _on_intruder(self, msg) -> None:
        """Keep the sim's report; one that is not the JSON object it should be is kept as
        text, never dropped."""
        try:
            report = json.loads(msg.data)
            if not isinstance(report, dict):
                raise ValueError('not an object')
        except ValueError:
            report = {'topic': '', 'node': '', 'namespace': '', 'reason': msg.data}
        self.state.intruders.append(report)
        self.node.get_logger().error(
            f'intruder on {report.get("topic")}: {report.get("reason")}')

    @property
    def is_open(self) -> bool:
        return self.node is not None

    def spin_once(self, timeout: float) -> None:
        self._executor.spin_once(timeout_sec=timeout)

    def gaps(self) -> list[str]:
        """What this manager still waits for before step 0: the recorder matched on every
        topic it records (its own count), /sim/swarm_state matched here, /sim/start."""
        missing = []
        if self.state.unmatched is None:
            missing.append('recorder: no /recorder/unmatched report yet')
        elif self.state.unmatched:
            missing.append(f'recorder: {self.state.unmatched} topics without a matched '
                           'publisher')
        if self._state_sub.get_publisher_count() == 0:
            missing.append('manager <- /sim/swarm_state')
        if not self._start_client.service_is_ready():
            missing.append('/sim/start')
        return missing

    def start_sim(self, timeout: float = 10.0) -> None:
        from std_srvs.srv import Trigger
        future = self._start_client.call_async(Trigger.Request())
        self._executor.spin_until_future_complete(future, timeout_sec=timeout)

    def warning(self, text: str) -> None:
        self.node.get_logger().warning(text)

    def error(self, text: str) -> None:
        self.node.get_logger().error(text)

    def score(self) -> TrialScore:
        return self._accumulator.result(t_exp=self.spec.duration)

    def close(self) -> None:
        if self.node is not None:
            self.node.destroy_node()
        if self._context is not None and self._context.ok():
            import rclpy
            rclpy.shutdown(context=self._context)
