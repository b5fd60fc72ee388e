"""/sim/markers looked at as a picture: a running sim's MarkerArray rendered from
above by tools/markers_to_png.py shows the nest, the prey and every robot in its LED colour."""

from collections import deque
import subprocess
import sys

import matplotlib.colors
import numpy as np
import pytest

from helpers.ros_required import import_rclpy
rclpy = import_rclpy()
from rclpy.executors import SingleThreadedExecutor  # noqa: E402
from rclpy.qos import QoSProfile, ReliabilityPolicy  # noqa: E402
from swarm_interfaces.msg import LedColour  # noqa: E402
from visualization_msgs.msg import Marker, MarkerArray  # noqa: E402

from helpers.ros_process import executable, REPO, start, stop, wait_for  # noqa: E402

sys.path.insert(0, str(REPO / 'tools'))
import markers_to_png  # noqa: E402

pytestmark = pytest.mark.ros

ROBOTS = 5
RELIABLE = QoSProfile(depth=10, reliability=ReliabilityPolicy.RELIABLE)
#: LEDs the test lights before taking the picture: robot -> colour.
LEDS = {0: LedColour.BLUE, 1: LedColour.GREEN, 2: LedColour.RED}


def blobs(png, rgb, tol: int = 3, min_px: int = 30) -> list:
    """Pixel counts of the connected regions (4-neighbourhood) of colour `rgb` (0-1 floats)
    in a PNG, ignoring specks of anti-aliasing smaller than min_px."""
    from PIL import Image
    img = np.asarray(Image.open(png).convert('RGB')).astype(int)
    # Only inside the axes (the background's bounding box): anti-aliased tick labels outside
    # it have grey pixels of every shade.
    bg = np.asarray(matplotlib.colors.to_rgb(markers_to_png.BACKGROUND)) * 255
    ys, xs = np.nonzero((np.abs(img - np.round(bg)) <= 1).all(axis=2))
    img = img[ys.min():ys.max() + 1, xs.min():xs.max() + 1]
    target = np.round(np.asarray(rgb) * 255).astype(int)
    mask = (np.abs(img - target) <= tol).all(axis=2)
    seen = np.zeros_like(mask)
    h, w = mask.shape
    sizes = []
    for y, x in zip(*np.nonzero(mask)):
        if seen[y, x]:
            continue
        seen[y, x] = True
        queue, size = deque([(y, x)]), 0
        while queue:
            cy, cx = queue.popleft()
            size += 1
            for ny, nx in ((cy + 1, cx), (cy - 1, cx), (cy, cx + 1), (cy, cx - 1)):
                if 0 <= ny < h and 0 <= nx < w and mask[ny, nx] and not seen[ny, nx]:
                    seen[ny, nx] = True
                    queue.append((ny, nx))
        if size >= min_px:
            sizes.append(size)
    return sizes


def test_markers_render_to_a_picture_of_the_world(ros_domain, tmp_path):
    log = tmp_path / 'sim.log'
    # Seed 3: five robots at least 0.18 m apart, so no two discs touch in the picture.
    sim = start([executable('sbot_sim', 'sim'), '--ros-args', '-p', f'robot_count:={ROBOTS}',
                 '-p', 'seed:=3', '-p', 'prey_distance:=1.8', '-p', 'lockstep:=false',
                 '-p', 'command_timeout:=100.0', '-p', 'markers_every:=1'], log_path=log)
    ctx = rclpy.Context()
    rclpy.init(context=ctx)
    node = rclpy.create_node('markers_probe', context=ctx)
    executor = SingleThreadedExecutor(context=ctx)
    executor.add_node(node)
    got = []
    try:
        node.create_subscription(MarkerArray, '/sim/markers', got.append, 10)
        leds = {i: node.create_publisher(LedColour, f'/sbot_{i}/led', RELIABLE) for i in LEDS}

        def spin(t):
            executor.spin_once(timeout_sec=t)
        assert wait_for(lambda: got and all(p.get_subscription_count() for p in leds.values()),
                        30, spin), log.read_text()
        for i, colour in LEDS.items():
            leds[i].publish(LedColour(step=0, colour=colour))

        def lit(m: MarkerArray) -> bool:
            robots = {k.id: k for k in m.markers if k.ns == 'sbots'}
            return all(i in robots and robots[i].color.b != robots[i].color.r for i in LEDS)
        mark = len(got)
        assert wait_for(lambda: any(lit(m) for m in got[mark:]), 20, spin), 'LEDs not shown'
        markers = next(m for m in got[mark:] if lit(m))

        png = tmp_path / 'markers.png'
        drawn = markers_to_png.render(markers, png)
        assert png.is_file() and png.stat().st_size > 10_000
        assert drawn == {'sbots': ROBOTS, 'headings': ROBOTS, 'nest': 1, 'prey': 1}, drawn
        robots = sorted((m for m in markers.markers if m.ns == 'sbots'), key=lambda m: m.id)
        assert [m.type for m in robots] == [Marker.CYLINDER] * ROBOTS
        assert all(m.scale.x == pytest.approx(2 * 0.059) for m in robots)
        # In the picture: one disc per robot, in the colour its marker carries (three lit, two
        # white explorers), one nest and one prey disc.
        colours = {}
        for m in markers.markers:
            if m.type == Marker.CYLINDER:
                key = (round(m.color.r, 3), round(m.color.g, 3), round(m.color.b, 3))
                colours[key] = colours.get(key, 0) + 1
        assert sorted(colours.values()) == [1, 1, 1, 1, 1, 2], colours
        total = 0
        for rgb, expected in colours.items():
            sizes = blobs(png, rgb)
            assert len(sizes) == expected, (rgb, sizes)
            total += len(sizes)
        assert total == ROBOTS + 2
        # Robots (r 0.059 m) are drawn smaller than the nest (0.12 m): area ratio ~ 4.
        white = blobs(png, (robots[4].color.r, robots[4].color.g, robots[4].color.b))
        nest = next(m for m in markers.markers if m.ns == 'nest')
        nest_px = blobs(png, (nest.color.r, nest.color.g, nest.color.b))
        assert 2.5 < nest_px[0] / np.mean(white) < 6.0, (nest_px, white)

        # The command-line tool grabs a MarkerArray from the running sim by itself.
        cli_png = tmp_path / 'cli.png'
        out = subprocess.run([sys.executable, REPO / 'tools' / 'markers_to_png.py', '--out',
                              cli_png, '--timeout', '30'], capture_output=True, text=True,
                             timeout=60)
        assert out.returncode == 0, out.stderr
        assert cli_png.is_file() and f'{ROBOTS} sbots' in out.stdout, out.stdout
    finally:
        code = stop(sim)
        executor.shutdown()
        node.destroy_node()
        ctx.try_shutdown()
        assert code == 0, log.read_text()
