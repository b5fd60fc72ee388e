"""Sweeps: grid expansion, trial ids, the results file, and a real sweep end to end on
Dask local clusters: resumed after a SIGKILL, with failing trials recorded, not fatal."""

import collections
import os
from pathlib import Path
import signal
import subprocess
import sys
import textwrap
import time

import pytest

from sbot_core.experiments.sweep import (
    backup_path, COLUMNS, latest_rows, load_sweep, read_results, ResultsFile, run_trial,
    STATUS_ERROR, STATUS_OK, sweep_from_dict, SweepError, trial_id)
from sbot_core.experiments.headless import run_headless
from sbot_core.experiments.trial_spec import TrialSpec

REPO = Path(__file__).resolve().parents[3]
SWEEPS = REPO / 'experiment_manager' / 'config' / 'sweeps'
GRID = [0.001, 0.002, 0.005, 0.01, 0.02, 0.05, 0.1, 0.2, 0.5, 1.0]


# -- the shipped sweep files ----------------------------------------------------------------------

@pytest.mark.slow
def test_full_chain_formation_sweep_is_the_source_experiment():
    trials = load_sweep(SWEEPS / 'chain_formation.yaml').trials()
    assert len(trials) == 2 * 3 * 10 * 10 * 100
    assert len({t.trial_id for t in trials}) == len(trials)
    specs = [t.spec for t in trials]
    assert {s.robots for s in specs} == {5, 10}
    assert {s.strategy for s in specs} == {'static', 'aligning', 'moving'}
    assert sorted({s.p_expl_to_chain for s in specs}) == GRID
    assert sorted({s.p_chain_to_expl for s in specs}) == GRID
    assert {s.seed for s in specs} == set(range(100))
    assert {(s.prey_distance, s.duration) for s in specs} == {(0.0, 1000.0)}
    # seed-major order: a sweep stopped early (or --limit) has covered every cell
    assert {s.seed for s in specs[:600]} == {0}


@pytest.mark.slow
def test_full_goal_search_sweep_has_per_strategy_prey_distances():
    trials = load_sweep(SWEEPS / 'goal_search.yaml').trials()
    assert len(trials) == (3 * 3 + 3) * 10 * 10 * 100
    cells = collections.Counter((t.spec.strategy, t.spec.prey_distance) for t in trials)
    for strategy in ('static', 'aligning'):
        assert {d for s, d in cells if s == strategy} == {1.80, 2.25, 2.70}
    assert {d for s, d in cells if s == 'moving'} == {1.80, 2.25, 2.70, 3.15, 3.60, 4.05}
    assert set(cells.values()) == {10 * 10 * 100}
    assert all(t.spec.robots == 10 and t.spec.stop_on_success for t in trials[:50])


def test_small_sweeps_are_small():
    small = {'chain_formation_small.yaml': 108, 'goal_search_small.yaml': 180}
    for name, size in small.items():
        trials = load_sweep(SWEEPS / name).trials()
        assert len(trials) == size, name
        assert {t.spec.duration for t in trials} == {200.0}
        assert len({t.spec.seed for t in trials}) == 2


# -- ids and validation ---------------------------------------------------------------------------

def test_trial_id_is_a_stable_hash_of_the_full_spec():
    spec = TrialSpec(strategy='static', robots=5, seed=3, duration=50.0)
    assert trial_id(spec) == trial_id(spec.to_dict()) == trial_id(TrialSpec.from_dict(
        {'strategy': 'static', 'robots': 5, 'seed': 3, 'duration': 50}))
    assert len(trial_id(spec)) == 16
    assert trial_id(spec.with_(seed=4)) != trial_id(spec)
    assert trial_id(spec.with_(proximity_noise=0.02)) != trial_id(spec)
    # the same in another interpreter (no per-process hash salt)
    code = ('from sbot_core.experiments.sweep import trial_id; '
            'from sbot_core.experiments.trial_spec import '
            "TrialSpec; print(trial_id(TrialSpec(strategy='static', robots=5, seed=3, "
            'duration=50.0)))')
    other = subprocess.run([sys.executable, '-c', code], capture_output=True, text=True,
                           env={**os.environ, 'PYTHONHASHSEED': '123'}, check=True)
    assert other.stdout.strip() == trial_id(spec)


