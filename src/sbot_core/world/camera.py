"""The omnidirectional camera of every robot at once, computed analytically from the poses.

This is the source's own method (3.3.2): no image is rendered; for each of the 360 bearings the
camera reports the distance to, and the colour of, the first body the ray from the robot's centre
meets (docs/design.md#geometry). All bodies are upright cylinders, so in the plane they are
circles and a
ray cast is an exact ray-circle intersection. Bodies occlude what is behind them; a robot never
sees its own body.

Speed: pairs (viewer, body) whose nearest surface point is beyond d_camera are dropped first.
For each remaining pair only the bearings inside the body's angular extent (and the bearing just
outside it on each side) are intersected, and the nearest hit per (viewer, bearing) wins.

Noise model (CameraNoise; zero everywhere gives the exact geometry):
- colour: each bearing that sees a body is misread with probability colour_flip_prob as a
  uniformly chosen *other* colour of {BLUE, GREEN, RED, WHITE} (an LED colour; the nest or prey
  is misread as any of the four);
- range: r' = r * (1 + range_sigma_rel * z), z standard normal, clipped to >= 0; a noisy range
  beyond d_camera becomes +inf with colour NONE, as for a body out of range.
Nothing is made up where nothing is seen (+inf stays +inf). The draws, in this fixed order, are
taken only for the bearings that see a body, in row-major (viewer, bearing) order: first one
`rng.random` u per bearing for the colour (misread when u < p; then u / p, uniform in [0, 1),
picks the new colour), then one `rng.standard_normal` per bearing for the range; a noise term
that is zero draws nothing.
"""

from functools import lru_cache
import math

import numpy as np

from sbot_core.world import _camera
from sbot_core import colours as col
from sbot_core.world.params import CameraNoise


@lru_cache(maxsize=8)
def _bearing_tables(n_bearings: int) -> tuple[np.ndarray, np.ndarray]:
    """exp(-i theta_k) and k mod n for k in [0, 3n): candidate bearings are offset by n so
    that a body's angular extent never needs a wrap-around test."""
    k = np.arange(3 * n_bearings)
    conj_ray = np.exp(-1j * (k % n_bearings) * (2.0 * math.pi / n_bearings))
    fold = k % n_bearings
    conj_ray.flags.writeable = False
    fold.flags.writeable = False
    return conj_ray, fold


def bearing_angles(n_bearings: int = 360) -> np.ndarray:
    """Angle [rad] of bearing k, counter-clockwise from the heading: k * 2 pi / n."""
    return np.arange(n_bearings) * (2.0 * math.pi / n_bearings)


def scan_all(poses: np.ndarray, robot_colours: np.ndarray, *, r_sbot: float,
             static_xyr: np.ndarray | None = None, static_colours: np.ndarray | None = None,
             d_camera: float, n_bearings: int = 360, noise: CameraNoise | None = None,
             rng: np.random.Generator | None = None) -> tuple[np.ndarray, np.ndarray]:
    """Camera scans of all N robots, with noise: what the CameraScan messages carry.

    poses: (N, 3) x [m], y [m], yaw [rad]; robot_colours: (N,) LED colours;
    static_xyr: (M, 3) x, y, radius [m] of the nest, prey, ...; static_colours: (M,).
    Returns ranges float32 (N, n_bearings) [m] (+inf: nothing within d_camera) and colours uint8
    (N, n_bearings) (NONE where nothing is seen), the element types of CameraScan.
    """
    ranges, seen = cast_all(poses, robot_colours, r_sbot=r_sbot, static_xyr=static_xyr,
                            static_colours=static_colours, d_camera=d_camera,
                            n_bearings=n_bearings)
    if noise is not None:
        add_noise(ranges, seen, noise, rng, d_camera)
    return ranges.astype(np.float32), seen


