"""What defines one trial: the single specification a YAML file, the CLI or Python gives.

The same TrialSpec drives the headless runner, the ROS-graph runner and the sweeps, and is
stored with every bag so a bag says how it was made.
"""

from collections.abc import Mapping
from dataclasses import asdict, dataclass, fields, is_dataclass, replace
import math
import os
from pathlib import Path

import numpy as np
import yaml

from sbot_core.controller.params import ControllerParams, STRATEGIES
from sbot_core.world.params import CameraNoise, ProximityModel, WorldParams

T_EXP = 1000.0            # [s] duration of one experiment (Table 4.1)
PROBABILITY_GRID = (0.001, 0.002, 0.005, 0.01, 0.02, 0.05, 0.1, 0.2, 0.5, 1.0)  # (4.1.1)
PREY_CHAIN_LENGTHS = (3, 4, 5, 6, 7, 8)  # n of source 5.1.1
PREY_DISTANCES = (1.80, 2.25, 2.70, 3.15, 3.60, 4.05)  # [m] SPEC section 4


class SpecError(ValueError):
    """A trial specification value that cannot be used; the message names the field."""


@dataclass(frozen=True)
class TrialSpec:
    strategy: str = 'moving'
    p_expl_to_chain: float = 0.01     # [1/step]
    p_chain_to_expl: float = 0.01     # [1/step]
    robots: int = 10                  # [1]
    prey_distance: float = 0.0        # [m] nest centre to prey centre; 0: no prey
    duration: float = T_EXP           # [s] simulated time
    seed: int = 0
    camera_range_noise: float = CameraNoise().range_sigma_rel   # [1]
    camera_colour_noise: float = CameraNoise().colour_flip_prob  # [1]
    proximity_noise: float = ProximityModel().noise_sigma       # [1]
    r_init: float = WorldParams().r_init  # [m] robots start within this radius (Table 4.1)
    lockstep: bool = True             # ROS graph only: lock-stepped simulator
    stop_on_success: bool = False     # end the trial at the step the prey is found
    single_process: bool = False      # ROS graph only: all controllers in one process
    record_sensors: bool = False      # ROS graph only: also record camera_scan and proximity
    real_time_factor: float = 1.0     # ROS graph, free-running only

    def __post_init__(self) -> None:
        self.validate()

    # -- validation -------------------------------------------------------------------------

    def validate(self) -> None:
        if self.strategy not in STRATEGIES:
            raise SpecError(f'strategy must be one of {", ".join(STRATEGIES)}, '
                            f'not {self.strategy!r}')
        for name in ('p_expl_to_chain', 'p_chain_to_expl'):
            value = getattr(self, name)
            if not isinstance(value, (int, float)) or not 0.0 <= value <= 1.0:
                raise SpecError(f'{name} must be a probability in [0, 1], not {value!r}')
        if not isinstance(self.robots, int) or isinstance(self.robots, bool) \
                or not 1 <= self.robots <= 500:
            raise SpecError(f'robots must be an integer in 1..500, not {self.robots!r}')
        if not isinstance(self.prey_distance, (int, float)) \
                or not math.isfinite(self.prey_distance) or self.prey_distance < 0.0:
            raise SpecError(f'prey_distance must be >= 0 m (0: no prey), '
                            f'not {self.prey_distance!r}')
        world = WorldParams()
        if not isinstance(self.r_init, (int, float)) or not math.isfinite(self.r_init) \
                or not world.r_nest + world.r_sbot < self.r_init <= 20.0:
            raise SpecError(f'r_init must be in ({world.r_nest + world.r_sbot}, 20] m, '
                            f'not {self.r_init!r}')
        if 0.0 < self.prey_distance < self.r_init + 0.25:
            raise SpecError(f'prey_distance {self.prey_distance} m lies inside the start area '
                            f'(r_init {self.r_init} m); use 0 for no prey or >= '
                            f'{self.r_init + 0.25} m')
        if not isinstance(self.duration, (int, float)) or not math.isfinite(self.duration) \
                or self.duration <= 0.0:
            raise SpecError(f'duration must be > 0 s, not {self.duration!r}')
        if not isinstance(self.seed, int) or isinstance(self.seed, bool) \
                or not 0 <= self.seed < 2**63:
            raise SpecError(f'seed must be an integer in [0, 2^63), not {self.seed!r}')
        for name in ('camera_range_noise', 'camera_colour_noise', 'proximity_noise'):
            value = getattr(self, name)
            if not isinstance(value, (int, float)) or not 0.0 <= value <= 1.0:
                raise SpecError(f'{name} must be in [0, 1], not {value!r}')
        for name in ('lockstep', 'stop_on_success', 'single_process', 'record_sensors'):
            if not isinstance(getattr(self, name), bool):
                raise SpecError(f'{name} must be true or false, not {getattr(self, name)!r}')
        if not isinstance(self.real_time_factor, (int, float)) \
                or not 0.01 <= self.real_time_factor <= 1000.0:
            raise SpecError(f'real_time_factor must be in [0.01, 1000], '
                            f'not {self.real_time_factor!r}')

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

    @classmethod
    def from_dict(cls, data: dict, where: str = 'trial specification') -> 'TrialSpec':
        if not isinstance(data, dict):
            raise SpecError(f'{where}: expected a mapping of fields, got {type(data).__name__}')
        known = {f.name: f for f in fields(cls)}
        unknown = sorted(set(data) - set(known))
        if unknown:
            raise SpecError(f'{where}: unknown field(s) {", ".join(unknown)}; '
                            f'known: {", ".join(known)}')
        values = {}
        for name, value in data.items():
            kind = known[name].type
            if kind in ('float', float) and isinstance(value, int) \
                    and not isinstance(value, bool):
                value = float(value)
            values[name] = value
        try:
            return cls(**values)
        except SpecError as exc:
            raise SpecError(f'{where}: {exc}') from None

    @classmethod
    def from_yaml(cls, path: str | Path) -> 'TrialSpec':
        path = Path(path)
        try:
            data = yaml.safe_load(path.read_text()) or {}
        except (OSError, yaml.YAMLError) as exc:
            raise SpecError(f'{path}: cannot read the trial specification: {exc}') from None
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
