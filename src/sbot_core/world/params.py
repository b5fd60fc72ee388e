"""The simulated world's parameters: the s-bot body, the nest and prey (source 3.3.2, Table
4.1), the camera's and proximity sensors' models.
"""

from dataclasses import dataclass, field
import math


@dataclass(frozen=True)
class CameraNoise:
    """Noise of the simulated camera (source 3.3.2: 'some noise is added to both the perception
    of the distance and the colour'). Zero everywhere gives the exact geometry."""

    range_sigma_rel: float = 0.02    # [1] Gaussian range noise, std as a fraction of the range
    colour_flip_prob: float = 0.002  # [1] per seen bearing: colour misread as another LED colour


@dataclass(frozen=True)
class ProximityModel:
    """The 16 lateral infra-red sensors (source 3.3.1)."""

    count: int = 16                  # [1] sensors, evenly spaced, sensor 0 straight ahead
    range: float = 0.05              # [m] surface-to-surface gap at which activation reaches 0
    half_aperture: float = math.pi / 16  # [rad] half opening angle of each sensor's cone
    noise_sigma: float = 0.01        # [1] additive Gaussian noise on the activation


@dataclass(frozen=True)
class WorldParams:
    """World and experiment parameters (source Table 4.1, docs/design.md#world)."""

    r_sbot: float = 0.059            # [m]
    sbot_height: float = 0.06        # [m]
    axle_length: float = 0.10        # [m] distance between the two lateral driven wheels
    sbot_mass: float = 0.66          # [kg]
    r_nest: float = 0.12             # [m] (Table 4.1)
    r_prey: float = 0.12             # [m] same as the nest (source 5.1.1)
    r_init: float = 0.50             # [m] robots start within this radius of the nest centre
    d_camera: float = 0.50           # [m]
    camera_bearings: int = 360       # [1]
    v_max: float = 0.075             # [m/s] commands above are clipped
    t_control: float = 0.1           # [s]
    physics_substeps: int = 4        # [1] pybullet steps per control step
    camera_noise: CameraNoise = field(default_factory=CameraNoise)
    proximity: ProximityModel = field(default_factory=ProximityModel)