def cast_all(poses: np.ndarray, robot_colours: np.ndarray, *, r_sbot: float,
             static_xyr: np.ndarray | None = None, static_colours: np.ndarray | None = None,
             d_camera: float, n_bearings: int = 360) -> tuple[np.ndarray, np.ndarray]:
    """Exact (noise-free) scans: ranges float64 (N, n_bearings) [m], colours uint8.

    The compiled kernel (_camera.c) computes what `cast_all_reference` computes, in plain
    IEEE double arithmetic (no fused multiply-add, libm's trigonometry), so its scans do not
    depend on which SIMD paths this machine's numpy takes; it is about 10x quicker.
    """
    poses, robot_colours, static_xyr, static_colours = _bodies(
        poses, robot_colours, static_xyr, static_colours)
    n_robots = poses.shape[0]
    ranges = np.empty((n_robots, n_bearings))
    seen_colours = np.empty((n_robots, n_bearings), dtype=np.uint8)
    ray_cos, ray_sin = _ray_directions(n_bearings)
    _camera.cast_all(poses, robot_colours, static_xyr, static_colours, float(r_sbot),
                     float(d_camera), ray_cos, ray_sin, ranges, seen_colours)
    return ranges, seen_colours


def _bodies(poses, robot_colours, static_xyr, static_colours) -> tuple:
    """The camera's inputs as C-contiguous arrays: poses float64 (N, 3), robot colours uint8
    (N,), static bodies float64 (M, 3) and their colours uint8 (M,); checked for one colour per
    body and finite values."""
    poses = np.ascontiguousarray(poses, dtype=np.float64).reshape(-1, 3)
    if static_xyr is None or len(static_xyr) == 0:
        static_xyr = np.zeros((0, 3))
        static_colours = np.zeros(0, dtype=np.uint8)
    static_xyr = np.ascontiguousarray(static_xyr, dtype=np.float64).reshape(-1, 3)
    if static_colours is None or len(static_colours) != len(static_xyr):
        raise ValueError('static_colours must give one colour per static body')
    robot_colours = np.ascontiguousarray(robot_colours, dtype=np.uint8)
    if robot_colours.shape != (poses.shape[0],):
        raise ValueError('robot_colours must give one colour per robot')
    # A NaN or infinite yaw (or position) has no bearing: the kernel would index rays outside
    # the scan with it.
    if not (np.isfinite(poses).all() and np.isfinite(static_xyr).all()):
        raise ValueError('the camera needs finite poses and bodies (x, y [m], yaw [rad])')
    return (poses, robot_colours, static_xyr,
            np.ascontiguousarray(static_colours, dtype=np.uint8))


@lru_cache(maxsize=8)
def _ray_directions(n_bearings: int) -> tuple[np.ndarray, np.ndarray]:
    """cos and sin of each bearing's angle k 2 pi / n (the real and negated imaginary parts of
    _bearing_tables' exp(-i theta_k)), read-only."""
    conj_ray, _ = _bearing_tables(n_bearings)
    ray_cos = np.ascontiguousarray(conj_ray[:n_bearings].real)
    ray_sin = np.ascontiguousarray(-conj_ray[:n_bearings].imag)
    ray_cos.flags.writeable = False
    ray_sin.flags.writeable = False
    return ray_cos, ray_sin


