"""The launch files, run against a stand-in of launch's API (tests/helpers/launch_standin.py):
they start what `experiment trial` starts for the same arguments, from its process table."""

from dataclasses import replace
import filecmp
import os
from pathlib import Path

import pytest
import yaml

from experiment_manager.cli import build_parser
from experiment_manager.graph import launch_table
from experiment_manager.graph.files import TrialFiles
from experiment_manager.graph.processes import by_role, CONTROLLER, SIM, TrialGraph
from experiment_manager.trial_cmd import spec_from_args
from helpers import launch_standin
from helpers.ros_process import REPO
from sbot_core.experiments.trial_spec import SpecError, TrialSpec
from sbot_core.fields import settings
from sbot_core.seeding import controller_seed

LAUNCH = REPO / 'experiment_manager' / 'launch'
TRIAL, CONTROLLER_FILE, SIM_FILE = (LAUNCH / f'{name}.launch.py'
                                    for name in ('trial', 'controller', 'sim'))
#: The sim's start-up settings, the one difference: no manager calls /sim/start.
START_UP = {'start_paused', 'state_subscribers'}


@pytest.fixture(autouse=True)
def standin(monkeypatch):
    launch_standin.install(monkeypatch)


def _cli_table(argv: list[str], bag: Path):
    """What `experiment trial ARGV --bag BAG` starts."""
    spec = spec_from_args(build_parser().parse_args(['trial', *argv, '--bag', str(bag)]))
    files = TrialFiles(bag, bag.with_name(bag.name + '_logs'))
    return spec, TrialGraph().processes(spec, files)


def _node_parameters(node) -> tuple[list[Path], dict]:
    files = [Path(p) for p in node.parameters if not isinstance(p, dict)]
    values = {}
    for p in node.parameters:
        if isinstance(p, dict):
            values.update(p)
    return files, values


def _plain(parameters: dict) -> dict:
    return {k: os.fspath(v) if isinstance(v, os.PathLike) else v for k, v in parameters.items()}


def _assert_node_is(node, process, except_parameters: frozenset = frozenset()) -> None:
    """The Node starts `process`: its executable, namespace, arguments, parameter files (as
    written on disk) and parameters."""
    assert (node.package, node.executable) == (process.package, process.executable)
    assert node.namespace == process.namespace
    assert node.arguments == [str(a.path) if hasattr(a, 'path') else str(a)
                              for a in process.arguments]
    files, values = _node_parameters(node)
    assert files == [Path(p.path) for p in process.params_files]
    for written in process.files():
        assert yaml.safe_load(Path(written.path).read_text()) == dict(written.content)
    wanted = _plain(process.parameters)
    assert {k: v for k, v in values.items() if k not in except_parameters} == \
        {k: v for k, v in wanted.items() if k not in except_parameters}
    assert set(values) == set(wanted)
    assert node.node_name is None     # the node keeps its own name, as under `ros2 run`


CASES = [
    (['--robots', '3', '--strategy', 'static', '--seed', '7', '--prey-distance', '1.8',
      '--duration', '5', '--p-expl-to-chain', '0.05', '--p-chain-to-expl', '0.02'],
     {'robots': '3', 'strategy': 'static', 'seed': '7', 'prey_distance': '1.8',
      'duration': '5', 'p_expl_to_chain': '0.05', 'p_chain_to_expl': '0.02'}),
    (['--robots', '2', '--free-running', '--real-time-factor', '4', '--record-sensors',
      '--camera-colour-noise', '0', '--r-init', '0.6'],
     {'robots': '2', 'lockstep': 'false', 'real_time_factor': '4', 'record_sensors': 'true',
      'camera_colour_noise': '0', 'r_init': '0.6'}),
    (['--robots', '4', '--single-process', '--seed', '11'],
     {'robots': '4', 'single_process': 'true', 'seed': '11'}),
]


@pytest.mark.parametrize('argv, arguments', CASES)
def test_trial_launch_starts_what_experiment_trial_starts(tmp_path, argv, arguments):
    bag = tmp_path / 'bags' / 'trial'
    nodes = launch_standin.run(TRIAL, {**arguments, 'bag': str(bag)})
    spec, table = _cli_table(argv, bag)
    assert len(nodes) == len(table)
    for node, process in zip(nodes, table):
        _assert_node_is(node, process, except_parameters=START_UP if process.role == SIM
                        else frozenset())
    (sim_node,) = [n for n in nodes if n.executable == 'sim']
    _, sim = _node_parameters(sim_node)
    (managed,) = by_role(table, SIM)
    assert managed.parameters['start_paused'] is True and \
        managed.parameters['state_subscribers'] == 2       # the recorder and the manager
    assert sim['start_paused'] is False and sim['state_subscribers'] == 1   # the recorder
    # The specification the recorder stores with the bag is the trial's.
    assert yaml.safe_load((tmp_path / 'bags' / 'trial_logs' / 'trial.yaml').read_text()) == \
        spec.to_dict()
    assert not bag.exists()       # the recorder creates it


def test_trial_launch_reads_a_config_file_as_experiment_trial_does(tmp_path):
    config = tmp_path / 'trial.yaml'
    config.write_text(yaml.safe_dump({'robots': 5, 'strategy': 'aligning', 'seed': 3}))
    bag = tmp_path / 'b'
    nodes = launch_standin.run(TRIAL, {'config': str(config), 'seed': '9', 'bag': str(bag)})
    spec, table = _cli_table(['--config', str(config), '--seed', '9'], bag)
    assert (spec.robots, spec.strategy, spec.seed) == (5, 'aligning', 9)
    assert [n.namespace for n in nodes] == [p.namespace for p in table]
    for node, process in zip(nodes, table):
        _assert_node_is(node, process, START_UP if process.role == SIM else frozenset())


