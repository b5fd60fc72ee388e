"""Trial scoring from the simulator's ground truth (docs/design.md#scoring), without ROS.

The chain graph of one step has the nest and every robot showing BLUE, GREEN or RED as nodes.
An edge X -> Y exists when Y's colour is the successor of X's (NEST -> BLUE -> GREEN -> RED ->
BLUE ...) and the distance from Y's centre to X's surface (centre distance minus X's radius) is
at most `d_camera`: Y could see X with its camera. A robot belongs to a chain when a path of such
edges leads to it from the nest.

Per step:
- `chains`: the number of BLUE robots joined directly to the nest,
- `max_distance` [m]: the largest centre-to-centre nest distance of a robot that belongs to a
  chain (0 when none does),
- `prey_reached`: a robot that belongs to a chain has the prey's surface within `d_camera` of its
  centre. Only robots count here: the nest is a graph node but not a robot that can see the prey.

Time convention: the simulator publishes SwarmState with `step = k` for the world *after* k
control steps (k = 0 is the initial placement), so the state of step k is the state at simulated
time t = k * t_control, and its score is the score at that time. A goal-search trial's
`completion_time` is therefore the t of the first step whose state has the prey reached.

All steps of a trial are scored in one vectorised pass (the graph search runs on all steps at
once), so scoring a 10,000-step bag costs milliseconds. The live `ScoreAccumulator` calls the same
kernel one step at a time, so live and batch scores are bit-identical.
"""

from collections.abc import Mapping
from dataclasses import dataclass, field
import math

import numpy as np

from sbot_core import colours

#: Node index used for the nest in `StepScore.edges`; robots keep their input index 0..N-1.
NEST_NODE = -1

#: Steps scored per block in the batch kernel, at most; bounds the (T, M, M) work arrays' memory.
_BLOCK_STEPS = 4096
#: Node pairs (steps x M x M) per block, at most: the (T, M, M, 2) float64 offsets then take
#: 8 MiB, whatever the robot count (4096 steps of 11 nodes fit; 100 robots get 51 steps).
_BLOCK_PAIRS = 2 ** 19

# successor lookup over all uint8 codes; 0 (NONE) for colours that are not chain-members.
_SUCCESSOR_TABLE = np.zeros(256, dtype=np.uint8)
for _c in colours.MEMBER_COLOURS:
    _SUCCESSOR_TABLE[_c] = colours.successor(_c)
_MEMBER_TABLE = np.zeros(256, dtype=bool)
_MEMBER_TABLE[list(colours.MEMBER_COLOURS)] = True


@dataclass(frozen=True)
class ScoringParams:
    """Geometry and timing the score depends on (docs/design.md#scoring), SI units."""

    r_nest: float = 0.12     # [m] nest radius
    r_prey: float = 0.12     # [m] prey radius
    r_sbot: float = 0.059    # [m] s-bot radius
    d_camera: float = 0.50   # [m] camera sensing range
    t_control: float = 0.1   # [s] control step: step k is at t = k * t_control

    def __post_init__(self) -> None:
        for name in ('r_nest', 'r_prey', 'r_sbot', 'd_camera', 't_control'):
            value = getattr(self, name)
            if not (math.isfinite(value) and value > 0.0):
                raise ValueError(f'{name} must be a finite value > 0, not {value}')

    @classmethod
    def from_mapping(cls, values: Mapping | None) -> 'ScoringParams':
        """Take the fields present in a trial specification (top level, or its 'world' or
        'controller' sub-dict), so a bag recorded with other geometry is scored with it."""
        if not values:
            return cls()
        found = {}
        for source in (values.get('controller'), values.get('world'), values):
            if isinstance(source, Mapping):
                for name in cls.__dataclass_fields__:
                    if isinstance(source.get(name), (int, float)) \
                            and not isinstance(source.get(name), bool):
                        found[name] = float(source[name])
        return cls(**found)


@dataclass(frozen=True)
class StepScore:
    """The score of one step, plus the chain graph for drawing."""

    chains: int                 # [1] BLUE robots joined directly to the nest
    max_distance: float         # [m] largest nest distance of a robot in a chain; 0 if none
    prey_reached: bool          # a robot in a chain has the prey's surface within d_camera
    #: chain-graph edges (from, to); robots by input index, the nest as NEST_NODE (-1)
    edges: list[tuple[int, int]] = field(default_factory=list)
    #: (N,) bool: robot belongs to a chain (a path from the nest reaches it)
    in_chain: np.ndarray = field(default_factory=lambda: np.zeros(0, dtype=bool))


@dataclass(frozen=True)
class SeriesScore:
    """Per-step scores of a whole series, as arrays of length T."""

    chains: np.ndarray          # int64 (T,)
    max_distance: np.ndarray    # float64 (T,) [m]
    prey_reached: np.ndarray    # bool (T,)
    in_chain: np.ndarray        # bool (T, N)


