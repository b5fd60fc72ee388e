"""One trial through the ROS graph: simulator, one controller process per robot, recorder.

The run reads as its phases: prepare (files, the process table), start (domain, the manager's
node, the processes), wait until connected, follow /sim/swarm_state (live score, progress, the
trial's end, a dead or stalled process), shut down. The manager shuts every process down, and
leaves none behind, on the trial's end, on Ctrl-C and SIGTERM (a second one included) and when
a process dies; killed outright, its processes die with it.
"""

from dataclasses import dataclass, field
from pathlib import Path
import sys
import time

from sbot_core.experiments.scoring import TrialScore
from sbot_core.experiments.trial_spec import TrialSpec

from experiment_manager.graph.domain import lease_trial_domain, TrialDomain
from experiment_manager.graph.errors import TrialFailed
from experiment_manager.graph.files import TrialFiles
from experiment_manager.graph.launcher import Launcher
from experiment_manager.graph.monitor import TrialMonitor
from experiment_manager.graph.processes import (
    by_role, CONTROLLER, ProcessSpec, RECORDER, SIM, TrialGraph)
from experiment_manager.graph.signals import SignalGuard
from experiment_manager.graph.startup import HungControllers, wait_until_connected
from experiment_manager.shm_cleanup import remove_zombie_segments

#: [s] without a new step from a recorder still behind the manager before the bag is closed
#: anyway.
RECORDER_IDLE_TIMEOUT = 30.0


@dataclass
class RosTrialResult:
    spec: TrialSpec
    score: TrialScore
    bag: Path
    wall_time: float            # [s]
    steps: int                  # steps seen on /sim/swarm_state
    faults: int                 # robot-steps whose command timed out
    log_dir: Path
    #: publishers of robots' commands other than their controllers (TrialProgress.intruders)
    intruders: list[dict] = field(default_factory=list)


def run_ros_trial(spec: TrialSpec, bag: Path, progress=None, log_dir: Path | None = None,
                  startup_timeout: float = 120.0, stall_timeout: float = 60.0,
                  graph: TrialGraph | None = None) -> RosTrialResult:
    """Run `spec` through the ROS graph, recording `bag` (a folder that must not exist).

    `progress(step, steps, score)` is called for every SwarmState received.
    """
    files = TrialFiles.prepare(spec, bag, log_dir)
    table = (graph or TrialGraph()).processes(spec, files)
    started = time.perf_counter()
    run = TrialRun(spec, files, table, progress)
    with SignalGuard() as signals:
        try:
            run.start()
            run.wait_until_connected(startup_timeout)
            run.follow(startup_timeout, stall_timeout)
        except Exception:
            signals.interruption_lost()     # a signal's KeyboardInterrupt that rclpy re-raised
            raise
        finally:
            signals.clean_up()
            run.shut_down()
    state = run.monitor.state
    return RosTrialResult(spec, run.monitor.score(), files.bag, time.perf_counter() - started,
                          state.step + 1, state.faults, files.log_dir, list(state.intruders))


