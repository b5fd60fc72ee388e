"""`experiment plot`: heat maps and summary tables from a fixture results file with
known values, for both experiments in one file."""

import csv
from pathlib import Path
import statistics

from PIL import Image
import pytest

from experiment_manager.cli import main as experiment
from sbot_core.experiments.sweep import base_row, ResultsFile, STATUS_ERROR, STATUS_OK
from sbot_core.experiments.trial_spec import TrialSpec

PROBS = (0.001, 0.01, 0.1)
#: chain formation, static, 5 s-bots, P_e->c 0.01, P_c->e 0.1: chains and max_distance per seed
KNOWN_CHAINS = [1, 2, 4]
KNOWN_REACH = [0.9, 1.3, 2.0]
#: goal search, moving, prey 2.25 m, P_e->c 0.1, P_c->e 0.001: success and completion per seed
KNOWN_SUCCESS = [True, False, True, True]
KNOWN_COMPLETION = [120.0, 500.0, 80.0, 250.0]    # the failure has t_exp = 500 s


def _row(status=STATUS_OK, **values) -> dict:
    score = {k: values.pop(k) for k in ('success', 'completion_time', 'chains', 'max_distance')
             if k in values}
    spec = TrialSpec(**values)
    row = base_row(spec.to_dict(), 'headless')
    row.update(status=status, wall_time=1.0, finished_at='2026-01-01T00:00:00+00:00')
    if status == STATUS_OK:
        row.update(score, steps=spec.steps + 1, t_exp=spec.duration)
    else:
        row['error'] = 'PlacementError: could not place'
    return row


@pytest.fixture(scope='module')
def results(tmp_path_factory) -> Path:
    path = tmp_path_factory.mktemp('plot') / 'mixed.csv'
    rows = []
    for strategy in ('static', 'aligning', 'moving'):
        for robots in (5, 10):
            for i, pe in enumerate(PROBS):
                for j, pc in enumerate(PROBS):
                    for seed in range(3):
                        known = (strategy, robots, pe, pc) == ('static', 5, 0.01, 0.1)
                        rows.append(_row(
                            strategy=strategy, robots=robots, p_expl_to_chain=pe,
                            p_chain_to_expl=pc, seed=seed, duration=500.0,
                            chains=KNOWN_CHAINS[seed] if known else (i + seed) % 4,
                            max_distance=(KNOWN_REACH[seed] if known
                                          else 0.3 * (i + j) + 0.1 * seed),
                            success=False, completion_time=500.0))
    for strategy, distances in (('static', (1.8, 2.25)), ('moving', (1.8, 2.25, 3.15))):
        for prey in distances:
            for i, pe in enumerate(PROBS):
                for j, pc in enumerate(PROBS):
                    for seed in range(4):
                        known = (strategy, prey, pe, pc) == ('moving', 2.25, 0.1, 0.001)
                        ok = KNOWN_SUCCESS[seed] if known else (i + j + seed) % 3 != 0
                        rows.append(_row(
                            strategy=strategy, robots=10, prey_distance=prey,
                            p_expl_to_chain=pe, p_chain_to_expl=pc, seed=seed,
                            duration=500.0, stop_on_success=True, chains=1 + seed % 2,
                            max_distance=prey - 0.5, success=ok,
                            completion_time=KNOWN_COMPLETION[seed] if known
                            else (100.0 * (1 + i + j) if ok else 500.0)))
    # a failed trial in the known goal-search cell, and a failure later retried successfully
    rows.append(_row(STATUS_ERROR, strategy='moving', robots=10, prey_distance=2.25,
                     p_expl_to_chain=0.1, p_chain_to_expl=0.001, seed=7, duration=500.0,
                     stop_on_success=True))
    retried = _row(strategy='static', robots=5, p_expl_to_chain=0.001, p_chain_to_expl=0.001,
                   seed=0, duration=500.0)
    rows.insert(0, {**retried, 'status': STATUS_ERROR, 'error': 'worker died'})
    with ResultsFile(path) as out:
        for row in rows:
            out.append(row)
    return path


@pytest.fixture(scope='module')
def plotted(results) -> Path:
    out = results.parent / 'figures'
    assert experiment(['plot', str(results), '--out', str(out)]) == 0
    return out


def _summary(plotted) -> list[dict]:
    with open(plotted / 'summary.csv', newline='') as handle:
        return list(csv.DictReader(handle))


