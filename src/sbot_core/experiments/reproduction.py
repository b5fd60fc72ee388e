"""The reproduction's analysis of a sweep's cells: the best cells, the trends along each
probability, and what the source's statements are checked with (docs/results.md).

The statements themselves are `goal_search_checks` and `chain_formation_checks`; `source_checks`
runs them all. Every check is a claim of the source (its section), how it is measured here,
whether it holds, and the figures that decide it. The measures are stated before the data are
looked at and are the same for every strategy; a threshold (the "close to 1" of a success rate,
the "about linear" of a growth) is written in the check's text. Nothing here moves a parameter:
a check that does not hold is reported as such.
"""

from dataclasses import dataclass
import math
from typing import Callable, Iterable

import numpy as np

from sbot_core.experiments.cells import (
    Cell, CHAIN_FORMATION, GOAL_SEARCH, strategy_rank)

#: The source's probability grid [1/step] (both axes).
GRID = (0.001, 0.005, 0.01, 0.1, 1.0)
AXES = ('p_expl_to_chain', 'p_chain_to_expl')
#: Prey distances [m] run with every strategy; the farther ones are the moving strategy's.
SHARED_DISTANCES = (1.80, 2.25, 2.70)
#: Success rate [%] read as the source's "close to 1".
CLOSE_TO_ONE = 90.0
#: A fragment outliving this [s] (five t_orphan) is one that nothing ends.
ORPHAN_SURVIVAL = 100.0
#: Reach growth from 5 to 10 robots read as "about linear": the chains' length (reach less the
#: nest radius) grows by a factor in this range (2 for exact proportionality).
LINEAR_GROWTH = (1.5, 2.5)
#: [m] r_nest (Table 4.1), subtracted from the reach to get the chains' length.
R_NEST = 0.12


@dataclass(frozen=True)
class Check:
    claim: str          # the source's statement, with its section
    measure: str        # how it is measured on the cells
    holds: bool
    evidence: str       # the figures that decide it


def p_label(value: float) -> str:
    text = f'{value:g}'
    return text if ('.' in text or 'e' in text) else text + '.0'


def better(a: Cell, b: Cell) -> bool:
    """a did better than b in goal search: a higher success rate, or the same one and a lower
    mean completion time."""
    if a.success_rate != b.success_rate:
        return a.success_rate > b.success_rate
    return a.completion_time_mean < b.completion_time_mean


def group_cells(cells: Iterable[Cell], experiment: str) -> dict[tuple, list[Cell]]:
    """(robots, prey_distance, strategy) -> the cells of that grid."""
    groups: dict[tuple, list[Cell]] = {}
    for cell in cells:
        if cell.experiment == experiment and cell.trials > 0:
            groups.setdefault((cell.robots, cell.prey_distance, cell.strategy), []).append(cell)
    return dict(sorted(groups.items(), key=lambda kv: (kv[0][0], kv[0][1],
                                                       strategy_rank(kv[0][2]))))


def best_cells(cells: Iterable[Cell]) -> list[Cell]:
    """Goal search: per robot count, prey distance and strategy, the cell that did best."""
    best = []
    for members in group_cells(cells, GOAL_SEARCH).values():
        top = members[0]
        for cell in members[1:]:
            if better(cell, top):
                top = cell
        best.append(top)
    return best


def most_reaching_cells(cells: Iterable[Cell]) -> list[Cell]:
    """Chain formation: per robot count and strategy, the cell with the farthest mean reach."""
    return [max(members, key=lambda c: c.max_distance_mean)
            for members in group_cells(cells, CHAIN_FORMATION).values()]


def marginal(cells: Iterable[Cell], attribute: str, axis: str) -> dict[float, float]:
    """The mean of a cell measure at each value of one probability, over the other one."""
    values: dict[float, list[float]] = {}
    for cell in cells:
        value = getattr(cell, attribute)
        if not math.isnan(value):
            values.setdefault(getattr(cell, axis), []).append(value)
    return {p: float(np.mean(v)) for p, v in sorted(values.items())}


def trends(cells: Iterable[Cell], experiment: str, attribute: str
           ) -> dict[tuple, dict[str, dict[float, float]]]:
    """(robots, prey, strategy) -> axis -> probability -> mean of `attribute` over the other."""
    return {key: {axis: marginal(members, attribute, axis) for axis in AXES}
            for key, members in group_cells(cells, experiment).items()}


def cell_at(cells: list[Cell], pe: float, pc: float) -> Cell | None:
    for cell in cells:
        if cell.p_expl_to_chain == pe and cell.p_chain_to_expl == pc:
            return cell
    return None


def cells_of(groups: dict[tuple, list[Cell]], robots: int, prey: float,
             strategy: str) -> list[Cell]:
    return groups.get((robots, prey, strategy), [])


def success_text(cell: Cell) -> str:
    return (f'{cell.success_rate:.0f} % [{cell.success_low:.0f}, {cell.success_high:.0f}], '
            f'{cell.completion_time_mean:.0f} s')


def grid_mean(cells: list[Cell], attribute: str,
              keep: Callable[[Cell], bool] = lambda c: True) -> float:
    values = [getattr(c, attribute) for c in cells if keep(c)]
    values = [v for v in values if not math.isnan(v)]
    return float(np.mean(values)) if values else math.nan


def orphan_check(cells: list[Cell]) -> Check | None:
    """No fragment left standing: the sweep's orphan columns over every trial."""
    audited = [c for c in cells if not math.isnan(c.longest_orphan_run_max)]
    if not audited:
        return None
    longest = max(audited, key=lambda c: c.longest_orphan_run_max)
    trials = sum(c.trials for c in audited)
    ended = sum(c.orphaned_at_end for c in audited)
    return Check(
        'no chain fragment is left standing on its own: chains stay connected to the nest '
        '(4.2.1, Figure 3.11)',
        f'per trial, the longest time one robot stayed lit and cut off from the nest; none '
        f'over {ORPHAN_SURVIVAL:.0f} s', longest.longest_orphan_run_max <= ORPHAN_SURVIVAL,
        f'{trials} trials: longest {longest.longest_orphan_run_max:.1f} s ({longest.strategy}, '
        f'{longest.robots} robots, {p_label(longest.p_expl_to_chain)} / '
        f'{p_label(longest.p_chain_to_expl)}'
        + (f', prey {longest.prey_distance:.2f} m' if longest.prey_distance else '')
        + f'); {ended} trials ended with an orphan (a fragment then younger than the longest)')
