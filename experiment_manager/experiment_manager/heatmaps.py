"""The source's kind of figure for a sweep's cells: heat maps over the two log-scaled
probabilities, and the per-cell summary tables (no ROS; the cells are sbot_core's).
"""

from dataclasses import dataclass, field
import math
from pathlib import Path
import textwrap

import matplotlib
matplotlib.use('Agg')
from matplotlib import colormaps  # noqa: E402
from matplotlib.colors import Normalize  # noqa: E402
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from sbot_core.experiments.cells import (  # noqa: E402, F401 (the cells, from here too)
    Cell, CHAIN_FORMATION, GOAL_SEARCH, KIND_TITLES, STRATEGY_ORDER, SUMMARY_COLUMNS,
    strategy_rank, summarise)
from sbot_core.experiments.sweep import latest_rows  # noqa: E402, F401

X_LABEL = r'$P_{\mathrm{chain}\rightarrow\mathrm{expl}}$ [per step]'
Y_LABEL = r'$P_{\mathrm{expl}\rightarrow\mathrm{chain}}$ [per step]'

#: Markdown headers with units.
SUMMARY_HEADERS = {
    'p_expl_to_chain': 'P_expl→chain [1/step]', 'p_chain_to_expl': 'P_chain→expl [1/step]',
    'trials': 'n', 'errors': 'failed', 'duration': 't_exp [s]',
    'chains_mean': 'chains mean', 'chains_std': 'chains std',
    'max_distance_mean': 'max dist. mean [m]', 'max_distance_std': 'max dist. std [m]',
    'success_rate': 'success [%] (95 % CI)', 'completion_time_mean': 'completion mean [s]',
    'completion_time_std': 'completion std [s]', 'prey_distance': 'prey [m]',
    'robots': 'robots',
}


@dataclass(frozen=True)
class Measure:
    column: str         # Cell attribute prefix
    title: str          # what it is, for the figure title
    unit_label: str     # colour bar label with unit
    fmt: str            # cell annotation format
    cmap: str
    std: bool = True    # also draw the standard deviation
    kinds: tuple = (CHAIN_FORMATION, GOAL_SEARCH)


MEASURES = (
    Measure('chains', 'number of chains (blue robots joined to the nest) at the end',
            'chains [count]', '{:.1f}', 'viridis'),
    Measure('max_distance', 'largest nest distance of a chain member at the end',
            'max. distance [m]', '{:.2f}', 'viridis'),
    Measure('success_rate', 'success rate (prey found)', 'success rate [%]', '{:.0f}', 'RdYlGn',
            std=False, kinds=(GOAL_SEARCH,)),
    Measure('completion_time', 'completion time (t_exp when the prey is not found)',
            'completion time [s]', '{:.0f}', 'viridis_r', kinds=(GOAL_SEARCH,)),
)


# ----------------------------------------------------------------------------------------------
# tables


def _cell_text(value) -> str:
    if isinstance(value, float):
        if math.isnan(value):
            return ''
        return f'{value:.10g}'
    return str(value)


def write_summary_csv(cells: list[Cell], path: Path) -> Path:
    import csv
    with open(path, 'w', newline='', encoding='utf-8') as handle:
        writer = csv.writer(handle, lineterminator='\n')
        writer.writerow(SUMMARY_COLUMNS)
        for cell in cells:
            writer.writerow([_cell_text(v) for v in cell.as_row().values()])
    return path


def _group_title(experiment: str, robots: int, prey: float) -> str:
    text = f'{KIND_TITLES[experiment]}, {robots} s-bots'
    return text + (f', prey at {prey:.2f} m' if experiment == GOAL_SEARCH else '')


