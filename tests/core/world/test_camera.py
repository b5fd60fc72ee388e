"""The analytic camera: geometry, occlusion, range limit, wrap-around, noise
(docs/design.md#geometry)."""

import math

import numpy as np
import pytest

from sbot_core import colours as col
from sbot_core.world.camera import (
    add_noise, add_noise_reference, bearing_angles, cast_all, cast_all_reference, scan_all)
from sbot_core.experiments.trial_spec import PREY_CHAIN_LENGTHS, PREY_DISTANCES
from sbot_core.world.params import CameraNoise, WorldParams

R = 0.059          # [m] r_sbot
D_CAM = 0.50       # [m]
NEST = np.array([[0.0, 0.0, 0.12]])
NEST_COLOUR = np.array([col.NEST], dtype=np.uint8)
EXACT = CameraNoise(range_sigma_rel=0.0, colour_flip_prob=0.0)


def scan(poses, colours, statics=None, static_colours=None, **kw):
    poses = np.asarray(poses, dtype=float).reshape(-1, 3)
    return scan_all(poses, np.asarray(colours, dtype=np.uint8), r_sbot=R, static_xyr=statics,
                    static_colours=static_colours, d_camera=kw.pop('d_camera', D_CAM), **kw)


def reference_scan(poses, colours, statics, static_colours, d_camera, n=360):
    """Slow, obvious ray caster: every ray against every body, nearest hit wins."""
    bodies = [(x, y, R, c, i) for i, ((x, y, _), c) in enumerate(zip(poses, colours))]
    bodies += [(x, y, r, c, None) for (x, y, r), c in zip(statics, static_colours)]
    ranges = np.full((len(poses), n), np.inf)
    seen = np.zeros((len(poses), n), dtype=np.uint8)
    for i, (px, py, yaw) in enumerate(poses):
        for k in range(n):
            a = yaw + k * 2 * math.pi / n
            ux, uy = math.cos(a), math.sin(a)
            for bx, by, r, c, owner in bodies:
                if owner == i:
                    continue
                cx, cy = bx - px, by - py
                b = cx * ux + cy * uy
                disc = b * b - (cx * cx + cy * cy - r * r)
                if disc < 0 or b <= 0:
                    continue
                t = b - math.sqrt(disc)
                if t <= d_camera and t < ranges[i, k]:
                    ranges[i, k], seen[i, k] = t, c
    return ranges, seen


def expected_range(distance, radius, offset):
    """Ray-circle distance for a ray `offset` rad off the direction to the circle's centre."""
    across = distance * math.sin(offset)
    return distance * math.cos(offset) - math.sqrt(radius ** 2 - across ** 2)


def seen_bearings(colours_row, colour):
    return set(np.flatnonzero(colours_row == colour).tolist())


# Single objects ----------------------------------------------------------------------------

@pytest.mark.parametrize('target_angle_deg, viewer_yaw_deg', [(0, 0), (90, 0), (200, 30),
                                                              (-45, 120), (90, 90)])
def test_distance_and_bearing_of_a_single_robot(target_angle_deg, viewer_yaw_deg):
    centre_distance = 0.3
    a = math.radians(target_angle_deg)
    poses = [(0.1, -0.2, math.radians(viewer_yaw_deg)),
             (0.1 + centre_distance * math.cos(a), -0.2 + centre_distance * math.sin(a), 1.0)]
    ranges, colours = scan(poses, [col.WHITE, col.GREEN], noise=EXACT)
    bearing = round((target_angle_deg - viewer_yaw_deg) % 360) % 360
    assert colours[0, bearing] == col.GREEN
    assert ranges[0, bearing] == pytest.approx(centre_distance - R, abs=1e-6)
    # The run of GREEN bearings is the robot's angular extent, 2 asin(r / d) wide.
    half = math.degrees(math.asin(R / centre_distance))
    run = seen_bearings(colours[0], col.GREEN)
    expected = {k % 360 for k in range(bearing - 40, bearing + 41)
                if abs(k - bearing) <= half}
    assert run == expected
    # Every seen bearing carries the exact ray-circle distance.
    for k in run:
        off = math.radians(((k - bearing + 180) % 360) - 180)
        assert ranges[0, k] == pytest.approx(expected_range(centre_distance, R, off), abs=1e-6)
    # Nothing else is seen.
    assert np.isinf(ranges[0, colours[0] == col.NONE]).all()
    assert len(run) == np.isfinite(ranges[0]).sum()


