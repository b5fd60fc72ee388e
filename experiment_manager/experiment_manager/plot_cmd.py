"""`experiment plot RESULTS`: heat maps (PNG) and per-cell summary tables (CSV, Markdown).

    experiment plot results/chain_formation_small.csv     # -> results/chain_formation_small_plots/
    experiment plot results/goal_search.csv --out figures/goal_search

Which experiment a row belongs to is read from its prey distance (> 0: goal search), so a
results file may hold either or both. For each robot count (chain formation) or robot count and
prey distance (goal search) there is one figure per measure, with a column per strategy and the
mean (top row) and standard deviation (bottom row) over the seeds of each cell:
chains and max_distance [m] for both experiments, success rate [%] and completion time [s]
for goal search. The axes are the grid's values of the two probabilities, as categories (so
they are evenly spaced on the log-scaled grid): x = P_chain->expl, y = P_expl->chain, per step.
"""

import argparse
from pathlib import Path
import sys

from sbot_core.experiments.sweep import read_results, STATUS_OK, SweepError


def default_out_dir(results: Path) -> Path:
    return results.with_name(results.stem + '_plots')


def make_plots(results: Path, out_dir: Path):
    """Read `results`, write the figures and tables into `out_dir`; a heatmaps.PlotReport."""
    from experiment_manager import heatmaps
    rows = read_results(results)
    report = heatmaps.PlotReport()
    if not rows:
        raise SweepError(f'{results}: no trial rows to plot')
    unique = heatmaps.latest_rows(rows)
    report.trials = len(unique)
    report.failed = sum(1 for r in unique if r['status'] != STATUS_OK)
    ok = [r for r in unique if r['status'] == STATUS_OK]
    if not ok:
        raise SweepError(f'{results}: all {len(unique)} trials failed; nothing to plot')
    for name in ('duration', 'camera_range_noise', 'camera_colour_noise', 'proximity_noise'):
        values = {r[name] for r in ok}
        if len(values) > 1:
            report.warnings.append(f'the trials have several values of {name} '
                                   f'({", ".join(str(v) for v in sorted(values))}); '
                                   'cells pool them')
    out_dir.mkdir(parents=True, exist_ok=True)
    report.cells = heatmaps.summarise(rows)
    report.summary_csv = heatmaps.write_summary_csv(report.cells, out_dir / 'summary.csv')
    report.summary_md = heatmaps.write_summary_markdown(report.cells, out_dir / 'summary.md',
                                                        source=str(results))
    report.figures = heatmaps.draw_all(report.cells, out_dir)
    return report


def main(args: argparse.Namespace) -> int:
    results = Path(args.results)
    out_dir = Path(args.out) if args.out else default_out_dir(results)
    try:
        report = make_plots(results, out_dir)
    except SweepError as exc:
        print(f'experiment plot: {exc}', file=sys.stderr)
        return 2
    for warning in report.warnings:
        print(f'experiment plot: warning: {warning}', file=sys.stderr)
    print(f'{report.trials} trials ({report.failed} failed) in {len(report.cells)} cells '
          f'from {results}')
    print(f'tables:  {report.summary_csv}  {report.summary_md}')
    print(f'figures: {len(report.figures)} in {out_dir}/')
    for figure in report.figures:
        print(f'  {figure.name}')
    return 0
