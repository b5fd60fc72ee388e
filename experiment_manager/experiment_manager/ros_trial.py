"""One trial through the ROS graph: simulator, one controller process per robot, recorder.

Every process is started as `ros2 run` would start it (the installed executable, the robot's
namespace, a parameter file), in a ROS domain of this trial's own with discovery kept on
loopback. The manager (this process) follows /sim/swarm_state to score live, show progress and
stop early; it shuts every process down, and leaves none behind, on the trial's end, on Ctrl-C
and when a process dies.
"""

from dataclasses import dataclass
import os
from pathlib import Path
import signal
import subprocess
import sys
import time

import numpy as np
from experiment_manager.ros_domain import (
    lease_domain, local_ros_env, LOCALHOST_PEER_RANGE, write_peers_profile)
from sbot_core.experiments.scoring import ScoreAccumulator, TrialScore
from sbot_core.seeding import controller_seed
from experiment_manager.shm_cleanup import remove_zombie_segments
from sbot_core.experiments.trial_spec import TrialSpec
import yaml

# s without a new step from a recorder still behind the manager before the bag is closed anyway
RECORDER_IDLE_TIMEOUT = 30.0


class TrialFailed(RuntimeError):
    """The trial could not run to its end (a process died, nothing arrived...)."""


def executable(package: str, name: str) -> Path:
    """What `ros2 run PACKAGE NAME` execs: <prefix of PACKAGE>/lib/PACKAGE/NAME."""
    from ament_index_python.packages import get_package_prefix, PackageNotFoundError
    try:
        path = Path(get_package_prefix(package)) / 'lib' / package / name
    except PackageNotFoundError:
        raise TrialFailed(f'package {package} not found on AMENT_PREFIX_PATH: build and source '
                          'the workspace first (make setup; . scripts/env.sh)') from None
    if not path.is_file():
        raise TrialFailed(f'{path} not found: build the workspace first (make setup)')
    return path


@dataclass
class RosTrialResult:
    spec: TrialSpec
    score: TrialScore
    bag: Path
    wall_time: float            # [s]
    steps: int                  # steps seen on /sim/swarm_state
    faults: int                 # robot-steps whose command timed out
    log_dir: Path


def controller_parameters(spec: TrialSpec) -> dict:
    """The controllers' parameter file content: the spec's controller values for every robot
    (`/**`), each robot's seed given on its own command line.

    Lock-stepped, a controller needs no clock: it steps on scans and answers with their stamps.
    Without use_sim_time it does not process /clock every step, which costs about a third of
    its CPU time (docs/performance.md); its stale-input check then runs on wall time, which
    only fires when the simulator really stalls."""
    values = spec.controller_params().as_dict()
    values['use_sim_time'] = False
    return {'/**': {'ros__parameters': values}}


class _Processes:
    """The trial's child processes, each in its own process group, stopped in order."""

    def __init__(self, env: dict, log_dir: Path) -> None:
        self.env = env
        self.log_dir = log_dir
        self.procs: dict[str, subprocess.Popen] = {}
        self._logs = []

    def start(self, name: str, cmd: list, reason: str | None = None) -> subprocess.Popen:
        """Start `name`; with a reason it is a restart, logged after the earlier output."""
        log = open(self.log_dir / f'{name}.log', 'a' if reason else 'w')
        if reason:
            log.write(f'--- restarted by the experiment manager: {reason}\n')
            log.flush()
        self._logs.append(log)
        proc = subprocess.Popen([str(c) for c in cmd], env=self.env, stdout=log,
                                stderr=subprocess.STDOUT, stdin=subprocess.DEVNULL,
                                start_new_session=True)
        self.procs[name] = proc
        return proc

    def cpu_seconds(self, name: str) -> float | None:
        """CPU time [s] the process has used so far; None if it is gone."""
        import psutil
        try:
            times = psutil.Process(self.procs[name].pid).cpu_times()
        except (KeyError, psutil.Error):
            return None
        return times.user + times.system

    def dead(self) -> dict:
        return {n: p.returncode for n, p in self.procs.items() if p.poll() is not None}

    def stop(self, names: list, timeout: float = 10.0) -> None:
        """Ctrl-C (SIGINT) to each, then SIGTERM, then SIGKILL of its process group."""
        live = [self.procs[n] for n in names if n in self.procs]
        for sig, wait in ((signal.SIGINT, timeout), (signal.SIGTERM, 3.0),
                          (signal.SIGKILL, 3.0)):
            live = [p for p in live if p.poll() is None]
            if not live:
                break
            for p in live:
                try:
                    os.killpg(p.pid, sig)
                except ProcessLookupError:
                    pass
            deadline = time.monotonic() + wait
            for p in live:
                try:
                    p.wait(max(0.0, deadline - time.monotonic()))
                except subprocess.TimeoutExpired:
                    pass

    def close(self) -> None:
        self.stop(list(self.procs))
        for log in self._logs:
            log.close()


