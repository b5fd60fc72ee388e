"""What a trial did: per robot, its states, LED colours and the conditions that moved it; per
step, the chain graph with its fragments, branches and loops.

A trial's record (a `Timeline`) comes from a bag (/sim/swarm_state and the robots' /status) or
from a headless run. `inspect` turns it into events (joins, releases by condition, getting lost),
fragments (groups of lit members that no path of the chain graph joins to the nest, followed
from the step they appear to the step the last of them is gone), cuts (the steps at which
members are cut off from the nest, by what took a member out, or 'stretched' when no one left)
and per-step flags; the `experiment inspect` command prints and draws them.

The chain graph is the scorer's (scoring.py): an edge from X to Y when Y shows the successor
of X's colour and Y's centre is within d_camera of X's surface. On top of it:
- an *orphan* is a robot showing a chain colour that no path from the nest reaches;
- a *branch* is a member with two or more successors in the graph;
- a *loop* is a directed cycle among robots (colours cycle BLUE, GREEN, RED, so a loop has a
  multiple of three members).
"""

from dataclasses import dataclass, field
from typing import Iterable

import numpy as np

from sbot_core import colours
from sbot_core.experiments.scoring import ScoringParams, chain_graph
from sbot_core.controller.states import Condition, State

#: A state or condition not known at a step (no status recorded for it).
UNKNOWN = 255

#: Event kinds by condition (ControllerStatus.condition).
EVENT_KINDS = {
    Condition.JOINED: 'joined', Condition.LEFT: 'left', Condition.MERGED: 'merged',
    Condition.CHAIN_SEEN: 'chain seen', Condition.LOST_CHAIN: 'lost chain',
    Condition.LOST_ROBOTS: 'lost robots', Condition.NEXT_SEEN: 'not last',
    Condition.NEXT_NOT_SEEN: 'last', Condition.NEST_SEEN: 'nest seen',
    Condition.LINK_LOST: 'link lost'}
#: Conditions that take a member out of its chain.
RELEASES = (Condition.LEFT, Condition.MERGED, Condition.LINK_LOST)


@dataclass(frozen=True)
class Timeline:
    """A trial's record over T steps and N robots (arrays in step order)."""

    steps: np.ndarray                 # int64 (T,) control step; the state at step * t_control
    positions: np.ndarray             # float64 (T, N, 2) [m]
    colours: np.ndarray               # uint8 (T, N) LedColour codes shown
    names: tuple[str, ...]            # robot names, column order
    nest: tuple[float, float] = (0.0, 0.0)   # [m]
    #: uint8 (T, N) controller State at each step (UNKNOWN where no status was recorded);
    #: None when the record has no states at all (a bag without /status).
    states: np.ndarray | None = None
    #: uint8 (T, N) Condition of the transition at each step; None as for states.
    conditions: np.ndarray | None = None
    t_control: float = 0.1            # [s]
    spec: dict = field(default_factory=dict)
    prey: tuple[float, float] | None = None   # [m] None in chain formation

    @property
    def robot_count(self) -> int:
        return len(self.names)

    @property
    def times(self) -> np.ndarray:
        """[s] (T,) simulated time of each step."""
        return self.steps * self.t_control


@dataclass(frozen=True)
class ChainStructure:
    """The chain graph's shape at every step."""

    chains: np.ndarray                # int64 (T,) BLUE robots joined to the nest
    in_chain: np.ndarray              # bool (T, N) reached from the nest
    orphan: np.ndarray                # bool (T, N) lit, but not reached from the nest
    branch: np.ndarray                # bool (T, N) a member with two or more successors
    loop: np.ndarray                  # bool (T,) the graph has a cycle among robots
    #: bool (T, N) unlit, with no lit member, not the nest and not the prey within d_camera
    #: (ground truth, occlusion ignored): out of reach of every chain, lost whatever its state
    #: says (a robot that has found the prey is not).
    stray: np.ndarray | None = None


@dataclass(frozen=True)
class Event:
    """One robot's transition at one step."""

    step: int
    time: float                       # [s]
    robot: str
    kind: str                         # EVENT_KINDS, or 'lit'/'unlit' from colours alone
    condition: int | None             # Condition; None when only the colours are known
    colour_before: int
    colour_after: int


