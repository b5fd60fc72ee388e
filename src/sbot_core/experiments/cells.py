"""A sweep's cells: the statistics of the trials that share everything but their seed.

A cell is one (experiment, strategy, robot count, prey distance, P_expl->chain, P_chain->expl);
its statistics pool the cell's seeds. An experiment is goal search when the prey distance is
> 0, chain formation otherwise. Standard deviations are sample standard deviations (n - 1); a
cell with one trial has none. The completion time of a goal-search trial that never found the
prey is t_exp (docs/design.md#scoring), so its mean and deviation include those trials at
t_exp. Success rates come with their 95 % Wilson score interval, which stays inside 0-100 %
and is honest at 0 and 20 of 20, where the normal approximation collapses to a point.
"""

from dataclasses import dataclass
import math

import numpy as np

from sbot_core.experiments.sweep import latest_rows, STATUS_OK

CHAIN_FORMATION = 'chain_formation'
GOAL_SEARCH = 'goal_search'
KIND_TITLES = {CHAIN_FORMATION: 'Chain formation', GOAL_SEARCH: 'Goal search'}
STRATEGY_ORDER = ('static', 'aligning', 'moving')
#: z of a two-sided 95 % interval.
Z_95 = 1.959963984540054

#: Columns of the summary table (CSV), in order.
SUMMARY_COLUMNS = ('experiment', 'strategy', 'robots', 'prey_distance', 'p_expl_to_chain',
                   'p_chain_to_expl', 'trials', 'errors', 'duration', 'chains_mean',
                   'chains_std', 'max_distance_mean', 'max_distance_std', 'success_rate',
                   'success_low', 'success_high', 'completion_time_mean',
                   'completion_time_std', 'longest_orphan_run_max', 'orphaned_at_end')


@dataclass
class Cell:
    experiment: str
    strategy: str
    robots: int
    prey_distance: float                    # [m] 0 for chain formation
    p_expl_to_chain: float                  # [1/step]
    p_chain_to_expl: float                  # [1/step]
    trials: int = 0                         # ok trials (the statistics' n)
    errors: int = 0                         # failed trials, counted and not averaged
    duration: float = math.nan              # [s] t_exp, when all trials share it
    chains_mean: float = math.nan
    chains_std: float = math.nan
    max_distance_mean: float = math.nan     # [m]
    max_distance_std: float = math.nan      # [m]
    successes: int = 0
    success_rate: float = math.nan          # [%]
    success_low: float = math.nan           # [%] 95 % Wilson interval
    success_high: float = math.nan          # [%]
    completion_time_mean: float = math.nan  # [s]
    completion_time_std: float = math.nan   # [s]
    #: [s] the longest orphan run of the cell's trials (sweep ORPHAN_FIELDS; nan without them)
    longest_orphan_run_max: float = math.nan
    orphaned_at_end: int = 0                # trials that ended with an orphan

    def as_row(self) -> dict:
        return {c: getattr(self, c) for c in SUMMARY_COLUMNS}

    @property
    def key(self) -> tuple:
        return (self.experiment, self.strategy, self.robots, self.prey_distance,
                self.p_expl_to_chain, self.p_chain_to_expl)


def experiment_of(row: dict) -> str:
    return GOAL_SEARCH if (row.get('prey_distance') or 0.0) > 0.0 else CHAIN_FORMATION


def wilson_interval(successes: int, trials: int, z: float = Z_95) -> tuple[float, float]:
    """The Wilson score interval of a binomial proportion, as fractions (nan without trials)."""
    if trials <= 0:
        return math.nan, math.nan
    p = successes / trials
    denominator = 1.0 + z * z / trials
    centre = (p + z * z / (2 * trials)) / denominator
    half = z * math.sqrt(p * (1 - p) / trials + z * z / (4 * trials * trials)) / denominator
    return max(0.0, centre - half), min(1.0, centre + half)


def mean_std(values: list) -> tuple[float, float]:
    if not values:
        return math.nan, math.nan
    array = np.asarray(values, dtype=float)
    return float(array.mean()), float(array.std(ddof=1)) if len(array) > 1 else math.nan


def strategy_rank(strategy: str) -> tuple:
    return (STRATEGY_ORDER.index(strategy) if strategy in STRATEGY_ORDER else 99, strategy)


def summarise(rows: list[dict]) -> list[Cell]:
    """Cells of the (deduplicated) rows: ok trials give the statistics, failed ones are
    counted in `errors`."""
    groups: dict[tuple, list] = {}
    for row in latest_rows(rows):
        key = (experiment_of(row), row['strategy'], int(row['robots']),
               float(row['prey_distance'] or 0.0), float(row['p_expl_to_chain']),
               float(row['p_chain_to_expl']))
        groups.setdefault(key, []).append(row)
    cells = []
    for key, members in groups.items():
        cell = Cell(*key)
        ok = [r for r in members if r['status'] == STATUS_OK]
        cell.trials, cell.errors = len(ok), len(members) - len(ok)
        if ok:
            durations = {r['duration'] for r in ok}
            cell.duration = durations.pop() if len(durations) == 1 else math.nan
            cell.chains_mean, cell.chains_std = mean_std([r['chains'] for r in ok])
            cell.max_distance_mean, cell.max_distance_std = mean_std(
                [r['max_distance'] for r in ok])
            if cell.experiment == GOAL_SEARCH:
                cell.successes = sum(1 for r in ok if r['success'])
                cell.success_rate = 100.0 * cell.successes / len(ok)
                low, high = wilson_interval(cell.successes, len(ok))
                cell.success_low, cell.success_high = 100.0 * low, 100.0 * high
                cell.completion_time_mean, cell.completion_time_std = mean_std(
                    [r['completion_time'] for r in ok])
            runs = [r.get('longest_orphan_run') for r in ok]
            if runs and all(v is not None for v in runs):
                cell.longest_orphan_run_max = float(max(runs))
                cell.orphaned_at_end = sum(1 for r in ok if (r.get('orphans_final') or 0) > 0)
        cells.append(cell)
    cells.sort(key=lambda c: (c.experiment, c.robots, c.prey_distance, strategy_rank(c.strategy),
                              c.p_expl_to_chain, c.p_chain_to_expl))
    return cells
