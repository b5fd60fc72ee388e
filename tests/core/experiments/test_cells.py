"""A sweep's cells: seeds pooled, errors counted apart, success with its Wilson interval."""

import math

import pytest

from sbot_core.experiments.cells import (
    CHAIN_FORMATION, GOAL_SEARCH, mean_std, summarise, wilson_interval)


def row(seed: int, status: str = 'ok', **values) -> dict:
    base = {'trial_id': f't{seed}-{values.get("strategy", "static")}-'
                        f'{values.get("prey_distance", 0.0)}', 'status': status,
            'strategy': 'static', 'robots': 10, 'prey_distance': 0.0, 'p_expl_to_chain': 0.01,
            'p_chain_to_expl': 0.01, 'duration': 1000.0, 'chains': 2, 'max_distance': 1.5,
            'success': False, 'completion_time': 1000.0, 'longest_orphan_run': 0.0,
            'orphans_final': 0}
    base.update(values)
    return base


@pytest.mark.parametrize('successes, low, high', [(0, 0.0, 0.161), (20, 0.839, 1.0),
                                                  (10, 0.299, 0.701)])
def test_the_wilson_interval_of_20_trials(successes, low, high):
    a, b = wilson_interval(successes, 20)
    assert a == pytest.approx(low, abs=5e-4) and b == pytest.approx(high, abs=5e-4)


def test_the_wilson_interval_is_undefined_without_trials():
    assert all(math.isnan(v) for v in wilson_interval(0, 0))


def test_one_value_has_a_mean_and_no_sample_deviation():
    mean, std = mean_std([3.0])
    assert mean == 3.0 and math.isnan(std)
    assert mean_std([1.0, 3.0]) == (2.0, pytest.approx(math.sqrt(2.0)))


def test_goal_search_cells_pool_seeds_and_count_errors_apart():
    rows = [row(s, prey_distance=1.8, success=s < 3, completion_time=100.0 if s < 3 else 1000.0,
                chains=1, max_distance=1.8 if s < 3 else 1.0) for s in range(4)]
    rows.append(row(9, status='error', prey_distance=1.8, chains=None, max_distance=None))
    (cell,) = summarise(rows)
    assert cell.experiment == GOAL_SEARCH and cell.trials == 4 and cell.errors == 1
    assert cell.successes == 3 and cell.success_rate == 75.0
    assert cell.success_low < 75.0 < cell.success_high
    assert cell.completion_time_mean == pytest.approx(325.0)
    assert cell.max_distance_mean == pytest.approx(1.6)


def test_a_retried_trial_counts_once_with_its_ok_row():
    rows = [row(0, status='error', chains=None), row(0, chains=3), row(1, chains=1)]
    (cell,) = summarise(rows)
    assert cell.experiment == CHAIN_FORMATION and cell.trials == 2 and cell.errors == 0
    assert cell.chains_mean == 2.0 and math.isnan(cell.success_rate)


def test_orphan_columns_give_the_cells_longest_run_and_trials_ending_orphaned():
    rows = [row(0, longest_orphan_run=12.5, orphans_final=0),
            row(1, longest_orphan_run=40.0, orphans_final=2), row(2)]
    (cell,) = summarise(rows)
    assert cell.longest_orphan_run_max == 40.0 and cell.orphaned_at_end == 1


def test_rows_without_orphan_columns_leave_the_audit_undefined():
    rows = [row(0, longest_orphan_run=None, orphans_final=None), row(1)]
    (cell,) = summarise(rows)
    assert math.isnan(cell.longest_orphan_run_max)


def test_cells_are_ordered_by_experiment_robots_distance_and_strategy():
    rows = [row(0, strategy='moving', prey_distance=1.8),
            row(0, strategy='static', prey_distance=1.8),
            row(0, strategy='aligning', prey_distance=1.8), row(0, strategy='moving')]
    keys = [(c.experiment, c.strategy) for c in summarise(rows)]
    assert keys == [(CHAIN_FORMATION, 'moving'), (GOAL_SEARCH, 'static'),
                    (GOAL_SEARCH, 'aligning'), (GOAL_SEARCH, 'moving')]