class TrialRun:
    """The phases of one run; `shut_down` undoes whatever the others got to."""

    def __init__(self, spec: TrialSpec, files: TrialFiles, table: list[ProcessSpec],
                 progress=None) -> None:
        self.spec = spec
        self.files = files
        self.table = table
        (self.sim,) = by_role(table, SIM)
        (self.recorder,) = by_role(table, RECORDER)
        self.controllers = by_role(table, CONTROLLER)
        self.monitor = TrialMonitor(spec, progress)
        self.domain: TrialDomain | None = None
        self.launcher: Launcher | None = None

    def start(self) -> None:
        # Segments of killed Fast DDS processes can hang the new ones (see shm_cleanup).
        remove_zombie_segments()
        self.domain = lease_trial_domain(self.files, participants=len(self.table) + 1)
        self.launcher = Launcher(self.domain.env, self.files, self.domain.lease_fd)
        self.monitor.open(self.domain.domain_id)     # the manager's node first
        for process in self.table:
            self.launcher.start(process)

    @property
    def started(self) -> Launcher:
        """The launcher of the processes that `start` began: every later phase needs it."""
        assert self.launcher is not None, 'start() first'
        return self.launcher

    def wait_until_connected(self, timeout: float) -> None:
        """Step 0 only once everything that must hear it is connected; then start the sim."""
        hung = HungControllers(self.controllers, self.spec.robots, self.started, self.monitor)
        wait_until_connected(self.spec, self.files, self.monitor, self.started, hung, timeout)
        self.monitor.start_sim()

    def follow(self, startup_timeout: float, stall_timeout: float) -> None:
        """Spin until the trial's end; TrialFailed when the sim or the recorder dies, or when
        no step comes. A dead controller is reported once: the sim stops its wheels."""
        state = self.monitor.state
        reported = set()
        last_progress = time.monotonic()
        first_deadline = time.monotonic() + startup_timeout
        last_step = -1
        while not state.done:
            self.monitor.spin_once(0.05)
            dead = self.started.dead()
            for process in (self.sim, self.recorder):
                if process.name in dead:
                    raise TrialFailed(f'the {process.role} process exited with '
                                      f'{dead[process.name]} '
                                      f'(log: {self.files.log(process.name)})')
            for process in self.controllers:
                if process.name in dead and process.name not in reported:
                    reported.add(process.name)
                    self.monitor.error(
                        f'{process.name} exited with {dead[process.name]}; the simulator stops '
                        f'its wheels (log: {self.files.log(process.name)})')
            now = time.monotonic()
            if state.step != last_step:
                last_step, last_progress = state.step, now
            elif state.step < 0 and now > first_deadline:
                raise TrialFailed(f'no /sim/swarm_state within {startup_timeout} s '
                                  f'(logs: {self.files.log_dir})')
            elif state.step >= 0 and now - last_progress > stall_timeout:
                raise TrialFailed(f'the trial stalled at step {state.step} '
                                  f'(logs: {self.files.log_dir})')

    def shut_down(self) -> None:
        try:
            if self.launcher is not None:
                self._stop_processes()
                self._finish_bag()
        finally:
            self.monitor.close()
            if self.domain is not None:
                self.domain.release()

    def _stop_processes(self) -> None:
        """The recorder must write every step this manager saw before it closes the bag. After
        the last step the sim is idle (max_steps), and its writer must stay alive until the
        recorder has the samples: a lagging recorder would lose what a stopped writer had not
        delivered. Otherwise (stop on success, an interrupted trial) the sim stops first so
        that nothing new comes."""
        launcher, sim = self.started, [self.sim.name]
        sim_idle = self.monitor.state.step >= self.spec.steps and self.sim.name not in \
            launcher.dead()
        if not sim_idle:
            launcher.stop(sim)
        if self.monitor.is_open:
            self._wait_for_recorder()
        if sim_idle:
            launcher.stop(sim)
        launcher.stop([self.recorder.name], timeout=30.0)
        launcher.close()

    def _wait_for_recorder(self, idle_timeout: float = RECORDER_IDLE_TIMEOUT) -> None:
        """Spin until the recorder reports the manager's last step, it dies, or it stops
        advancing.

        No overall deadline: a recorder far behind under load still gets to write everything,
        as long as it keeps reporting progress.
        """
        state = self.monitor.state
        last, last_change = state.recorded, time.monotonic()
        while state.recorded < state.step and self.recorder.name not in self.started.dead():
            self.monitor.spin_once(0.05)
            if state.recorded != last:
                last, last_change = state.recorded, time.monotonic()
            elif time.monotonic() - last_change > idle_timeout:
                print(f'experiment: the recorder stopped at step {state.recorded} of '
                      f'{state.step} for {idle_timeout:.0f} s; closing the bag', file=sys.stderr)
                return

    def _finish_bag(self) -> None:
        """A recorder that died without closing the bag: rebuild what it had flushed."""
        bag = self.files.bag
        if bag.is_dir() and not (bag / 'metadata.yaml').exists():
            from sbot_core.bags.errors import BagError
            from sbot_core.bags.recovery import recover_bag
            try:
                recover_bag(bag)
            except BagError as exc:
                print(f'experiment: {exc}', file=sys.stderr)