def cast_all_reference(poses: np.ndarray, robot_colours: np.ndarray, *, r_sbot: float,
                       static_xyr: np.ndarray | None = None,
                       static_colours: np.ndarray | None = None, d_camera: float,
                       n_bearings: int = 360) -> tuple[np.ndarray, np.ndarray]:
    """`cast_all` in numpy: the definition the kernel follows (used by the tests).

    Its last bits may differ from the kernel's where this machine's numpy fuses a complex
    multiplication's products (AVX-512); near a grazing ray the difference grows (up to about
    1e-13 m seen), no hit or colour differs.
    """
    poses, robot_colours, static_xyr, static_colours = _bodies(
        poses, robot_colours, static_xyr, static_colours)
    n_robots = poses.shape[0]
    ranges = np.empty((n_robots, n_bearings))
    ranges.fill(np.inf)
    seen_colours = np.zeros((n_robots, n_bearings), dtype=np.uint8)
    if n_robots == 0:
        return ranges, seen_colours

    # Bodies as complex numbers x + iy: rotating into a viewer's frame is one multiplication.
    robot_z = poses[:, 0] + 1j * poses[:, 1]
    body_z = np.concatenate((robot_z, static_xyr[:, 0] + 1j * static_xyr[:, 1]))
    body_r = np.empty(body_z.size)
    body_r[:n_robots] = r_sbot
    body_r[n_robots:] = static_xyr[:, 2]
    body_colour = np.concatenate((np.asarray(robot_colours, dtype=np.uint8),
                                  np.asarray(static_colours, dtype=np.uint8)))
    n_bodies = body_z.size

    # Pairs (viewer, body) whose nearest surface point can be within d_camera.
    rel = body_z[None, :] - robot_z[:, None]
    reach = d_camera + body_r
    near = rel.real * rel.real + rel.imag * rel.imag <= reach * reach
    near.ravel()[::n_bodies + 1][:n_robots] = False   # a robot never sees its own body
    pair_index = near.ravel().nonzero()[0]
    if pair_index.size:
        viewer = pair_index // n_bodies
        body = pair_index - viewer * n_bodies
        local = rel.ravel().take(pair_index) * np.exp(-1j * poses[:, 2]).take(viewer)
        _cast(local, viewer, body_r.take(body), body_colour.take(body), d_camera, n_bearings,
              ranges.ravel(), seen_colours.ravel())
    return ranges, seen_colours


def _cast(local: np.ndarray, viewer: np.ndarray, radius: np.ndarray, colour: np.ndarray,
          d_camera: float, n_bearings: int, ranges: np.ndarray, seen_colours: np.ndarray) -> None:
    """Intersect the candidate bearings of every pair and keep the nearest hit per bearing.

    local: body centre in the viewer's frame (x + iy) [m]. ranges and seen_colours are the flat
    (viewer, bearing) outputs, +inf and NONE where nothing is hit within d_camera.
    """
    conj_ray, fold = _bearing_tables(n_bearings)
    inv_increment = n_bearings / (2.0 * math.pi)
    dist_sq = local.real * local.real + local.imag * local.imag
    radius_sq = radius * radius
    q = dist_sq - radius_sq             # > 0: the viewer's centre is outside the body
    inside = q <= 0.0
    # Angular extent of the body: centre bearing in (-pi, pi] +- asin(r / distance) <= pi / 2.
    centre = np.arctan2(local.imag, local.real)
    half = np.arcsin(np.sqrt(np.minimum(radius_sq / np.maximum(dist_sq, 1e-300), 1.0)))
    k_lo = np.floor((centre - half) * inv_increment).astype(np.int64)
    count = np.floor((centre + half) * inv_increment).astype(np.int64) - k_lo + 2
    np.minimum(count, n_bearings, out=count)
    count[inside] = 0
    k_lo += n_bearings                 # k in [n/4 - 1, 7n/4 + 2] indexes the tables

    total = int(count.sum())
    if total:
        # One candidate per (pair, bearing in the pair's angular extent), bearings consecutive.
        pair = np.arange(viewer.size).repeat(count)
        k = np.arange(total) + (k_lo - (count.cumsum() - count)).repeat(count)
        qp = q.take(pair)
        b = (local.take(pair) * conj_ray.take(k)).real   # centre projected on the ray [m]
        disc = b * b - qp
        # Near root q / (b + sqrt(disc)), free of cancellation; +inf where the ray misses or
        # the hit is beyond d_camera.
        t = np.empty(total)
        t.fill(np.inf)
        np.divide(qp, b + np.sqrt(np.maximum(disc, 0.0)), out=t, where=(disc >= 0.0) & (b > 0.0))
        t[t > d_camera] = np.inf
        flat = (viewer * n_bearings).take(pair) + fold.take(k)
        np.minimum.at(ranges, flat, t)
        nearest = t == ranges.take(flat)
        nearest &= t <= d_camera
        seen_colours[flat[nearest]] = colour.take(pair[nearest])
    if np.count_nonzero(inside):
        # The viewer's centre is inside a body (deep interpenetration): it sees that body at 0.
        for i in np.flatnonzero(inside):
            rows = slice(viewer[i] * n_bearings, (viewer[i] + 1) * n_bearings)
            ranges[rows] = 0.0
            seen_colours[rows] = colour[i]


