"""What defines one trial: the single specification a YAML file, the CLI or Python gives.

The same TrialSpec drives the headless runner, the ROS-graph runner and the sweeps, and is
stored with every bag so a bag says how it was made.
"""

from collections.abc import Mapping
from dataclasses import asdict, dataclass, fields, is_dataclass, replace
import os
from pathlib import Path

import numpy as np
import yaml

from sbot_core.controller.params import ControllerParams, STRATEGIES
from sbot_core.fields import check, check_all, field_type, FieldError, info, setting, settings
from sbot_core.world.params import CameraNoise, ProximityModel, WorldParams

T_EXP = 1000.0            # [s] duration of one experiment (Table 4.1)
PROBABILITY_GRID = (0.001, 0.002, 0.005, 0.01, 0.02, 0.05, 0.1, 0.2, 0.5, 1.0)  # (4.1.1)
PREY_CHAIN_LENGTHS = (3, 4, 5, 6, 7, 8)  # n of source 5.1.1
PREY_DISTANCES = (1.80, 2.25, 2.70, 3.15, 3.60, 4.05)  # [m] (docs/design.md#geometry)


class SpecError(FieldError):
    """A trial specification value that cannot be used; the message names the field."""


_WORLD = WorldParams()
_NOISE = CameraNoise()
#: [m] A prey closer to the nest than r_init + this lies inside the start area.
PREY_CLEARANCE = 0.25
#: Robot-steps of one trial at most: a headless trial keeps every step's positions and colours
#: (17 bytes a robot-step), so this bounds it near 1 GiB.
MAX_ROBOT_STEPS = 60_000_000


@dataclass(frozen=True)
class TrialSpec:
    """One trial. Every field's help, unit, bounds, sim parameter and `experiment trial` option
    are given here once (sbot_core.fields); the checks, the CLI, the sim's parameter
    declarations and the launch arguments are made from them."""

    strategy: str = setting('moving', 'chain-member strategy', choices=STRATEGIES,
                            option='strategy')
    p_expl_to_chain: float = setting(0.01, 'P_expl->chain per control step', '[1/step]',
                                     low=0.0, high=1.0, option='p-expl-to-chain')
    p_chain_to_expl: float = setting(0.01, 'P_chain->expl per control step', '[1/step]',
                                     low=0.0, high=1.0, option='p-chain-to-expl')
    robots: int = setting(10, 'number of s-bots', low=1, high=500, sim='robot_count',
                          option='robots')
    prey_distance: float = setting(0.0, 'nest centre to prey centre; <= 0: no prey (chain '
                                   'formation)', '[m]', high=20.0, sim='prey_distance',
                                   option='prey-distance')
    duration: float = setting(T_EXP, 'simulated time of the trial', '[s]', low=0.0,
                              low_open=True, high=100_000.0, option='duration')
    seed: int = setting(0, "the trial's one seed: placement, prey, noise, every controller",
                        low=0, high=2 ** 63 - 1, sim='seed', option='seed')
    camera_range_noise: float = setting(
        _NOISE.range_sigma_rel, 'camera range noise: std as a fraction of the range', '[1]',
        low=0.0, high=1.0, sim='camera_range_noise', option='camera-range-noise')
    camera_colour_noise: float = setting(
        _NOISE.colour_flip_prob, 'camera colour noise: per-bearing probability of a misread '
        'colour', '[1]', low=0.0, high=1.0, sim='camera_colour_noise',
        option='camera-colour-noise')
    proximity_noise: float = setting(
        ProximityModel().noise_sigma, 'proximity noise: std of the additive activation noise',
        '[1]', low=0.0, high=1.0, sim='proximity_noise', option='proximity-noise')
    r_init: float = setting(_WORLD.r_init, 'robots start within this radius of the nest centre '
                            '(Table 4.1)', '[m]', low=_WORLD.r_nest + _WORLD.r_sbot,
                            low_open=True, high=20.0, sim='r_init', option='r-init')
    lockstep: bool = setting(True, 'ROS graph: the sim waits for every command of a step; '
                             'the flag lets it step on its own clock instead', sim='lockstep',
                             option='free-running', flag_value=False)
    stop_on_success: bool = setting(False, 'end the trial at the step the prey is found',
                                    option='stop-on-success')
    single_process: bool = setting(False, 'ROS graph: all controller nodes in one process',
                                   option='single-process')
    record_sensors: bool = setting(False, 'ROS graph: also record every camera_scan and '
                                   'proximity', option='record-sensors')
    real_time_factor: float = setting(1.0, 'free-running: simulated seconds per wall second',
                                      low=0.01, high=1000.0, sim='real_time_factor',
                                      option='real-time-factor')

    def __post_init__(self) -> None:
        self.validate()

    # -- validation -------------------------------------------------------------------------

    def validate(self) -> None:
        """Each field within its bounds, then how they relate; SpecError names the field."""
        try:
            check_all(self)
        except FieldError as exc:
            raise SpecError(str(exc)) from None
        check_world(self.robots, self.prey_distance, self.r_init)
        if self.robots * (self.steps + 1) > MAX_ROBOT_STEPS:
            raise SpecError(f'robots x steps ({self.robots} x {self.steps + 1}) must be at most '
                            f'{MAX_ROBOT_STEPS:,}: shorten duration or use fewer robots')

    def sim_parameters(self) -> dict:
        """The sim node's ROS parameters for this trial, by name."""
        return {meta.sim_parameter: getattr(self, f.name)
                for f, meta in settings(TrialSpec) if meta.sim_parameter}

    # -- derived ----------------------------------------------------------------------------

    @property
    def steps(self) -> int:
        """Control steps of the trial: duration / t_control."""
        return int(round(self.duration / ControllerParams().t_control))

    @property
    def has_prey(self) -> bool:
        return self.prey_distance > 0.0

    def controller_params(self) -> ControllerParams:
        return ControllerParams(strategy=self.strategy, p_expl_to_chain=self.p_expl_to_chain,
                                p_chain_to_expl=self.p_chain_to_expl)

    def world_params(self) -> WorldParams:
        return WorldParams(
            r_init=float(self.r_init),
            camera_noise=CameraNoise(range_sigma_rel=self.camera_range_noise,
                                     colour_flip_prob=self.camera_colour_noise),
            proximity=ProximityModel(noise_sigma=self.proximity_noise))

    # -- (de)serialisation ------------------------------------------------------------------

    def to_dict(self) -> dict:
        return asdict(self)

    def with_(self, **changes) -> 'TrialSpec':
        try:
            return replace(self, **changes)
        except TypeError as exc:
            raise SpecError(str(exc)) from exc

    @staticmethod
    def coerce(name: str, value):
        """A value as a field takes it from YAML: an integer given for a float is a float."""
        if field_type(_FIELDS[name]) is float and isinstance(value, int) \
                and not isinstance(value, bool):
            return float(value)
        return value

    @classmethod
    def from_dict(cls, data: dict, where: str = 'trial specification') -> 'TrialSpec':
        if not isinstance(data, dict):
            raise SpecError(f'{where}: expected a mapping of fields, got {type(data).__name__}')
        known = {f.name: f for f in fields(cls)}
        if not_names := [k for k in data if not isinstance(k, str)]:
            raise SpecError(f'{where}: field names must be text, not {not_names[0]!r}')
        unknown = sorted(set(data) - set(known))
        if unknown:
            raise SpecError(f'{where}: unknown field(s) {", ".join(unknown)}; '
                            f'known: {", ".join(known)}')
        values = {name: cls.coerce(name, value) for name, value in data.items()}
        try:
            return cls(**values)
        except SpecError as exc:
            raise SpecError(f'{where}: {exc}') from None

    @classmethod
    def from_yaml(cls, path: str | Path) -> 'TrialSpec':
        path = Path(path)
        try:
            data = yaml.safe_load(path.read_bytes().decode('utf-8')) or {}
        except OSError as exc:
            raise SpecError(f'{path}: cannot read the trial specification: '
                            f'{exc.strerror or exc}') from None
        except UnicodeDecodeError as exc:
            raise SpecError(f'{path}: not UTF-8 text (byte {exc.start})') from None
        except yaml.YAMLError as exc:
            mark = getattr(exc, 'problem_mark', None)
            where = f':{mark.line + 1}:{mark.column + 1}' if mark is not None else ''
            problem = getattr(exc, 'problem', None) or str(exc).splitlines()[0]
            raise SpecError(f'{path}{where}: not valid YAML: {problem}') from None
        return cls.from_dict(data, where=str(path))