def test_nest_distance_and_bearing():
    ranges, colours = scan([(0.4, 0.0, math.pi)], [col.WHITE], NEST, NEST_COLOUR, noise=EXACT)
    assert colours[0, 0] == col.NEST
    assert ranges[0, 0] == pytest.approx(0.4 - 0.12, abs=1e-6)
    half = math.degrees(math.asin(0.12 / 0.4))
    assert seen_bearings(colours[0], col.NEST) == {k % 360 for k in range(-40, 41)
                                                   if abs(k) <= half}


def test_prey_distance_and_bearing():
    statics = np.array([[0.0, 0.0, 0.12], [2.0, 0.0, 0.12]])
    kinds = np.array([col.NEST, col.PREY], dtype=np.uint8)
    # Viewer between nest and prey, heading +y: prey at bearing 270, nest at bearing 90.
    ranges, colours = scan([(1.6, 0.0, math.pi / 2)], [col.RED], statics, kinds, noise=EXACT)
    assert colours[0, 270] == col.PREY
    assert ranges[0, 270] == pytest.approx(0.4 - 0.12, abs=1e-6)
    assert not (colours[0] == col.NEST).any()    # the nest is 1.48 m away
    assert seen_bearings(colours[0], col.PREY) == set(range(253, 288))


# Occlusion, range, wrap-around, own body ----------------------------------------------------

def test_a_robot_behind_another_is_not_seen():
    poses = [(0, 0, 0), (0.2, 0, 0), (0.4, 0, 0)]
    ranges, colours = scan(poses, [col.WHITE, col.BLUE, col.RED], noise=EXACT)
    assert not (colours[0] == col.RED).any()
    assert colours[0, 0] == col.BLUE
    # Seen from the far side, the middle robot hides the viewer's robot instead.
    assert not (colours[2] == col.WHITE).any()


def test_a_partly_hidden_robot_is_seen_only_where_visible():
    poses = [(0, 0, 0), (0.2, 0, 0), (0.4, 0.1, 0)]
    ranges, colours = scan(poses, [col.WHITE, col.BLUE, col.RED], noise=EXACT)
    front = seen_bearings(colours[0], col.BLUE)
    behind = seen_bearings(colours[0], col.RED)
    # B at bearing atan(0.1 / 0.4) = 14 deg with half width 8.3 deg; A covers +-17.2 deg.
    assert behind and behind == set(range(18, 23))
    assert not front & behind
    assert max(front - {k for k in front if k > 180}) == 17
    ref_ranges, ref_colours = reference_scan(poses, [col.WHITE, col.BLUE, col.RED],
                                             np.zeros((0, 3)), [], D_CAM)
    np.testing.assert_array_equal(colours, ref_colours)
    np.testing.assert_allclose(ranges, ref_ranges, rtol=1e-6)


def test_static_bodies_occlude_robots():
    poses = [(0.45, 0.0, math.pi), (-0.3, 0.0, 0.0)]
    _, colours = scan(poses, [col.WHITE, col.GREEN], NEST, NEST_COLOUR, noise=EXACT)
    assert not (colours[0] == col.GREEN).any()     # the nest is between them
    assert (colours[0] == col.NEST).any()


def test_range_limit():
    surface = 0.49
    ranges, colours = scan([(0, 0, 0), (surface + R, 0, 0)], [col.WHITE, col.RED], noise=EXACT)
    assert colours[0, 0] == col.RED and ranges[0, 0] == pytest.approx(surface, abs=1e-6)
    ranges, colours = scan([(0, 0, 0), (0.51 + R, 0, 0)], [col.WHITE, col.RED], noise=EXACT)
    assert np.isinf(ranges[0]).all() and (colours[0] == col.NONE).all()
    # A body whose near side is in range and whose edges are not: only the near part is seen.
    ranges, colours = scan([(0.45 + 0.12, 0, math.pi)], [col.WHITE], NEST, NEST_COLOUR,
                           noise=EXACT)
    finite = np.isfinite(ranges[0])
    assert finite.any()
    assert ranges[0][finite].max() <= D_CAM
    assert finite.sum() < 2 * math.degrees(math.asin(0.12 / 0.57))
    assert ((colours[0] == col.NEST) == finite).all()


