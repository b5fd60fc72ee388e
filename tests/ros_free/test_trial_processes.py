"""The process table of a trial: what each process is started with, read without ROS."""

from dataclasses import replace
from pathlib import Path
import signal

import pytest
import yaml

from experiment_manager.graph.files import TrialFiles
from experiment_manager.graph.processes import (
    by_role, CONTROLLER, controller_parameters, ParamsFile, ProcessSpec, RECORDER, SIM,
    TrialGraph)
from sbot_core.experiments.trial_spec import TrialSpec
from sbot_core.seeding import controller_seed

SPEC = TrialSpec(strategy='aligning', robots=3, prey_distance=2.25, seed=42, duration=12.0,
                 p_expl_to_chain=0.05, r_init=0.6)
FILES = TrialFiles(Path('/data/bags/t42'), Path('/data/bags/t42_logs'))


def _after(command: list[str], name: str) -> str:
    """The value of `-p name:=value` in a command line."""
    values = [a.split(':=', 1)[1] for a in command if a.startswith(f'{name}:=')]
    assert len(values) == 1, (name, command)
    return values[0]


def test_start_order_roles_and_robots():
    table = TrialGraph().processes(SPEC, FILES)
    assert [p.name for p in table] == ['recorder', 'controller_0', 'controller_1',
                                       'controller_2', 'sim']
    assert [p.role for p in table] == [RECORDER, CONTROLLER, CONTROLLER, CONTROLLER, SIM]
    assert [p.robots for p in by_role(table, CONTROLLER)] == [(0,), (1,), (2,)]


def test_each_controller_runs_in_its_namespace_with_its_own_seed_and_the_shared_file():
    controllers = by_role(TrialGraph().processes(SPEC, FILES), CONTROLLER)
    for i, process in enumerate(controllers):
        assert (process.package, process.executable) == ('sbot_controller', 'controller')
        assert process.namespace == f'/sbot_{i}'
        assert process.parameters == {'seed': controller_seed(SPEC.seed, i)}
        (params,) = process.params_files
        assert params.path == FILES.controller_params
        assert params.content == controller_parameters(SPEC)
    values = controller_parameters(SPEC)['/**']['ros__parameters']
    # Every controller value of the spec, and no /clock to follow (lock-stepped).
    assert values == {**SPEC.controller_params().as_dict(), 'use_sim_time': False}
    assert values['strategy'] == 'aligning' and values['p_expl_to_chain'] == 0.05


def test_the_sim_gets_the_spec_and_starts_paused_for_its_two_state_subscribers():
    (sim,) = by_role(TrialGraph().processes(SPEC, FILES), SIM)
    assert (sim.package, sim.executable) == ('sbot_sim', 'sim')
    assert sim.parameters == {
        'robot_count': 3, 'seed': 42, 'prey_distance': 2.25, 'lockstep': True,
        'max_steps': 120, 'start_paused': True, 'state_subscribers': 2,
        'real_time_factor': 1.0, 'camera_range_noise': SPEC.camera_range_noise,
        'camera_colour_noise': SPEC.camera_colour_noise,
        'proximity_noise': SPEC.proximity_noise, 'r_init': 0.6}


def test_the_recorder_records_into_the_bag_with_the_spec():
    (recorder,) = by_role(TrialGraph().processes(SPEC.with_(record_sensors=True), FILES),
                          RECORDER)
    assert recorder.parameters == {'bag': FILES.bag, 'robot_count': 3, 'record_sensors': True,
                                   'spec_file': FILES.log_dir / 'trial.yaml'}


def test_single_process_controllers_are_one_process_for_every_robot():
    spec = SPEC.with_(single_process=True)
    (controllers,) = by_role(TrialGraph().processes(spec, FILES), CONTROLLER)
    assert controllers.name == 'controllers' and controllers.robots == (0, 1, 2)
    seeds = ','.join(str(controller_seed(spec.seed, i)) for i in range(3))
    assert controllers.arguments[:4] == ('--robots', 3, '--seeds', seeds)
    assert controllers.files() == [ParamsFile(FILES.controller_params,
                                              controller_parameters(spec))]


def test_command_lines_read_as_ros2_run_would_be_given_them():
    process = ProcessSpec('x', CONTROLLER, None, '/opt/bin/ctl', arguments=('--fast', 3),
                          namespace='/sbot_4', params_files=(ParamsFile(Path('/p.yaml'), {}),),
                          parameters={'seed': 7, 'lockstep': False, 'gain': 0.5})
    assert process.command() == [
        '/opt/bin/ctl', '--fast', '3', '--ros-args', '-r', '__ns:=/sbot_4',
        '--params-file', '/p.yaml', '-p', 'seed:=7', '-p', 'lockstep:=false', '-p', 'gain:=0.5']
    # Without ROS arguments there is no --ros-args; a prefix wraps the whole command.
    bare = ProcessSpec('y', SIM, None, 'sim', arguments=('--robots', 2), prefix=('nice',))
    assert bare.command() == ['nice', 'sim', '--robots', '2']


def test_installed_executables_are_what_ros2_run_finds(repo):
    table = TrialGraph().processes(SPEC, FILES)
    commands = {p.name: p.command() for p in table}
    install = repo / 'install'
    assert commands['sim'][0] == str(install / 'sbot_sim' / 'lib' / 'sbot_sim' / 'sim')
    assert _after(commands['sim'], 'seed') == '42'
    assert _after(commands['sim'], 'lockstep') == 'true'
    assert _after(commands['recorder'], 'bag') == '/data/bags/t42'
    assert commands['controller_1'][:5] == [
        str(install / 'sbot_controller' / 'lib' / 'sbot_controller' / 'controller'),
        '--ros-args', '-r', '__ns:=/sbot_1', '--params-file']


def test_params_files_are_written_as_ros_reads_them(tmp_path):
    params = ParamsFile(tmp_path / 'c.yaml', controller_parameters(SPEC))
    params.write()
    assert yaml.safe_load(params.path.read_text()) == controller_parameters(SPEC)


def test_names_must_be_unique():
    class Twice(TrialGraph):
        def controllers(self, spec, files):
            (one, *_) = super().controllers(spec, files)
            return [one, replace(one, robots=(1,))]

    with pytest.raises(ValueError, match='unique'):
        Twice().processes(SPEC, FILES)


def test_only_the_recorder_is_asked_to_finish_when_the_manager_dies():
    table = TrialGraph().processes(SPEC, FILES)
    assert {p.name: p.death_signal for p in table} == {
        'recorder': signal.SIGTERM, 'controller_0': signal.SIGKILL,
        'controller_1': signal.SIGKILL, 'controller_2': signal.SIGKILL, 'sim': signal.SIGKILL}
