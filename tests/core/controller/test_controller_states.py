"""The controller's state model (source 3.4.2, conditions 1-9), strategies and input checks.

Perceptions are built from painted camera scans: runs of bearings (first index, width, colour,
range [m]) on a 360-bearing ring with bearing k at k degrees, or a small ray caster over discs
for geometric cases (merging).
"""

from dataclasses import replace
import math

import numpy as np
import pytest

from sbot_core import colours as C
from sbot_core.controller.behaviours import (
    adjust_angle, adjust_distance, adjust_distance_lost, merge, move_perpendicular, weighted_sum)
from sbot_core.controller.transitions import (
    JOIN_MARGIN, ControllerState, linked_to_chain, merge_releases, transition)
from sbot_core.controller.controller import Controller
from sbot_core.controller.step import control_step
from sbot_core.controller.motion import motion_vector
from sbot_core.controller.motor import motor_control
from sbot_core.controller.params import ControllerParams
from sbot_core.controller.perception import Perception
from sbot_core.controller.readings import CameraReading, ProximityReading, WheelCommand
from sbot_core.controller.states import Condition, State, is_explorer, is_lost, is_member

from helpers.readings import painted_scan

DEG = math.pi / 180.0
PROX_ANGLES = np.arange(16) * (2 * math.pi / 16)
F, BW = State.FORWARD_EXPLORER, State.BACKWARD_EXPLORER
LAST, NOT_LAST = State.CHAIN_MEMBER_LAST, State.CHAIN_MEMBER_NOT_LAST
LOST_CHAIN, LOST_ROBOTS = State.LOST_CHAIN, State.LOST_ROBOTS


# --- helpers -------------------------------------------------------------------------------

def params(**changes) -> ControllerParams:
    base = ControllerParams(strategy='aligning', p_expl_to_chain=0.5, p_chain_to_expl=0.5)
    return base.with_(**changes)


def camera(*runs: tuple[int, int, int, float]) -> CameraReading:
    return painted_scan(*runs)