def write_summary_markdown(cells: list[Cell], path: Path, source: str = '') -> Path:
    lines = ['# Sweep summary', '']
    if source:
        lines += [f'Results: `{source}`. One row per cell; mean and sample standard deviation '
                  'over the cell\'s seeds; failed trials are counted, not averaged.', '']
    for (experiment, robots, prey), members in _groups(cells).items():
        columns = ['strategy', 'p_expl_to_chain', 'p_chain_to_expl', 'trials', 'errors',
                   'chains_mean', 'chains_std', 'max_distance_mean', 'max_distance_std']
        if experiment == GOAL_SEARCH:
            columns += ['success_rate', 'completion_time_mean', 'completion_time_std']
        lines += [f'## {_group_title(experiment, robots, prey)}', '']
        lines.append('| ' + ' | '.join(SUMMARY_HEADERS.get(c, c) for c in columns) + ' |')
        lines.append('|' + '|'.join('---' if c == 'strategy' else '---:' for c in columns) + '|')
        for cell in members:
            values = []
            for c in columns:
                value = getattr(cell, c)
                if c == 'success_rate' and not math.isnan(value):
                    values.append(f'{value:.1f} ({cell.success_low:.1f}–{cell.success_high:.1f})')
                    continue
                if isinstance(value, float) and not math.isnan(value) \
                        and c not in ('p_expl_to_chain', 'p_chain_to_expl'):
                    value = f'{value:.1f}' if c in ('success_rate', 'completion_time_mean',
                                                    'completion_time_std') else f'{value:.3f}'
                elif c in ('p_expl_to_chain', 'p_chain_to_expl'):
                    value = prob_label(value)
                values.append(_cell_text(value) or '–')
            lines.append('| ' + ' | '.join(values) + ' |')
        lines.append('')
    path.write_text('\n'.join(lines), encoding='utf-8')
    return path


# ----------------------------------------------------------------------------------------------
# heat maps


def prob_label(value: float) -> str:
    """0.001 -> '0.001', 1.0 -> '1.0' (the grid's values, as the source labels them)."""
    text = f'{value:g}'
    return text if ('.' in text or 'e' in text) else text + '.0'


def _groups(cells: list[Cell]) -> dict:
    groups: dict[tuple, list] = {}
    for cell in cells:
        groups.setdefault((cell.experiment, cell.robots, cell.prey_distance), []).append(cell)
    return groups


def _matrix(cells: list[Cell], attribute: str, ys: list, xs: list) -> np.ndarray:
    matrix = np.full((len(ys), len(xs)), np.nan)
    for cell in cells:
        matrix[ys.index(cell.p_expl_to_chain), xs.index(cell.p_chain_to_expl)] = \
            getattr(cell, attribute)
    return matrix


def _annotate(ax, matrix: np.ndarray, fmt: str, cmap, norm, size: float) -> None:
    for (i, j), value in np.ndenumerate(matrix):
        if math.isnan(value):
            ax.text(j, i, 'n/a', ha='center', va='center', fontsize=size, color='#555555')
            continue
        r, g, b, _ = cmap(norm(value))
        dark = 0.299 * r + 0.587 * g + 0.114 * b < 0.5
        ax.text(j, i, fmt.format(value), ha='center', va='center', fontsize=size,
                color='white' if dark else 'black')


def _limits(measure: Measure | None, matrices: list, duration: float) -> tuple[float, float]:
    """Colour scale of a row of heat maps, shared by its strategies: from 0 to the largest
    value (success rate: 0-100 %; completion time: up to t_exp). measure None: a std row."""
    finite = np.concatenate([m[np.isfinite(m)] for m in matrices] or [np.zeros(0)])
    if measure is not None and measure.column == 'success_rate':
        return 0.0, 100.0
    high = float(finite.max()) if finite.size else 1.0
    if measure is not None and measure.column == 'completion_time' and math.isfinite(duration):
        high = max(high, duration)
    return 0.0, high if high > 0 else 1.0


