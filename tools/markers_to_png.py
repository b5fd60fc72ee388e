#!/usr/bin/env python3
"""Render the simulator's /sim/markers (visualization_msgs/MarkerArray) from above to a PNG.

    source scripts/env.sh
    python tools/markers_to_png.py --out docs/markers.png          # from a running sim
    python tools/markers_to_png.py --out m.png --topic /sim/markers --timeout 30

It draws what the markers say, not what the world is: every CYLINDER marker (nest, prey,
s-bots) as a disc of its own scale and colour, every ARROW marker (the robots' headings) as an
arrow along its orientation, in the markers' frame (x right, y up, metres). It needs no RViz2:
on this machine there is none (docs/design.md#platform). From Python,
`render(marker_array, path)` draws
a MarkerArray already at hand and returns what it drew, per marker namespace.
"""

import argparse
from collections import Counter
import math
import os
from pathlib import Path
import sys
import time

import matplotlib
matplotlib.use('Agg')
import matplotlib.pyplot as plt  # noqa: E402
from matplotlib.patches import Circle, FancyArrow  # noqa: E402

#: Figure background and size. The background is a colour no marker uses (robots are white or
#: in chain colours), so the discs can be found again in the picture.
BACKGROUND = '#c3c8cf'
SIZE_INCHES = 8.0
DPI = 100
CYLINDER = 3   # visualization_msgs/Marker.CYLINDER
ARROW = 0      # visualization_msgs/Marker.ARROW
DELETE, DELETEALL = 2, 3


def _yaw(q) -> float:
    return math.atan2(2.0 * (q.w * q.z + q.x * q.y), 1.0 - 2.0 * (q.y * q.y + q.z * q.z))


def render(markers, path, title: str | None = None, margin: float = 0.25) -> Counter:
    """Draw a MarkerArray seen from above into the PNG `path`; returns the number of markers
    drawn per namespace (e.g. {'sbots': 5, 'headings': 5, 'nest': 1, 'prey': 1})."""
    live = {}
    for m in markers.markers:       # later markers of the same (ns, id) replace earlier ones
        if m.action == DELETEALL:
            live.clear()
        elif m.action == DELETE:
            live.pop((m.ns, m.id), None)
        else:
            live[(m.ns, m.id)] = m
    fig, ax = plt.subplots(figsize=(SIZE_INCHES, SIZE_INCHES), dpi=DPI)
    fig.patch.set_facecolor('white')
    ax.set_facecolor(BACKGROUND)
    drawn = Counter()
    xs, ys = [0.0], [0.0]
    # Cylinders lowest first (nest and prey under robots), arrows on top.
    cylinders = sorted((m for m in live.values() if m.type == CYLINDER),
                       key=lambda m: m.pose.position.z)
    for m in cylinders:
        x, y, r = m.pose.position.x, m.pose.position.y, 0.5 * m.scale.x
        colour = (m.color.r, m.color.g, m.color.b, m.color.a or 1.0)
        ax.add_patch(Circle((x, y), r, facecolor=colour, edgecolor='black', lw=0.8, zorder=2))
        xs += [x - r, x + r]
        ys += [y - r, y + r]
        drawn[m.ns] += 1
    for m in live.values():
        if m.type != ARROW:
            continue
        x, y, yaw, length = m.pose.position.x, m.pose.position.y, _yaw(m.pose.orientation), \
            m.scale.x
        ax.add_patch(FancyArrow(x, y, length * math.cos(yaw), length * math.sin(yaw),
                                width=0.3 * m.scale.y, head_width=m.scale.y * 1.6,
                                head_length=m.scale.y * 1.6, length_includes_head=True,
                                color=(m.color.r, m.color.g, m.color.b), zorder=3))
        drawn[m.ns] += 1
    skipped = len(live) - sum(drawn.values())
    x0, x1, y0, y1 = min(xs) - margin, max(xs) + margin, min(ys) - margin, max(ys) + margin
    half = 0.5 * max(x1 - x0, y1 - y0)
    cx, cy = 0.5 * (x0 + x1), 0.5 * (y0 + y1)
    ax.set_xlim(cx - half, cx + half)
    ax.set_ylim(cy - half, cy + half)
    ax.set_aspect('equal')
    ax.set_xlabel('x [m]')
    ax.set_ylabel('y [m]')
    frame = markers.markers[0].header.frame_id if markers.markers else '?'
    stamp = markers.markers[0].header.stamp if markers.markers else None
    t = f', t = {stamp.sec + stamp.nanosec * 1e-9:.1f} s' if stamp is not None else ''
    summary = ', '.join(f'{n} {ns}' for ns, n in sorted(drawn.items()))
    if skipped:
        summary += f', {skipped} not drawn'
    ax.set_title(title or f'/sim/markers from above (frame {frame}{t})\n{summary}', fontsize=10)
    ax.grid(True, lw=0.3, color='white', alpha=0.6, zorder=0)
    fig.tight_layout()
    Path(path).parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=DPI)
    plt.close(fig)
    return drawn


def grab(topic: str = '/sim/markers', timeout: float = 30.0, min_markers: int = 1):
    """The first MarkerArray on `topic` with at least `min_markers` markers (own rclpy
    context, in the environment's ROS domain)."""
    import rclpy
    from rclpy.executors import SingleThreadedExecutor
    from visualization_msgs.msg import MarkerArray

    os.environ.setdefault('ROS_AUTOMATIC_DISCOVERY_RANGE', 'LOCALHOST')
    ctx = rclpy.Context()
    rclpy.init(context=ctx)
    got = []
    try:
        node = rclpy.create_node('markers_to_png', context=ctx)
        executor = SingleThreadedExecutor(context=ctx)
        executor.add_node(node)
        node.create_subscription(
            MarkerArray, topic,
            lambda m: got.append(m) if len(m.markers) >= min_markers else None, 10)
        deadline = time.monotonic() + timeout
        while not got and time.monotonic() < deadline:
            executor.spin_once(timeout_sec=0.1)
        executor.shutdown()
        node.destroy_node()
    finally:
        ctx.try_shutdown()
    if not got:
        raise TimeoutError(f'no MarkerArray on {topic} within {timeout} s '
                           f'(ROS_DOMAIN_ID={os.environ.get("ROS_DOMAIN_ID", "0")})')
    return got[0]


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('--out', required=True, help='PNG file to write')
    parser.add_argument('--topic', default='/sim/markers')
    parser.add_argument('--timeout', type=float, default=30.0, help='wait this long [s]')
    parser.add_argument('--title', help='figure title (default: frame, time, counts)')
    opts = parser.parse_args(argv)
    try:
        markers = grab(opts.topic, opts.timeout)
    except TimeoutError as exc:
        print(f'markers_to_png: {exc}', file=sys.stderr)
        return 1
    drawn = render(markers, opts.out, opts.title)
    print(f'{opts.out}: ' + ', '.join(f'{n} {ns}' for ns, n in sorted(drawn.items())))
    return 0


if __name__ == '__main__':
    sys.exit(main())
