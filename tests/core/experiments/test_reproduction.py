"""The reproduction's checks decide on the figures they are given, both ways."""

import math

import pytest

from sbot_core.experiments.cells import Cell, CHAIN_FORMATION, GOAL_SEARCH
from sbot_core.experiments.reproduction import (
    best_cells, GRID, marginal, most_reaching_cells, orphan_check)
from sbot_core.experiments.source_checks import checks


def goal(strategy: str, prey: float, pe: float, pc: float, rate: float, time_s: float) -> Cell:
    return Cell(GOAL_SEARCH, strategy, 10, prey, pe, pc, trials=20, successes=int(rate / 5),
                success_rate=rate, completion_time_mean=time_s, chains_mean=1.0,
                max_distance_mean=prey, longest_orphan_run_max=5.0)


def chain(strategy: str, robots: int, pe: float, pc: float, chains: float, reach: float
          ) -> Cell:
    return Cell(CHAIN_FORMATION, strategy, robots, 0.0, pe, pc, trials=20, chains_mean=chains,
                chains_std=0.5, max_distance_mean=reach, longest_orphan_run_max=5.0)


def named(found, text: str):
    (check,) = [c for c in found if text in c.claim]
    return check


def test_the_best_cell_is_the_highest_success_then_the_fastest():
    cells = [goal('moving', 1.8, 0.01, 0.001, 90.0, 400.0),
             goal('moving', 1.8, 0.005, 0.001, 90.0, 300.0),
             goal('moving', 1.8, 1.0, 1.0, 40.0, 100.0)]
    (best,) = best_cells(cells)
    assert (best.p_expl_to_chain, best.completion_time_mean) == (0.005, 300.0)


def test_marginal_averages_over_the_other_probability():
    cells = [chain('static', 5, pe, pc, pe * 10 + pc, 1.0) for pe in (0.001, 1.0)
             for pc in (0.001, 1.0)]
    line = marginal(cells, 'chains_mean', 'p_expl_to_chain')
    assert line == pytest.approx({0.001: 0.5105, 1.0: 10.5005})


def ordered_goal_search(moving: float, aligning: float, static: float) -> list[Cell]:
    cells = []
    for prey in (1.8, 2.25, 2.7):
        for strategy, rate in (('moving', moving), ('aligning', aligning), ('static', static)):
            cells.append(goal(strategy, prey, 0.01, 0.001, rate, 500.0 - rate))
    return cells


def test_the_strategy_ordering_holds_or_not_on_the_figures():
    assert named(checks(ordered_goal_search(95, 70, 50)), 'moving > aligning').holds
    failing = named(checks(ordered_goal_search(50, 70, 95)), 'moving > aligning')
    assert not failing.holds and 'not in order' in failing.evidence


def chain_grid(strategy: str, robots: int, chains_at, reach_at) -> list[Cell]:
    return [chain(strategy, robots, pe, pc, chains_at(pe, pc), reach_at(pe, pc))
            for pe in GRID for pc in GRID]


def test_more_chains_with_a_high_p_expl_to_chain():
    rising = chain_grid('static', 10, lambda pe, pc: 1 + 3 * pe, lambda pe, pc: 1.0)
    assert named(checks(rising), 'high P_expl→chain forms more').holds
    falling = chain_grid('static', 10, lambda pe, pc: 4 - 3 * pe, lambda pe, pc: 1.0)
    assert not named(checks(falling), 'high P_expl→chain forms more').holds


def test_reach_against_static_cell_by_cell():
    static = chain_grid('static', 10, lambda pe, pc: 2.0, lambda pe, pc: 1.5)
    far = chain_grid('moving', 10, lambda pe, pc: 1.0, lambda pe, pc: 2.0)
    assert named(checks(static + far), 'reach farther than static').holds
    mixed = chain_grid('moving', 10, lambda pe, pc: 1.0,
                       lambda pe, pc: 2.0 if pe < 1.0 else 1.0)
    check = named(checks(static + mixed), 'reach farther than static')
    assert not check.holds and '20 of 25' in check.evidence


def test_reach_growth_with_the_robot_count():
    five = chain_grid('moving', 5, lambda pe, pc: 1.0, lambda pe, pc: 1.12)
    twice = chain_grid('moving', 10, lambda pe, pc: 1.0, lambda pe, pc: 2.12)
    assert named(checks(five + twice), 'about linearly').holds
    flat = chain_grid('moving', 10, lambda pe, pc: 1.0, lambda pe, pc: 1.22)
    assert not named(checks(five + flat), 'about linearly').holds


def test_a_missing_strategy_or_robot_count_does_not_break_the_checks():
    cells = chain_grid('moving', 5, lambda pe, pc: 1.0, lambda pe, pc: 1.0)
    cells += chain_grid('static', 10, lambda pe, pc: 2.0, lambda pe, pc: 1.5)
    assert all(isinstance(c.holds, bool) for c in checks(cells))
    assert most_reaching_cells(cells)


def test_the_orphan_audit_fails_on_a_fragment_that_outlives_the_limit():
    cells = chain_grid('moving', 10, lambda pe, pc: 1.0, lambda pe, pc: 2.0)
    assert orphan_check(cells).holds
    cells[3].longest_orphan_run_max = 640.0
    cells[3].orphaned_at_end = 1
    check = orphan_check(cells)
    assert not check.holds and '640.0 s' in check.evidence and '1 trials ended' in check.evidence


def test_no_audit_without_orphan_columns():
    cells = [chain('static', 5, 0.01, 0.01, 1.0, 1.0)]
    cells[0].longest_orphan_run_max = math.nan
    assert orphan_check(cells) is None