class TrialGraph:
    """The commands of a trial's simulator and controllers, as `ros2 run` would start them.

    A benchmark substitutes its own (bench/bench_ros_graph.py runs the bare baseline graph
    through the same manager, start-up protocol and recorder).
    """

    def sim_command(self, spec: TrialSpec) -> list:
        return [
            executable('sbot_sim', 'sim'), '--ros-args',
            '-p', f'robot_count:={spec.robots}', '-p', f'seed:={spec.seed}',
            '-p', f'prey_distance:={float(spec.prey_distance)}',
            '-p', f'lockstep:={str(spec.lockstep).lower()}',
            '-p', f'max_steps:={spec.steps}', '-p', 'start_paused:=true',
            '-p', 'state_subscribers:=2',   # the recorder and the manager
            '-p', f'real_time_factor:={float(spec.real_time_factor)}',
            '-p', f'camera_range_noise:={float(spec.camera_range_noise)}',
            '-p', f'camera_colour_noise:={float(spec.camera_colour_noise)}',
            '-p', f'proximity_noise:={float(spec.proximity_noise)}',
            '-p', f'r_init:={float(spec.r_init)}']

    def controller_commands(self, spec: TrialSpec, params_file: Path) -> list:
        """(process name, command) pairs: one process per robot, or one for all."""
        seeds = [controller_seed(spec.seed, i) for i in range(spec.robots)]
        if spec.single_process:
            return [('controllers', [
                executable('sbot_controller', 'controllers'), '--robots', spec.robots,
                '--seeds', ','.join(str(s) for s in seeds), '--params-file', params_file])]
        return [(f'controller_{i}', [
            executable('sbot_controller', 'controller'), '--ros-args',
            '-r', f'__ns:=/sbot_{i}', '--params-file', params_file, '-p', f'seed:={seed}'])
            for i, seed in enumerate(seeds)]