def _plain(value):
    """`value` as plain YAML-safe Python (numpy scalars, tuples, paths, dataclasses)."""
    if is_dataclass(value) and not isinstance(value, type):
        return {f.name: _plain(getattr(value, f.name)) for f in fields(value)}
    if isinstance(value, Mapping):
        return {str(k): _plain(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_plain(v) for v in value]
    if isinstance(value, np.ndarray):
        return _plain(value.tolist())
    if isinstance(value, np.generic):
        return value.item()
    if isinstance(value, os.PathLike):
        return os.fspath(value)
    if value is None or isinstance(value, (bool, int, float, str)):
        return value
    return str(value)


def dump_spec(spec: Mapping | None) -> str:
    return yaml.safe_dump(_plain(dict(spec or {})), sort_keys=False, allow_unicode=True)


def load_spec(text: str | None) -> dict:
    loaded = yaml.safe_load(text) if text else None
    return loaded if isinstance(loaded, dict) else {}


def spec_value(spec: Mapping, name: str):
    """A value from the spec's top level, or from its 'trial', 'controller' or 'world' part."""
    for part in (spec, spec.get('trial'), spec.get('controller'), spec.get('world')):
        if isinstance(part, Mapping) and part.get(name) is not None:
            return part[name]
    return None


def check_world(robots: int, prey_distance: float, r_init: float,
                robots_name: str = 'robots') -> None:
    """A world's robots, prey and start area: each within its TrialSpec bounds, and the prey
    outside the start area. The sim's reset service checks its requests with this too (its
    field is robot_count: `robots_name`)."""
    for name, value in (('robots', robots), ('prey_distance', prey_distance),
                        ('r_init', r_init)):
        f = _FIELDS[name]
        try:
            check(robots_name if name == 'robots' else name, field_type(f), value, info(f))
        except FieldError as exc:
            raise SpecError(str(exc)) from None
    if 0.0 < prey_distance < r_init + PREY_CLEARANCE:
        raise SpecError(f'prey_distance {prey_distance} m lies inside the start area (r_init '
                        f'{r_init} m); use 0 for no prey or >= {r_init + PREY_CLEARANCE} m')


_FIELDS = {f.name: f for f in fields(TrialSpec)}