@dataclass(eq=False)
class TrialScore:
    """A trial's result (docs/design.md#scoring) and the time series behind it."""

    success: bool               # goal search: the prey was reached; always False without prey
    completion_time: float      # [s] first step with the prey reached, else t_exp
    chains: int                 # [1] at the trial's last step
    max_distance: float         # [m] at the trial's last step
    seed: int | None = None
    strategy: str | None = None
    has_prey: bool = False
    robots: int = 0             # [1]
    t_exp: float = 0.0          # [s] trial duration used for an unsuccessful completion_time
    time: np.ndarray = field(default_factory=lambda: np.zeros(0))  # [s] (T,) k * t_control
    chains_series: np.ndarray = field(default_factory=lambda: np.zeros(0, dtype=np.int64))
    max_distance_series: np.ndarray = field(default_factory=lambda: np.zeros(0))  # [m] (T,)
    prey_reached_series: np.ndarray = field(default_factory=lambda: np.zeros(0, dtype=bool))

    def to_json_dict(self) -> dict:
        """The one-object-per-trial JSON of `experiment trial|score --json`
        (docs/design.md#json-output);
        scalars only, so it stays one short line per trial."""
        return {
            'success': bool(self.success),
            'completion_time': float(self.completion_time),
            'chains': int(self.chains),
            'max_distance': float(self.max_distance),
            'seed': None if self.seed is None else int(self.seed),
            'strategy': self.strategy,
            'has_prey': bool(self.has_prey),
            'robots': int(self.robots),
            't_exp': float(self.t_exp),
            'steps': int(len(self.time)),
        }

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, TrialScore):
            return NotImplemented
        scalars = ('success', 'completion_time', 'chains', 'max_distance', 'seed', 'strategy',
                   'has_prey', 'robots', 't_exp')
        arrays = ('time', 'chains_series', 'max_distance_series', 'prey_reached_series')
        return all(getattr(self, n) == getattr(other, n) for n in scalars) and all(
            np.array_equal(getattr(self, n), getattr(other, n)) for n in arrays)


def chain_graph(positions: np.ndarray, robot_colours: np.ndarray, nest: np.ndarray,
                params: ScoringParams) -> np.ndarray:
    """Adjacency (T, M, M) of the chain graph: [t, x, y] is the edge from node x to node y at
    step t; node 0 = nest, node 1 + i = robot i."""
    t_steps, n_robots = robot_colours.shape
    centres = np.empty((t_steps, n_robots + 1, 2))
    centres[:, 0] = nest
    centres[:, 1:] = positions
    node_colours = np.empty((t_steps, n_robots + 1), dtype=np.uint8)
    node_colours[:, 0] = colours.NEST
    node_colours[:, 1:] = robot_colours
    member = _MEMBER_TABLE[node_colours]
    # colour condition: colour(Y) == successor(colour(X)), both chain-members
    adjacency = _SUCCESSOR_TABLE[node_colours][:, :, None] == node_colours[:, None, :]
    adjacency &= member[:, :, None] & member[:, None, :]
    # distance condition: |c_Y - c_X| - r_X <= d_camera (Y's camera sees X's surface)
    delta = centres[:, None, :, :] - centres[:, :, None, :]
    centre_distance = np.sqrt(delta[..., 0] * delta[..., 0] + delta[..., 1] * delta[..., 1])
    radius = np.full(n_robots + 1, params.r_sbot)
    radius[0] = params.r_nest
    adjacency &= centre_distance - radius[None, :, None] <= params.d_camera
    return adjacency


def _reachable(adjacency: np.ndarray) -> np.ndarray:
    """(T, M) bool: node reachable from node 0 (the nest); breadth-first on all steps at once."""
    reach = np.zeros(adjacency.shape[:2], dtype=bool)
    reach[:, 0] = True
    for _ in range(adjacency.shape[1]):
        grown = reach | (reach[:, :, None] & adjacency).any(axis=1)
        if np.array_equal(grown, reach):
            break
        reach = grown
    return reach


def _broadcast_point(point, t_steps: int, name: str) -> np.ndarray:
    array = np.asarray(point, dtype=np.float64)
    if array.shape == (2,) or array.shape == (3,):
        array = np.broadcast_to(array[:2], (t_steps, 2))
    elif array.ndim == 2 and array.shape[0] == t_steps and array.shape[1] in (2, 3):
        array = array[:, :2]
    else:
        raise ValueError(f'{name} must have shape (2,) or (T, 2), not {array.shape}')
    return array


