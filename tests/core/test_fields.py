"""Settings said once (sbot_core.fields): checks, CLI options, ROS parameter ranges."""

import math

import pytest

from sbot_core.controller.params import ControllerParams
from sbot_core.experiments.trial_spec import check_world, SpecError, TrialSpec
from sbot_core.fields import check, FieldError, FieldInfo, parameter_spec, settings


def test_check_names_the_field_its_unit_and_bounds():
    meta = FieldInfo('a distance', '[m]', low=0.0, low_open=True, high=2.0)
    assert check('d', float, 1, meta) == 1.0 and isinstance(check('d', float, 1, meta), float)
    for bad, text in [(0.0, r'd \[m\] must be in \(0, 2\], not 0.0'), (math.inf, 'finite'),
                      (2.5, r'\(0, 2\]'), ('1', 'a number'), (True, 'a number')]:
        with pytest.raises(FieldError, match=text):
            check('d', float, bad, meta)
    with pytest.raises(FieldError, match='an integer'):
        check('n', int, 1.5, FieldInfo('a count', low=1, high=5))


def test_ros_ranges_come_from_the_bounds():
    spec = parameter_spec(float, FieldInfo('x', '[m]', low=0.0, low_open=True, high=10.0))
    assert spec.float_range[0] > 0.0 and spec.float_range[1] == 10.0
    assert spec.description == 'x [m]'
    assert parameter_spec(int, FieldInfo('n', low=1, high=500)).int_range == (1, 500)
    assert 'moving' in parameter_spec(str, FieldInfo('s', choices=('moving',))) \
        .additional_constraints


def test_every_field_is_described():
    for cls in (TrialSpec, ControllerParams):
        for f, meta in settings(cls):
            assert meta.help, f.name
            check(f.name, type(f.default), f.default, meta)      # the default is valid


def test_the_sim_takes_the_fixed_parameter_names():
    assert set(TrialSpec().sim_parameters()) == {
        'robot_count', 'seed', 'prey_distance', 'lockstep', 'r_init', 'camera_range_noise',
        'camera_colour_noise', 'proximity_noise', 'real_time_factor'}


def test_world_bounds_are_finite_and_shared():
    for robots, prey, r_init, field in [(0, 0.0, 0.5, 'robots'), (10, 1e300, 0.5, 'prey_distance'),
                                        (10, 0.3, 0.5, 'prey_distance'),
                                        (10, 0.0, 0.17, 'r_init')]:
        with pytest.raises(SpecError, match=field):
            check_world(robots, prey, r_init)
    with pytest.raises(SpecError, match='robots x steps'):
        TrialSpec(robots=500, duration=100_000.0)


@pytest.mark.parametrize('changes, text', [
    (dict(d_camera=1e-9), 'd_camera'), (dict(d_chain=9.0), 'd_chain'),
    (dict(d_merge=0.5, d_chain=0.4), 'd_merge'), (dict(t_orphan=0.0), 't_orphan'),
    (dict(g_ad=-1.0), 'g_ad'), (dict(strategy='walk'), 'strategy')])
def test_controller_parameters_are_checked_against_each_other(changes, text):
    with pytest.raises(ValueError, match=text):
        ControllerParams(**changes)
