"""The controller's parameters: every value of the source's Table 3.3, in SI units, and the two
probabilities of Chapter 4.

Names follow the source (`d_chain`, `g_ad`, ...). The controller node declares one parameter
per field with the same name; the headless runner and the sweeps build the same dataclass.
"""

from dataclasses import asdict, dataclass, fields, replace

from sbot_core.fields import check_all, FieldError, setting

STRATEGIES = ('static', 'aligning', 'moving')


def _distance(default: float, help: str, high: float = 10.0) -> float:
    # The upper ends are generous, but catch a value given in centimetres where metres are meant.
    return setting(default, help, '[m]', low=0.0, low_open=True, high=high)


def _gain(default: float, help: str) -> float:
    return setting(default, help, low=0.0, high=100.0)


@dataclass(frozen=True)
class ControllerParams:
    """Controller parameters (source Table 3.3, plus the two probabilities of Chapter 4)."""

    strategy: str = setting('moving', 'chain-member strategy (source 3.4.3.2)',
                            choices=STRATEGIES)
    p_expl_to_chain: float = setting(
        0.01, 'probability per control step that an explorer aggregates (condition 1)',
        '[1/step]', low=0.0, high=1.0)
    p_chain_to_expl: float = setting(
        0.01, 'probability per control step that a last member leaves (condition 2)',
        '[1/step]', low=0.0, high=1.0)
    r_sbot: float = _distance(0.059, 's-bot radius (the source says 5.9 cm)', 1.0)
    d_camera: float = _distance(0.50, 'camera sensing range')
    d_chain: float = _distance(0.40, 'desired distance between two neighbouring chain-members')
    d_expl: float = _distance(0.15, 'desired distance between an explorer and its chosen '
                              'chain-member')
    d_lost: float = _distance(0.10, 'desired distance of a lost robot to other detected robots')
    d_merge: float = _distance(0.03, 'gap below which two chain-members of the same colour '
                               'merge', 1.0)
    v_max: float = setting(0.075, 'maximum wheel ground speed', '[m/s]', low=0.0, low_open=True,
                           high=2.0)
    t_control: float = setting(0.1, 'control time step', '[s]', low=0.0, low_open=True,
                               high=10.0)
    g_ad: float = _gain(5.0, 'gain of adjust distance')
    g_mp: float = _gain(1.0, 'gain of move perpendicular for explorers (eq. 3.4)')
    g_mp_moving: float = _gain(0.7, 'gain of move perpendicular of the last member, moving '
                               'strategy (eq. 3.10)')
    g_ac: float = _gain(1.0, 'gain of avoid collisions')
    g_al: float = _gain(1.0, 'gain of align (adjust angle, eq. 3.6)')
    g_merge: float = _gain(1.0, 'gain of the merge behaviour (eq. 3.7)')
    #: Not in the source, which is silent on a member that has lost its predecessor for good:
    #: after this long without a link to it, it leaves the chain (condition 10). Longer than a
    #: passing explorer hides a predecessor (docs/design.md#deviations).
    t_orphan: float = setting(20.0, 'a member without a link to its predecessor this long '
                              'leaves the chain (not in the source)', '[s]', low=0.0,
                              low_open=True, high=3600.0)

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


#: The distances that must stay inside the camera's range, and the reason.
_WITHIN_CAMERA = {'r_sbot': 'a robot must see beyond its own body',
                  'd_chain': 'a member must see its predecessor',
                  'd_expl': 'an explorer must see its chain-member',
                  'd_lost': 'a lost robot must see the robots it follows'}


def validate_controller_params(p: ControllerParams) -> None:
    """Raise ValueError naming the first bad value: its own bounds, then how the distances
    relate (a camera that cannot see what the behaviours steer by is a mistake)."""
    check_all(p)
    for name, reason in _WITHIN_CAMERA.items():
        if getattr(p, name) >= p.d_camera:
            raise FieldError(f'{name} ({getattr(p, name)} m) must be less than d_camera '
                             f'({p.d_camera} m): {reason}')
    if p.d_merge >= p.d_chain:
        raise FieldError(f'd_merge ({p.d_merge} m) must be less than d_chain ({p.d_chain} m)')


def controller_param_names() -> tuple[str, ...]:
    return tuple(f.name for f in fields(ControllerParams))