def run_ros_trial(spec: TrialSpec, bag: Path, progress=None, log_dir: Path | None = None,
                  startup_timeout: float = 120.0, stall_timeout: float = 60.0,
                  graph: TrialGraph | None = None) -> RosTrialResult:
    """Run `spec` through the ROS graph, recording `bag` (a folder that must not exist).

    `progress(step, steps, score)` is called for every SwarmState received.
    """
    import rclpy
    from rclpy.executors import SingleThreadedExecutor
    from rclpy.qos import QoSProfile, ReliabilityPolicy
    from std_msgs.msg import String, UInt64
    from std_srvs.srv import Trigger
    from swarm_interfaces.msg import SwarmState

    from experiment_manager.recorder_node import trial_topics

    bag = Path(bag)
    if bag.exists():
        raise TrialFailed(f'bag {bag} exists already; choose another --bag or remove it')
    bag.parent.mkdir(parents=True, exist_ok=True)
    log_dir = Path(log_dir) if log_dir else bag.with_name(bag.name + '_logs')
    log_dir.mkdir(parents=True, exist_ok=True)
    params_file = log_dir / 'controller_params.yaml'
    params_file.write_text(yaml.safe_dump(controller_parameters(spec), sort_keys=False))
    spec_file = log_dir / 'trial.yaml'
    spec_file.write_text(yaml.safe_dump(spec.to_dict(), sort_keys=False))

    started = time.perf_counter()
    # Segments of killed Fast DDS processes can hang the new ones (see shm_cleanup).
    remove_zombie_segments()
    lease = lease_domain()
    # More processes than rmw_fastrtps' loopback peer range would not all find each other.
    participants = (1 if spec.single_process else spec.robots) + 3   # + sim, recorder, manager
    if participants > LOCALHOST_PEER_RANGE and os.environ.get('FASTRTPS_DEFAULT_PROFILES_FILE'):
        print(f'experiment: {participants} ROS processes with your own '
              f'FASTRTPS_DEFAULT_PROFILES_FILE: unless it lists their discovery peers, some '
              f'will not find each other on loopback', file=sys.stderr)
    env = local_ros_env(lease.domain_id, peers_profile=write_peers_profile(
        log_dir / 'fastdds_peers.xml', lease.domain_id, participants))
    procs = _Processes(env, log_dir)
    context = rclpy.Context()
    node = None
    accumulator = ScoreAccumulator(seed=spec.seed, strategy=spec.strategy)
    seen = {'step': -1, 'recorded': -1, 'unmatched': None, 'faults': 0, 'nest': None,
            'prey': None}
    try:
        # The manager's own node first: same domain, loopback discovery (read by rclpy.init).
        os.environ['ROS_AUTOMATIC_DISCOVERY_RANGE'] = 'LOCALHOST'
        rclpy.init(context=context, domain_id=lease.domain_id,
                   signal_handler_options=rclpy.signals.SignalHandlerOptions.NO)
        node = rclpy.create_node('experiment_manager', context=context)
        executor = SingleThreadedExecutor(context=context)
        executor.add_node(node)
        done = {'flag': False}

        def on_state(msg: SwarmState) -> None:
            positions = np.array([(r.x, r.y) for r in msg.robots])
            colours = np.array([r.colour for r in msg.robots], dtype=np.uint8)
            prey = (msg.prey.x, msg.prey.y) if msg.has_prey else None
            seen['nest'], seen['prey'] = (msg.nest.x, msg.nest.y), prey
            score = accumulator.add(msg.step, positions, colours, seen['nest'], prey)
            seen['step'] = msg.step
            seen['faults'] += sum(1 for r in msg.robots if r.fault)
            if progress is not None:
                progress(msg.step, spec.steps, score)
            if msg.step >= spec.steps or (spec.stop_on_success and score.prey_reached):
                done['flag'] = True

        state_sub = node.create_subscription(
            SwarmState, '/sim/swarm_state', on_state,
            QoSProfile(depth=1000, reliability=ReliabilityPolicy.RELIABLE))
        node.create_subscription(String, '/sim/faults', lambda m: node.get_logger().warning(
            m.data), 10)
        start_client = node.create_client(Trigger, '/sim/start')
        node.create_subscription(UInt64, '/recorder/swarm_state_step',
                                 lambda m: seen.__setitem__('recorded', m.data),
                                 QoSProfile(depth=10, reliability=ReliabilityPolicy.RELIABLE))
        node.create_subscription(UInt64, '/recorder/unmatched',
                                 lambda m: seen.__setitem__('unmatched', m.data),
                                 QoSProfile(depth=10, reliability=ReliabilityPolicy.RELIABLE))

        procs.start('recorder', [
            executable('experiment_manager', 'recorder'), '--ros-args',
            '-p', f'bag:={bag}', '-p', f'robot_count:={spec.robots}',
            '-p', f'record_sensors:={str(spec.record_sensors).lower()}',
            '-p', f'spec_file:={spec_file}'])
        graph = graph or TrialGraph()
        controller_commands = dict(graph.controller_commands(spec, params_file))
        for name, cmd in controller_commands.items():
            procs.start(name, cmd)
        procs.start('sim', graph.sim_command(spec))

        # Step 0 only once everything that must hear it is connected, as the receiving ends
        # see it: the recorder on every topic it records (its own matched counts), this
        # manager; the sim then waits for its links to the controllers.
        deadline = time.monotonic() + startup_timeout
        restart_at = time.monotonic() + startup_timeout * RESTART_AFTER
        restarts: dict[str, int] = {}
        cpu_seen: dict[str, tuple[float, float]] = {}
        while True:
            missing = []
            if seen['unmatched'] is None:
                missing.append('recorder: no /recorder/unmatched report yet')
            elif seen['unmatched']:
                missing.append(f'recorder: {seen["unmatched"]} topics without a matched '
                               'publisher')
            if state_sub.get_publisher_count() == 0:
                missing.append('manager <- /sim/swarm_state')
            if not start_client.service_is_ready():
                missing.append('/sim/start')
            if not missing:
                break
            dead = procs.dead()
            if dead:
                name = sorted(dead)[0]
                raise TrialFailed(f'{name} exited with {dead[name]} during start-up '
                                  f'(log: {log_dir / (name + ".log")})')
            if time.monotonic() > restart_at:
                restart_at = time.monotonic() + HUNG_CHECK_S
                _restart_hung_controllers(node, spec, controller_commands, procs, restarts,
                                          cpu_seen)
            if time.monotonic() > deadline:
                # Which topics, as far as the graph shows (names for the message only).
                missing += _unconnected(node, trial_topics(spec.robots, spec.record_sensors))
                raise TrialFailed(f'start-up incomplete after {startup_timeout} s: '
                                  f'{", ".join(missing[:5])}{" ..." if len(missing) > 5 else ""}'
                                  f' (logs: {log_dir})')
            executor.spin_once(timeout_sec=0.1)
        start_future = start_client.call_async(Trigger.Request())
        executor.spin_until_future_complete(start_future, timeout_sec=10.0)

        last_progress = time.monotonic()
        first_deadline = time.monotonic() + startup_timeout
        last_step = -1
        while not done['flag']:
            executor.spin_once(timeout_sec=0.05)
            dead = procs.dead()
            if 'sim' in dead or 'recorder' in dead:
                which = 'sim' if 'sim' in dead else 'recorder'
                raise TrialFailed(f'the {which} process exited with {dead[which]} '
                                  f'(log: {log_dir / (which + ".log")})')
            for name in controller_commands:
                if name in dead and not seen.get(f'dead_{name}'):
                    seen[f'dead_{name}'] = True
                    node.get_logger().error(
                        f'{name} exited with {dead[name]}; the simulator stops its wheels '
                        f'(log: {log_dir / (name + ".log")})')
            now = time.monotonic()
            if seen['step'] != last_step:
                last_step, last_progress = seen['step'], now
            elif seen['step'] < 0 and now > first_deadline:
                raise TrialFailed(f'no /sim/swarm_state within {startup_timeout} s '
                                  f'(logs: {log_dir})')
            elif seen['step'] >= 0 and now - last_progress > stall_timeout:
                raise TrialFailed(f'the trial stalled at step {seen["step"]} '
                                  f'(logs: {log_dir})')
    finally:
        # The recorder must write every step this manager saw before it closes the bag. After
        # the last step the sim is idle (max_steps), and its writer must stay alive until the
        # recorder has the samples: a lagging recorder would lose what a stopped writer had not
        # delivered. Otherwise (stop on success, an interrupted trial) the sim stops first so
        # that nothing new comes.
        sim_idle = seen['step'] >= spec.steps and 'sim' not in procs.dead()
        if not sim_idle:
            procs.stop(['sim'])
        if node is not None:
            _wait_for_recorder(executor, seen, procs)
        if sim_idle:
            procs.stop(['sim'])
        procs.stop(['recorder'], timeout=30.0)
        procs.close()
        if bag.is_dir() and not (bag / 'metadata.yaml').exists():
            # The recorder died without closing the bag: rebuild what it had flushed.
            from sbot_core.bags.errors import BagError
            from sbot_core.bags.recovery import recover_bag
            try:
                recover_bag(bag)
            except BagError as exc:
                print(f'experiment: {exc}', file=sys.stderr)
        if node is not None:
            node.destroy_node()
        if context.ok():
            rclpy.shutdown(context=context)
        lease.release()
    score = accumulator.result(t_exp=spec.duration)
    return RosTrialResult(spec, score, bag, time.perf_counter() - started, seen['step'] + 1,
                          seen['faults'], log_dir)


