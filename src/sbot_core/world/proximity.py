"""The 16 lateral infra-red proximity sensors of every robot at once, computed analytically.

The source samples Khepera readings (3.3.1); no such table exists for the s-bot, so the model is
geometric and documented here (ProximityModel holds its parameters):

- sensor j points at angle 2 pi j / 16 from the heading (sensor 0 straight ahead) and looks along
  the rays leaving the robot's perimeter radially within +- half_aperture of that direction;
- its gap is the shortest distance along those rays from the robot's surface to another body's
  surface (robots, nest, prey; never the robot itself; a nearer body hides one behind it);
- activation A = max(0, 1 - gap / range) ** 2: 0 at and beyond a gap of `range` (0.05 m), rising
  smoothly (zero slope at the far end, like a real IR sensor's fading reflection) to 1 when the
  surfaces touch (gap <= 0);
- noise: A + noise_sigma * z (z standard normal, one draw per sensor of every robot, row-major,
  always, so the number of draws never depends on the scene), clipped to [0, 1]; noise_sigma = 0
  draws nothing and gives the exact curve.

Two ways to evaluate it: `sense_all` intersects each cone with the bodies exactly (the reference);
`sense_from_ranges` takes the rays of the exact camera scan that fall in each cone (the fast path
the World uses: a ray's camera range minus r_sbot is that ray's gap, so the cone's gap is the
smallest of them). They agree up to the 1 degree sampling of the cone (a few 0.1 mm of gap).
"""

from functools import lru_cache
import math

import numpy as np

from sbot_core.world.params import ProximityModel


@lru_cache(maxsize=8)
def sensor_angles(count: int = 16) -> np.ndarray:
    """Sensor directions [rad] relative to the heading, float32 as in the Proximity message."""
    angles = (np.arange(count) * (2.0 * math.pi / count)).astype(np.float32)
    angles.flags.writeable = False
    return angles


def activation(gap: np.ndarray | float, sensing_range: float) -> np.ndarray:
    """Noise-free response curve: 1 when touching (gap <= 0 m), 0 from gap >= range on."""
    a = np.maximum(1.0 - np.asarray(gap, dtype=np.float64) * (1.0 / sensing_range), 0.0)
    return np.minimum(a * a, 1.0)


def add_noise(activations: np.ndarray, model: ProximityModel,
              rng: np.random.Generator | None) -> np.ndarray:
    """Activations float32 (N, count) with the additive noise of the model, clipped to [0, 1]."""
    result = np.asarray(activations, dtype=np.float64)
    if model.noise_sigma > 0.0:
        if rng is None:
            raise ValueError('proximity noise needs a random generator')
        result = result + model.noise_sigma * rng.standard_normal(result.shape)
        np.maximum(result, 0.0, out=result)
        np.minimum(result, 1.0, out=result)
    return result.astype(np.float32)


# Fast path: from the camera's exact ranges ----------------------------------------------------

@lru_cache(maxsize=8)
def _cone_bearings(count: int, half_aperture: float, n_bearings: int) -> np.ndarray:
    """(count, K) camera bearings inside each sensor's cone, padded by repeating one of them; a
    cone narrower than one bearing gets the bearing nearest to its axis."""
    k = np.arange(n_bearings)
    rows = []
    for j in range(count):
        off = (k * (2.0 * math.pi / n_bearings) - j * (2.0 * math.pi / count) + math.pi) \
            % (2.0 * math.pi) - math.pi
        inside = np.flatnonzero(np.abs(off) <= half_aperture + 1e-12)
        rows.append(inside if inside.size else np.array([np.argmin(np.abs(off))]))
    width = max(r.size for r in rows)
    table = np.array([np.concatenate((r, np.full(width - r.size, r[0]))) for r in rows])
    table.flags.writeable = False
    return table


@lru_cache(maxsize=8)
def _cone_segments(count: int, half_aperture: float, n_bearings: int) -> np.ndarray | None:
    """reduceat indices for cones that are contiguous arcs splitting the ring of bearings, as
    the s-bot's 16 cones of +- pi/16 are: cone 0 wraps through bearing 0, so with the
    indices [0, start_1, ..., start_(count-1), start_0] segment j (1 <= j < count) is cone j
    and the first and last segments together are cone 0. None for any other layout."""
    cones = [set(row.tolist()) for row in _cone_bearings(count, half_aperture, n_bearings)]
    if sum(len(c) for c in cones) != n_bearings or len(set().union(*cones)) != n_bearings:
        return None                                  # cones overlap or leave gaps
    starts = []
    for cone in cones:
        first = [k for k in cone if (k - 1) % n_bearings not in cone]
        if len(first) != 1:
            return None                              # not one contiguous arc
        starts.append(first[0])
    if not (0 in cones[0] and starts[0] != 0 and starts[1:] == sorted(starts[1:])
            and starts[-1] < starts[0]):
        return None
    indices = np.array([0] + starts[1:] + [starts[0]], dtype=np.intp)
    indices.flags.writeable = False
    return indices


