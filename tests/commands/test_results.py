"""`experiment results`: docs/results.md regenerated from the reproduction's results files."""

from pathlib import Path

import pytest

from experiment_manager.cli import main as experiment
from sbot_core.experiments.sweep import base_row, load_sweep, ResultsFile, STATUS_OK

REPO = Path(__file__).resolve().parents[2]
SWEEP = """name: tiny_chain_formation
fixed: {duration: 100.0, robots: 5}
grid:
  strategy: [static, moving]
  p_expl_to_chain: [0.01]
  p_chain_to_expl: [0.01]
  seed: {start: 0, count: 2}
"""
TEMPLATE = """# Tiny

{{status}}

{{chain_formation_best}}

{{checks}}

{{figures}}
"""


def write_rows(sweep: Path, results: Path, seeds: set[int]) -> None:
    with ResultsFile(results) as out:
        for trial in load_sweep(sweep).trials():
            if trial.spec.seed not in seeds:
                continue
            row = base_row(trial.spec_dict(), 'headless')
            moving = trial.spec.strategy == 'moving'
            row.update(status=STATUS_OK, wall_time=1.0, finished_at='2026-01-01T00:00:00+00:00',
                       success=False, completion_time=100.0, chains=1 if moving else 2,
                       max_distance=1.9 if moving else 1.1, steps=trial.spec.steps + 1,
                       t_exp=100.0, longest_orphan_run=3.5, orphans_final=0)
            out.append(row)


@pytest.fixture
def layout(tmp_path) -> dict:
    (tmp_path / 'sweep.yaml').write_text(SWEEP)
    (tmp_path / 'template.md').write_text(TEMPLATE)
    return {'sweep': tmp_path / 'sweep.yaml', 'csv': tmp_path / 'cf.csv',
            'out': tmp_path / 'results.md', 'figures': tmp_path / 'figures', 'root': tmp_path}


def run(layout: dict, *extra: str) -> int:
    return experiment(['results', '--chain-formation', str(layout['csv']),
                       '--chain-formation-sweep', str(layout['sweep']),
                       '--goal-search', str(layout['root'] / 'absent.csv'),
                       '--template', str(layout['root'] / 'template.md'),
                       '--out', str(layout['out']), '--figures', str(layout['figures']), *extra])


def test_a_sweep_under_way_is_reported_with_its_seeds_and_resumes_into_the_document(layout):
    write_rows(layout['sweep'], layout['csv'], {0})
    assert run(layout) == 0
    text = layout['out'].read_text()
    assert ('| Chain formation | `cf.csv` | 2 of 4 | 0 | 0–0 | '
            'partial (make reproduce resumes it) |') in text
    assert '| moving | 5 | 0.01 / 0.01 | 1 | 1.90 ± – | 1.00 ± – |' in text
    assert '{{' not in text
    assert sorted(p.name for p in layout['figures'].glob('*.png')) == [
        'chain_formation_robots5_chains.png', 'chain_formation_robots5_max_distance.png']
    assert '(figures/chain_formation_robots5_chains.png)' in text

    write_rows(layout['sweep'], layout['csv'], {1})
    assert run(layout, '--check', '--no-figures') == 1     # the document is now stale
    assert run(layout, '--no-figures') == 0
    text = layout['out'].read_text()
    assert '| 4 of 4 | 0 | 0–1 | complete |' in text
    assert 'the moving strategy forms fewer chains than the other two (4.2.2): holds' in text
    assert 'Figures: 5 robots: static 2.00, moving 1.00' in text
    assert run(layout, '--check', '--no-figures') == 0


def test_an_unknown_block_is_refused_by_name(layout, capsys):
    (layout['root'] / 'template.md').write_text('{{status}} {{typo_block}}')
    assert run(layout, '--no-figures') == 2
    assert 'typo_block' in capsys.readouterr().err
    assert not layout['out'].exists()


def test_the_committed_document_is_what_the_committed_results_files_give(monkeypatch, capsys):
    monkeypatch.chdir(REPO)
    assert experiment(['results', '--check', '--no-figures']) == 0, capsys.readouterr().err
