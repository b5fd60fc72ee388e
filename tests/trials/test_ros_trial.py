"""Trials through the real ROS graph: faithful to the headless run, recorded, robust to faults."""

from dataclasses import replace
import json
import signal
import time

import numpy as np
import psutil
import pytest

from experiment_manager.graph import run_ros_trial, TrialGraph
from experiment_manager.sweep_ros import run_ros_trial_row
from sbot_core.bags.series import read_swarm_states
from sbot_core.experiments.bag_scoring import score_bag
from sbot_core.experiments.headless import run_headless
from sbot_core.experiments.sweep import read_results, ResultsFile
from sbot_core.experiments.trial_spec import TrialSpec

from helpers.trial_process import command_line, experiment, wait_for_stepping

pytestmark = [pytest.mark.ros, pytest.mark.slow]

#: Short goal-search trials: long enough for chains to form and a member to light up.
SPEC = TrialSpec(strategy='moving', robots=5, prey_distance=1.8, duration=25.0, seed=11,
                 p_expl_to_chain=0.05, p_chain_to_expl=0.01)


def _run_trial(spec: TrialSpec, bag, *extra) -> dict:
    proc = experiment('trial', '--strategy', spec.strategy, '--robots', str(spec.robots),
                      '--prey-distance', str(spec.prey_distance), '--seed', str(spec.seed),
                      '--duration', str(spec.duration),
                      '--p-expl-to-chain', str(spec.p_expl_to_chain),
                      '--p-chain-to-expl', str(spec.p_chain_to_expl),
                      '--bag', str(bag), '--json', *extra)
    out, err = proc.communicate(timeout=240)
    assert proc.returncode == 0, err
    return json.loads(out.strip().splitlines()[-1])


def _assert_bag_equals_headless(bag, spec: TrialSpec) -> None:
    series = read_swarm_states(bag)
    headless = run_headless(spec, record=True)
    steps, poses, colours = headless.record.arrays()
    assert list(series.steps) == list(steps), 'the bag misses or repeats steps'
    # Bit-identical: the same float32 readings reach the same controller code.
    np.testing.assert_array_equal(series.positions, poses[:, :, :2])
    np.testing.assert_array_equal(series.yaws, poses[:, :, 2])
    np.testing.assert_array_equal(series.colours, colours)
    assert score_bag(bag) == headless.score


def test_a_ros_sweep_row_has_the_score_the_bag_and_who_commanded(tmp_path):
    """What `experiment sweep --ros` writes for one trial: the headless score, the bag, the
    command faults and the intruders (none here), read back from a results file."""
    spec = TrialSpec(strategy='moving', robots=2, prey_distance=1.8, duration=3.0, seed=4)
    row = run_ros_trial_row(spec.to_dict(), str(tmp_path / 'bags'))
    assert row['status'] == 'ok', row['error']
    with ResultsFile(tmp_path / 'r.csv') as results:
        results.append(row)
    (read,) = read_results(tmp_path / 'r.csv')
    assert (read['mode'], read['command_faults'], read['intruders']) == ('ros', 0, 0)
    assert score_bag(read['bag']).chains == read['chains'] == run_headless(spec).score.chains


def test_ros_graph_trial_equals_headless_step_for_step(tmp_path):
    row = _run_trial(SPEC, tmp_path / 'bag')
    assert row['mode'] == 'ros' and row['command_faults'] == 0
    assert row['intruders'] == []          # its own controllers only
    assert row['steps_seen'] == SPEC.steps + 1
    _assert_bag_equals_headless(tmp_path / 'bag', SPEC)
    # Something happened: chains formed, robots moved, so equality is not between two stills.
    series = read_swarm_states(tmp_path / 'bag')
    assert np.abs(series.positions[-1] - series.positions[0]).max() > 0.05
    assert (series.colours[-1] != 4).any(), 'no robot became a chain-member'
    # The live score printed by `trial` is the recorded bag's score.
    rescored = score_bag(tmp_path / 'bag').to_json_dict()
    for key in ('success', 'completion_time', 'chains', 'max_distance', 'seed', 'strategy'):
        assert rescored[key] == row[key], key


def test_single_process_controllers_give_the_same_trial(tmp_path):
    spec = SPEC.with_(seed=12, duration=15.0, single_process=True)
    _run_trial(spec, tmp_path / 'bag', '--single-process')
    _assert_bag_equals_headless(tmp_path / 'bag', spec)


def test_two_trials_at_once_do_not_hear_each_other(tmp_path):
    specs = [SPEC.with_(seed=21, duration=15.0), SPEC.with_(seed=22, duration=15.0)]
    procs = [experiment('trial', '--robots', '5', '--prey-distance', '1.8', '--seed',
                        str(s.seed), '--duration', '15', '--p-expl-to-chain', '0.05',
                        '--bag', str(tmp_path / f'bag{s.seed}'), '--json') for s in specs]
    for proc in procs:
        out, err = proc.communicate(timeout=300)
        assert proc.returncode == 0, err
    for spec in specs:
        series = read_swarm_states(tmp_path / f'bag{spec.seed}')
        assert series.robot_count == 5
        # Cross-talk would add robots, steps or commands of the other trial: equality fails.
        # Under load one recorder lags its trial: the bag must still hold every step.
        _assert_bag_equals_headless(tmp_path / f'bag{spec.seed}', spec)