@dataclass(frozen=True)
class Fragment:
    """Lit members cut off from the nest, followed while they stay so (by shared members)."""

    first_step: int
    last_step: int
    members: tuple[str, ...]          # every robot that was part of it
    largest: int                      # most members at one step
    t_control: float = 0.1

    @property
    def duration(self) -> float:
        """[s] from its first step to its last, inclusive."""
        return (self.last_step - self.first_step + 1) * self.t_control


@dataclass(frozen=True)
class Cut:
    """A step at which members joined to the nest at the step before are cut off from it."""

    step: int
    members: tuple[str, ...]          # the robots cut off (still lit)
    #: Why: the kinds of the releases (EVENT_KINDS of RELEASES, or 'unlit' without statuses)
    #: that took a member out at the step before, or STRETCHED when none did: a link grew
    #: beyond d_camera, or a member took another robot of its predecessor's colour as its own.
    causes: tuple[str, ...]


#: Cut.causes when no member left the chain: the chain came apart by its own motion.
STRETCHED = 'stretched'


@dataclass(frozen=True)
class Inspection:
    timeline: Timeline
    structure: ChainStructure
    events: list[Event]
    fragments: list[Fragment]
    cuts: list[Cut] = field(default_factory=list)

    def summary(self) -> dict:
        """Counts and durations, JSON-serialisable."""
        t = self.timeline
        kinds: dict[str, int] = {}
        for e in self.events:
            kinds[e.kind] = kinds.get(e.kind, 0) + 1
        releases = {EVENT_KINDS[c]: kinds.get(EVENT_KINDS[c], 0) for c in RELEASES}
        durations = sorted((f.duration for f in self.fragments), reverse=True)
        steps = max(len(t.steps), 1)
        out = {
            'robots': t.robot_count, 'steps': int(len(t.steps)),
            'duration': float(len(t.steps) * t.t_control),
            'has_status': t.conditions is not None,
            'joins': kinds.get('joined', kinds.get('lit', 0)),
            'releases': releases if t.conditions is not None else {'unlit': kinds.get('unlit', 0)},
            'lost': self._entered_lost(),
            'fragments': len(self.fragments),
            'cuts': self._cuts_by_cause(),
            'members_cut': sum(len(c.members) for c in self.cuts),
            'fragment_durations': [round(d, 1) for d in durations],
            'longest_fragment': round(durations[0], 1) if durations else 0.0,
            'orphan_robot_seconds': round(float(self.structure.orphan.sum()) * t.t_control, 1),
            'steps_with_branch': round(float(self.structure.branch.any(axis=1).sum()) / steps, 4),
            'steps_with_loop': round(float(self.structure.loop.sum()) / steps, 4),
            'chains_final': int(self.structure.chains[-1]) if len(t.steps) else 0,
        }
        out.update(self._strays())
        if t.states is not None:
            known = t.states != UNKNOWN
            out['state_share'] = {
                s.name.lower(): round(float(((t.states == s) & known).sum())
                                      / max(int(known.sum()), 1), 4) for s in State}
        return out

    def _strays(self) -> dict:
        """The robots out of reach of every chain: lost for good unless one comes by."""
        stray = self.structure.stray
        if stray is None or not len(stray):
            return {}
        t = self.timeline
        at_end = np.flatnonzero(stray[-1])
        since = trailing_run(stray, t.t_control)[at_end]
        distance = np.hypot(*(t.positions[-1, at_end, :2] - np.asarray(t.nest)).T)
        return {'longest_stray_run': round(longest_run(stray, t.t_control), 1),
                'strays_final': len(at_end),
                'strays_final_since': round(float(since.min()), 1) if len(at_end) else 0.0,
                'strays_final_distance': [round(float(d), 2) for d in sorted(distance)]}

    def _cuts_by_cause(self) -> dict[str, int]:
        """How many cuts each cause made (a cut with two causes counts for both)."""
        kinds = [EVENT_KINDS[c] for c in RELEASES] if self.timeline.conditions is not None \
            else ['unlit']
        counts = dict.fromkeys(kinds + [STRETCHED], 0)
        for cut in self.cuts:
            for cause in cut.causes:
                counts[cause] = counts.get(cause, 0) + 1
        return counts

    def _entered_lost(self) -> int:
        """How often a robot went from another state into a lost one (conditions 5, 6)."""
        t = self.timeline
        if t.conditions is None or t.states is None:
            return 0
        into = np.isin(t.conditions, (Condition.LOST_CHAIN, Condition.LOST_ROBOTS))
        before = np.vstack([np.full((1, t.robot_count), State.FORWARD_EXPLORER, np.uint8),
                            t.states[:-1]])
        return int((into & ~np.isin(before, (State.LOST_CHAIN, State.LOST_ROBOTS))).sum())


