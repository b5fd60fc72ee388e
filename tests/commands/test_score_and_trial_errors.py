"""`experiment score` on partial and bad bags, `experiment trial --headless --bag`, and the
one-line errors (exit 2) of `experiment trial` for unusable input."""

import json
import subprocess

import pytest

from experiment_manager.cli import main as experiment
from sbot_core.bags.series import read_swarm_states
from sbot_core.experiments.bag_scoring import score_bag
from sbot_core.experiments.headless import run_headless, timeline
from sbot_core.experiments.headless_bag import write_trial_bag
from sbot_core.experiments.inspection import inspect
from sbot_core.experiments.trial_spec import TrialSpec

from helpers.ros_process import executable


@pytest.mark.slow
def test_a_headless_bag_is_the_trial(tmp_path, capsys):
    """--headless --bag writes /sim/swarm_state, /status and /clock: the bag scores and
    inspects as the run itself."""
    bag = tmp_path / 'h'
    args = ['trial', '--headless', '--robots', '5', '--seed', '3', '--duration', '60',
            '--prey-distance', '1.8', '--bag', str(bag), '--json']
    assert experiment(args) == 0
    row = json.loads(capsys.readouterr().out)
    assert row['bag'] == str(bag)
    run = run_headless(TrialSpec(robots=5, seed=3, duration=60.0, prey_distance=1.8),
                       record=True)
    assert score_bag(bag) == run.score
    from sbot_core.bags.series import read_timeline
    from_bag, direct = inspect(read_timeline(bag)).summary(), inspect(timeline(run)).summary()
    assert from_bag == direct
    assert experiment(args) == 2                        # exists: --overwrite needed
    assert 'exists' in capsys.readouterr().err


def test_a_partial_bag_says_so(tmp_path, capsys):
    """A trial killed at step 222 of 600 is no whole failed trial: complete false, its last
    step, and no completion time."""
    spec = TrialSpec(robots=4, seed=1, duration=60.0, prey_distance=1.8)
    result = run_headless(spec.with_(duration=22.2), record=True)
    result.spec = spec                               # recorded with the 60 s specification
    bag = write_trial_bag(result, tmp_path / 'partial')
    assert experiment(['score', str(bag), '--json']) == 0
    out = capsys.readouterr()
    row = json.loads(out.out)
    assert (row['complete'], row['last_step'], row['completion_time']) == (False, 222, None)
    assert 'partial: recorded up to step 222 of 600' in out.err
    whole = write_trial_bag(run_headless(spec, record=True), tmp_path / 'whole')
    assert experiment(['score', str(whole), '--json']) == 0
    row = json.loads(capsys.readouterr().out)
    assert row['complete'] and row['last_step'] == 600 and row['completion_time'] > 0
    assert len(read_swarm_states(whole)) == 601


def test_score_exits_2_for_a_bad_bag_and_names_the_recovery(tmp_path, capsys):
    (tmp_path / 'empty').mkdir()
    assert experiment(['score', str(tmp_path / 'empty')]) == 2
    killed = tmp_path / 'killed'
    killed.mkdir()
    (killed / 'killed.mcap').write_bytes(b'\x89MCAP0\r\n' + b'\0' * 40)
    assert experiment(['score', str(killed)]) == 2
    assert 'experiment score --recover' in capsys.readouterr().err


@pytest.mark.parametrize('content, text', [
    (b'1: 2\n', 'field names must be text, not 1'),
    (b'\xff\xfe\x00bad', 'not UTF-8 text'),
    (b'robots: [1, 2\n', ':2:1: not valid YAML'),
])
def test_bad_config_files_get_one_line(tmp_path, content, text):
    config = tmp_path / 'c.yaml'
    config.write_bytes(content)
    out = subprocess.run([executable('experiment_manager', 'experiment'), 'trial', '--headless',
                          '--config', str(config)], capture_output=True, text=True, timeout=60)
    assert out.returncode == 2
    lines = [line for line in out.stderr.splitlines() if 'pybullet build time' not in line]
    assert lines == [f'experiment trial: {config}{lines[0].split(str(config), 1)[1]}']
    assert text in lines[0]


@pytest.mark.parametrize('args, text', [
    (['--duration', '1e12'], 'duration [s] must be in (0, 100000]'),
    (['--robots', '60'], 'could not place 60 robots'),
    (['--prey-distance', '1e300'], 'prey_distance [m] must be in'),
    (['--bag', '/dev/null/x'], 'cannot write there'),
])
def test_unusable_trial_values_exit_2_with_one_line(args, text, capsys):
    assert experiment(['trial', '--headless', *args]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and text in err[0], err
