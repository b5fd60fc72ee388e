"""The controller's parameters: every value of the source's Table 3.3, in SI units, and the two
probabilities of Chapter 4.

Names follow the source (`d_chain`, `g_ad`, ...). The controller node declares one parameter
per field with the same name; the headless runner and the sweeps build the same dataclass.
"""

from dataclasses import asdict, dataclass, fields, replace
import math

STRATEGIES = ('static', 'aligning', 'moving')


@dataclass(frozen=True)
class ControllerParams:
    """Controller parameters (source Table 3.3, plus the two probabilities of Chapter 4)."""

    strategy: str = 'moving'
    p_expl_to_chain: float = 0.01   # [1/step] condition 1
    p_chain_to_expl: float = 0.01   # [1/step] condition 2
    r_sbot: float = 0.059           # [m] s-bot radius (SPEC 4; the source says 5.9 cm)
    d_camera: float = 0.50          # [m] camera sensing range
    d_chain: float = 0.40           # [m] desired distance between neighbouring chain-members
    d_expl: float = 0.15            # [m] desired distance explorer <-> chosen chain-member
    d_lost: float = 0.10            # [m] desired distance of a lost robot to detected robots
    d_merge: float = 0.03           # [m] gap below which two same-colour members merge
    v_max: float = 0.075            # [m/s] maximum wheel ground speed
    t_control: float = 0.1          # [s] control time step
    g_ad: float = 5.0               # [1] gain, adjust distance
    g_mp: float = 1.0               # [1] gain, move perpendicular (explorers)
    g_mp_moving: float = 0.7        # [1] gain, move perpendicular of the moving last member (3.10)
    g_ac: float = 1.0               # [1] gain, avoid collisions
    g_al: float = 1.0               # [1] gain, align / adjust angle
    g_merge: float = 1.0            # [1] gain, merge
    #: [s] Not in the source, which is silent on a member that has lost its predecessor for
    #: good: after this long without perceiving its predecessor colour it leaves the chain
    #: (condition 10). Longer than a passing explorer hides a predecessor (README, deviations).
    t_orphan: float = 20.0

    def __post_init__(self) -> None:
        validate_controller_params(self)

    def with_(self, **changes) -> 'ControllerParams':
        return replace(self, **changes)

    def as_dict(self) -> dict:
        return asdict(self)

    @property
    def orphan_steps(self) -> int:
        """t_orphan in control steps (at least one)."""
        return max(1, round(self.t_orphan / self.t_control))


#: Names of ControllerParams fields that are distances or times and must be > 0.
POSITIVE_CONTROLLER_FIELDS = ('r_sbot', 'd_camera', 'd_chain', 'd_expl', 'd_lost', 'd_merge',
                              'v_max', 't_control', 't_orphan')
GAIN_FIELDS = ('g_ad', 'g_mp', 'g_mp_moving', 'g_ac', 'g_al', 'g_merge')
PROBABILITY_FIELDS = ('p_expl_to_chain', 'p_chain_to_expl')


def validate_controller_params(p: ControllerParams) -> None:
    """Raise ValueError naming the first bad value."""
    if p.strategy not in STRATEGIES:
        raise ValueError(f'strategy must be one of {STRATEGIES}, not {p.strategy!r}')
    for name in PROBABILITY_FIELDS:
        value = getattr(p, name)
        if not (0.0 <= value <= 1.0):
            raise ValueError(f'{name} must be in [0, 1], not {value}')
    for name in POSITIVE_CONTROLLER_FIELDS:
        value = getattr(p, name)
        if not (math.isfinite(value) and value > 0.0):
            raise ValueError(f'{name} must be a finite value > 0, not {value}')
    for name in GAIN_FIELDS:
        value = getattr(p, name)
        if not (math.isfinite(value) and value >= 0.0):
            raise ValueError(f'{name} must be a finite value >= 0, not {value}')


def controller_param_names() -> tuple[str, ...]:
    return tuple(f.name for f in fields(ControllerParams))
