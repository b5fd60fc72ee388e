"""The process set of a trial: one table of every process the manager starts.

An entry says what `ros2 run` (or a launch file's Node action) would be given: package and
executable, arguments, namespace, parameter files and parameters, extra environment; and what
the manager needs besides: the process's role, the robots it runs controllers for, and the
signal it gets when the manager dies. Entries are plain data, started exactly as they read, so
that launch files can be generated from this table or checked against it.
"""

from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
import signal

from sbot_core.experiments.trial_spec import TrialSpec
from sbot_core.seeding import controller_seed
import yaml

from experiment_manager.graph.errors import TrialFailed
from experiment_manager.graph.files import TrialFiles

SIM, CONTROLLER, RECORDER = 'sim', 'controller', 'recorder'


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


def ros_value(value) -> str:
    """A parameter value as `-p name:=value` spells it (YAML: true/false, not True/False)."""
    return str(value).lower() if isinstance(value, bool) else str(value)


@dataclass(frozen=True)
class ParamsFile:
    """A ROS parameter file the trial writes: its path and its content."""

    path: Path
    content: Mapping    # node name pattern -> {'ros__parameters': {...}}

    def write(self) -> None:
        Path(self.path).write_text(yaml.safe_dump(dict(self.content), sort_keys=False))


@dataclass(frozen=True)
class ProcessSpec:
    """One process of the trial, as it is started."""

    name: str                                   # unique in the trial; also its log's name
    role: str                                   # SIM, CONTROLLER or RECORDER
    package: str | None                         # None: `executable` is a command or a path
    executable: str
    #: Before any ROS arguments; a ParamsFile stands for its path.
    arguments: tuple = ()
    namespace: str | None = None                # -r __ns:=...
    params_files: tuple[ParamsFile, ...] = ()   # --params-file ...
    parameters: Mapping = field(default_factory=dict)   # -p name:=value, in this order
    env: Mapping = field(default_factory=dict)  # on top of the trial's ROS environment
    robots: tuple[int, ...] = ()                # the robots whose controllers it runs
    #: Sent to it when the manager dies, however: SIGTERM lets it close what it writes.
    death_signal: int = signal.SIGKILL
    prefix: tuple = ()                          # a wrapper command, as launch's `prefix`

    def command(self) -> list[str]:
        """The command line (the installed executable resolved as `ros2 run` does)."""
        exe = executable(self.package, self.executable) if self.package else self.executable
        ros = []
        if self.namespace:
            ros += ['-r', f'__ns:={self.namespace}']
        for params in self.params_files:
            ros += ['--params-file', str(params.path)]
        for name, value in self.parameters.items():
            ros += ['-p', f'{name}:={ros_value(value)}']
        args = [a.path if isinstance(a, ParamsFile) else a for a in self.arguments]
        return [str(c) for c in (*self.prefix, exe, *args, *(['--ros-args'] if ros else []),
                                 *ros)]

    def files(self) -> list[ParamsFile]:
        """The parameter files it reads, which must exist before it starts."""
        return [*self.params_files, *(a for a in self.arguments if isinstance(a, ParamsFile))]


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


class TrialGraph:
    """The processes of a trial, as `ros2 run` would start them, in their start order.

    Managed (`experiment trial`), the sim waits paused until the manager, which follows the
    trial on its own node, calls /sim/start. Unmanaged (the launch files: nothing calls
    /sim/start), it starts by itself once the recorder, if there is one, hears step 0 and
    every controller is connected. Nothing else differs.

    A benchmark or a test substitutes its own sim or controllers (bench/bench_ros_graph.py runs
    the bare baseline graph through the same manager, start-up protocol and recorder).
    """

    #: Class defaults too, for subclasses with an __init__ of their own.
    managed: bool = True
    recorded: bool = True

    def __init__(self, managed: bool = True, recorded: bool = True) -> None:
        self.managed = managed
        self.recorded = recorded

    def processes(self, spec: TrialSpec, files: TrialFiles) -> list[ProcessSpec]:
        """Recorder first, then the controllers, the sim last: step 0 waits for all of them."""
        table = [*([self.recorder(spec, files)] if self.recorded else []),
                 *self.controllers(spec, files), self.sim(spec)]
        names = [p.name for p in table]
        if len(set(names)) != len(names):
            raise ValueError(f'process names must be unique: {names}')
        return table

    def recorder(self, spec: TrialSpec, files: TrialFiles) -> ProcessSpec:
        return ProcessSpec(
            'recorder', RECORDER, 'experiment_manager', 'recorder',
            parameters={'bag': files.bag, 'robot_count': spec.robots,
                        'record_sensors': spec.record_sensors, 'spec_file': files.spec_file},
            death_signal=signal.SIGTERM)     # it closes the bag on SIGTERM, as on Ctrl-C

    def sim(self, spec: TrialSpec) -> ProcessSpec:
        """The sim with the trial's world (TrialSpec.sim_parameters: one list of names, the
        fields' own) and the start-up settings: who must hear step 0 before it is sent."""
        listeners = int(self.recorded) + int(self.managed)     # the recorder, the manager
        return ProcessSpec('sim', SIM, 'sbot_sim', 'sim', parameters={
            **spec.sim_parameters(), 'max_steps': spec.steps, 'start_paused': self.managed,
            'state_subscribers': listeners})

    def controllers(self, spec: TrialSpec, files: TrialFiles) -> list[ProcessSpec]:
        """One process per robot, or one for all."""
        if spec.single_process:
            seeds = [controller_seed(spec.seed, i) for i in range(spec.robots)]
            return [ProcessSpec(
                'controllers', CONTROLLER, 'sbot_controller', 'controllers',
                arguments=('--robots', spec.robots, '--seeds', ','.join(map(str, seeds)),
                           '--params-file', self.controller_params(spec, files)),
                robots=tuple(range(spec.robots)))]
        return [self.controller(spec, files, i) for i in range(spec.robots)]

    def controller(self, spec: TrialSpec, files: TrialFiles, robot: int,
                   namespace: str | None = None) -> ProcessSpec:
        """Robot `robot`'s controller, in /sbot_<robot> unless another namespace is given (a
        real s-bot's driver may use its own)."""
        return ProcessSpec(f'controller_{robot}', CONTROLLER, 'sbot_controller', 'controller',
                           namespace=namespace or f'/sbot_{robot}',
                           params_files=(self.controller_params(spec, files),),
                           parameters={'seed': controller_seed(spec.seed, robot)},
                           robots=(robot,))

    @staticmethod
    def controller_params(spec: TrialSpec, files: TrialFiles) -> ParamsFile:
        return ParamsFile(files.controller_params, controller_parameters(spec))


def by_role(table: list[ProcessSpec], role: str) -> list[ProcessSpec]:
    return [p for p in table if p.role == role]