def test_range_limit_is_a_parameter():
    poses = [(0, 0, 0), (0.3 + R, 0, 0)]
    ranges, _ = scan(poses, [col.WHITE, col.RED], d_camera=0.25, noise=EXACT)
    assert np.isinf(ranges[0]).all()
    ranges, _ = scan(poses, [col.WHITE, col.RED], d_camera=0.35, noise=EXACT)
    assert np.isfinite(ranges[0]).any()


@pytest.mark.parametrize('yaw_deg', [0.0, 0.5, -0.3, 359.7])
def test_wrap_around_at_bearing_zero(yaw_deg):
    ranges, colours = scan([(0, 0, math.radians(yaw_deg)), (0.3, 0, 0)], [col.WHITE, col.BLUE],
                           noise=EXACT)
    run = seen_bearings(colours[0], col.BLUE)
    assert {359, 0} <= run or {0, 1} <= run
    assert 358 in run and 1 in run
    # One contiguous run across the wrap: no gap between 180 and the run's two ends.
    assert 180 not in run and len(run) == np.isfinite(ranges[0]).sum()
    ordered = sorted((k + 180) % 360 for k in run)
    assert ordered == list(range(ordered[0], ordered[-1] + 1))


def test_own_body_is_never_seen():
    ranges, colours = scan([(0.3, 0.2, 0.4)], [col.RED], noise=EXACT)
    assert np.isinf(ranges).all() and (colours == col.NONE).all()
    # Even when other robots are around, the viewer's own colour only comes from them.
    poses = [(0, 0, 0), (0.3, 0, 0)]
    _, colours = scan(poses, [col.RED, col.BLUE], noise=EXACT)
    assert not (colours[0] == col.RED).any() and not (colours[1] == col.BLUE).any()


def test_matches_a_brute_force_ray_caster_in_random_scenes():
    rng = np.random.default_rng(7)
    statics = np.array([[0.0, 0.0, 0.12], [0.8, 0.3, 0.12]])
    kinds = np.array([col.NEST, col.PREY], dtype=np.uint8)
    for _ in range(5):
        n = 8
        poses = []
        while len(poses) < n:       # bodies may touch but never overlap
            x, y = rng.uniform(-0.7, 1.2), rng.uniform(-0.6, 0.8)
            if all(math.hypot(x - px, y - py) >= 2 * R for px, py, _ in poses) and \
                    all(math.hypot(x - sx, y - sy) >= R + sr for sx, sy, sr in statics):
                poses.append((x, y, rng.uniform(-math.pi, math.pi)))
        poses = np.array(poses)
        colours = rng.integers(1, 5, n).astype(np.uint8)
        ranges, seen = cast_all(poses, colours, r_sbot=R, static_xyr=statics,
                                static_colours=kinds, d_camera=D_CAM)
        ref_ranges, ref_seen = reference_scan(poses, colours, statics, kinds, D_CAM)
        np.testing.assert_array_equal(seen, ref_seen)
        np.testing.assert_allclose(ranges, ref_ranges, rtol=1e-9, atol=1e-12)


def test_a_viewer_whose_centre_is_inside_a_body_sees_it_at_zero_everywhere():
    # Deep interpenetration cannot come out of the physics; the answer is still defined.
    ranges, colours = scan([(0.05, 0.0, 0.0), (0.6, 0.0, 0.0)], [col.WHITE, col.BLUE], NEST,
                           NEST_COLOUR, noise=EXACT)
    assert (ranges[0] == 0.0).all() and (colours[0] == col.NEST).all()


