"""A headless trial written as the bag a ROS-graph trial of it records: /sim/swarm_state,
every robot's /status, and /clock, with the trial's specification. Scoring, inspection, replay
and animation then work on fast trials too; a lock-stepped ROS trial of the same seed has the
same SwarmState at every step.
"""

from pathlib import Path

from sbot_core.bags import typestore as bag_types
from sbot_core.bags.recorder import BagRecorder
from sbot_core.experiments.headless import HeadlessResult

STATUS = 'swarm_interfaces/msg/ControllerStatus'
CLOCK = 'rosgraph_msgs/msg/Clock'


def write_trial_bag(result: HeadlessResult, path: Path, chunk_steps: int | None = None
                    ) -> Path:
    """Write `result` (run_headless(record=True)) as a bag at `path` (which must not exist).

    chunk_steps: end an MCAP chunk every so many steps, as the ROS recorder does about once a
    second (None: rosbags' 1 MiB chunks)."""
    rec = result.record
    if rec is None:
        raise ValueError('the trial was run without record=True')
    store = bag_types.swarm_typestore()
    t = store.types
    names = [f'sbot_{i}' for i in range(result.spec.robots)]
    topics = {bag_types.SWARM_STATE_TOPIC: bag_types.SWARM_STATE, '/clock': CLOCK}
    topics.update({f'/{name}/status': STATUS for name in names})
    header, point = t['std_msgs/msg/Header'], t['geometry_msgs/msg/Point']
    robot_state, swarm_state = t[bag_types.ROBOT_STATE], t[bag_types.SWARM_STATE]
    status, clock, time = t[STATUS], t[CLOCK], t['builtin_interfaces/msg/Time']
    nest = point(x=float(result.nest[0]), y=float(result.nest[1]), z=0.0)
    prey = point(x=float(result.prey[0]), y=float(result.prey[1]), z=0.0) \
        if result.prey is not None else point(x=0.0, y=0.0, z=0.0)
    t_control_ns = round(result.spec.controller_params().t_control * 1e9)
    recorder = BagRecorder(store, flush_interval_s=None)
    with recorder.open(path, topics, result.spec.to_dict()) as bag:
        for k, step in enumerate(rec.steps):
            if chunk_steps and k and k % chunk_steps == 0:
                bag.flush()
            stamp_ns = int(step) * t_control_ns
            stamp = time(sec=stamp_ns // 1_000_000_000, nanosec=stamp_ns % 1_000_000_000)
            bag.write('/clock', stamp_ns, clock(clock=stamp))
            poses, cols = rec.poses[k], rec.colours[k]
            robots = [robot_state(name=name, x=float(x), y=float(y), yaw=float(yaw),
                                  colour=int(c), fault=False)
                      for name, (x, y, yaw), c in zip(names, poses.tolist(), cols.tolist())]
            bag.write(bag_types.SWARM_STATE_TOPIC, stamp_ns, swarm_state(
                header=header(stamp=stamp, frame_id='world'), step=int(step), robots=robots,
                nest=nest, has_prey=result.prey is not None, prey=prey))
            if k >= len(rec.states):
                continue        # the last step is recorded but not answered
            # A status carries the LED the robot answered with: what the next step shows.
            answered = rec.colours[k + 1] if k + 1 < len(rec.colours) else cols
            for name, state, colour, condition in zip(
                    names, rec.states[k].tolist(), answered.tolist(),
                    rec.conditions[k].tolist()):
                bag.write(f'/{name}/status', stamp_ns, status(
                    header=header(stamp=stamp, frame_id=''), step=int(step), state=int(state),
                    colour=int(colour), condition=int(condition), input_ok=True, fault=''))
    return path
