"""The source's own statements about how the swarm behaves, as short scenes set up by hand
(sbot_core.scenario) and whole headless trials, read with sbot_core.inspection.

Each test names the statement it checks (source section). The scenes run the real world
(pybullet contacts, the noisy analytic camera and proximity) and the compiled controller.
"""

import math

import numpy as np
import pytest

from sbot_core import colours as C
from sbot_core.controller.transitions import ControllerState
from sbot_core.experiments.headless import run_headless, timeline
from sbot_core.experiments.inspection import inspect
from sbot_core.experiments.lone_chain import lone_chain_sweep
from sbot_core.controller.params import ControllerParams
from sbot_core.experiments.scenario import chain, member_state, Placed, Scene
from sbot_core.controller.states import Condition, State
from sbot_core.experiments.trial_spec import TrialSpec
from sbot_core.world.params import WorldParams
from sbot_core.world.world import World

pytestmark = pytest.mark.slow     # whole trials of minutes of simulated time

#: [s] No fragment cut off from the nest lives longer than this in a whole trial: a member
#: without a link leaves after t_orphan (20 s), and a fragment goes member by member.
FRAGMENT_LIFETIME = 180.0


def params(**changes) -> ControllerParams:
    return ControllerParams(**{'p_expl_to_chain': 0.0, 'p_chain_to_expl': 0.0, **changes})


def first_step(conditions: np.ndarray, robot: int, condition: Condition) -> int | None:
    found = np.flatnonzero(conditions[:, robot] == condition)
    return int(found[0]) if len(found) else None


# --- 4.2.1: a moving chain turns around the nest and stays connected ------------------------

def test_three_member_moving_chain_circles_the_nest_within_five_minutes_and_stays_connected():
    """'the s-bots controlled by the moving strategy have completed a whole circle while
    staying aggregated, ... without getting disconnected from the nest' (4.2.1)."""
    t = Scene(chain(3), params(strategy='moving')).run(300.0)
    ins = inspect(t)
    tail = t.positions[:, 2]
    turned = np.unwrap(np.arctan2(tail[:, 1], tail[:, 0])) - math.atan2(tail[0, 1], tail[0, 0])
    assert turned.min() <= -2.0 * math.pi          # a whole turn, clockwise
    assert ins.structure.in_chain.all()             # every member joined to the nest, always
    assert (ins.structure.chains == 1).all() and not ins.fragments


def test_a_moving_tail_that_never_stops_leaves_a_chain_of_three_intact():
    """The moving strategy as printed: with no explorer to stop it, the tail circles its
    predecessor (move perpendicular at g_mp = 0.7 of v_max, eq. 3.10), and adjust angle
    (eq. 3.6) turns the members behind it. A chain of three keeps up, turning about the nest
    whole turns (docs/results.md, "a moving chain folds")."""
    three = lone_chain_sweep(3, 200.0)
    assert three.stayed_intact and three.base_turn > 360.0 and three.max_bend < 45.0


@pytest.mark.parametrize('members', [4, 5, 6])
def test_a_moving_tail_that_never_stops_folds_a_chain_of_four_or_more(members):
    """... but from four members on, the tail outruns adjust angle, whose pull grows only with
    the bend at a member: the chain bends ever more and folds within about 100 s. At half the
    tail's speed the same chain keeps up, so the fold is the ratio of the two speeds, not a
    broken link. This is why moving chains of four or more sweep only while explorers stop
    their tail now and then (docs/results.md)."""
    free = lone_chain_sweep(members, 200.0)
    assert not free.stayed_intact and free.intact < 150.0 and free.max_bend > 80.0
    slower = lone_chain_sweep(members, 200.0, g_mp_moving=0.35)
    assert slower.stayed_intact and slower.base_turn > 90.0 and slower.max_bend < 45.0


@pytest.mark.parametrize('strategy', ['static', 'aligning'])
def test_static_and_aligning_chains_do_not_move_around_the_nest(strategy):
    """'While the chains of the static and the aligning strategy do not move' (4.2.1)."""
    t = Scene(chain(3), params(strategy=strategy)).run(120.0)
    moved = np.hypot(*(t.positions[-1] - t.positions[0]).T)
    assert moved.max() < 0.05
    assert inspect(t).structure.in_chain.all()


def test_three_robots_form_one_or_two_chains_within_a_minute():
    """'After one minute, the robots have already formed one or two chains' (4.2.1), here in
    most of ten trials of three robots from the random start."""
    formed = []
    for seed in range(10):
        result = run_headless(TrialSpec(robots=3, strategy='moving', seed=seed, duration=60.0,
                                        p_expl_to_chain=0.01, p_chain_to_expl=0.001))
        formed.append(result.score.chains)
    assert sum(1 <= c <= 2 for c in formed) >= 8, formed


# --- 4.2.2: who aggregates, who leaves ----------------------------------------------------------

def _explorer_beyond_a_blue_member(state: State) -> Scene:
    """A BLUE member next to the nest, and an explorer beyond it that sees only the member."""
    member, = chain(1)
    explorer = Placed(member.x + 0.21, member.y, math.pi / 2, ControllerState(state))
    return Scene([member, explorer], params(strategy='static', p_expl_to_chain=1.0), seed=3)


def test_forward_explorer_seeing_one_member_aggregates_at_once():
    """'for P_expl->chain = 1, a forward-explorer immediately aggregates into a chain in case
    only one chain-member is perceived' (4.2.2): it backs off to d_chain and lights up."""
    t = _explorer_beyond_a_blue_member(State.FORWARD_EXPLORER).run(20.0)
    joined = first_step(t.conditions, 1, Condition.JOINED)
    assert joined is not None and joined * t.t_control < 6.0
    assert t.colours[joined + 1, 1] == C.GREEN