def test_output_types_are_those_of_the_message():
    ranges, colours = scan([(0, 0, 0), (0.3, 0, 0)], [col.WHITE, col.BLUE],
                           noise=CameraNoise(), rng=np.random.default_rng(1))
    assert ranges.dtype == np.float32 and ranges.shape == (2, 360)
    assert colours.dtype == np.uint8 and colours.shape == (2, 360)
    angles = bearing_angles()
    assert angles[0] == 0.0 and angles[90] == pytest.approx(math.pi / 2)


# Noise -----------------------------------------------------------------------------------------

def crowd():
    """A scene in which most bearings of most robots see something."""
    rng = np.random.default_rng(3)
    xs, ys = np.meshgrid(np.arange(6) * 0.2, np.arange(6) * 0.2)
    poses = np.column_stack((xs.ravel(), ys.ravel(), rng.uniform(-math.pi, math.pi, 36)))
    colours = rng.integers(1, 5, 36).astype(np.uint8)
    return poses, colours


def test_zero_noise_is_exact_and_draws_nothing():
    poses, colours = crowd()
    rng = np.random.default_rng(5)
    state = rng.bit_generator.state
    ranges, seen = scan(poses, colours, NEST, NEST_COLOUR, noise=EXACT, rng=rng)
    exact, exact_seen = cast_all(poses, colours, r_sbot=R, static_xyr=NEST,
                                 static_colours=NEST_COLOUR, d_camera=D_CAM)
    np.testing.assert_array_equal(ranges, exact.astype(np.float32))
    np.testing.assert_array_equal(seen, exact_seen)
    assert rng.bit_generator.state == state


def test_range_noise_statistics():
    poses, colours = crowd()
    exact, exact_seen = cast_all(poses, colours, r_sbot=R, d_camera=D_CAM)
    noise = CameraNoise(range_sigma_rel=0.05, colour_flip_prob=0.0)
    ranges, seen = scan(poses, colours, noise=noise, rng=np.random.default_rng(11))
    both = np.isfinite(ranges) & np.isfinite(exact)
    assert both.sum() > 5000
    rel = ranges[both] / exact[both] - 1.0
    assert abs(rel.mean()) < 0.004
    assert rel.std() == pytest.approx(0.05, rel=0.1)
    # Colours are untouched by range noise, except where a range fell beyond d_camera.
    np.testing.assert_array_equal(seen[both], exact_seen[both])
    lost = np.isfinite(exact) & ~np.isfinite(ranges)
    assert (seen[lost] == col.NONE).all()
    assert lost.sum() < 0.05 * np.isfinite(exact).sum()
    # Nothing appears where nothing was seen, and nothing lies beyond the range limit.
    assert np.isinf(ranges[~np.isfinite(exact)]).all()
    assert ranges[np.isfinite(ranges)].max() <= D_CAM
    assert ranges[np.isfinite(ranges)].min() >= 0.0


def test_a_noisy_range_beyond_the_limit_is_nothing():
    # A robot whose near surface is 0.49 m away: with 5 % noise about a third of its rays
    # come out beyond 0.5 m, and those bearings must read as nothing seen.
    poses = [(0, 0, 0), (0.49 + R, 0, 0)]
    noise = CameraNoise(range_sigma_rel=0.05, colour_flip_prob=0.0)
    lost = seen_count = 0
    rng = np.random.default_rng(21)
    for _ in range(50):
        ranges, colours = scan(poses, [col.WHITE, col.RED], noise=noise, rng=rng)
        finite = np.isfinite(ranges[0])
        assert ranges[0][finite].max() <= D_CAM
        assert ((colours[0] == col.RED) == finite).all()
        seen_count += finite.sum()
        lost += (~finite)[[358, 359, 0, 1, 2]].sum()
    assert 0.2 < lost / 250 < 0.6 and seen_count > 0