@pytest.mark.parametrize('data, message', [
    ({'grid': {'strategy': ['static', 'nope']}}, 'strategy must be one of'),
    ({'grid': {'p_expl_to_chain': [0.1, 2.0]}}, 'p_expl_to_chain [1/step] must be in [0, 1]'),
    ({'grid': {'robot': [5]}}, 'unknown field(s) robot'),
    ({'fixed': {'seed': 1}, 'grid': {'seed': [1, 2]}}, 'seed is both fixed and a grid axis'),
    ({'grid': {'seed': {'count': 0}}}, 'seed must be a list of integers'),
    ({'grids': []}, 'grids must be a non-empty list'),
    ({'grid': {}, 'extra': 1}, 'unknown key(s) extra'),
])
def test_bad_sweep_files_are_refused_before_anything_runs(data, message):
    with pytest.raises(SweepError, match=None) as info:
        sweep_from_dict(data).trials()
    assert message in str(info.value)


def test_duplicate_trials_of_overlapping_sub_grids_run_once():
    config = sweep_from_dict({'fixed': {'duration': 10.0}, 'grid': {'seed': [0, 1]},
                              'grids': [{'strategy': ['static', 'moving']},
                                        {'strategy': ['moving', 'aligning']}]})
    trials = config.trials()
    assert len(trials) == 6
    assert [t.spec.seed for t in trials] == [0, 0, 0, 1, 1, 1]


# -- the trial function and the results file ------------------------------------------------------

def test_a_trial_that_fails_at_run_time_returns_an_error_row():
    # valid for TrialSpec (robots <= 500), impossible for the world: 60 s-bots do not fit
    # within r_init of the nest, which only the placement at run time finds out
    spec = TrialSpec(robots=60, duration=1.0).to_dict()
    row = run_trial(spec)
    assert row['status'] == STATUS_ERROR
    assert 'PlacementError' in row['error'] and 'could not place 60 robots' in row['error']
    assert row['trial_id'] == trial_id(spec) and row['robots'] == 60


def test_a_trial_row_has_spec_score_and_time():
    spec = TrialSpec(strategy='static', robots=3, duration=5.0, seed=2)
    row = run_trial(spec.to_dict())
    assert row['status'] == STATUS_OK and row['error'] == ''
    assert set(COLUMNS) <= set(row)
    assert row['steps'] == 51 and row['t_exp'] == 5.0
    # The row's score is the trial's.
    score = run_headless(spec).score.to_json_dict()
    assert {k: row[k] for k in score if k in row} == {k: v for k, v in score.items() if k in row}
    assert row['wall_time'] > 0 and row['mode'] == 'headless' and row['seed'] == 2


def test_results_file_appends_resumes_and_repairs_a_cut_last_row(tmp_path):
    path = tmp_path / 'r.csv'
    rows = [run_trial(TrialSpec(robots=60, duration=1.0, seed=s).to_dict()) for s in (1, 2)]
    with ResultsFile(path) as results:
        for row in rows:
            results.append(row)
        with pytest.raises(SweepError, match='another sweep is writing'):
            ResultsFile(path).open()
    with open(path, 'a') as handle:                 # a kill in the middle of a row
        handle.write('deadbeefdeadbeef,ok,,headless,1.0')
    assert len(read_results(path)) == 2             # a reader ignores the cut row
    with ResultsFile(path) as results:
        assert results.repaired
        assert results.finished_ids() == {r['trial_id'] for r in rows}
        assert results.finished_ids(include_errors=False) == set()
    assert path.read_text().endswith('\n')
    typed = read_results(path)
    assert [r['robots'] for r in typed] == [60, 60] and typed[0]['duration'] == 1.0
    assert typed[0]['lockstep'] is True and typed[0]['chains'] is None
    other = tmp_path / 'other.csv'
    other.write_text('trial_id,status,x\n')
    with pytest.raises(SweepError, match='other columns'):
        ResultsFile(other).open()


def test_a_results_file_of_an_older_version_is_upgraded_and_nothing_is_lost(tmp_path):
    """A sweep of today's version resumes a results file that an older one wrote with fewer
    columns: rewritten under today's header, the rows as they were, the old file kept."""
    path = tmp_path / 'r.csv'
    rows = [run_trial(TrialSpec(robots=5, duration=1.0, seed=s).to_dict()) for s in (1, 2)]
    older = [c for c in COLUMNS if c != 'intruders']
    with ResultsFile(path, columns=older) as results:
        for row in rows:
            results.append(row)
    before = path.read_text()
    with ResultsFile(path) as results:
        assert results.upgraded
        assert results.finished_ids() == {r['trial_id'] for r in rows}
        results.append(run_trial(TrialSpec(robots=5, duration=1.0, seed=3).to_dict()))
    assert backup_path(path).read_text() == before
    assert path.read_text().splitlines()[0] == ','.join(COLUMNS)
    typed = read_results(path)
    assert [r['seed'] for r in typed] == [1, 2, 3]
    assert [r['intruders'] for r in typed] == [None, None, None]     # headless: no graph
    assert [r['chains'] for r in typed[:2]] == [r['chains'] for r in rows]
    with ResultsFile(path) as results:               # today's file: left as it is
        assert not results.upgraded