@pytest.mark.slow   # the plotted figures: a whole results file
def test_figures_for_every_group_and_measure(plotted):
    names = {p.name for p in plotted.glob('*.png')}
    expected = set()
    for robots in (5, 10):
        for measure in ('chains', 'max_distance'):
            expected.add(f'chain_formation_robots{robots}_{measure}.png')
    for prey in ('1.80', '2.25', '3.15'):
        for measure in ('chains', 'max_distance', 'success_rate', 'completion_time'):
            expected.add(f'goal_search_robots10_prey{prey}_{measure}.png')
    assert names == expected
    for name in names:
        path = plotted / name
        assert path.stat().st_size > 20_000, name
        with Image.open(path) as image:
            assert image.format == 'PNG'
            assert image.width >= 400 and image.height >= 400
    # three strategies side by side are wider than the moving-only group at 3.15 m
    with Image.open(plotted / 'goal_search_robots10_prey1.80_success_rate.png') as two, \
            Image.open(plotted / 'goal_search_robots10_prey3.15_success_rate.png') as one:
        assert two.width > one.width * 1.5


@pytest.mark.slow   # the plotted figures: a whole results file
def test_summary_table_of_a_known_chain_formation_cell(plotted):
    rows = _summary(plotted)
    cell = [r for r in rows if r['experiment'] == 'chain_formation' and r['strategy'] == 'static'
            and r['robots'] == '5' and float(r['p_expl_to_chain']) == 0.01
            and float(r['p_chain_to_expl']) == 0.1]
    assert len(cell) == 1
    cell = cell[0]
    assert cell['trials'] == '3' and cell['errors'] == '0'
    assert float(cell['chains_mean']) == pytest.approx(statistics.mean(KNOWN_CHAINS))
    assert float(cell['chains_std']) == pytest.approx(statistics.stdev(KNOWN_CHAINS))
    assert float(cell['max_distance_mean']) == pytest.approx(statistics.mean(KNOWN_REACH))
    assert float(cell['max_distance_std']) == pytest.approx(statistics.stdev(KNOWN_REACH))
    assert cell['success_rate'] == '' and cell['completion_time_mean'] == ''
    # 3 strategies x 2 robot counts x 9 cells, + goal search (2 + 3 distances) x 9 cells
    assert len(rows) == 3 * 2 * 9 + 5 * 9
    retried = [r for r in rows if r['experiment'] == 'chain_formation'
               and r['strategy'] == 'static' and r['robots'] == '5'
               and float(r['p_expl_to_chain']) == 0.001 and float(r['p_chain_to_expl']) == 0.001]
    assert retried[0]['trials'] == '3' and retried[0]['errors'] == '0'


@pytest.mark.slow   # the plotted figures: a whole results file
def test_summary_table_of_a_known_goal_search_cell(plotted):
    cell = [r for r in _summary(plotted) if r['experiment'] == 'goal_search'
            and r['strategy'] == 'moving' and float(r['prey_distance']) == 2.25
            and float(r['p_expl_to_chain']) == 0.1 and float(r['p_chain_to_expl']) == 0.001]
    assert len(cell) == 1
    cell = cell[0]
    assert cell['trials'] == '4' and cell['errors'] == '1'
    assert float(cell['success_rate']) == pytest.approx(75.0)
    assert float(cell['completion_time_mean']) == pytest.approx(
        statistics.mean(KNOWN_COMPLETION))
    assert float(cell['completion_time_std']) == pytest.approx(
        statistics.stdev(KNOWN_COMPLETION))
    assert float(cell['duration']) == 500.0


@pytest.mark.slow   # the plotted figures: a whole results file
def test_markdown_summary(plotted):
    text = (plotted / 'summary.md').read_text()
    assert '## Chain formation, 5 s-bots' in text
    assert '## Goal search, 10 s-bots, prey at 3.15 m' in text
    assert 'success [%]' in text and 'max dist. mean [m]' in text
    line = next(line for line in text.splitlines()
                if line.startswith('| moving | 0.1 | 0.001 | 4 | 1 |'))
    # 3 of 4: 75 %, with its 95 % Wilson interval
    assert '| 75.0 (30.1–95.4) |' in line
    assert f'| {statistics.mean(KNOWN_COMPLETION):.1f} |' in line


def test_plot_reports_unusable_input(tmp_path, capsys):
    empty = tmp_path / 'empty.csv'
    with ResultsFile(empty):
        pass
    assert experiment(['plot', str(empty)]) == 2
    assert 'no trial rows' in capsys.readouterr().err
    assert experiment(['plot', str(tmp_path / 'missing.csv')]) == 2
    assert 'cannot read the results file' in capsys.readouterr().err