def test_colour_noise_statistics():
    poses, colours = crowd()
    statics = np.array([[0.5, 0.5, 0.12]])
    kinds = np.array([col.PREY], dtype=np.uint8)
    exact, exact_seen = cast_all(poses, colours, r_sbot=R, static_xyr=statics,
                                 static_colours=kinds, d_camera=D_CAM)
    noise = CameraNoise(range_sigma_rel=0.0, colour_flip_prob=0.1)
    ranges, seen = scan(poses, colours, statics, kinds, noise=noise,
                        rng=np.random.default_rng(12))
    visible = np.isfinite(exact)
    np.testing.assert_array_equal(ranges, exact.astype(np.float32))
    flipped = visible & (seen != exact_seen)
    assert flipped.sum() / visible.sum() == pytest.approx(0.1, abs=0.01)
    # A misread colour is another LED colour, each of the others about equally often.
    assert set(np.unique(seen[flipped]).tolist()) <= set(col.ROBOT_COLOURS)
    assert (seen[~visible] == col.NONE).all()
    was_white = flipped & (exact_seen == col.WHITE)
    counts = np.bincount(seen[was_white], minlength=5)[1:4]
    assert counts.min() > 0.7 * counts.mean()
    # The prey is misread too (as any of the four LED colours).
    assert (flipped & (exact_seen == col.PREY)).any()


def test_noise_is_deterministic_for_a_given_generator():
    poses, colours = crowd()
    a = scan(poses, colours, noise=CameraNoise(), rng=np.random.default_rng(99))
    b = scan(poses, colours, noise=CameraNoise(), rng=np.random.default_rng(99))
    c = scan(poses, colours, noise=CameraNoise(), rng=np.random.default_rng(98))
    assert a[0].tobytes() == b[0].tobytes() and a[1].tobytes() == b[1].tobytes()
    assert a[0].tobytes() != c[0].tobytes()


def test_noise_needs_a_generator():
    with pytest.raises(ValueError):
        scan([(0, 0, 0), (0.3, 0, 0)], [col.WHITE, col.BLUE], noise=CameraNoise(), rng=None)
    with pytest.raises(ValueError):
        add_noise(np.zeros((1, 360), dtype=np.float32), np.zeros((1, 360), dtype=np.uint8),
                  CameraNoise(), np.random.default_rng(0), D_CAM)


# Chain length needed to see the prey (docs/design.md#geometry) ---------------------------

def straight_chain(members: int, params: WorldParams) -> np.ndarray:
    """Members along +x, each centre d_chain from the previous body's surface (nest first)."""
    xs = [params.r_nest + 0.40]
    for _ in range(members - 1):
        xs.append(xs[-1] + 0.40 + params.r_sbot)
    return np.array([(x, 0.0, 0.0) for x in xs])


@pytest.mark.parametrize('prey_distance, members',
                         list(zip(PREY_DISTANCES, PREY_CHAIN_LENGTHS)))
def test_spec_chain_length_needed_to_see_the_prey(prey_distance, members):
    params = WorldParams()
    statics = np.array([[0.0, 0.0, params.r_nest], [prey_distance, 0.0, params.r_prey]])
    kinds = np.array([col.NEST, col.PREY], dtype=np.uint8)
    for n, sees in ((members, True), (members - 1, False)):
        poses = straight_chain(n, params)
        chain_colours = np.array([(col.BLUE, col.GREEN, col.RED)[k % 3] for k in range(n)],
                                 dtype=np.uint8)
        _, colours = scan_all(poses, chain_colours, r_sbot=params.r_sbot, static_xyr=statics,
                              static_colours=kinds, d_camera=params.d_camera, noise=EXACT)
        assert (colours[-1] == col.PREY).any() == sees, (prey_distance, n)
        # Only the last member can ever see the prey; the first one sees the nest.
        assert not (colours[:-1] == col.PREY).any()
        assert (colours[0] == col.NEST).any()


