"""docs/results.md from its template and the reproduction's results files.

The template is hand-written prose (what was inspected, what deviates and why) with blocks
`{{name}}` that are filled from the cells here, so every figure the document quotes is
regenerated from the committed CSVs and a test can check that the committed document is what
they give. Blocks: `status`, `goal_search_best`, `chain_formation_best`, `marginals`,
`checks`, `figures`. A block whose experiment has no rows yet says so instead of a table.
"""

from dataclasses import dataclass, field
import math
import re

from sbot_core.experiments.cells import (
    Cell, CHAIN_FORMATION, GOAL_SEARCH, KIND_TITLES, strategy_rank)
from sbot_core.experiments.reproduction import AXES, best_cells, most_reaching_cells, trends
from sbot_core.experiments.source_checks import checks

BLOCK = re.compile(r'\{\{\s*([a-z_]+)\s*\}\}')
AXIS_NAMES = {'p_expl_to_chain': 'P_expl→chain', 'p_chain_to_expl': 'P_chain→expl'}


@dataclass
class Progress:
    """How far one experiment's sweep has come."""

    experiment: str
    results: str            # the results file, as the document names it
    done: int = 0           # trials with a row (ok or error)
    total: int = 0          # trials of the sweep
    errors: int = 0
    seeds: list = field(default_factory=list)   # seeds with every cell done

    @property
    def complete(self) -> bool:
        return self.total > 0 and self.done >= self.total


def _p(value: float) -> str:
    text = f'{value:g}'
    return text if ('.' in text or 'e' in text) else text + '.0'


def _f(value: float, digits: int = 2) -> str:
    return '–' if math.isnan(value) else f'{value:.{digits}f}'


def _table(header: list[str], rows: list[list[str]]) -> str:
    align = ['---' if i == 0 else '---:' for i in range(len(header))]
    lines = ['| ' + ' | '.join(header) + ' |', '|' + '|'.join(align) + '|']
    lines += ['| ' + ' | '.join(row) + ' |' for row in rows]
    return '\n'.join(lines)


def status_block(progress: list[Progress]) -> str:
    rows = []
    for p in progress:
        seeds = (f'{min(p.seeds)}–{max(p.seeds)}' if p.seeds else 'none yet')
        rows.append([KIND_TITLES[p.experiment], f'`{p.results}`', f'{p.done} of {p.total}',
                     str(p.errors), seeds,
                     'complete' if p.complete else 'partial (make reproduce resumes it)'])
    return _table(['experiment', 'results file', 'trials', 'errors', 'seeds in every cell',
                   'state'], rows)


def goal_search_best_block(cells: list[Cell]) -> str:
    best = best_cells(cells)
    if not best:
        return '*No goal-search trials yet.*'
    rows = []
    for c in best:
        rows.append([c.strategy, f'{c.prey_distance:.2f}', f'{_p(c.p_expl_to_chain)} / '
                     f'{_p(c.p_chain_to_expl)}', str(c.trials),
                     f'{c.success_rate:.0f} [{c.success_low:.0f}, {c.success_high:.0f}]',
                     f'{c.completion_time_mean:.0f} ± {_f(c.completion_time_std, 0)}',
                     _f(c.chains_mean), _f(c.max_distance_mean)])
    return _table(['strategy', 'prey [m]', 'P_expl→chain / P_chain→expl', 'trials',
                   'success [%] (95 % CI)', 'completion [s] mean ± std', 'chains',
                   'reach [m]'], rows)


def chain_formation_best_block(cells: list[Cell]) -> str:
    top = most_reaching_cells(cells)
    if not top:
        return '*No chain-formation trials yet.*'
    rows = [[c.strategy, str(c.robots), f'{_p(c.p_expl_to_chain)} / {_p(c.p_chain_to_expl)}',
             str(c.trials), f'{_f(c.max_distance_mean)} ± {_f(c.max_distance_std)}',
             f'{_f(c.chains_mean)} ± {_f(c.chains_std)}'] for c in top]
    return _table(['strategy', 'robots', 'P_expl→chain / P_chain→expl', 'trials',
                   'reach [m] mean ± std', 'chains mean ± std'], rows)


def marginals_block(cells: list[Cell]) -> str:
    """Each measure averaged over one probability, along the other: the trends the source
    describes, one table per experiment and measure."""
    parts = []
    for experiment, measures in ((CHAIN_FORMATION, ('chains_mean', 'max_distance_mean')),
                                 (GOAL_SEARCH, ('success_rate', 'completion_time_mean'))):
        for attribute in measures:
            lines = trends(cells, experiment, attribute)
            if not lines:
                continue
            rows = []
            for (robots, prey, strategy), by_axis in lines.items():
                for axis in AXES:
                    line = by_axis[axis]
                    where = f'{robots}' + (f', {prey:.2f} m' if prey else '')
                    rows.append([strategy, where, AXIS_NAMES[axis]]
                                + [_f(line[p], 0 if experiment == GOAL_SEARCH else 2)
                                   if p in line else '–' for p in sorted(_grid(cells))])
            title = {'chains_mean': 'chains', 'max_distance_mean': 'reach [m]',
                     'success_rate': 'success [%]',
                     'completion_time_mean': 'completion time [s]'}[attribute]
            parts.append(f'**{KIND_TITLES[experiment]}, {title}**, along one probability '
                         '(mean over the other):\n\n'
                         + _table(['strategy', 'robots' + (', prey' if experiment ==
                                                           GOAL_SEARCH else ''), 'along']
                                  + [_p(p) for p in sorted(_grid(cells))], rows))
    return '\n\n'.join(parts) if parts else '*No trials yet.*'


def _grid(cells: list[Cell]) -> set[float]:
    return {c.p_expl_to_chain for c in cells} | {c.p_chain_to_expl for c in cells}


def checks_block(cells: list[Cell]) -> str:
    found = checks(cells)
    if not found:
        return '*No trials yet.*'
    held = sum(1 for c in found if c.holds)
    lines = [f'{held} of {len(found)} hold.', '']
    for check in found:
        mark = 'holds' if check.holds else '**does not hold**'
        lines += [f'- {check.claim}: {mark}.', f'  Measured as: {check.measure}.',
                  f'  Figures: {check.evidence}.']
    return '\n'.join(lines)


def figures_block(figures: list[str]) -> str:
    if not figures:
        return '*No figures yet.*'
    return '\n'.join(f'- [{name.rsplit("/", 1)[-1]}]({name})' for name in figures)


def render(template: str, cells: list[Cell], progress: list[Progress],
           figures: list[str]) -> str:
    """The template with every block filled in; an unknown block is an error."""
    cells = sorted(cells, key=lambda c: (c.experiment, c.robots, c.prey_distance,
                                         strategy_rank(c.strategy), c.p_expl_to_chain,
                                         c.p_chain_to_expl))
    blocks = {
        'status': lambda: status_block(progress),
        'goal_search_best': lambda: goal_search_best_block(cells),
        'chain_formation_best': lambda: chain_formation_best_block(cells),
        'marginals': lambda: marginals_block(cells),
        'checks': lambda: checks_block(cells),
        'figures': lambda: figures_block(figures),
    }

    def fill(match: re.Match) -> str:
        name = match.group(1)
        if name not in blocks:
            raise KeyError(f'the template has an unknown block {{{{{name}}}}}; known: '
                           f'{", ".join(blocks)}')
        return blocks[name]()

    return BLOCK.sub(fill, template)