def draw_measure(cells: list[Cell], measure: Measure, title: str, out: Path) -> Path:
    """One figure: a column per strategy, a row for the mean (and one for the std)."""
    strategies = sorted({c.strategy for c in cells}, key=strategy_rank)
    ys = sorted({c.p_expl_to_chain for c in cells})
    xs = sorted({c.p_chain_to_expl for c in cells})
    stats = [('mean', f'{measure.column}_mean' if measure.std else measure.column)]
    if measure.std:
        stats.append(('standard deviation', f'{measure.column}_std'))
    ncols, nrows = len(strategies), len(stats)
    side = 0.42 * max(len(xs), 3) + 1.6
    fig, axes = plt.subplots(nrows, ncols, figsize=(side * ncols + 1.4, side * nrows + 1.3),
                             squeeze=False, dpi=110, layout='constrained')
    size = 7.5 if max(len(xs), len(ys)) <= 5 else 6.0
    trials = [c.trials for c in cells]
    durations = {c.duration for c in cells if math.isfinite(c.duration)}
    duration = durations.pop() if len(durations) == 1 else math.nan
    for r, (stat, attribute) in enumerate(stats):
        per_strategy = [_matrix([c for c in cells if c.strategy == s], attribute, ys, xs)
                        for s in strategies]
        cmap = colormaps[measure.cmap if stat == 'mean' else 'magma']
        norm = Normalize(*_limits(measure if stat == 'mean' else None, per_strategy,
                                  duration))
        image = None
        for c, (strategy, matrix) in enumerate(zip(strategies, per_strategy)):
            ax = axes[r][c]
            shown = np.ma.masked_invalid(matrix)
            cm = cmap.with_extremes(bad='#dddddd')
            image = ax.imshow(shown, origin='lower', cmap=cm, norm=norm, aspect='equal',
                              interpolation='nearest')
            _annotate(ax, matrix, measure.fmt, cmap, norm, size)
            ax.set_xticks(range(len(xs)), [prob_label(x) for x in xs], rotation=45,
                          ha='right', rotation_mode='anchor', fontsize=8)
            ax.set_yticks(range(len(ys)), [prob_label(y) for y in ys], fontsize=8)
            if r == nrows - 1:
                ax.set_xlabel(X_LABEL, fontsize=9)
            if c == 0:
                ax.set_ylabel(Y_LABEL, fontsize=9)
            ax.set_title(f'{strategy} — {stat}', fontsize=10)
            ax.set_xticks(np.arange(len(xs) + 1) - 0.5, minor=True)
            ax.set_yticks(np.arange(len(ys) + 1) - 0.5, minor=True)
            ax.grid(which='minor', color='white', lw=0.8)
            ax.tick_params(which='minor', length=0)
        assert image is not None        # one axis per strategy, at least one strategy
        bar = fig.colorbar(image, ax=list(axes[r]), shrink=0.9, pad=0.02)
        bar.set_label(measure.unit_label if stat == 'mean'
                      else f'std of {measure.unit_label}', fontsize=9)
        bar.ax.tick_params(labelsize=8)
    n_text = f'{min(trials)}' if min(trials) == max(trials) else f'{min(trials)}–{max(trials)}'
    t_text = f', t_exp = {duration:g} s' if math.isfinite(duration) else ''
    width = int((side * ncols + 1.4) * 10)
    fig.suptitle(textwrap.fill(f'{title}: {measure.title}', width)
                 + f'\n(n = {n_text} trials per cell{t_text})', fontsize=11)
    out.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(out)
    plt.close(fig)
    return out


def figure_name(experiment: str, robots: int, prey: float, measure: Measure) -> str:
    group = f'robots{robots}' + (f'_prey{prey:.2f}' if experiment == GOAL_SEARCH else '')
    return f'{experiment}_{group}_{measure.column}.png'


def draw_all(cells: list[Cell], out_dir: Path) -> list[Path]:
    written = []
    for (experiment, robots, prey), members in _groups(cells).items():
        for measure in MEASURES:
            if experiment not in measure.kinds:
                continue
            out = out_dir / figure_name(experiment, robots, prey, measure)
            written.append(draw_measure(members, measure,
                                        _group_title(experiment, robots, prey), out))
    return written


@dataclass
class PlotReport:
    figures: list = field(default_factory=list)
    summary_csv: Path | None = None
    summary_md: Path | None = None
    cells: list = field(default_factory=list)
    trials: int = 0
    failed: int = 0
    warnings: list = field(default_factory=list)
