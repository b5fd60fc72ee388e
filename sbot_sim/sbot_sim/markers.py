"""What a viewer draws without our package: /sim/markers (the nest, the prey and the robots in
their LED colours, for RViz2 and Foxglove) and /sim/poses (geometry_msgs/PoseArray), both in
the `world` frame.

Every MarkerArray begins with a DELETEALL, so a viewer shows exactly this step's markers (after
a reset to fewer robots the old ones go).
"""

import math

from builtin_interfaces.msg import Duration
from geometry_msgs.msg import Pose, PoseArray
from sbot_core import colours as C
from std_msgs.msg import ColorRGBA
from visualization_msgs.msg import Marker, MarkerArray

RGB = {C.NONE: (0.3, 0.3, 0.3), C.BLUE: (0.1, 0.3, 1.0), C.GREEN: (0.1, 0.8, 0.2),
       C.RED: (0.9, 0.1, 0.1), C.WHITE: (0.95, 0.95, 0.95), C.NEST: (1.0, 0.8, 0.1),
       C.PREY: (0.7, 0.2, 0.8)}
#: The viewers' topics and frame, named once: the sim publishes them, the recorder records them,
#: and the RViz2 config and the Foxglove layout show them (tests/ros_free/test_viewer_configs.py).
MARKERS_TOPIC = '/sim/markers'
POSES_TOPIC = '/sim/poses'
WORLD_FRAME = 'world'


def rgba(colour: int, alpha: float = 1.0) -> ColorRGBA:
    r, g, b = RGB.get(colour, RGB[C.NONE])
    return ColorRGBA(r=r, g=g, b=b, a=alpha)


def _cylinder(mid: int, ns: str, x: float, y: float, radius: float, height: float,
              colour: int, stamp) -> Marker:
    m = Marker(ns=ns, id=mid, type=Marker.CYLINDER, action=Marker.ADD)
    m.header.frame_id = WORLD_FRAME
    m.header.stamp = stamp
    m.pose.position.x, m.pose.position.y, m.pose.position.z = x, y, height / 2.0
    m.pose.orientation.w = 1.0
    m.scale.x = m.scale.y = 2.0 * radius
    m.scale.z = height
    m.color = rgba(colour)
    m.lifetime = Duration(sec=0)
    return m


def world_markers(stamp, poses, colours, nest, prey, r_sbot: float, height: float,
                  r_nest: float, r_prey: float) -> MarkerArray:
    out = MarkerArray()
    clear = Marker(action=Marker.DELETEALL)
    clear.header.frame_id = WORLD_FRAME
    clear.header.stamp = stamp
    out.markers.append(clear)
    out.markers.append(_cylinder(0, 'nest', nest[0], nest[1], r_nest, 0.08, C.NEST, stamp))
    if prey is not None:
        out.markers.append(_cylinder(0, 'prey', prey[0], prey[1], r_prey, 0.08, C.PREY, stamp))
    for i, (pose, colour) in enumerate(zip(poses, colours)):
        out.markers.append(_cylinder(i, 'sbots', pose[0], pose[1], r_sbot, height, int(colour),
                                     stamp))
        heading = Marker(ns='headings', id=i, type=Marker.ARROW, action=Marker.ADD)
        heading.header.frame_id = WORLD_FRAME
        heading.header.stamp = stamp
        heading.pose.position.x, heading.pose.position.y = pose[0], pose[1]
        heading.pose.position.z = height + 0.005
        heading.pose.orientation.z = math.sin(pose[2] / 2.0)
        heading.pose.orientation.w = math.cos(pose[2] / 2.0)
        heading.scale.x, heading.scale.y, heading.scale.z = r_sbot * 1.5, 0.012, 0.012
        heading.color = rgba(C.NONE)
        out.markers.append(heading)
    return out


def world_poses(stamp, poses) -> PoseArray:
    """Every robot's pose in `world` (z at half the body height is left to the viewer)."""
    out = PoseArray()
    out.header.frame_id = WORLD_FRAME
    out.header.stamp = stamp
    for x, y, yaw in poses:
        pose = Pose()
        pose.position.x, pose.position.y = float(x), float(y)
        pose.orientation.z = math.sin(float(yaw) / 2.0)
        pose.orientation.w = math.cos(float(yaw) / 2.0)
        out.poses.append(pose)
    return out