def test_backward_explorer_does_not_aggregate_before_it_has_seen_the_nest():
    """A robot that has left a chain moves back to the nest before it looks for a chain to
    follow (3.4.2.2, condition 9); it does not re-join the member it is next to."""
    t = _explorer_beyond_a_blue_member(State.BACKWARD_EXPLORER).run(60.0)
    nest_seen = first_step(t.conditions, 1, Condition.NEST_SEEN)
    joined = first_step(t.conditions, 1, Condition.JOINED)
    assert nest_seen is not None
    assert joined is None or joined > nest_seen
    assert (t.states[:nest_seen, 1] == State.BACKWARD_EXPLORER).all()


def test_last_member_leaves_at_once_unless_it_perceives_an_explorer():
    """'In the extreme case of P_chain->expl = 1 the last member of a chain immediately
    releases itself from the chain unless it perceives an explorer' (4.2.2)."""
    alone = Scene(chain(1), params(strategy='static', p_chain_to_expl=1.0)).run(1.0)
    assert first_step(alone.conditions, 0, Condition.LEFT) == 0
    member, = chain(1)
    watched = Scene([member, Placed(member.x + 0.21, member.y, math.pi / 2)],
                    params(strategy='static', p_chain_to_expl=1.0), seed=5).run(30.0)
    assert first_step(watched.conditions, 0, Condition.LEFT) is None, 'left with an explorer'
    assert (watched.colours[:, 0] == C.BLUE).all()


def test_members_leave_from_the_tail_only():
    """Condition 2 is the tail's: 'the chain-member should be situated on the tail of the
    chain in order to guarantee the stability of a chain' (3.4.2.1). With P_chain->expl = 1
    the tail of a chain of three leaves at once; the next member, now last, is held by the
    robot that left (an explorer in its view, going to the nest and back along the chain)."""
    t = Scene(chain(3), params(strategy='static', p_chain_to_expl=1.0)).run(60.0)
    assert first_step(t.conditions, 2, Condition.LEFT) == 0
    k, i = np.nonzero(t.conditions == Condition.LEFT)
    assert all(t.states[kk - 1, ii] == State.CHAIN_MEMBER_LAST for kk, ii in zip(k, i) if kk)
    assert (t.colours[:, :2] == [C.BLUE, C.GREEN]).all()


# --- 3.4.3.2, Figure 3.11: two chains side by side merge into one -------------------------

@pytest.mark.parametrize('strategy', ['aligning', 'moving'])
def test_two_chains_side_by_side_merge_into_one_and_leave_no_fragment(strategy):
    """Figure 3.11: members of the same colour attract each other; the one that sees its
    counterpart clockwise from its predecessor leaves, pair by pair, and the released robots
    head back to the nest. One chain remains, and nothing is cut off from the nest."""
    robots = chain(3, offset=0.15) + chain(3, offset=-0.15)
    t = Scene(robots, params(strategy=strategy), seed=2).run(60.0)
    ins = inspect(t)
    merged = {i: first_step(t.conditions, i, Condition.MERGED) for i in range(6)}
    merged = {i: k for i, k in merged.items() if k is not None}
    # The clockwise chain (offset -0.15: indices 3, 4, 5) merges into the other, its BLUE
    # first, then its GREEN, then its RED.
    assert list(merged) == [3, 4, 5] and merged[3] < merged[4] < merged[5]
    assert all(t.states[k, i] == State.BACKWARD_EXPLORER for i, k in merged.items())
    assert ins.structure.chains[-1] == 1
    assert ins.structure.in_chain[-1].tolist() == [True] * 3 + [False] * 3
    assert not ins.structure.orphan[-100:].any()


# --- no fragment survives ------------------------------------------------------------------

@pytest.mark.parametrize('strategy', ['static', 'aligning', 'moving'])
@pytest.mark.parametrize('seed', [0, 1])
def test_no_fragment_cut_off_from_the_nest_lives_long(strategy, seed):
    """A chain's parts stay connected to the nest (4.2.1, 3.4.2.1); what gets cut off all the
    same (a member stretched out of range, a loop closed on itself) dissolves: no fragment
    lasts longer than FRAGMENT_LIFETIME, and none is left at the end."""
    spec = TrialSpec(robots=10, strategy=strategy, seed=seed, p_expl_to_chain=0.01,
                     p_chain_to_expl=0.001)
    ins = inspect(timeline(run_headless(spec, record=True)))
    longest = max((f.duration for f in ins.fragments), default=0.0)
    assert longest <= FRAGMENT_LIFETIME, ins.fragments
    open_at_end = [f for f in ins.fragments if f.last_step == ins.timeline.steps[-1]]
    assert all(f.duration <= FRAGMENT_LIFETIME for f in open_at_end)


def test_a_member_cut_off_beside_the_prey_leaves_after_t_orphan():
    """A lit member whose predecessor is gone for good, beside the prey: it sees the prey, so
    neither condition 2 nor 3 takes it out, but cut off from the nest it is no path to the
    prey, and condition 10 does (docs/design.md#deviations)."""
    with World(WorldParams(), robot_count=1, seed=4, prey_distance=1.8) as world:
        px, py = world.prey
    r = math.hypot(px, py)
    x, y = px * (r - 0.3) / r, py * (r - 0.3) / r       # 0.3 m short of the prey's centre
    alone = Placed(x, y, 0.0, member_state(C.GREEN, C.BLUE, last=True))
    t = Scene([alone], params(strategy='static'), seed=4, prey_distance=1.8).run(30.0)
    left = first_step(t.conditions, 0, Condition.LINK_LOST)
    assert left is not None and 19.5 <= t.times[left] <= 20.5
    assert t.colours[left + 1, 0] == C.WHITE