def test_latest_rows_prefers_the_successful_attempt():
    rows = [{'trial_id': 'a', 'status': STATUS_ERROR, 'n': 1},
            {'trial_id': 'a', 'status': STATUS_OK, 'n': 2},
            {'trial_id': 'a', 'status': STATUS_ERROR, 'n': 3},
            {'trial_id': 'b', 'status': STATUS_ERROR, 'n': 4}]
    assert sorted(r['n'] for r in latest_rows(rows)) == [2, 4]


# -- end to end on Dask ---------------------------------------------------------------------------

SWEEP = textwrap.dedent("""\
    name: e2e
    fixed:
      duration: 40.0
    grid:
      strategy: [static, moving]
      robots: [4, 60]            # 60 s-bots cannot be placed: those trials fail in the worker
      p_expl_to_chain: [0.01, 0.1]
      p_chain_to_expl: [0.01]
      seed: {start: 0, count: 3}
    """)


def _experiment() -> list:
    exe = REPO / 'install' / 'experiment_manager' / 'lib' / 'experiment_manager' / 'experiment'
    return [sys.executable, str(exe)]


def _data_rows(path: Path) -> int:
    if not path.exists():
        return 0
    return max(0, path.read_text().count('\n') - 1)


@pytest.mark.slow
def test_sweep_end_to_end_resumes_after_a_kill_and_records_failures(tmp_path):
    from distributed import LocalCluster

    config = tmp_path / 'e2e.yaml'
    config.write_text(SWEEP)
    results = tmp_path / 'out' / 'e2e.csv'
    total = len(load_sweep(config).trials())
    assert total == 24
    command = _experiment() + ['sweep', str(config), '--results', str(results)]

    # 1. a local cluster of 2 worker processes, killed (SIGKILL, all its processes) mid-sweep
    log1 = open(tmp_path / 'first.log', 'w')
    first = subprocess.Popen(command + ['--workers', '2'], stdout=log1, stderr=subprocess.STDOUT,
                             start_new_session=True)
    deadline = time.monotonic() + 60
    while _data_rows(results) < 5 and first.poll() is None and time.monotonic() < deadline:
        time.sleep(0.05)
    os.killpg(first.pid, signal.SIGKILL)
    first.wait(10)
    log1.close()
    before = read_results(results)
    assert 5 <= len(before) < total, (tmp_path / 'first.log').read_text()
    text_before = results.read_text()

    # 2. the same command resumes, this time on an existing scheduler (--scheduler)
    with LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                      dashboard_address=None) as cluster:
        second = subprocess.run(command + ['--scheduler', cluster.scheduler_address],
                                capture_output=True, text=True, timeout=120)
    after = read_results(results)
    ids = collections.Counter(r['trial_id'] for r in after)
    expected = {t.trial_id for t in load_sweep(config).trials()}
    assert set(ids) == expected and set(ids.values()) == {1}, second.stderr  # none ran twice
    assert f'{total - len(before)} to run' in second.stderr
    assert f'{total}/{total}' in second.stderr                 # the progress bar, done/total
    # rows finished before the kill are kept as they were (a cut last row may be dropped)
    kept = text_before[:text_before.rfind('\n') + 1]
    assert results.read_text().startswith(kept)

    by_status = collections.Counter((r['robots'], r['status']) for r in after)
    assert by_status == {(4, STATUS_OK): 12, (60, STATUS_ERROR): 12}
    for row in after:
        if row['status'] == STATUS_ERROR:
            assert 'PlacementError' in row['error'], row
            assert row['chains'] is None
        else:
            assert row['error'] is None and row['steps'] == 401
            assert row['wall_time'] > 0 and row['t_exp'] == 40.0
    # A row read back holds its trial's score (one of them, rerun here).
    row = next(r for r in after if r['status'] == STATUS_OK)
    spec = TrialSpec.from_dict({f: row[f] for f in TrialSpec.__dataclass_fields__})
    score = run_headless(spec).score
    assert (row['chains'], row['max_distance']) == (score.chains, score.max_distance)
    new_errors = {r['trial_id'] for r in after if r['status'] == STATUS_ERROR} - \
        {r['trial_id'] for r in before}
    assert second.returncode == (1 if new_errors else 0), second.stderr

    # 3. a finished sweep reruns nothing
    third = subprocess.run(command + ['--no-progress'], capture_output=True, text=True,
                           timeout=60)
    assert third.returncode == 0 and 'nothing to run' in third.stderr
    assert len(read_results(results)) == total