def chain_structure(timeline: Timeline, params: ScoringParams = ScoringParams(),
                    with_strays: bool = False) -> ChainStructure:
    """The chain graph of every step: chains, reach from the nest, orphans, branches, loops
    (and, with_strays, the robots out of reach of every chain: the sweeps' audit skips it)."""
    t_steps, n = timeline.colours.shape
    chains = np.zeros(t_steps, dtype=np.int64)
    in_chain = np.zeros((t_steps, n), dtype=bool)
    branch = np.zeros((t_steps, n), dtype=bool)
    loop = np.zeros(t_steps, dtype=bool)
    stray = np.zeros((t_steps, n), dtype=bool) if with_strays else None
    nest = np.broadcast_to(np.asarray(timeline.nest, dtype=np.float64), (2,))
    member = np.isin(timeline.colours, colours.CHAIN_COLOURS)
    block = max(1, 2 ** 19 // (n + 1) ** 2)
    for start in range(0, t_steps, block):
        part = slice(start, min(start + block, t_steps))
        adjacency = chain_graph(timeline.positions[part], timeline.colours[part], nest, params)
        reach = np.zeros(adjacency.shape[:2], dtype=bool)
        reach[:, 0] = True
        for _ in range(n + 1):
            grown = reach | (reach[:, :, None] & adjacency).any(axis=1)
            if np.array_equal(grown, reach):
                break
            reach = grown
        chains[part] = adjacency[:, 0, 1:].sum(axis=1)
        in_chain[part] = reach[:, 1:]
        robots = adjacency[:, 1:, 1:]
        branch[part] = robots.sum(axis=2) >= 2
        loop[part] = _has_cycle(robots)
        if stray is not None:
            stray[part] = _strays(timeline.positions[part], member[part], nest,
                                  timeline.prey, params)
    return ChainStructure(chains, in_chain, member & ~in_chain, branch, loop, stray)


def _strays(positions: np.ndarray, member: np.ndarray, nest: np.ndarray,
            prey: tuple[float, float] | None, params: ScoringParams) -> np.ndarray:
    """(T, N) bool: unlit robots that see no lit member, nor the nest, nor the prey (the seen
    object's surface within d_camera of the centre, as in the chain graph)."""
    delta = positions[:, :, None, :2] - positions[:, None, :, :2]
    sees_member = (np.hypot(delta[..., 0], delta[..., 1]) - params.r_sbot <= params.d_camera)
    sees_member &= member[:, None, :]
    to_nest = positions[:, :, :2] - nest
    sees_nest = np.hypot(to_nest[..., 0], to_nest[..., 1]) - params.r_nest <= params.d_camera
    stray = ~member & ~sees_member.any(axis=2) & ~sees_nest
    if prey is not None:
        to_prey = positions[:, :, :2] - np.asarray(prey, dtype=np.float64)
        stray &= np.hypot(to_prey[..., 0], to_prey[..., 1]) - params.r_prey > params.d_camera
    return stray


def longest_orphan_run(orphan: np.ndarray, t_control: float) -> float:
    """[s] The longest time one robot stayed an orphan without a break (0 without orphans).

    The measure of the orphaned fragments that condition 10 ends: a robot lit as a member,
    cut off from the nest, that can never leave is an orphan until the trial ends."""
    return longest_run(orphan, t_control)


def longest_run(mask: np.ndarray, t_control: float) -> float:
    """[s] The longest run of one column of a (T, N) mask without a break (0 if all False)."""
    mask = np.asarray(mask, dtype=bool)
    if not mask.any():
        return 0.0
    t_steps = mask.shape[0]
    padded = np.vstack([np.zeros((1,) + mask.shape[1:], bool), mask,
                        np.zeros((1,) + mask.shape[1:], bool)]).astype(np.int8)
    change = np.diff(padded, axis=0)
    starts = np.argwhere(change == 1)          # (step, robot), in row-major order
    ends = np.argwhere(change == -1)
    order_s = np.lexsort((starts[:, 0], starts[:, 1]))
    order_e = np.lexsort((ends[:, 0], ends[:, 1]))
    runs = ends[order_e, 0] - starts[order_s, 0]
    return float(min(int(runs.max()), t_steps)) * t_control


def trailing_run(mask: np.ndarray, t_control: float) -> np.ndarray:
    """[s] (N,) How long each column of a (T, N) mask has been True at the last step."""
    mask = np.asarray(mask, dtype=bool)
    if not len(mask):
        return np.zeros(mask.shape[1:])
    backwards = mask[::-1]
    steps = np.where(backwards.all(axis=0), len(mask), np.argmin(backwards, axis=0))
    return steps * t_control


def orphan_audit(positions, colours_, nest=(0.0, 0.0), t_control: float = 0.1,
                 params: ScoringParams = ScoringParams()) -> dict:
    """The sweep's orphan columns of one trial from its swarm state (T, N, 2), (T, N):
    longest_orphan_run [s] and orphans_final (orphans at the last step)."""
    t_steps = len(colours_)
    timeline = timeline_from_arrays(range(t_steps), positions, colours_, nest=nest,
                                    t_control=t_control)
    orphan = chain_structure(timeline, params).orphan
    return {'longest_orphan_run': round(longest_orphan_run(orphan, t_control), 1),
            'orphans_final': int(orphan[-1].sum()) if t_steps else 0}


def _has_cycle(adjacency: np.ndarray) -> np.ndarray:
    """(T,) bool: a directed cycle in each (N, N) graph (transitive closure by squaring)."""
    n = adjacency.shape[1]
    closure = adjacency.astype(np.float32)
    for _ in range(max(1, int(np.ceil(np.log2(max(n, 2)))) + 1)):
        closure = np.minimum(closure + closure @ closure, 1.0)
    return np.asarray(np.diagonal(closure, axis1=1, axis2=2).any(axis=1))


def events(timeline: Timeline) -> list[Event]:
    """Every state transition (from the statuses' conditions), or, without statuses, every
    robot lighting up ('lit') or going back to WHITE ('unlit')."""
    found = []
    times = timeline.times
    cols = timeline.colours
    if timeline.conditions is not None:
        steps, robots = np.nonzero((timeline.conditions != Condition.NONE)
                                   & (timeline.conditions != UNKNOWN))
        for k, i in zip(steps.tolist(), robots.tolist()):
            condition = Condition(int(timeline.conditions[k, i]))
            before = int(cols[k, i])
            after = int(cols[k + 1, i]) if k + 1 < len(cols) else before
            found.append(Event(int(timeline.steps[k]), float(times[k]), timeline.names[i],
                               EVENT_KINDS[condition], int(condition), before, after))
        return found
    lit = np.isin(cols, colours.CHAIN_COLOURS)
    steps, robots = np.nonzero(lit[1:] != lit[:-1])
    for k, i in zip(steps.tolist(), robots.tolist()):
        kind = 'lit' if lit[k + 1, i] else 'unlit'
        found.append(Event(int(timeline.steps[k + 1]), float(times[k + 1]), timeline.names[i],
                           kind, None, int(cols[k, i]), int(cols[k + 1, i])))
    return found


def fragments(timeline: Timeline, structure: ChainStructure,
              params: ScoringParams = ScoringParams()) -> list[Fragment]:
    """Fragments: groups of orphans joined by chain-graph edges (either way), followed across
    steps by the members they share; two that meet become one, one that splits goes on in
    each part (the part with the first member keeps its start)."""
    orphan = structure.orphan
    active: list[dict] = []            # {'first', 'last', 'members', 'largest', 'now'}
    done: list[dict] = []
    nest = np.broadcast_to(np.asarray(timeline.nest, dtype=np.float64), (2,))
    rows = np.flatnonzero(orphan.any(axis=1))
    previous_row = None
    for k in rows.tolist():
        if previous_row is not None and k != previous_row + 1:
            done.extend(active)
            active = []
        previous_row = k
        groups = _groups(chain_graph(timeline.positions[k:k + 1], timeline.colours[k:k + 1],
                                     nest, params)[0, 1:, 1:], orphan[k])
        step = int(timeline.steps[k])
        next_active = []
        claimed = set()
        for group in groups:
            parents = [j for j, f in enumerate(active) if f['now'] & group]
            if parents:
                first = min(active[j]['first'] for j in parents)
                members = set().union(*(active[j]['members'] for j in parents)) | group
                largest = max(max(active[j]['largest'] for j in parents), len(group))
                claimed.update(parents)
            else:
                first, members, largest = step, set(group), len(group)
            next_active.append({'first': first, 'last': step, 'members': members,
                                'largest': largest, 'now': group})
        done.extend(f for j, f in enumerate(active) if j not in claimed)
        active = next_active
    done.extend(active)
    names = timeline.names
    return sorted((Fragment(f['first'], f['last'], tuple(names[i] for i in sorted(f['members'])),
                            f['largest'], timeline.t_control) for f in done),
                  key=lambda f: (f.first_step, f.members))


def cuts(timeline: Timeline, structure: ChainStructure) -> list[Cut]:
    """Every step at which lit members joined to the nest one step before are cut off, with
    what took members out of the chain at the step before (whose colours show at this step)."""
    cut = structure.in_chain[:-1] & structure.orphan[1:]          # (T - 1, N)
    conditions = timeline.conditions
    if conditions is not None:
        def causes(k: int) -> set[str]:
            return {EVENT_KINDS[Condition(int(c))] for c in conditions[k] if c in RELEASES}
    else:
        lit = np.isin(timeline.colours, colours.CHAIN_COLOURS)
        went_dark = np.asarray((lit[:-1] & ~lit[1:]).any(axis=1))

        def causes(k: int) -> set[str]:
            return {'unlit'} if went_dark[k] else set()
    return [Cut(int(timeline.steps[k + 1]),
                tuple(timeline.names[i] for i in np.flatnonzero(cut[k]).tolist()),
                tuple(sorted(causes(k))) or (STRETCHED,))
            for k in np.flatnonzero(cut.any(axis=1)).tolist()]


def _groups(adjacency: np.ndarray, orphan: np.ndarray) -> list[set[int]]:
    """Connected groups of orphan robots (edges either way)."""
    linked = adjacency | adjacency.T
    left = set(np.flatnonzero(orphan).tolist())
    groups = []
    while left:
        seed = left.pop()
        group, frontier = {seed}, [seed]
        while frontier:
            i = frontier.pop()
            for j in np.flatnonzero(linked[i]).tolist():
                if j in left:
                    left.discard(j)
                    group.add(j)
                    frontier.append(j)
        groups.append(group)
    return groups


def inspect(timeline: Timeline, params: ScoringParams | None = None) -> Inspection:
    """Events, fragments and the chain structure of a trial."""
    if params is None:
        params = ScoringParams.from_mapping(timeline.spec)
    structure = chain_structure(timeline, params, with_strays=True)
    return Inspection(timeline, structure, events(timeline),
                      fragments(timeline, structure, params), cuts(timeline, structure))


def format_report(inspection: Inspection, with_events: bool = False,
                  limit: int | None = None) -> str:
    """A plain-text timeline summary (and, with_events, the events themselves)."""
    s = inspection.summary()
    t = inspection.timeline
    if s['has_status']:
        source = ''
    elif t.states is not None:
        source = ('; its /status has no conditions (recorded before they were): joins and '
                  'releases from the LED colours')
    else:
        source = '; no /status recorded: joins and releases from the LED colours'
    lines = [f'{s["robots"]} robots, {s["duration"]:.1f} s ({s["steps"]} steps){source}']
    releases = ', '.join(f'{k} {v}' for k, v in s['releases'].items())
    lines.append(f'joins {s["joins"]}; releases: {releases}; entered lost {s["lost"]}')
    if 'state_share' in s:
        lines.append('time per state: ' + ', '.join(
            f'{k.replace("_", " ")} {100 * v:.0f} %' for k, v in s['state_share'].items()))
    if s['fragments']:
        longest = max(inspection.fragments, key=lambda f: f.duration)
        lines.append(f'fragments {s["fragments"]} (orphan robot-seconds '
                     f'{s["orphan_robot_seconds"]:.1f}); longest {longest.duration:.1f} s from '
                     f't = {longest.first_step * t.t_control:.1f} s: '
                     f'{", ".join(longest.members)}')
        for f in sorted(inspection.fragments, key=lambda f: -f.duration)[:limit or 5]:
            lines.append(f'  {f.first_step * t.t_control:8.1f} s  {f.duration:7.1f} s  '
                         f'largest {f.largest}  {", ".join(f.members)}')
    else:
        lines.append('fragments 0: every lit member was joined to the nest at every step')
    if inspection.cuts:
        causes = ', '.join(f'{k} {v}' for k, v in s['cuts'].items() if v)
        lines.append(f'cuts from the nest {len(inspection.cuts)} ({causes}); members cut off '
                     f'{s["members_cut"]}')
    if s.get('longest_stray_run'):
        line = (f'strays (no lit member, nest or prey within d_camera): longest '
                f'{s["longest_stray_run"]:.1f} s')
        if s['strays_final']:
            far = s['strays_final_distance']
            line += (f'; at the end {s["strays_final"]}, {far[0]:.2f}-{far[-1]:.2f} m from the '
                     f'nest, each out of reach for the last {s["strays_final_since"]:.1f} s '
                     f'or more')
        lines.append(line)
    lines.append(f'steps with a branch {100 * s["steps_with_branch"]:.1f} %, with a loop '
                 f'{100 * s["steps_with_loop"]:.1f} %; chains at the end {s["chains_final"]}')
    if with_events:
        lines.append('events:')
        shown = inspection.events if limit is None else inspection.events[:limit]
        for e in shown:
            cond = '' if e.condition is None else f' (condition {e.condition})'
            lines.append(f'  {e.time:8.1f} s  {e.robot:>8}  {e.kind}{cond}  '
                         f'{colours.NAMES.get(e.colour_before, e.colour_before)} -> '
                         f'{colours.NAMES.get(e.colour_after, e.colour_after)}')
        if limit is not None and len(inspection.events) > limit:
            lines.append(f'  ... {len(inspection.events) - limit} more')
        if inspection.cuts:
            lines.append('cuts:')
            shown_cuts = inspection.cuts if limit is None else inspection.cuts[:limit]
            for c in shown_cuts:
                lines.append(f'  {c.step * t.t_control:8.1f} s  {", ".join(c.causes)}: '
                             f'{", ".join(c.members)} cut off')
            if limit is not None and len(inspection.cuts) > limit:
                lines.append(f'  ... {len(inspection.cuts) - limit} more')
    return '\n'.join(lines)


def timeline_from_arrays(steps: Iterable[int], poses, colours_, names=None, states=None,
                         conditions=None, nest=(0.0, 0.0), t_control: float = 0.1,
                         spec: dict | None = None, prey=None) -> Timeline:
    """A Timeline from plain arrays (poses (T, N, 2 or 3)); states/conditions may cover one
    step fewer (the last step was not answered): the state then carries on, as a bag's statuses
    are read (bags.series), and the condition is NONE."""
    steps = np.asarray(list(steps), dtype=np.int64)
    positions = np.asarray(poses, dtype=np.float64)[:, :, :2]
    cols = np.asarray(colours_, dtype=np.uint8)
    t_steps, n = cols.shape
    names = tuple(names) if names is not None else tuple(f'sbot_{i}' for i in range(n))

    def padded(array, fill):
        if array is None:
            return None
        array = np.asarray(array, dtype=np.uint8).reshape(-1, n)
        missing = t_steps - len(array)
        if missing > 0:
            if fill is None and len(array):          # a state carries on
                rows = np.repeat(array[-1:], missing, axis=0)
            else:
                rows = np.full((missing, n), UNKNOWN if fill is None else fill, np.uint8)
            array = np.concatenate([array, rows])
        return array[:t_steps]

    return Timeline(steps, positions, cols, names, tuple(nest), padded(states, None),
                    padded(conditions, Condition.NONE), float(t_control), dict(spec or {}),
                    None if prey is None else (float(prey[0]), float(prey[1])))