def _score_block(positions: np.ndarray, robot_colours: np.ndarray, nest: np.ndarray,
                 prey: np.ndarray, prey_valid: np.ndarray, params: ScoringParams):
    """The kernel: adjacency, chains, max_distance, prey_reached and in_chain of T steps."""
    adjacency = chain_graph(positions, robot_colours, nest, params)
    in_chain = _reachable(adjacency)[:, 1:]
    chains = adjacency[:, 0, 1:].sum(axis=1)
    to_nest = positions - nest[:, None, :]
    nest_distance = np.sqrt(to_nest[..., 0] * to_nest[..., 0] + to_nest[..., 1] * to_nest[..., 1])
    max_distance = np.where(in_chain, nest_distance, 0.0).max(axis=1, initial=0.0)
    to_prey = positions - prey[:, None, :]
    prey_gap = np.sqrt(to_prey[..., 0] * to_prey[..., 0]
                       + to_prey[..., 1] * to_prey[..., 1]) - params.r_prey
    prey_reached = (in_chain & (prey_gap <= params.d_camera)).any(axis=1) & prey_valid
    return adjacency, chains, max_distance, prey_reached, in_chain


def _prepare(positions, robot_colours, nest, prey, has_prey
             ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Validate shapes and broadcast nest and prey to (T, 2)."""
    positions = np.asarray(positions, dtype=np.float64)
    robot_colours = np.asarray(robot_colours, dtype=np.uint8)
    if positions.ndim != 3 or positions.shape[2] < 2:
        raise ValueError(f'positions must have shape (T, N, 2), not {positions.shape}')
    positions = positions[:, :, :2]
    t_steps, n_robots = positions.shape[:2]
    if robot_colours.shape != (t_steps, n_robots):
        raise ValueError(f'colours must have shape {(t_steps, n_robots)}, '
                         f'not {robot_colours.shape}')
    nest = _broadcast_point(nest, t_steps, 'nest')
    if prey is None:
        prey_valid = np.zeros(t_steps, dtype=bool)
        prey = np.zeros((t_steps, 2))
    else:
        prey = _broadcast_point(prey, t_steps, 'prey')
        prey_valid = np.ones(t_steps, dtype=bool) if has_prey is None \
            else np.broadcast_to(np.asarray(has_prey, dtype=bool), (t_steps,))
    return positions, robot_colours, nest, prey, prey_valid


def score_steps(positions, robot_colours, nest=(0.0, 0.0), prey=None, has_prey=None,
                params: ScoringParams = ScoringParams()) -> SeriesScore:
    """Score T steps at once.

    positions: (T, N, 2) [m]; robot_colours: (T, N) LedColour codes; nest: (2,) or (T, 2) [m];
    prey: None (no prey), (2,) or (T, 2) [m]; has_prey: None (= prey is not None) or (T,) bool,
    for bags whose SwarmState says per step whether the prey position means anything.
    """
    positions, robot_colours, nest, prey, prey_valid = _prepare(
        positions, robot_colours, nest, prey, has_prey)
    t_steps, n_robots = robot_colours.shape
    chains = np.zeros(t_steps, dtype=np.int64)
    max_distance = np.zeros(t_steps)
    prey_reached = np.zeros(t_steps, dtype=bool)
    in_chain = np.zeros((t_steps, n_robots), dtype=bool)
    # Steps are scored independently, so the block length never changes a result.
    block_steps = max(1, min(_BLOCK_STEPS, _BLOCK_PAIRS // (n_robots + 1) ** 2))
    for start in range(0, t_steps, block_steps):
        block = slice(start, min(start + block_steps, t_steps))
        _, chains[block], max_distance[block], prey_reached[block], in_chain[block] = \
            _score_block(positions[block], robot_colours[block], nest[block], prey[block],
                         prey_valid[block], params)
    return SeriesScore(chains, max_distance, prey_reached, in_chain)


def score_step(positions, robot_colours, nest=(0.0, 0.0), prey=None,
               params: ScoringParams = ScoringParams()) -> StepScore:
    """Score one step: positions (N, 2) [m], colours (N,) LedColour codes, prey None or (2,)."""
    positions = np.asarray(positions, dtype=np.float64)
    if positions.size == 0:
        positions = positions.reshape(0, 2)
    robot_colours = np.asarray(robot_colours, dtype=np.uint8).reshape(-1)
    adjacency, chains, max_distance, prey_reached, in_chain = _score_block(
        *_prepare(positions[None], robot_colours[None], nest, prey, None), params)
    edges = [(int(a) - 1, int(b) - 1) for a, b in np.argwhere(adjacency[0])]
    return StepScore(int(chains[0]), float(max_distance[0]), bool(prey_reached[0]), edges,
                     in_chain[0])


def prey_in_reach(positions, robot_colours, prey, params: ScoringParams = ScoringParams()) -> bool:
    """A necessary condition of one step's `prey_reached`: some robot showing a chain colour has
    the prey's surface within d_camera (the kernel's own expression). When it is False the
    step's prey_reached is False; when it is True, score_step decides. It lets a live loop skip
    the chain-graph search on the steps where the prey cannot have been reached."""
    if prey is None:
        return False
    positions = np.asarray(positions, dtype=np.float64).reshape(-1, 2)
    to_prey = positions - np.asarray(prey, dtype=np.float64)[:2]
    prey_gap = np.sqrt(to_prey[:, 0] * to_prey[:, 0] + to_prey[:, 1] * to_prey[:, 1]) \
        - params.r_prey
    member = _MEMBER_TABLE[np.asarray(robot_colours, dtype=np.uint8).reshape(-1)]
    return bool((member & (prey_gap <= params.d_camera)).any())


def trial_score(steps, series: SeriesScore, has_prey: bool,
                params: ScoringParams = ScoringParams(), t_exp: float | None = None,
                seed: int | None = None, strategy: str | None = None) -> TrialScore:
    """Turn per-step scores into a trial result.

    steps: (T,) control step indices (time = step * t_control). t_exp [s] is the completion time
    of a trial that never reaches the prey; None means the time of the last step (right for a
    complete recording; pass the intended duration when the recording may be cut short).
    """
    steps = np.asarray(steps, dtype=np.int64)
    time = steps * params.t_control
    if t_exp is None:
        t_exp = float(time[-1]) if len(time) else 0.0
    reached = series.prey_reached if has_prey else np.zeros(len(steps), dtype=bool)
    hits = np.flatnonzero(reached)
    success = bool(has_prey and len(hits))
    completion_time = float(time[hits[0]]) if success else float(t_exp)
    last = len(steps) - 1
    return TrialScore(
        success=success,
        completion_time=completion_time,
        chains=int(series.chains[last]) if len(steps) else 0,
        max_distance=float(series.max_distance[last]) if len(steps) else 0.0,
        seed=seed, strategy=strategy, has_prey=bool(has_prey),
        robots=int(series.in_chain.shape[1]) if series.in_chain.ndim == 2 else 0,
        t_exp=float(t_exp), time=time, chains_series=np.asarray(series.chains),
        max_distance_series=np.asarray(series.max_distance),
        prey_reached_series=np.asarray(reached))


def score_trial(steps, positions, robot_colours, nest=(0.0, 0.0), prey=None, has_prey=None,
                params: ScoringParams = ScoringParams(), t_exp: float | None = None,
                seed: int | None = None, strategy: str | None = None) -> TrialScore:
    """Score a whole recorded series (see `score_steps` for the array shapes)."""
    series = score_steps(positions, robot_colours, nest, prey, has_prey, params)
    trial_has_prey = prey is not None and (has_prey is None or bool(np.any(has_prey)))
    return trial_score(steps, series, trial_has_prey, params, t_exp, seed, strategy)


class ScoreAccumulator:
    """Scores steps one at a time as they arrive (live scoring from the ROS graph).

    `result()` gives exactly the TrialScore that `score_trial` gives for the same steps, because
    every step goes through the same kernel.
    """

    def __init__(self, params: ScoringParams = ScoringParams(), seed: int | None = None,
                 strategy: str | None = None) -> None:
        self.params = params
        self.seed = seed
        self.strategy = strategy
        self._steps: list[int] = []
        self._chains: list[int] = []
        self._max_distance: list[float] = []
        self._prey_reached: list[bool] = []
        self._in_chain: list[np.ndarray] = []
        self._has_prey = False
        self._robots = 0

    def __len__(self) -> int:
        return len(self._steps)

    def add(self, step: int, positions, robot_colours, nest=(0.0, 0.0), prey=None) -> StepScore:
        """Score the state after `step` control steps; prey None when the trial has none."""
        score = score_step(positions, robot_colours, nest, prey, self.params)
        self._steps.append(int(step))
        self._chains.append(score.chains)
        self._max_distance.append(score.max_distance)
        self._prey_reached.append(score.prey_reached)
        self._in_chain.append(score.in_chain)
        self._has_prey |= prey is not None
        self._robots = len(score.in_chain)
        return score

    @property
    def first_success_step(self) -> int | None:
        """Step at which the prey was first reached, or None (lets a trial stop early)."""
        for step, reached in zip(self._steps, self._prey_reached):
            if reached:
                return step
        return None

    def result(self, t_exp: float | None = None) -> TrialScore:
        in_chain = np.array(self._in_chain, dtype=bool).reshape(len(self._steps), self._robots)
        series = SeriesScore(np.array(self._chains, dtype=np.int64),
                             np.array(self._max_distance, dtype=np.float64),
                             np.array(self._prey_reached, dtype=bool), in_chain)
        return trial_score(self._steps, series, self._has_prey, self.params, t_exp, self.seed,
                           self.strategy)