def test_the_compiled_scan_equals_the_numpy_reference_up_to_rounding():
    """The kernel is plain IEEE double arithmetic; numpy here may fuse a complex product's
    multiplications (AVX-512), so the last bits can differ, amplified near a grazing ray."""
    rng = np.random.default_rng(21)
    for trial in range(1500):
        n = int(rng.integers(1, 40))
        spread = rng.choice([0.1, 0.5, 2.0])     # 0.1: crowded, bodies inside each other
        poses = np.column_stack([rng.uniform(-spread, spread, (n, 2)),
                                 rng.uniform(-math.pi, math.pi, n)])
        colours = rng.integers(1, 5, n).astype(np.uint8)
        statics = np.array([[0.0, 0.0, 0.12], [*rng.uniform(-1, 1, 2), 0.06]])
        static_colours = np.array([col.NEST, col.PREY], dtype=np.uint8)
        got = cast_all(poses, colours, r_sbot=R, static_xyr=statics,
                       static_colours=static_colours, d_camera=D_CAM)
        want = cast_all_reference(poses, colours, r_sbot=R, static_xyr=statics,
                                  static_colours=static_colours, d_camera=D_CAM)
        np.testing.assert_array_equal(np.isinf(got[0]), np.isinf(want[0]))
        np.testing.assert_allclose(got[0], want[0], rtol=0, atol=1e-12)
        np.testing.assert_array_equal(got[1], want[1])


def test_the_compiled_scan_refuses_inconsistent_inputs():
    with pytest.raises(ValueError, match='one colour per robot'):
        cast_all(np.zeros((2, 3)), np.zeros(3, np.uint8), r_sbot=R, d_camera=D_CAM)
    with pytest.raises(ValueError, match='one colour per static body'):
        cast_all(np.zeros((1, 3)), np.zeros(1, np.uint8), r_sbot=R, static_xyr=NEST,
                 static_colours=np.zeros(2, np.uint8), d_camera=D_CAM)
    ranges, colours = cast_all(np.zeros((0, 3)), np.zeros(0, np.uint8), r_sbot=R,
                               static_xyr=NEST, static_colours=NEST_COLOUR, d_camera=D_CAM)
    assert ranges.shape == (0, 360) and colours.shape == (0, 360)


@pytest.mark.parametrize('noise', [CameraNoise(0.02, 0.002), CameraNoise(0.3, 0.5),
                                   CameraNoise(0.0, 0.2), CameraNoise(0.1, 0.0)])
def test_the_compiled_noise_is_the_numpy_reference_bit_for_bit(noise):
    rng = np.random.default_rng(4)
    for trial in range(200):
        n = int(rng.integers(1, 20))
        poses = np.column_stack([rng.uniform(-0.4, 0.4, (n, 2)), rng.uniform(-3, 3, n)])
        ranges, colours = cast_all(poses, rng.integers(1, 5, n).astype(np.uint8), r_sbot=R,
                                   static_xyr=NEST, static_colours=NEST_COLOUR, d_camera=D_CAM)
        got, want = (ranges.copy(), colours.copy()), (ranges.copy(), colours.copy())
        add_noise(*got, noise, np.random.default_rng(trial), D_CAM)
        add_noise_reference(*want, noise, np.random.default_rng(trial), D_CAM)
        np.testing.assert_array_equal(got[0], want[0])
        np.testing.assert_array_equal(got[1], want[1])


def test_the_kernel_gives_a_viewer_whose_pose_is_not_finite_no_bearing():
    """camera.cast_all refuses such poses; the kernel itself sees nothing from them rather
    than index outside the scan (tests/packaging/test_sanitizers.py runs this under ASan)."""
    from sbot_core.world import _camera, camera
    poses = np.array([[0.0, 0.0, np.nan], [0.2, 0.0, 0.0], [np.inf, 0.0, 0.0]])
    ray_cos, ray_sin = camera._ray_directions(360)
    ranges, seen = np.empty((3, 360)), np.empty((3, 360), dtype=np.uint8)
    _camera.cast_all(poses, np.full(3, col.WHITE, dtype=np.uint8), np.zeros((0, 3)),
                     np.zeros(0, dtype=np.uint8), 0.058, 0.5, ray_cos, ray_sin, ranges, seen)
    assert np.isinf(ranges[0]).all() and not seen[0].any()
    with pytest.raises(ValueError, match='finite'):
        camera.cast_all(poses, np.full(3, col.WHITE, dtype=np.uint8), r_sbot=0.058, d_camera=0.5)