def add_noise(ranges: np.ndarray, seen_colours: np.ndarray, noise: CameraNoise,
              rng: np.random.Generator | None, d_camera: float) -> None:
    """Apply the module's noise model in place to float64 ranges and their colours.

    The draws are numpy's (the same calls, in the same order, as `add_noise_reference`); the
    kernel applies them with the same operations, so the result is bit-identical.
    """
    draws = _noise_generator(ranges, noise, rng)
    if draws is None:
        return
    if seen_colours.dtype != np.uint8 or not seen_colours.flags.c_contiguous \
            or seen_colours.size != ranges.size:
        raise ValueError('add_noise needs C-contiguous uint8 colours, one per range')
    seen = _camera.count_seen(ranges)
    if seen == 0:
        return
    u = draws.random(seen) if noise.colour_flip_prob > 0.0 else _NO_DRAWS
    z = draws.standard_normal(seen) if noise.range_sigma_rel > 0.0 else _NO_DRAWS
    _camera.apply_noise(ranges, seen_colours, u, z, float(noise.colour_flip_prob),
                        float(noise.range_sigma_rel), float(d_camera), col.BLUE, col.WHITE,
                        col.NONE)


_NO_DRAWS = np.zeros(0)


def _noise_generator(ranges: np.ndarray, noise: CameraNoise,
                     rng: np.random.Generator | None) -> np.random.Generator | None:
    """The generator to draw the noise from, None for zero noise (nothing to do); raises for
    what noise cannot be applied to."""
    if noise.range_sigma_rel <= 0.0 and noise.colour_flip_prob <= 0.0:
        return None
    if rng is None:
        raise ValueError('camera noise needs a random generator')
    if ranges.dtype != np.float64 or not ranges.flags.c_contiguous:
        raise ValueError('add_noise works in place on C-contiguous float64 ranges')
    return rng


def add_noise_reference(ranges: np.ndarray, seen_colours: np.ndarray, noise: CameraNoise,
                        rng: np.random.Generator | None, d_camera: float) -> None:
    """`add_noise` in numpy: the definition the kernel follows (used by the tests)."""
    draws = _noise_generator(ranges, noise, rng)
    if draws is None:
        return
    ranges = ranges.ravel()
    seen_colours = seen_colours.ravel()
    seen = (ranges < np.inf).nonzero()[0]
    if seen.size == 0:
        return
    if noise.colour_flip_prob > 0.0:
        u = draws.random(seen.size)
        misread = u < noise.colour_flip_prob
        flipped = seen[misread]
        if flipped.size:
            true = seen_colours[flipped].astype(np.int64)
            is_led = (true >= col.BLUE) & (true <= col.WHITE)
            # An LED colour turns into one of the 3 others, the nest or prey into one of 4.
            # Given u < p, u / p is uniform in [0, 1): it picks the new colour, no extra draw.
            choices = np.where(is_led, 3, 4)
            pick = np.minimum((u[misread] / noise.colour_flip_prob * choices).astype(np.int64),
                              choices - 1)
            led_index = np.where(is_led, (true - col.BLUE + 1 + pick) % 4, pick)
            seen_colours[flipped] = (col.BLUE + led_index).astype(np.uint8)
    if noise.range_sigma_rel > 0.0:
        noisy = ranges[seen] * (1.0 + noise.range_sigma_rel * draws.standard_normal(seen.size))
        np.maximum(noisy, 0.0, out=noisy)
        lost = noisy > d_camera
        noisy[lost] = np.inf
        ranges[seen] = noisy
        seen_colours[seen[lost]] = col.NONE
