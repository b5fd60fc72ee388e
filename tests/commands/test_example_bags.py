"""The checked-in example bags score as they did when they were recorded."""

import json
import subprocess

import pytest

from sbot_core.bags.series import read_swarm_states
from sbot_core.experiments.bag_scoring import score_bag

from helpers.ros_process import executable, REPO

EXAMPLES = REPO / 'bags' / 'examples'


def test_success_bag():
    score = score_bag(EXAMPLES / 'goal_search_success')
    assert score.success is True
    assert score.completion_time == pytest.approx(36.0)
    assert score.chains == 4
    assert score.robots == 10 and score.strategy == 'moving' and score.seed == 2


def test_failure_bag():
    score = score_bag(EXAMPLES / 'goal_search_failure')
    assert score.success is False
    assert score.completion_time == pytest.approx(40.0)
    assert score.chains == 4
    assert score.max_distance == pytest.approx(1.3728, abs=1e-4)


def test_example_bags_are_self_describing():
    series = read_swarm_states(EXAMPLES / 'goal_search_failure')
    assert series.spec['prey_distance'] == pytest.approx(1.8)
    assert len(series) == 401 and series.robot_count == 10


def test_score_cli_scores_both_and_reports_a_bad_bag(tmp_path):
    bogus = tmp_path / 'not_a_bag'
    bogus.mkdir()
    out = subprocess.run([executable('experiment_manager', 'experiment'), 'score',
                          str(EXAMPLES / 'goal_search_success'), str(bogus),
                          str(EXAMPLES / 'goal_search_failure'), '--json'],
                         capture_output=True, text=True, timeout=120)
    assert out.returncode == 2
    rows = [json.loads(line) for line in out.stdout.splitlines()]
    assert [r['success'] for r in rows] == [True, False]
    assert str(bogus) in out.stderr
