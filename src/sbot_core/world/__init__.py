"""The simulated world without ROS: pybullet bodies and contacts, the analytic camera and
proximity sensors (source 3.3.2), and the start placement."""

from sbot_core.world.params import CameraNoise, ProximityModel, WorldParams
from sbot_core.world.world import World

__all__ = ['CameraNoise', 'ProximityModel', 'World', 'WorldParams']
