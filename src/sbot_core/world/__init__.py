"""The simulated world without ROS: pybullet bodies and contacts, the analytic camera and
proximity sensors (source 3.3.2), and the start placement.

`World` is imported on first use: the parameters (world.params) come without pybullet.
"""

from sbot_core.world.params import CameraNoise, ProximityModel, WorldParams

__all__ = ['CameraNoise', 'ProximityModel', 'World', 'WorldParams']


def __getattr__(name: str):
    if name == 'World':
        from sbot_core.world.world import World
        return World
    raise AttributeError(f'module {__name__!r} has no attribute {name!r}')