def activations_from_ranges(exact_ranges: np.ndarray, *, r_sbot: float,
                            model: ProximityModel = ProximityModel()) -> np.ndarray:
    """Noise-free activations float64 (N, count) from exact camera ranges (N, n_bearings) [m].

    The scan's range limit must reach r_sbot + model.range, or near bodies would be missed.
    A cone's gap is the smallest range of its bearings minus r_sbot; when the cones are
    contiguous arcs, np.minimum.reduceat finds those minima (min is exact, so any grouping
    of the same bearings gives the same number), else a gather of each cone's bearings.
    """
    n_bearings = exact_ranges.shape[1]
    segments = _cone_segments(model.count, float(model.half_aperture), n_bearings)
    if segments is None:
        table = _cone_bearings(model.count, float(model.half_aperture), n_bearings)
        nearest = np.take(exact_ranges, table, axis=1).min(axis=2)
    else:
        nearest = np.minimum.reduceat(exact_ranges, segments, axis=1)
        np.minimum(nearest[:, 0], nearest[:, -1], out=nearest[:, 0])   # cone 0 wraps
        nearest = nearest[:, :-1]
    gap = nearest - r_sbot
    return activation(gap, model.range)


def sense_from_ranges(exact_ranges: np.ndarray, *, r_sbot: float,
                      model: ProximityModel = ProximityModel(),
                      rng: np.random.Generator | None = None) -> np.ndarray:
    """Activations float32 (N, count) in [0, 1] from exact camera ranges, with noise."""
    return add_noise(activations_from_ranges(exact_ranges, r_sbot=r_sbot, model=model), model,
                     rng)


# Reference: exact cone-body intersection ------------------------------------------------------

@lru_cache(maxsize=8)
def _sensor_conj(count: int) -> np.ndarray:
    conj = np.exp(-1j * np.arange(count) * (2.0 * math.pi / count))
    conj.flags.writeable = False
    return conj


def sense_all(poses: np.ndarray, *, r_sbot: float, static_xyr: np.ndarray | None = None,
              model: ProximityModel = ProximityModel(),
              rng: np.random.Generator | None = None) -> np.ndarray:
    """Activations float32 (N, model.count) in [0, 1] of all N robots, cones intersected exactly.

    poses: (N, 3) x [m], y [m], yaw [rad]; static_xyr: (M, 3) x, y, radius [m] of the nest, prey.
    The strongest body in a cone wins: the nearest surface over all rays of the cone is the
    nearest of the bodies' nearest surfaces, so occlusion needs no extra care.
    """
    poses = np.asarray(poses, dtype=np.float64)
    n_robots = poses.shape[0]
    result = np.zeros((n_robots, model.count))
    if static_xyr is None:
        static_xyr = np.zeros((0, 3))
    static_xyr = np.asarray(static_xyr, dtype=np.float64).reshape(-1, 3)
    if n_robots:
        robot_z = poses[:, 0] + 1j * poses[:, 1]
        body_z = np.concatenate((robot_z, static_xyr[:, 0] + 1j * static_xyr[:, 1]))
        body_r = np.concatenate((np.full(n_robots, float(r_sbot)), static_xyr[:, 2]))
        rel = body_z[None, :] - robot_z[:, None]
        reach = r_sbot + body_r + model.range   # centre distance below which A can be > 0
        near = rel.real * rel.real + rel.imag * rel.imag < reach * reach
        near.ravel()[::body_z.size + 1][:n_robots] = False   # never its own body
        pair_index = np.flatnonzero(near)
        if pair_index.size:
            viewer = pair_index // body_z.size
            local = rel.ravel().take(pair_index) * np.exp(-1j * poses[:, 2]).take(viewer)
            radius = body_r.take(pair_index - viewer * body_z.size)
            a = activation(_cone_gaps(local, radius, float(r_sbot), model), model.range)
            np.maximum.at(result, viewer, a)
    return add_noise(result, model, rng)


def _cone_gaps(local: np.ndarray, radius: np.ndarray, r_sbot: float,
               model: ProximityModel) -> np.ndarray:
    """Gap [m] seen by each sensor (P, count) for each pair; +inf where the body is not in the
    cone. local: body centre in the viewer's frame (x + iy) [m]."""
    dist = np.abs(local)
    # cos and |sin| of the angle between each sensor's axis and the body's centre.
    w = (local / np.maximum(dist, 1e-300))[:, None] * _sensor_conj(model.count)[None, :]
    cos_off, sin_off = w.real, np.abs(w.imag)
    # delta: angle from the cone's nearest ray to the centre, 0 when the centre is in the cone.
    ch, sh = math.cos(model.half_aperture), math.sin(model.half_aperture)
    in_axis = cos_off >= ch
    cos_d = np.where(in_axis, 1.0, cos_off * ch + sin_off * sh)
    sin_d = np.where(in_axis, 0.0, sin_off * ch - cos_off * sh)
    d = dist[:, None]
    r = radius[:, None]
    across = d * sin_d              # distance of the centre from that ray [m]
    disc = r * r - across * across
    along = d * cos_d - np.sqrt(np.maximum(disc, 0.0))   # first hit along that ray [m]
    gap = np.where((disc >= 0.0) & (cos_d > 0.0), along - r_sbot, np.inf)
    inside = dist <= radius
    if inside.any():
        gap[inside] = -r_sbot       # the viewer's centre is inside the body: touching
    return gap