def at(bearing_deg: int, colour: int, distance: float, width: int = 5):
    """A run of `width` bearings centred on bearing_deg (width odd)."""
    return (bearing_deg - width // 2, width, colour, distance)


def proximity(activations: dict[int, float] | None = None) -> ProximityReading:
    act = np.zeros(16, dtype=np.float32)
    for k, a in (activations or {}).items():
        act[k] = a
    return ProximityReading(PROX_ANGLES.astype(np.float32), act)


def perc(*runs, prox: dict[int, float] | None = None) -> Perception:
    return Perception.from_readings(camera(*runs), proximity(prox))


def member(colour: int, prev: int, sub: State = LAST) -> ControllerState:
    return ControllerState(sub, colour, prev_colour=prev)


def ray_cast(viewer: tuple[float, float, float], bodies, d_camera: float = 0.5) -> CameraReading:
    """Camera scan of discs (x, y, radius, colour) in the world, seen from (x, y, yaw)."""
    vx, vy, yaw = viewer
    theta = yaw + np.arange(360) * DEG
    ux, uy = np.cos(theta), np.sin(theta)
    ranges = np.full(360, np.inf)
    cols = np.zeros(360, dtype=np.uint8)
    for bx, by, r, colour in bodies:
        px, py = bx - vx, by - vy
        along = px * ux + py * uy
        perp2 = (px * px + py * py) - along ** 2
        hit = (perp2 < r * r) & (along > 0)
        t = np.where(hit, along - np.sqrt(np.maximum(r * r - perp2, 0.0)), np.inf)
        nearer = (t < ranges) & (t <= d_camera)
        ranges[nearer] = t[nearer]
        cols[nearer] = colour
    return CameraReading(ranges.astype(np.float32), cols)


def step(state: ControllerState, perception: Perception, u: float = 0.99, **p):
    return control_step(state, perception, u, params(**p))


# --- states --------------------------------------------------------------------------------

def test_state_values_match_controller_status():
    assert [(s.name, int(s)) for s in State] == [
        ('FORWARD_EXPLORER', 0), ('BACKWARD_EXPLORER', 1), ('CHAIN_MEMBER_LAST', 2),
        ('CHAIN_MEMBER_NOT_LAST', 3), ('LOST_CHAIN', 4), ('LOST_ROBOTS', 5)]
    assert [s.is_explorer for s in State] == [True, True, False, False, False, False]
    assert [s.is_member for s in State] == [False, False, True, True, False, False]
    assert [s.is_lost for s in State] == [False, False, False, False, True, True]
    assert is_member(3) and is_explorer(1) and is_lost(5) and not is_lost(0)


def test_initial_state_is_a_white_forward_explorer():
    s = ControllerState()
    assert s.state == F and s.colour == C.WHITE and s.joining is None and s.prev_colour is None
    out = Controller(params(), seed=1).step(camera(), proximity())
    assert out.colour == C.WHITE and out.fault is None


# --- condition 1 and joining ---------------------------------------------------------------

def test_condition1_one_member_and_draw_below_p_starts_joining():
    p = perc(at(0, C.BLUE, 0.15))
    s, cmd, colour, _ = step(ControllerState(), p, u=0.49)
    assert s == ControllerState(F, joining=C.BLUE)
    assert colour == C.WHITE                  # still white while positioning
    assert cmd.left < 0 and cmd.right < 0     # backs away from the member ahead
    assert cmd.left == pytest.approx(cmd.right)


def test_condition1_not_when_draw_at_or_above_p():
    p = perc(at(0, C.BLUE, 0.15))
    for u in (0.5, 0.99):
        s, _, _, _ = step(ControllerState(), p, u=u)
        assert s == ControllerState(F)
    s, _, _, _ = step(ControllerState(), p, u=0.0, p_expl_to_chain=0.0)
    assert s.joining is None


def test_condition1_needs_exactly_one_member():
    p = perc(at(0, C.BLUE, 0.15), at(90, C.GREEN, 0.3))
    s, _, _, _ = step(ControllerState(), p, u=0.0)
    assert s.joining is None and s.state == F
    p = perc(at(0, C.NEST, 0.15), at(90, C.BLUE, 0.3))
    s, _, _, _ = step(ControllerState(), p, u=0.0)
    assert s.joining is None


def test_condition1_ignores_white_robots_and_prey_in_the_count():
    p = perc(at(0, C.GREEN, 0.2), at(90, C.WHITE, 0.1), at(200, C.PREY, 0.4))
    s, _, _, _ = step(ControllerState(), p, u=0.0)
    assert s.joining == C.GREEN


def test_shadowed_member_changes_the_member_count():
    # Nest ahead and a BLUE member to the left: two members, no aggregation.
    seen = (at(0, C.NEST, 0.2, 31), at(90, C.BLUE, 0.4, 9))
    s, _, _, _ = step(ControllerState(), perc(*seen), u=0.0)
    assert s.joining is None
    # An explorer between this robot and the BLUE member hides it: only WHITE is seen there,
    # so exactly one member (the nest) is perceived and condition 1 may fire.
    shadowed = seen + (at(90, C.WHITE, 0.15, 25),)
    p = perc(*shadowed)
    assert [o.colour for o in p.members()] == [C.NEST]
    s, _, _, _ = step(ControllerState(), p, u=0.0)
    assert s.joining == C.NEST


def test_joining_completes_at_d_chain_with_successor_colour():
    joining = ControllerState(F, joining=C.BLUE)
    s, cmd, colour, _ = step(joining, perc(at(0, C.BLUE, 0.39)))
    assert s == joining                       # not there yet
    s, cmd, colour, condition = step(joining, perc(at(0, C.BLUE, 0.40)))
    assert s == ControllerState(LAST, C.GREEN, prev_colour=C.BLUE)
    assert colour == C.GREEN and condition == Condition.JOINED


@pytest.mark.parametrize('other', [at(180, C.RED, 0.3), at(180, C.GREEN, 0.3),
                                   at(180, C.NEST, 0.45), at(90, C.BLUE, 0.47)])
def test_joining_in_position_gives_up_unless_exactly_one_member_is_seen(other):
    """Condition 1 still has to hold when the explorer connects (3.4.2.1, 3.4.3.2): with a
    second member in view it would make a loop, a branch or a merge; it stays an explorer."""
    joining = ControllerState(F, joining=C.BLUE)
    s, _, colour, condition = step(joining, perc(at(0, C.BLUE, 0.45), other), u=0.0)
    assert s == ControllerState(F) and colour == C.WHITE and condition == Condition.NONE
    # Short of d_chain the second member does not matter yet: it keeps positioning.
    s, _, _, _ = step(joining, perc(at(0, C.BLUE, 0.3), other), u=0.0)
    assert s == joining


def test_condition1_is_a_forward_explorers():
    """A backward-explorer has just left a chain: it does not re-join the member it left
    (source 4.2.2: 'a forward-explorer immediately aggregates'), whatever the draw."""
    for seen in ((at(0, C.BLUE, 0.15),), (at(0, C.RED, 0.45),)):
        s, _, _, _ = step(ControllerState(BW), perc(*seen), u=0.0, p_expl_to_chain=1.0)
        assert s == ControllerState(BW)
    # Once it has seen the nest (condition 9) it is forward again, and may aggregate there.
    s, _, _, condition = step(ControllerState(BW), perc(at(0, C.NEST, 0.2)), u=0.0,
                              p_expl_to_chain=1.0)
    assert s == ControllerState(F, joining=C.NEST) and condition == Condition.NEST_SEEN


@pytest.mark.parametrize('target, own', [(C.NEST, C.BLUE), (C.BLUE, C.GREEN),
                                         (C.GREEN, C.RED), (C.RED, C.BLUE)])
def test_member_takes_successor_colour_and_remembers_predecessor(target, own):
    s, _, colour, _ = step(ControllerState(F, joining=target), perc(at(10, target, 0.42)))
    assert (s.state, s.colour, s.prev_colour, colour) == (LAST, own, target, own)


def test_condition1_far_member_joins_at_once():
    s, _, _, _ = step(ControllerState(), perc(at(0, C.NEST, 0.45)), u=0.1)
    assert s == ControllerState(LAST, C.BLUE, prev_colour=C.NEST)


def test_joining_abandoned_when_target_not_perceived():
    s, _, _, _ = step(ControllerState(F, joining=C.BLUE), perc(at(0, C.GREEN, 0.2)), u=0.99)
    assert s == ControllerState(F)
    # The same step does not start a new joining (one probabilistic event per step at most).
    s, _, _, _ = step(ControllerState(F, joining=C.BLUE), perc(at(0, C.GREEN, 0.2)), u=0.0)
    assert s.joining is None


def test_joining_keeps_going_when_other_members_appear():
    s, _, _, _ = step(ControllerState(F, joining=C.BLUE),
                      perc(at(0, C.BLUE, 0.2), at(180, C.NEST, 0.3)))
    assert s == ControllerState(F, joining=C.BLUE)


def test_joining_vector_backs_away_to_d_chain():
    p = perc(at(90, C.GREEN, 0.2), prox={0: 0.5})
    s = ControllerState(F, joining=C.GREEN)
    par = params()
    expected = weighted_sum(
        (5.0, adjust_distance(0.2, math.pi / 2, par.d_chain + JOIN_MARGIN, par.d_camera)),
        (1.0, (-0.5, 0.0)))
    assert motion_vector(s, p, par) == pytest.approx(expected, abs=1e-6)
    assert expected[1] < 0                    # away from the member on the left


# --- condition 2 ---------------------------------------------------------------------------

def test_condition2_only_predecessor_seen_releases():
    s, _, colour, _ = step(member(C.GREEN, C.BLUE), perc(at(0, C.BLUE, 0.4)), u=0.49)
    assert s == ControllerState(BW) and colour == C.WHITE
    # The nest is neither a robot nor the prey, so it does not prevent leaving.
    s, _, _, _ = step(member(C.BLUE, C.NEST), perc(at(0, C.NEST, 0.4)), u=0.49)
    assert s.state == BW
    s, _, _, _ = step(member(C.GREEN, C.BLUE), perc(at(0, C.BLUE, 0.4), at(90, C.NEST, 0.45)),
                      u=0.49)
    assert s.state == BW


def test_condition2_not_when_draw_at_or_above_p():
    s, _, _, _ = step(member(C.GREEN, C.BLUE), perc(at(0, C.BLUE, 0.4)), u=0.5)
    assert s == member(C.GREEN, C.BLUE)


@pytest.mark.parametrize('other', [C.RED, C.WHITE, C.PREY, C.GREEN])
def test_condition2_blocked_by_any_other_robot_or_the_prey(other):
    # GREEN member after BLUE: successor RED, an explorer, the prey, or another GREEN.
    s, _, _, _ = step(member(C.GREEN, C.BLUE),
                      perc(at(0, C.BLUE, 0.4), at(180, other, 0.45)), u=0.0)
    assert s.state.is_member and s.colour == C.GREEN


def test_condition2_blocked_by_a_robot_of_the_other_chain_colour():
    # BLUE member after the nest sees a RED robot (another chain's member).
    s, _, _, _ = step(member(C.BLUE, C.NEST), perc(at(0, C.NEST, 0.4), at(180, C.RED, 0.45)),
                      u=0.0)
    assert s.state == LAST


def test_condition2_needs_the_predecessor():
    unseen_once = replace(member(C.GREEN, C.BLUE), unlinked_steps=1)
    s, _, _, _ = step(member(C.GREEN, C.BLUE), perc(), u=0.0)
    assert s == unseen_once
    s, _, _, _ = step(member(C.GREEN, C.BLUE), perc(at(0, C.NEST, 0.3)), u=0.0)
    assert s == unseen_once


def test_member_that_has_lost_its_predecessor_for_t_orphan_leaves():
    """Not in the source (docs/design.md#deviations): t_orphan without a sighting of the
    predecessor
    colour, and the member leaves as a backward-explorer (condition 10). A sighting is at
    least two bearings wide (one misread bearing can show any colour). Seeing the prey does not
    keep it: cut off from the nest, it is no path to the prey."""
    par = params(t_orphan=0.5)                    # 5 steps
    assert par.orphan_steps == 5
    nothing, predecessor = perc(at(0, C.WHITE, 0.2)), perc(at(0, C.BLUE, 0.4, width=2))
    glimpse = perc(at(0, C.WHITE, 0.2, width=11), at(5, C.BLUE, 0.2, width=1))
    s = member(C.GREEN, C.BLUE)
    for k in range(1, 5):
        s, _, _, condition = control_step(s, nothing if k % 2 else glimpse, 0.99, par)
        assert s.state == LAST and s.unlinked_steps == k and condition == Condition.NONE
    seen, _, _, _ = control_step(s, predecessor, 0.99, par)
    assert seen == member(C.GREEN, C.BLUE)
    with_prey, _, colour, condition = control_step(s, perc(at(0, C.PREY, 0.3)), 0.99, par)
    assert with_prey == ControllerState(BW) and colour == C.WHITE
    assert condition == Condition.LINK_LOST
    s, _, colour, condition = control_step(s, glimpse, 0.99, par)
    assert s == ControllerState(BW) and colour == C.WHITE
    assert condition == Condition.LINK_LOST


@pytest.mark.parametrize('next_at, linked', [(180, True), (100, True), (260, True), (60, False),
                                             (300, False), (0, False)])
def test_a_chain_folded_back_at_a_member_is_no_link(next_at, linked):
    """A next member in view within a right angle of the previous one: the chain has closed
    on itself (a ring cut off from the nest), which counts towards condition 10."""
    s = member(C.GREEN, C.BLUE, NOT_LAST)
    new, _, _, _ = step(s, perc(at(0, C.BLUE, 0.3), at(next_at, C.RED, 0.3)))
    assert new.unlinked_steps == (0 if linked else 1)
    assert linked_to_chain(s, perc(at(0, C.BLUE, 0.3), at(next_at, C.RED, 0.3))) == linked


def test_member_seeing_prey_leaves_by_neither_condition_2_nor_3():
    close_twin = at(90, C.GREEN, 0.059 + 0.01)          # merge distance undercut too
    for runs in [(at(0, C.BLUE, 0.4), at(200, C.PREY, 0.4)),
                 (at(0, C.BLUE, 0.4), at(200, C.PREY, 0.4), close_twin),
                 (at(0, C.BLUE, 0.4), at(200, C.PREY, 0.4), at(270, C.GREEN, 0.069))]:
        s, _, _, _ = step(member(C.GREEN, C.BLUE), perc(*runs), u=0.0, p_chain_to_expl=1.0)
        assert s.state == LAST and s.colour == C.GREEN


# --- condition 3 (merge) -------------------------------------------------------------------

NEST_BODY = (0.0, 0.0, 0.12, C.NEST)


def _pair(phi: float, half_gap: float):
    """Two BLUE members side by side, both next to the nest, the layout turned by phi."""
    c, s = math.cos(phi), math.sin(phi)
    a = (0.5 * c - half_gap * s, 0.5 * s + half_gap * c)   # counter-clockwise one
    b = (0.5 * c + half_gap * s, 0.5 * s - half_gap * c)   # clockwise one
    return a, b


@pytest.mark.parametrize('phi', [0.0, 1.0, 2.5, -2.0, math.pi])
@pytest.mark.parametrize('strategy', ['static', 'aligning', 'moving'])
def test_condition3_exactly_the_clockwise_one_releases(phi, strategy):
    a, b = _pair(phi, 0.06)        # centres 0.12 m apart: gap 0.002 m < d_merge
    rng = np.random.default_rng(abs(int(phi * 100)) + 7)
    released = {}
    for name, me, other in (('a', a, b), ('b', b, a)):
        viewer = (*me, float(rng.uniform(-math.pi, math.pi)))
        p = Perception.from_readings(ray_cast(viewer, [NEST_BODY, (*other, 0.059, C.BLUE)]),
                                     proximity())
        s, _, _, _ = step(member(C.BLUE, C.NEST), p, u=0.99, strategy=strategy)
        released[name] = s.state == BW
    # Seen from b, turning from the nest to a is a negative (clockwise) turn; seen from a,
    # turning from the nest to b is positive. So b releases, a stays.
    assert released == {'a': False, 'b': True}


def test_condition3_signed_angle_rule_directly():
    par = params()
    twin = 0.059 + 0.02                       # gap 0.02 m < 0.03 m
    s = member(C.GREEN, C.BLUE)
    # Predecessor ahead, twin at -30 degrees (clockwise from it): release.
    assert merge_releases(s, perc(at(0, C.BLUE, 0.4), at(330, C.GREEN, twin)), par)
    # Twin at +30 degrees (counter-clockwise): stay.
    assert not merge_releases(s, perc(at(0, C.BLUE, 0.4), at(30, C.GREEN, twin)), par)
    # Predecessor at 170 degrees, twin at -170 (= 190): 20 degrees counter-clockwise: stay.
    assert not merge_releases(s, perc(at(170, C.BLUE, 0.4), at(190, C.GREEN, twin)), par)
    assert merge_releases(s, perc(at(190, C.BLUE, 0.4), at(170, C.GREEN, twin)), par)


def test_condition3_needs_gap_below_d_merge_and_a_predecessor():
    par = params()
    s = member(C.GREEN, C.BLUE)
    assert not merge_releases(s, perc(at(0, C.BLUE, 0.4), at(330, C.GREEN, 0.059 + 0.03)), par)
    assert not merge_releases(s, perc(at(330, C.GREEN, 0.06)), par)
    # No predecessor perceived: no reference, no release - also through control_step.
    s2, _, _, _ = step(s, perc(at(330, C.GREEN, 0.06)), u=0.99)
    assert s2.state == LAST


def test_condition3_not_for_one_misread_bearing_of_a_touching_robot():
    """An explorer touching a member, one of its bearings misread as the member's own colour
    (the camera's colour noise), is no counterpart: condition 3 goes by sightings at least
    two bearings wide, the width of no real s-bot within d_merge."""
    par = params()
    s = member(C.GREEN, C.BLUE)
    touching = at(330, C.WHITE, 0.065, 41)
    misread = (330, 1, C.GREEN, 0.065)                   # one bearing inside the white run
    assert not merge_releases(s, perc(at(0, C.BLUE, 0.4), touching, misread), par)
    new, _, _, _ = step(s, perc(at(0, C.BLUE, 0.4), touching, misread), u=0.99)
    assert new.state == LAST
    # Two bearings are a sighting: the same member then does release.
    assert merge_releases(s, perc(at(0, C.BLUE, 0.4), touching, (330, 2, C.GREEN, 0.065)), par)


def test_condition3_wider_pair_does_not_release():
    a, b = _pair(0.3, 0.1)         # centres 0.2 m apart: gap 0.082 m
    for me, other in ((a, b), (b, a)):
        p = Perception.from_readings(ray_cast((*me, 0.0), [NEST_BODY, (*other, 0.059, C.BLUE)]),
                                     proximity())
        s, _, _, _ = step(member(C.BLUE, C.NEST), p, u=0.0)
        assert s.state == LAST


# --- conditions 4, 5, 6 --------------------------------------------------------------------

@pytest.mark.parametrize('explorer', [F, BW])
def test_condition5_no_member_but_robot_is_lost_chain(explorer):
    s, _, colour, _ = step(ControllerState(explorer), perc(at(45, C.WHITE, 0.2)))
    assert s == ControllerState(LOST_CHAIN, explorer_state_before_lost=explorer)
    assert colour == C.WHITE


@pytest.mark.parametrize('explorer', [F, BW])
def test_condition6_nothing_seen_is_lost_robots(explorer):
    s, cmd, _, _ = step(ControllerState(explorer, joining=C.RED), perc(prox={3: 0.9}))
    assert s == ControllerState(LOST_ROBOTS, explorer_state_before_lost=explorer)
    assert cmd == WheelCommand.stop()         # no movement at all, not even avoidance
    s, _, _, _ = step(ControllerState(explorer), perc(at(0, C.PREY, 0.3)))
    assert s.state == LOST_ROBOTS             # the prey is not a robot


def test_lost_substates_follow_perception():
    lost_chain = ControllerState(LOST_CHAIN, explorer_state_before_lost=BW)
    s, _, _, _ = step(lost_chain, perc())
    assert s == ControllerState(LOST_ROBOTS, explorer_state_before_lost=BW)   # condition 6
    s, _, _, _ = step(s, perc(at(0, C.WHITE, 0.3)))
    assert s == lost_chain                                                    # condition 5


@pytest.mark.parametrize('explorer', [F, BW])
@pytest.mark.parametrize('lost', [LOST_CHAIN, LOST_ROBOTS])
def test_condition4_member_seen_returns_to_previous_explorer_state(explorer, lost):
    s, _, colour, _ = step(ControllerState(lost, explorer_state_before_lost=explorer),
                           perc(at(0, C.GREEN, 0.3), at(90, C.WHITE, 0.2)))
    assert s == ControllerState(explorer) and colour == C.WHITE


def test_condition4_then_condition9_next_step():
    s, _, _, _ = step(ControllerState(LOST_ROBOTS, explorer_state_before_lost=BW),
                      perc(at(0, C.NEST, 0.3)))
    assert s.state == BW
    s, _, _, _ = step(s, perc(at(0, C.NEST, 0.3)))
    assert s.state == F


def test_members_never_get_lost():
    for sub in (LAST, NOT_LAST):
        s, cmd, colour, _ = step(member(C.RED, C.GREEN, sub), perc())
        assert s == replace(member(C.RED, C.GREEN, LAST), unlinked_steps=1)
        assert colour == C.RED
        assert cmd == WheelCommand.stop()      # no predecessor: remain still


def test_lost_chain_vector_is_eq_3_12_plus_avoidance():
    p = perc(at(0, C.WHITE, 0.3), at(90, C.WHITE, 0.05), prox={8: 0.4})
    s = ControllerState(LOST_CHAIN, explorer_state_before_lost=F)
    par = params()
    f_ad = adjust_distance_lost([(0.3, 0.0), (0.05, math.pi / 2)], 0.10, 0.5)
    assert f_ad == pytest.approx((0.4, -0.1), abs=1e-6)
    expected = weighted_sum((5.0, f_ad), (1.0, (0.4, 0.0)))   # sensor 8 is behind: push ahead
    assert motion_vector(s, p, par) == pytest.approx(expected, abs=1e-6)
    _, cmd, _, _ = step(s, p)
    assert cmd == motor_control(motion_vector(s, p, par), par.v_max)


# --- conditions 7, 8, 9 --------------------------------------------------------------------

def test_condition7_and_8_next_colour_decides_last():
    s, _, _, _ = step(member(C.GREEN, C.BLUE, LAST), perc(at(0, C.BLUE, 0.4), at(180, C.RED, 0.4)))
    assert s == member(C.GREEN, C.BLUE, NOT_LAST)                   # condition 7
    s, _, _, _ = step(s, perc(at(0, C.BLUE, 0.4), at(180, C.WHITE, 0.4)))
    assert s == member(C.GREEN, C.BLUE, LAST)                       # condition 8
    # The predecessor's colour is not "next", even when it cycles back (RED -> BLUE).
    s, _, _, _ = step(member(C.BLUE, C.RED), perc(at(0, C.RED, 0.4), at(180, C.GREEN, 0.4)))
    assert s.state == NOT_LAST


def test_condition9_backward_explorer_seeing_nest_turns_forward():
    s, _, _, _ = step(ControllerState(BW), perc(at(0, C.NEST, 0.3), at(90, C.BLUE, 0.2)))
    assert s == ControllerState(F)
    s, _, _, _ = step(ControllerState(BW), perc(at(0, C.GREEN, 0.3), at(90, C.BLUE, 0.2)))
    assert s == ControllerState(BW)
    s, _, _, _ = step(ControllerState(F), perc(at(0, C.NEST, 0.3), at(90, C.BLUE, 0.2)))
    assert s == ControllerState(F)


# --- behaviours per state and strategy -------------------------------------------------------

def test_explorer_vector_eq_3_4():
    # Chosen BLUE at d 0.3 to the left; sensor 0 (ahead) activated 0.5.
    p = perc(at(90, C.BLUE, 0.3), prox={0: 0.5})
    expected = (0.0 - 1.0 - 0.5, 5 * (0.3 - 0.15) / 0.5 + 0.0)   # F_ad + F_mp + F_ac
    assert motion_vector(ControllerState(F), p, params()) == pytest.approx(expected, abs=1e-6)


def test_forward_and_backward_explorers_refer_to_different_members():
    p = perc(at(0, C.NEST, 0.2), at(90, C.BLUE, 0.3))
    par = params()
    forward = weighted_sum((5, adjust_distance(0.3, math.pi / 2, 0.15, 0.5)),
                           (1, move_perpendicular(math.pi / 2)))
    backward = weighted_sum((5, adjust_distance(0.2, 0.0, 0.15, 0.5)),
                            (1, move_perpendicular(0.0)))
    assert motion_vector(ControllerState(F), p, par) == pytest.approx(forward, abs=1e-6)
    assert motion_vector(ControllerState(BW), p, par) == pytest.approx(backward, abs=1e-6)
    assert backward == pytest.approx((0.5, 1.0))


def test_static_members_never_move():
    p = perc(at(180, C.BLUE, 0.2), at(90, C.GREEN, 0.3), at(0, C.RED, 0.3), prox={4: 1.0})
    for sub in (LAST, NOT_LAST):
        s, cmd, _, _ = step(member(C.GREEN, C.BLUE, sub), p, strategy='static')
        assert cmd == WheelCommand.stop()
        assert motion_vector(s, p, params(strategy='static')) == (0.0, 0.0)


# Predecessor BLUE behind at 0.3 m, another GREEN to the left at 0.2 m, sensor 4 (left) 0.5.
ALIGN_RUNS = (at(180, C.BLUE, 0.3), at(90, C.GREEN, 0.2))
F_AD = (1.0, 0.0)        # 5 * (0.3 - 0.4) / 0.5 * (cos pi, sin pi): pulled forwards
F_ME = (0.0, 0.6)        # (0.5 - 0.2) / 0.5 towards the left
F_AC = (0.0, -0.5)


@pytest.mark.parametrize('strategy', ['aligning', 'moving'])
def test_last_member_vector_eq_3_8(strategy):
    # With a WHITE robot in sight the moving strategy adds nothing either (3.10 inactive).
    p = perc(*ALIGN_RUNS, at(300, C.WHITE, 0.4), prox={4: 0.5})
    s = member(C.GREEN, C.BLUE, LAST)
    assert weighted_sum((5, adjust_distance(0.3, math.pi, 0.4, 0.5))) == pytest.approx(F_AD)
    assert merge(0.2, math.pi / 2, 0.5) == pytest.approx(F_ME)
    expected = weighted_sum((1, F_AD), (1, F_ME), (1, F_AC))
    assert motion_vector(s, p, params(strategy=strategy)) == pytest.approx(expected, abs=1e-6)
    assert expected == pytest.approx((1.0, 0.1))


def test_moving_last_member_vector_eq_3_10():
    p = perc(*ALIGN_RUNS, prox={4: 0.5})
    s = member(C.GREEN, C.BLUE, LAST)
    f_mp = move_perpendicular(math.pi)                        # (0, -1)
    expected = weighted_sum((1, F_AD), (1, F_ME), (1, F_AC), (0.7, f_mp))
    assert motion_vector(s, p, params(strategy='moving')) == pytest.approx(expected, abs=1e-6)
    assert expected == pytest.approx((1.0, -0.6))
    assert motion_vector(s, p, params(strategy='aligning')) == pytest.approx((1.0, 0.1), abs=1e-6)


@pytest.mark.parametrize('strategy', ['aligning', 'moving'])
def test_not_last_member_vector_eq_3_9_and_3_11(strategy):
    p = perc(*ALIGN_RUNS, at(270, C.RED, 0.35), prox={4: 0.5})   # next RED to the right
    s, _, _, _ = step(member(C.GREEN, C.BLUE, LAST), p, strategy=strategy)
    assert s.state == NOT_LAST
    f_al = adjust_angle(math.pi, -math.pi / 2)               # (-1, -1)
    expected = weighted_sum((1, F_AD), (1, F_ME), (1, F_AC), (1, f_al))
    assert motion_vector(s, p, params(strategy=strategy)) == pytest.approx(expected, abs=1e-6)
    assert expected == pytest.approx((0.0, -0.9))


def test_member_uses_the_closest_predecessor_and_no_merge_term_without_twin():
    p = perc(at(180, C.BLUE, 0.45), at(0, C.BLUE, 0.3))
    s = member(C.GREEN, C.BLUE)
    expected = adjust_distance(0.3, 0.0, 0.4, 0.5)
    expected = (5 * expected[0], 5 * expected[1])
    assert motion_vector(s, p, params()) == pytest.approx(expected, abs=1e-6)


def test_member_without_predecessor_remains_still():
    p = perc(at(0, C.RED, 0.3), at(90, C.GREEN, 0.1), prox={0: 1.0})
    for strategy in ('aligning', 'moving'):
        _, cmd, _, _ = step(member(C.GREEN, C.BLUE, NOT_LAST), p, strategy=strategy)
        assert cmd == WheelCommand.stop()


def test_command_is_motor_control_of_the_vector():
    p = perc(*ALIGN_RUNS, prox={4: 0.5})
    s = member(C.GREEN, C.BLUE, LAST)
    par = params(strategy='moving')
    new, cmd, colour, _ = control_step(s, p, 0.99, par)
    assert cmd == motor_control(motion_vector(new, p, par), par.v_max)
    assert colour == C.GREEN
    assert transition(s, p, 0.99, par) == (new, Condition.NONE)


# --- the stateful wrapper: determinism and bad input -----------------------------------------

def _random_readings(rng: np.random.Generator):
    runs = []
    for _ in range(int(rng.integers(0, 6))):
        runs.append((int(rng.integers(0, 360)), int(rng.integers(1, 30)),
                     int(rng.integers(1, 7)), float(rng.uniform(0.06, 0.5))))
    act = np.where(rng.random(16) < 0.2, rng.random(16), 0.0).astype(np.float32)
    return camera(*runs), ProximityReading(PROX_ANGLES.astype(np.float32), act)


@pytest.mark.parametrize('strategy', ['static', 'aligning', 'moving'])
def test_same_seed_same_outputs(strategy):
    par = params(strategy=strategy, p_expl_to_chain=0.3, p_chain_to_expl=0.3)
    readings = [_random_readings(np.random.default_rng(k)) for k in range(1000)]
    runs = []
    for seed in (11, 11, 12):
        ctl = Controller(par, seed)
        runs.append([ctl.step(cam, prox) for cam, prox in readings])
    assert runs[0] == runs[1]
    assert runs[0] != runs[2]
    assert all(o.fault is None for o in runs[0])
    assert len({o.state for o in runs[0]}) >= 5               # the walk visits most states


def test_exactly_one_draw_per_valid_step():
    par = params(strategy='moving', p_expl_to_chain=0.3, p_chain_to_expl=0.3)
    ctl, rng = Controller(par, seed=23), np.random.default_rng(23)
    state = ControllerState()
    for k in range(300):
        cam, prox = _random_readings(np.random.default_rng(1000 + k))
        state, cmd, colour, _ = control_step(state, Perception.from_readings(cam, prox),
                                             float(rng.random()), par)
        out = ctl.step(cam, prox)
        assert (out.command, out.colour, out.state) == (cmd, colour, state.state)
        assert ctl.state == state


def _bad_inputs():
    good_cam, good_prox = camera(at(0, C.BLUE, 0.2)), proximity()
    nan = good_cam.ranges.copy()
    nan[5] = np.nan
    yield 'nan', replace(good_cam, ranges=nan), good_prox
    yield 'length', replace(good_cam, colours=good_cam.colours[:359]), good_prox
    yield 'increment', replace(good_cam, angle_increment=0.02), good_prox
    yield 'bearings', CameraReading(np.full(180, np.inf, np.float32),
                                    np.zeros(180, np.uint8), angle_increment=2 * DEG), good_prox
    yield 'prox length', good_cam, ProximityReading(PROX_ANGLES[:15], np.zeros(16))
    yield 'prox nan', good_cam, ProximityReading(PROX_ANGLES, np.full(16, np.nan))
    yield 'prox range', good_cam, ProximityReading(PROX_ANGLES, np.full(16, 2.0))
    yield 'no sensors', good_cam, ProximityReading(np.zeros(0, np.float32),
                                                   np.zeros(0, np.float32))
    yield 'colour code', replace(good_cam, colours=np.full(360, 9, np.uint8)), good_prox
    yield 'not arrays', replace(good_cam, ranges=None), good_prox
    yield 'none', None, None


@pytest.mark.parametrize('name, cam, prox', list(_bad_inputs()))
def test_invalid_input_stops_keeps_state_and_draws_nothing(name, cam, prox):
    par = params(p_expl_to_chain=0.3)
    ctl, reference = Controller(par, seed=5), Controller(par, seed=5)
    good = (camera(at(0, C.BLUE, 0.2)), proximity())
    for _ in range(3):
        ctl.step(*good)
        reference.step(*good)
    before = ctl.state
    out = ctl.step(cam, prox)
    assert out.command == WheelCommand.stop()
    assert out.fault and isinstance(out.fault, str)
    assert ctl.state == before and out.state == before.state and out.colour == before.colour
    # No random number was used: the next valid steps equal those of the untouched twin.
    for _ in range(20):
        assert ctl.step(*good) == reference.step(*good)


def test_fault_helper_for_stale_input():
    ctl = Controller(params(), seed=0)
    out = ctl.fault('no camera scan for 0.5 s', step=42)
    assert out.command == WheelCommand.stop() and out.fault.startswith('no camera')
    assert out.step == 42 and out.state == F and out.colour == C.WHITE


def test_output_echoes_scan_step():
    cam = replace(camera(at(0, C.BLUE, 0.2)), step=17)
    assert Controller(params(), 1).step(cam, proximity()).step == 17
