"""Scoring a trial from its bag's /sim/swarm_state (scoring.py's rules on a bags.SwarmSeries)."""

import math

from sbot_core.bags.series import read_swarm_states, SwarmSeries
from sbot_core.experiments.scoring import ScoringParams, score_trial, TrialScore
from sbot_core.experiments.trial_spec import spec_value


def score_series(series: SwarmSeries, params: ScoringParams | None = None,
                 t_exp: float | None = None, seed: int | None = None,
                 strategy: str | None = None) -> TrialScore:
    """Score a read series. Unset arguments come from the stored spec: scoring geometry and
    t_control, `duration` or `t_exp` [s], `seed`, `strategy`; t_exp falls back to the time of
    the last recorded step."""
    spec = series.spec
    if params is None:
        params = ScoringParams.from_mapping(spec)
    if t_exp is None:
        for name in ('duration', 't_exp'):
            value = spec_value(spec, name)
            if isinstance(value, (int, float)) and not isinstance(value, bool) \
                    and math.isfinite(value) and value > 0:
                t_exp = float(value)
                break
    seed = spec_value(spec, 'seed') if seed is None else seed
    strategy = spec_value(spec, 'strategy') if strategy is None else strategy
    prey = series.prey if series.trial_has_prey else None
    return score_trial(series.steps, series.positions, series.colours, series.nest, prey,
                       series.has_prey, params, t_exp,
                       None if seed is None else int(seed),
                       None if strategy is None else str(strategy))


def score_bag(bag_path, params: ScoringParams | None = None, t_exp: float | None = None,
              seed: int | None = None, strategy: str | None = None) -> TrialScore:
    """Read a bag's /sim/swarm_state and score the trial (docs/design.md#scoring)."""
    return score_series(read_swarm_states(bag_path), params, t_exp, seed, strategy)


def recorded_steps(series: SwarmSeries) -> tuple[bool, int, int | None]:
    """(complete, last step, planned last step): a bag is partial when its trial stopped (was
    killed, say) before the step its specification plans and not because it stopped at
    success. The planned step is None when the bag does not say how long the trial was."""
    last = int(series.steps[-1]) if len(series) else -1
    spec = series.spec
    duration = spec_value(spec, 'duration')
    if not isinstance(duration, (int, float)) or isinstance(duration, bool) \
            or not math.isfinite(duration) or duration <= 0:
        return True, last, None
    planned = int(round(duration / ScoringParams.from_mapping(spec).t_control))
    if last >= planned:
        return True, last, planned
    stopped_at_success = bool(spec_value(spec, 'stop_on_success')) and series.trial_has_prey \
        and score_series(series).success
    return stopped_at_success, last, planned
