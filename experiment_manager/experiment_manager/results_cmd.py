"""`experiment results`: docs/results.md and its figures from the reproduction's results files.

    make reproduce      # the sweeps (hours; rerun to resume)
    make results        # this: the document from whatever the CSVs hold so far

The document's prose is docs/results/template.md; its tables, checks and status are filled in
from the cells (sbot_core.experiments.results_doc), and its heat maps are drawn into
docs/results/figures/. A sweep still under way is reported as such, with how many trials and
which seeds are in.
"""

import argparse
from pathlib import Path
import sys

from sbot_core.experiments.cells import CHAIN_FORMATION, GOAL_SEARCH, summarise
from sbot_core.experiments.results_doc import Progress, render
from sbot_core.experiments.sweep import (
    latest_rows, load_sweep, read_results, STATUS_OK, SweepError)


def progress_of(experiment: str, results: Path, sweep: Path, rows: list[dict],
                shown: str) -> Progress:
    """Trials done of the sweep's, and the seeds whose every trial has a row."""
    trials = load_sweep(sweep).trials()
    done_ids = {r['trial_id'] for r in rows}
    progress = Progress(experiment, shown, total=len(trials))
    progress.done = sum(1 for t in trials if t.trial_id in done_ids)
    progress.errors = sum(1 for r in rows if r['status'] != STATUS_OK)
    by_seed: dict[int, bool] = {}
    for t in trials:
        by_seed[t.spec.seed] = by_seed.get(t.spec.seed, True) and t.trial_id in done_ids
    progress.seeds = sorted(seed for seed, full in by_seed.items() if full)
    return progress


def build(args: argparse.Namespace) -> tuple[str, list[Path]]:
    from experiment_manager import heatmaps
    out = Path(args.out)
    figures_dir = Path(args.figures)
    all_cells, progress, figures = [], [], []
    for experiment, results, sweep in ((CHAIN_FORMATION, args.chain_formation,
                                        args.chain_formation_sweep),
                                       (GOAL_SEARCH, args.goal_search, args.goal_search_sweep)):
        results = Path(results)
        rows = latest_rows(read_results(results)) if results.exists() else []
        progress.append(progress_of(experiment, results, Path(sweep), rows,
                                    _relative(results, out.parent)))
        cells = [c for c in summarise(rows) if c.experiment == experiment]
        all_cells += cells
        if cells and not args.no_figures:
            figures_dir.mkdir(parents=True, exist_ok=True)
            figures += heatmaps.draw_all(cells, figures_dir)
    template = Path(args.template).read_text(encoding='utf-8')
    # The figures on disk, whether drawn now or (with --no-figures) by an earlier run.
    names = [_relative(f, out.parent) for f in sorted(figures_dir.glob('*.png'))]
    return render(template, all_cells, progress, names), figures


def _relative(path: Path, base: Path) -> str:
    try:
        return str(path.resolve().relative_to(base.resolve()))
    except ValueError:
        return str(path)


def main(args: argparse.Namespace) -> int:
    try:
        text, figures = build(args)
    except (SweepError, OSError, KeyError) as exc:
        print(f'experiment results: {exc}', file=sys.stderr)
        return 2
    out = Path(args.out)
    if args.check:
        current = out.read_text(encoding='utf-8') if out.exists() else ''
        if current != text:
            print(f'experiment results: {out} is not what the results files give; run '
                  '`make results`', file=sys.stderr)
            return 1
        print(f'{out} is up to date')
        return 0
    out.write_text(text, encoding='utf-8')
    print(f'wrote {out} and {len(figures)} figures')
    return 0
