"""The executables lie where `ros2 run` looks for them, and start as ROS nodes."""

import subprocess
import time

import pytest

from helpers.ros_process import executable, start, stop

EXECUTABLES = [('sbot_sim', 'sim'), ('sbot_controller', 'controller'),
               ('experiment_manager', 'experiment'), ('experiment_manager', 'recorder')]
NODES = [('sbot_sim', 'sim'), ('sbot_controller', 'controller'),
         ('experiment_manager', 'recorder')]


@pytest.mark.parametrize('package,name', EXECUTABLES)
def test_executable_is_installed_where_ros2_run_looks(package, name):
    path = executable(package, name)
    assert path.is_file(), f'{path} missing: run `make setup`'
    assert path.stat().st_mode & 0o111, f'{path} is not executable'
    first = path.read_text().splitlines()[0]
    assert first.startswith('#!') and 'python' in first


@pytest.mark.parametrize('package,name', NODES)
def test_node_starts_and_stops_on_ctrl_c(package, name, ros_domain, tmp_path):
    log = tmp_path / f'{name}.log'
    extra = ['-p', f'bag:={tmp_path / "bag"}'] if name == 'recorder' else []
    proc = start([executable(package, name), '--ros-args', '-r', '__ns:=/sbot_0', *extra],
                 log_path=log)
    deadline = time.monotonic() + 30
    while time.monotonic() < deadline and 'ready' not in log.read_text():
        assert proc.poll() is None, f'{name} died at start:\n{log.read_text()}'
        time.sleep(0.1)
    assert 'ready' in log.read_text(), log.read_text()
    assert stop(proc) == 0, log.read_text()
    assert 'Traceback' not in log.read_text(), log.read_text()
    if name == 'recorder':
        assert (tmp_path / 'bag' / 'metadata.yaml').is_file(), 'Ctrl-C left an unfinished bag'


def test_experiment_cli_answers_help():
    out = subprocess.run([executable('experiment_manager', 'experiment'), '--help'],
                         capture_output=True, text=True, timeout=60)
    assert out.returncode == 0, out.stderr
    for verb in ('trial', 'score', 'sweep', 'plot', 'replay', 'animate'):
        assert verb in out.stdout
