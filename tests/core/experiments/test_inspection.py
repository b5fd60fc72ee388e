"""The trial inspection: events by condition, fragments followed over time, branches, loops."""

import numpy as np
import pytest

from sbot_core import colours as C
from sbot_core.experiments.headless import run_headless, timeline
from sbot_core.experiments.inspection import (
    format_report, inspect, longest_orphan_run, orphan_audit, timeline_from_arrays,
    trailing_run)
from sbot_core.experiments.sweep import run_trial
from sbot_core.controller.states import Condition, State
from sbot_core.experiments.trial_spec import TrialSpec

B, G, R, W = C.BLUE, C.GREEN, C.RED, C.WHITE
LINK = 0.459          # [m] centre to centre: d_chain from the predecessor's surface


def straight(n: int, start: float = 0.52) -> list[tuple[float, float]]:
    return [(start + LINK * i, 0.0) for i in range(n)]


def test_a_chain_cut_in_two_leaves_a_fragment_followed_until_it_is_gone():
    # Steps 0-9: nest - B - G - R. Steps 10-19: the BLUE is WHITE and has moved off: G and R
    # are a fragment. Steps 20-24: G is gone too; R alone. From 25 on: all white.
    poses, cols = [], []
    for k in range(30):
        p = straight(3)
        c = [B, G, R]
        if k >= 10:
            p[0], c[0] = (0.0, -1.0), W
        if k >= 20:
            p[1], c[1] = (0.0, -1.5), W
        if k >= 25:
            c[2] = W
        poses.append(p)
        cols.append(c)
    ins = inspect(timeline_from_arrays(range(30), poses, cols))
    assert ins.structure.orphan[:10].sum() == 0
    assert ins.structure.orphan[10].tolist() == [False, True, True]
    assert [(f.first_step, f.last_step, f.members, f.largest) for f in ins.fragments] == [
        (10, 24, ('sbot_1', 'sbot_2'), 2)]
    assert ins.fragments[0].duration == 1.5
    s = ins.summary()
    assert s['fragments'] == 1 and s['orphan_robot_seconds'] == 2.5
    assert orphan_audit(np.array(poses), np.array(cols)) == {
        'longest_orphan_run': 1.5, 'orphans_final': 0}
    assert orphan_audit(np.array(poses[:22]), np.array(cols[:22])) == {
        'longest_orphan_run': 1.2, 'orphans_final': 1}
    assert s['joins'] == 0 and s['releases'] == {'unlit': 3}   # no statuses: from colours


def test_cuts_say_what_cut_members_off_the_nest():
    # nest - B - G - R - B. Step 5: the GREEN leaves by condition 3 (its answer at step 4
    # shows at step 5), cutting off R and the second B. A second chain nest - B - G: from
    # step 8 its GREEN stands 0.7 m from its BLUE with no one leaving: stretched.
    poses, cols, states, conditions = [], [], [], []
    for k in range(10):
        p = straight(4) + [(-0.52, 0.0), (-0.52 - (LINK if k < 8 else 0.7), 0.0)]
        c = [B, G if k < 5 else W, R, B, B, G]
        poses.append(p)
        cols.append(c)
        states.append([State.CHAIN_MEMBER_NOT_LAST] * 6)
        conditions.append([Condition.NONE] * 6)
        if k == 4:
            conditions[-1][1] = Condition.MERGED
    ins = inspect(timeline_from_arrays(range(10), poses, cols, states=states,
                                       conditions=conditions))
    assert [(c.step, c.members, c.causes) for c in ins.cuts] == [
        (5, ('sbot_2', 'sbot_3'), ('merged',)), (8, ('sbot_5',), ('stretched',))]
    s = ins.summary()
    assert s['cuts'] == {'left': 0, 'merged': 1, 'link lost': 0, 'stretched': 1}
    assert s['members_cut'] == 3
    assert 'cuts from the nest 2 (merged 1, stretched 1); members cut off 3' in format_report(ins)
    listed = format_report(ins, with_events=True)
    assert '0.5 s  merged: sbot_2, sbot_3 cut off' in listed
    assert '0.8 s  stretched: sbot_5 cut off' in listed
    # Without statuses a member going dark is the cause.
    plain = inspect(timeline_from_arrays(range(10), poses, cols))
    assert [c.causes for c in plain.cuts] == [('unlit',), ('stretched',)]


def test_branch_and_loop_flags():
    # A BLUE with two GREEN successors is a branch; B -> G -> R -> B close together a loop.
    branch = [(0.52, 0.0), (0.52 + LINK, 0.2), (0.52 + LINK, -0.2)]
    ring = [(2.0, 0.0), (2.2, 0.0), (2.1, 0.17)]
    poses = [branch + ring]
    cols = [[B, G, G, B, G, R]]
    ins = inspect(timeline_from_arrays([0], poses, cols))
    assert ins.structure.branch[0].tolist() == [True, False, False, False, False, False]
    assert ins.structure.loop[0]
    assert ins.structure.orphan[0].tolist() == [False] * 3 + [True] * 3
    ins = inspect(timeline_from_arrays([0], [branch], [[B, G, G]]))
    assert not ins.structure.loop[0]


