"""The sim's parameters at run time: the ones it applies change at once, every other one is
read-only and refused with the reason (nothing is accepted and then ignored)."""

import pytest

from helpers.ros_required import import_rclpy
rclpy = import_rclpy()
from rcl_interfaces.srv import ListParameters, SetParameters  # noqa: E402
from rclpy.executors import SingleThreadedExecutor  # noqa: E402
from rclpy.parameter import Parameter  # noqa: E402
from visualization_msgs.msg import MarkerArray  # noqa: E402

from helpers.ros_process import executable, start, stop_cleanly, wait_for  # noqa: E402

pytestmark = pytest.mark.ros
LIVE = {'real_time_factor': 4.0, 'command_timeout': 2.0, 'retry_interval': 0.3,
        'markers_every': 1}


def _call(node, executor, client, request):
    future = client.call_async(request)
    assert wait_for(future.done, 15, lambda t: executor.spin_once(timeout_sec=t))
    return future.result()


def test_each_parameter_is_applied_or_refused(ros_ctx, tmp_path):
    log = tmp_path / 'sim.log'
    sim = start([executable('sbot_sim', 'sim'), '--ros-args', '-p', 'robot_count:=2',
                 '-p', 'lockstep:=false', '-p', 'markers_every:=50'], log_path=log)
    node = rclpy.create_node('sim_parameters_probe', context=ros_ctx)
    executor = SingleThreadedExecutor(context=ros_ctx)
    executor.add_node(node)
    markers = []
    node.create_subscription(MarkerArray, '/sim/markers', markers.append, 10)
    try:
        setter = node.create_client(SetParameters, '/sim/set_parameters')
        lister = node.create_client(ListParameters, '/sim/list_parameters')
        assert setter.wait_for_service(timeout_sec=30) and lister.wait_for_service(timeout_sec=5)
        names = _call(node, executor, lister, ListParameters.Request()).result.names
        assert {'robot_count', 'seed', 'prey_distance', 'lockstep', 'r_init'} <= set(names)
        # rclpy's own node parameters are not the sim's.
        for name in sorted(set(names) - {'use_sim_time', 'start_type_description_service'}):
            value = LIVE[name] if name in LIVE else _a_valid_other_value(name)
            request = SetParameters.Request(parameters=[
                Parameter(name, value=value).to_parameter_msg()])
            result = _call(node, executor, setter, request).results[0]
            if name in LIVE:
                assert result.successful, (name, result.reason)
            else:
                assert not result.successful, f'{name} was accepted and would be ignored'
                assert 'read-only' in result.reason or 'cannot change' in result.reason, \
                    (name, result.reason)
        # markers_every 1 took effect: markers now come every step, not every 50th.
        markers.clear()
        assert wait_for(lambda: len(markers) >= 20, 15,
                        lambda t: executor.spin_once(timeout_sec=t)), log.read_text()
    finally:
        stop_cleanly(sim, log)
        executor.shutdown()
        node.destroy_node()


def _a_valid_other_value(name: str):
    return {'robot_count': 3, 'seed': 5, 'prey_distance': 1.8, 'lockstep': True,
            'r_init': 0.6, 'camera_range_noise': 0.0, 'camera_colour_noise': 0.0,
            'proximity_noise': 0.0, 'startup_timeout': 1.0, 'start_paused': True,
            'state_subscribers': 1, 'max_steps': 10, 'physics_substeps': 2}[name]