@pytest.mark.parametrize('sig', [signal.SIGINT, signal.SIGTERM])
def test_interrupted_trial_leaves_a_readable_bag_and_no_process(tmp_path, sig):
    bag = tmp_path / 'bag'
    proc = experiment('trial', '--robots', '5', '--prey-distance', '1.8', '--seed', '5',
                      '--duration', '1000', '--bag', str(bag), '--json')
    wait_for_stepping(tmp_path / 'bag_logs', proc)
    children = psutil.Process(proc.pid).children(recursive=True)
    assert len(children) >= 7, 'expected sim, recorder and 5 controllers'
    proc.send_signal(sig)
    proc.communicate(timeout=60)
    assert proc.returncode != 0
    gone, alive = psutil.wait_procs(children, timeout=10)
    assert not alive, f'left behind: {[command_line(p) for p in alive]}'
    series = read_swarm_states(bag)
    assert 10 < len(series) < 10001
    assert list(series.steps) == list(range(len(series))), 'steps missing in the bag'
    score = score_bag(bag)
    assert score.robots == 5


def test_a_crashed_controller_is_survived_and_recorded(tmp_path):
    bag = tmp_path / 'bag'
    proc = experiment('trial', '--robots', '5', '--prey-distance', '1.8', '--seed', '6',
                      '--duration', '60', '--bag', str(bag), '--json')
    wait_for_stepping(tmp_path / 'bag_logs', proc, settle_s=1.0)
    victim = [p for p in psutil.Process(proc.pid).children(recursive=True)
              if '__ns:=/sbot_2' in command_line(p)]
    assert len(victim) == 1
    victim[0].kill()
    out, err = proc.communicate(timeout=300)
    assert proc.returncode == 0, err
    row = json.loads(out.strip().splitlines()[-1])
    assert row['command_faults'] > 0
    series = read_swarm_states(bag)
    assert len(series) == 601
    robot = series.names.index('sbot_2')
    assert series.faults[-1, robot], 'the dead robot is not marked as faulty'
    assert not series.faults[-1, [i for i in range(5) if i != robot]].any()
    # Its wheels were stopped: it no longer moves once the fault is recorded.
    first_fault = int(np.argmax(series.faults[:, robot]))
    assert np.allclose(series.positions[first_fault + 1:, robot],
                       series.positions[first_fault + 1, robot], atol=1e-3)
    assert 'sbot_2' in err or 'controller_2' in err


def test_a_lagging_recorder_still_gets_every_step_into_the_bag(tmp_path):
    """The manager waits for a recorder far behind the trial's end (here: frozen for 12 s,
    longer than any fixed grace period) instead of closing the bag under it."""
    spec = SPEC.with_(seed=23, robots=3, duration=3.0)
    bag = tmp_path / 'bag'
    proc = experiment('trial', '--robots', '3', '--prey-distance', '1.8', '--seed', '23',
                      '--duration', '3', '--p-expl-to-chain', '0.05', '--bag', str(bag),
                      '--json')
    deadline = time.monotonic() + 120
    recorder = []
    while not recorder and time.monotonic() < deadline:
        assert proc.poll() is None, proc.stderr.read()
        recorder = [p for p in psutil.Process(proc.pid).children(recursive=True)
                    if f'bag:={bag}' in command_line(p)]
        time.sleep(0.05)
    assert recorder, 'no recorder process'
    logs = tmp_path / 'bag_logs'
    while time.monotonic() < deadline and not (
            (logs / 'sim.log').exists() and 'stepping' in (logs / 'sim.log').read_text()):
        assert proc.poll() is None, proc.stderr.read()
        time.sleep(0.02)
    recorder[0].suspend()
    try:
        time.sleep(12.0)
    finally:
        recorder[0].resume()
    out, err = proc.communicate(timeout=120)
    assert proc.returncode == 0, err
    assert json.loads(out.strip().splitlines()[-1])['steps_seen'] == spec.steps + 1
    _assert_bag_equals_headless(bag, spec)


class _HangsOnceGraph(TrialGraph):
    """The real graph, except that robot 1's first controller process never joins it (as a
    Fast DDS participant hung in its shared-memory port does); later starts are real."""

    def __init__(self, marker) -> None:
        self.marker = marker

    def controllers(self, spec: TrialSpec, files) -> list:
        table = super().controllers(spec, files)
        script = f'if [ -e "{self.marker}" ]; then exec "$@"; fi; touch "{self.marker}"; ' \
            'exec sleep 600'
        table[1] = replace(table[1], prefix=('sh', '-c', script, 'sh'))
        return table


def test_a_controller_that_never_joins_is_restarted_before_step_0(tmp_path):
    spec = SPEC.with_(robots=3, seed=14, duration=10.0)
    result = run_ros_trial(spec, tmp_path / 'bag', log_dir=tmp_path / 'logs',
                           startup_timeout=60.0, graph=_HangsOnceGraph(tmp_path / 'hung'))
    assert (tmp_path / 'hung').exists(), 'the first start did not hang'
    log = (tmp_path / 'logs' / 'controller_1.log').read_text()
    assert '--- restarted by the experiment manager: its ROS endpoints had not appeared and it ' \
        'used no CPU' in log
    assert 'ready' in log.split('--- restarted')[1]
    for name in ('controller_0', 'controller_2'):
        assert '--- restarted' not in (tmp_path / 'logs' / f'{name}.log').read_text()
    # Restarted before any step, with the same seed: the trial is the headless one.
    assert result.faults == 0
    _assert_bag_equals_headless(tmp_path / 'bag', spec)