def test_events_come_from_the_conditions_when_statuses_are_there():
    cols = [[W], [B], [B], [W]]
    states = [[State.FORWARD_EXPLORER], [State.CHAIN_MEMBER_LAST], [State.BACKWARD_EXPLORER]]
    conditions = [[Condition.JOINED], [Condition.NONE], [Condition.LINK_LOST]]
    t = timeline_from_arrays(range(4), [[(0.52, 0.0)]] * 4, cols, states=states,
                             conditions=conditions)
    assert t.states[-1, 0] == State.BACKWARD_EXPLORER   # not answered: the state carries on
    ins = inspect(t)
    assert [(e.step, e.kind, e.condition, e.colour_before, e.colour_after)
            for e in ins.events] == [(0, 'joined', 1, W, B), (2, 'link lost', 10, B, W)]
    assert ins.summary()['releases'] == {'left': 0, 'merged': 0, 'link lost': 1}
    report = format_report(ins, with_events=True)
    assert 'link lost (condition 10)' in report and 'joins 1' in report


def test_a_headless_trial_is_inspected_with_its_conditions():
    result = run_headless(TrialSpec(robots=5, strategy='aligning', seed=3, duration=120.0,
                                    p_expl_to_chain=0.05), record=True)
    ins = inspect(timeline(result))
    joins = [e for e in ins.events if e.kind == 'joined']
    assert joins and all(e.colour_before == W and e.colour_after in C.CHAIN_COLOURS
                         for e in joins)
    lit = np.isin(ins.timeline.colours, C.CHAIN_COLOURS)
    assert len(joins) == int((lit[1:] & ~lit[:-1]).sum())     # every lighting-up is a join
    assert ins.summary()['chains_final'] == result.score.chains


def test_longest_orphan_run_is_per_robot_and_without_breaks():
    orphan = np.zeros((12, 3), dtype=bool)
    orphan[1:4, 0] = orphan[5:9, 0] = True      # 3 steps, a break, 4 steps
    orphan[0:2, 1] = orphan[10:12, 1] = True    # two short runs, one at each end
    assert longest_orphan_run(orphan, 0.1) == 0.4
    orphan[:, 2] = True                          # the whole trial
    assert longest_orphan_run(orphan, 0.5) == 6.0
    assert longest_orphan_run(np.zeros((5, 2), dtype=bool), 0.1) == 0.0


def test_trailing_run_is_how_long_each_column_has_been_true_at_the_end():
    mask = np.zeros((6, 3), dtype=bool)
    mask[1:3, 0] = True                          # true, but not at the end
    mask[3:, 1] = True                           # the last three steps
    mask[:, 2] = True                            # the whole record
    assert trailing_run(mask, 0.1).tolist() == pytest.approx([0.0, 0.3, 0.6])


def test_strays_are_unlit_robots_out_of_reach_of_every_chain_and_of_the_nest():
    # nest - B at 0.52 m. sbot_1 circles beside the BLUE; sbot_2 beside the nest until step
    # 4, then 2.0 m out; sbot_3 1.5 m out the whole time; from step 8 the BLUE goes WHITE,
    # and sbot_1, 0.60 m from the nest centre, still sees the nest.
    poses, cols = [], []
    for k in range(12):
        poses.append([(0.52, 0.0), (0.52, 0.3), (0.3, 0.0) if k < 4 else (-2.0, 0.0),
                      (0.0, 1.5)])
        cols.append([B if k < 8 else W, W, W, W])
    ins = inspect(timeline_from_arrays(range(12), poses, cols))
    assert ins.structure.stray[:, 0].sum() == 0                     # lit, then sees the nest
    assert ins.structure.stray[:, 1].sum() == 0
    assert ins.structure.stray[:, 2].tolist() == [False] * 4 + [True] * 8
    assert ins.structure.stray[:, 3].all()
    s = ins.summary()
    assert s['longest_stray_run'] == 1.2
    assert s['strays_final'] == 2 and s['strays_final_since'] == 0.8
    assert s['strays_final_distance'] == [1.5, 2.0]
    assert 'strays (no lit member, nest or prey within d_camera): longest 1.2 s; at the ' \
        'end 2, 1.50-2.00 m from the nest' in format_report(ins)
    # a robot by the prey has found it: not a stray (sbot_3, 0.1 m from the prey's centre)
    by_prey = inspect(timeline_from_arrays(range(12), poses, cols, prey=(0.0, 1.6)))
    assert not by_prey.structure.stray[:, 3].any()
    assert by_prey.structure.stray[:, 2].tolist() == [False] * 4 + [True] * 8
    # a robot 0.55 m from a lit member's centre sees its surface (d_camera 0.50 + r_sbot)
    near = inspect(timeline_from_arrays(range(2), [[(0.52, 0.0), (1.07, 0.0)]] * 2,
                                        [[B, W]] * 2))
    assert not near.structure.stray.any() and 'strays' not in format_report(near)


@pytest.mark.slow
def test_a_sweep_row_has_the_orphan_columns_of_its_trial():
    spec = TrialSpec(robots=5, strategy='moving', seed=1, duration=150.0,
                     p_expl_to_chain=0.1, p_chain_to_expl=0.01)
    result = run_headless(spec, record=True)
    orphan = inspect(timeline(result)).structure.orphan
    row = run_trial(spec.to_dict())
    assert row['status'] == 'ok'
    assert row['longest_orphan_run'] == round(longest_orphan_run(orphan, 0.1), 1)
    assert row['orphans_final'] == int(orphan[-1].sum())
    assert np.array_equal(result.positions, np.asarray(result.record.poses)[:, :, :2])
