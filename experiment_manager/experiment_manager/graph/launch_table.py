"""What the launch files start, from the process table `experiment trial` starts.

The launch files (experiment_manager/launch/*.launch.py) declare the arguments listed here and
turn each ProcessSpec of the table (graph/processes.py) into a launch_ros Node with
`node_arguments`. Their arguments are `experiment trial`'s options under the TrialSpec field
names (the keys of a --config file), read by the same function (trial_cmd.spec_from_args), so
a launched trial is the trial `experiment trial` runs with the same values; only the sim's
start differs, since no manager calls /sim/start (TrialGraph, managed=False).

Nothing here imports launch or ROS but `launch_description`, which builds a launch file's
description and imports launch when called: the launch files stay a few lines, and the rest
is tested without them (tests/ros_free/test_launch_files.py).
"""

import argparse
from collections.abc import Callable, Mapping
from dataclasses import dataclass
import os
from pathlib import Path
import tempfile

from sbot_core.experiments.trial_spec import SpecError, TrialSpec
from sbot_core.fields import field_type, settings

from experiment_manager.graph.files import TrialFiles
from experiment_manager.graph.processes import ParamsFile, ProcessSpec, TrialGraph


@dataclass(frozen=True)
class LaunchArgument:
    """A DeclareLaunchArgument's name, default and description."""

    name: str
    default: str
    description: str


#: Given as '' : the --config file's value, or the field's default.
UNSET = ''


def _spec_arguments(names: set[str] | None = None) -> list[LaunchArgument]:
    """One argument per TrialSpec field that `experiment trial` has an option for."""
    found = []
    for f, meta in settings(TrialSpec):
        if meta.option is None or (names is not None and f.name not in names):
            continue
        kind = field_type(f)
        values = 'true or false' if kind is bool else meta.bounds_text()
        found.append(LaunchArgument(
            f.name, UNSET, f'{meta.help}{" " + meta.unit if meta.unit else ""}: {values} '
            f'(default {str(f.default).lower() if kind is bool else f.default}; '
            f'experiment trial --{meta.option})'))
    return found


CONFIG = LaunchArgument('config', UNSET, 'YAML trial specification (experiment trial '
                        '--config); the arguments given override it')
#: The arguments of trial.launch.py: `experiment trial`'s, under the field names.
TRIAL_ARGUMENTS = [CONFIG, *_spec_arguments(), LaunchArgument(
    'bag', UNSET, 'bag folder to write (must not exist; default bags/<strategy>_<prey>_'
    'seed<seed>_<time>, as experiment trial); logs and parameter files go beside it')]
#: The arguments of controller.launch.py: one robot's controller beside its driver.
CONTROLLER_ARGUMENTS = [
    CONFIG, *_spec_arguments({'strategy', 'p_expl_to_chain', 'p_chain_to_expl', 'seed'}),
    LaunchArgument('robot', '0', "the robot's index in the swarm: its controller's seed is "
                   "the trial seed's stream of this index"),
    LaunchArgument('namespace', UNSET, "the driver's namespace (default /sbot_<robot>)"),
    LaunchArgument('params_dir', UNSET, 'where the parameter file is written (default a new '
                   'temporary folder)')]
#: The arguments of sim.launch.py: the sim alone, stepping once every controller is there.
SIM_ARGUMENTS = [
    CONFIG, *_spec_arguments({f.name for f, meta in settings(TrialSpec) if meta.sim_parameter}
                             | {'duration'})]


def _parse(name: str, text: str):
    kind = field_type(next(f for f, _ in settings(TrialSpec) if f.name == name))
    if kind is bool:
        if text.lower() not in ('true', 'false'):
            raise SpecError(f'{name} must be true or false, not {text!r}')
        return text.lower() == 'true'
    try:
        return kind(text)
    except ValueError:
        raise SpecError(f'{name} must be {"an integer" if kind is int else "a number"}, '
                        f'not {text!r}') from None