def _wait_for_recorder(executor, seen: dict, procs: _Processes,
                       idle_timeout: float = RECORDER_IDLE_TIMEOUT) -> None:
    """Spin until the recorder reports the manager's last step, it dies, or it stops advancing.

    No overall deadline: a recorder far behind under load still gets to write everything, as
    long as it keeps reporting progress.
    """
    last, last_change = seen['recorded'], time.monotonic()
    while seen['recorded'] < seen['step'] and 'recorder' not in procs.dead():
        executor.spin_once(timeout_sec=0.05)
        if seen['recorded'] != last:
            last, last_change = seen['recorded'], time.monotonic()
        elif time.monotonic() - last_change > idle_timeout:
            print(f'experiment: the recorder stopped at step {seen["recorded"]} of '
                  f'{seen["step"]} for {idle_timeout:.0f} s; closing the bag', file=sys.stderr)
            return


#: From this fraction of the start-up timeout on, every HUNG_CHECK_S a controller process whose
#: endpoints are not all in the ROS graph and that used less than HUNG_CPU_S of CPU since the
#: last check is restarted, at most MAX_RESTARTS times (see _restart_hung_controllers). One
#: that is merely slow (50 processes importing on 2 cores) is busy, so it is left alone.
RESTART_AFTER = 1.0 / 3.0
HUNG_CHECK_S = 10.0     # [s]
HUNG_CPU_S = 0.1        # [s]
MAX_RESTARTS = 2