def test_launch_arguments_are_the_trial_options_under_their_field_names():
    declared = launch_standin.declared(
        launch_standin.load(TRIAL).generate_launch_description())
    options = {f.name for f, meta in settings(TrialSpec) if meta.option}
    assert set(declared) == options | {'config', 'bag'}
    trial = set(vars(build_parser().parse_args(['trial']))) - {'verb', 'func'}
    # Every spec option of `experiment trial` is a launch argument; the rest are its own (a
    # launched trial has no manager to judge intruders: the bag holds the sim's reports).
    assert options <= trial
    assert trial - set(declared) == {'headless', 'json', 'progress', 'picture', 'overwrite',
                                     'allow_intruders'}
    for name in options:
        assert f'--{next(m.option for f, m in settings(TrialSpec) if f.name == name)}' in \
            declared[name].description


def test_controller_launch_starts_one_robot_controller_as_the_trial_does(tmp_path):
    (node,) = launch_standin.run(CONTROLLER_FILE, {
        'robot': '3', 'seed': '7', 'strategy': 'static', 'p_expl_to_chain': '0.05',
        'params_dir': str(tmp_path / 'params')})
    _, table = _cli_table(['--robots', '5', '--seed', '7', '--strategy', 'static',
                           '--p-expl-to-chain', '0.05'], tmp_path / 'bag')
    wanted = next(p for p in by_role(table, CONTROLLER) if p.robots == (3,))
    assert node.namespace == '/sbot_3'
    # The same file, written where it was told to go.
    _assert_node_is(node, replace(wanted, params_files=tuple(
        replace(p, path=tmp_path / 'params' / Path(p.path).name) for p in wanted.params_files)))


def test_controller_launch_takes_the_drivers_namespace(tmp_path):
    (node,) = launch_standin.run(CONTROLLER_FILE, {
        'robot': '2', 'namespace': '/lab/sbot_red', 'params_dir': str(tmp_path)})
    assert node.namespace == '/lab/sbot_red'
    _, values = _node_parameters(node)
    assert values == {'seed': controller_seed(TrialSpec().seed, 2)}


def test_controller_launch_without_a_folder_writes_its_parameters_somewhere_new():
    (node,) = launch_standin.run(CONTROLLER_FILE, {})
    files, _ = _node_parameters(node)
    assert len(files) == 1 and files[0].is_file()
    assert yaml.safe_load(files[0].read_text())['/**']['ros__parameters']['strategy'] == \
        TrialSpec().strategy


def test_sim_launch_starts_the_trials_sim_waiting_for_nobody_but_its_controllers(tmp_path):
    (node,) = launch_standin.run(SIM_FILE, {'robots': '5', 'prey_distance': '1.8',
                                            'seed': '4', 'duration': '30'})
    _, table = _cli_table(['--robots', '5', '--prey-distance', '1.8', '--seed', '4',
                           '--duration', '30'], tmp_path / 'bag')
    (sim,) = by_role(table, SIM)
    _assert_node_is(node, sim, except_parameters=START_UP)
    _, values = _node_parameters(node)
    assert values['start_paused'] is False and values['state_subscribers'] == 0
    assert values['max_steps'] == 300 and values['lockstep'] is True


@pytest.mark.parametrize('arguments, message', [
    ({'robots': 'ten'}, 'robots must be an integer'),
    ({'robots': '0'}, 'robots'),
    ({'prey_distance': 'far'}, 'prey_distance must be a number'),
    ({'lockstep': 'no'}, 'lockstep must be true or false'),
    ({'strategy': 'sideways'}, 'strategy'),
])
def test_bad_arguments_are_refused_with_the_fields_message(tmp_path, arguments, message):
    with pytest.raises(SpecError, match=message):
        launch_standin.run(TRIAL, {**arguments, 'bag': str(tmp_path / 'b')})


def test_an_existing_bag_is_refused(tmp_path):
    (tmp_path / 'b').mkdir()
    with pytest.raises(Exception, match='exists'):
        launch_standin.run(TRIAL, {'bag': str(tmp_path / 'b')})


def test_an_undeclared_argument_is_an_error_in_the_standin(tmp_path):
    with pytest.raises(KeyError, match='prey-distance'):
        launch_standin.run(TRIAL, {'prey-distance': '1.8'})


def test_every_launch_file_declares_what_its_function_reads():
    for path, arguments in ((TRIAL, launch_table.TRIAL_ARGUMENTS),
                            (CONTROLLER_FILE, launch_table.CONTROLLER_ARGUMENTS),
                            (SIM_FILE, launch_table.SIM_ARGUMENTS)):
        declared = launch_standin.declared(launch_standin.load(path).generate_launch_description())
        assert list(declared) == [a.name for a in arguments], path.name


@pytest.mark.ros
def test_the_launch_files_and_viewer_configs_are_installed():
    """What `ros2 launch experiment_manager trial.launch.py` and `rviz2 -d` find."""
    from ament_index_python.packages import get_package_share_directory
    share = Path(get_package_share_directory('experiment_manager'))
    for source in sorted(LAUNCH.glob('*.launch.py')):
        assert filecmp.cmp(source, share / 'launch' / source.name, shallow=False), source.name
    assert sorted(p.name for p in (share / 'launch').glob('*.launch.py')) == \
        ['controller.launch.py', 'sim.launch.py', 'trial.launch.py']
    for folder, pattern in (('rviz', '*.rviz'), ('foxglove', '*.json')):
        sources = sorted((REPO / 'experiment_manager' / folder).glob(pattern))
        assert sources, folder
        for source in sources:
            assert filecmp.cmp(source, share / folder / source.name, shallow=False), source