def spec_from_launch(values: Mapping[str, str]) -> TrialSpec:
    """The TrialSpec of the launch arguments, read as `experiment trial` reads its options."""
    from experiment_manager.trial_cmd import check_start, spec_from_args
    fields = {f.name for f, _ in settings(TrialSpec)}
    given = {name: _parse(name, text) for name, text in values.items()
             if name in fields and text != UNSET}
    args = argparse.Namespace(config=values.get('config') or None,
                              **{name: given.get(name) for name in fields})
    spec = spec_from_args(args)
    check_start(spec)
    return spec


def trial_processes(values: Mapping[str, str]) -> list[ProcessSpec]:
    """trial.launch.py: the trial's table (recorder, controllers, sim), its files written."""
    from experiment_manager.trial_cmd import check_bag_path, default_bag
    spec = spec_from_launch(values)
    bag = Path(values.get('bag') or default_bag(spec))
    check_bag_path(bag)
    files = TrialFiles.prepare(spec, bag)
    return _written(TrialGraph(managed=False).processes(spec, files))


def controller_processes(values: Mapping[str, str]) -> list[ProcessSpec]:
    """controller.launch.py: robot `robot`'s controller, as the trial table has it."""
    spec = spec_from_launch(values)
    try:
        robot = int(values.get('robot') or 0)
    except ValueError:
        raise SpecError(f'robot must be an integer, not {values.get("robot")!r}') from None
    if robot < 0:
        raise SpecError(f'robot must be at least 0, not {robot}')
    folder = Path(values.get('params_dir') or tempfile.mkdtemp(prefix='sbot_controller_'))
    folder.mkdir(parents=True, exist_ok=True)
    files = TrialFiles(folder / 'bag', folder)      # only its parameter file is written
    return _written([TrialGraph(managed=False, recorded=False).controller(
        spec, files, robot, values.get('namespace') or None)])


def sim_processes(values: Mapping[str, str]) -> list[ProcessSpec]:
    """sim.launch.py: the trial table's sim, with no recorder and no manager to wait for."""
    return [TrialGraph(managed=False, recorded=False).sim(spec_from_launch(values))]


def _written(table: list[ProcessSpec]) -> list[ProcessSpec]:
    for process in table:
        for params in process.files():
            params.write()
    return table


def _plain(value):
    return os.fspath(value) if isinstance(value, os.PathLike) else value


def node_arguments(process: ProcessSpec) -> dict:
    """launch_ros.actions.Node's keyword arguments for one process of the table: the command
    line ProcessSpec.command() spells, as a launch file gives it (parameter files first, then
    the `-p` values, so the same ones win)."""
    parameters: list[str | dict] = [os.fspath(p.path) for p in process.params_files]
    if process.parameters:
        parameters.append({name: _plain(v) for name, v in process.parameters.items()})
    node: dict[str, object] = {'package': process.package, 'executable': process.executable,
                               'output': 'screen'}
    if process.namespace:
        node['namespace'] = process.namespace
    if parameters:
        node['parameters'] = parameters
    if process.arguments:
        node['arguments'] = [os.fspath(a.path) if isinstance(a, ParamsFile) else str(a)
                             for a in process.arguments]
    if process.env:
        node['additional_env'] = {k: str(v) for k, v in process.env.items()}
    if process.prefix:
        node['prefix'] = ' '.join(map(str, process.prefix))
    return node


def launch_description(arguments: list[LaunchArgument],
                       processes: Callable[[Mapping[str, str]], list[ProcessSpec]]):
    """The LaunchDescription of one launch file: `arguments` declared, and at launch time
    one launch_ros Node per process that `processes` gives for their values. launch is
    imported here, so the rest of this module needs none of it."""
    from launch import LaunchDescription
    from launch.actions import DeclareLaunchArgument, OpaqueFunction
    from launch.substitutions import LaunchConfiguration
    from launch_ros.actions import Node

    def nodes(context) -> list:
        values = {a.name: LaunchConfiguration(a.name).perform(context) for a in arguments}
        return [Node(**node_arguments(p)) for p in processes(values)]

    return LaunchDescription([
        *(DeclareLaunchArgument(a.name, default_value=a.default, description=a.description)
          for a in arguments),
        OpaqueFunction(function=nodes)])