#: The endpoints a robot's controller creates: (topic under /sbot_i, published by it).
CONTROLLER_ENDPOINTS = (('camera_scan', False), ('proximity', False), ('wheel_speeds', True),
                        ('led', True), ('status', True))


def _silent_robots(node, robots: int) -> list[int]:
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


def _restart_hung_controllers(node, spec: TrialSpec, commands: dict, procs: _Processes,
                              restarts: dict, cpu_seen: dict) -> None:
    """Restart the controller processes that are silent in the graph and idle.

    A Fast DDS 2.14 participant can block for good on a shared-memory port mutex while it
    creates its endpoints, when another process holds the port it picked (docs/performance.md,
    50 controller processes). The sim is still paused: no robot has stepped, so a restarted
    controller (same command, same seed) gives the same trial.
    """
    silent = _silent_robots(node, spec.robots)
    if spec.single_process:
        names = ['controllers'] if silent and 'controllers' in commands else []
    else:
        names = [f'controller_{i}' for i in silent if f'controller_{i}' in commands]
    now = time.monotonic()
    hung = []
    for name in names:
        cpu = procs.cpu_seconds(name)
        before = cpu_seen.get(name)
        cpu_seen[name] = (now, cpu)
        if cpu is None or before is None or before[1] is None or restarts.get(name, 0) >= \
                MAX_RESTARTS:
            continue
        if now - before[0] >= 0.9 * HUNG_CHECK_S and cpu - before[1] < HUNG_CPU_S:
            hung.append(name)
    if not hung:
        return
    procs.stop(hung, timeout=2.0)
    for name in hung:
        restarts[name] = restarts.get(name, 0) + 1
        reason = (f'its ROS endpoints had not appeared and it used no CPU for '
                  f'{HUNG_CHECK_S:.0f} s (restart {restarts[name]} of {MAX_RESTARTS})')
        node.get_logger().warning(f'{name}: {reason}; restarting it')
        procs.start(name, commands[name], reason=reason)
        cpu_seen.pop(name, None)


def _unconnected(node, recorded: dict) -> list:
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
