"""`experiment inspect BAG`: the timeline summary, events, JSON and picture of a bag."""

import json
import subprocess

from experiment_manager.cli import main as experiment
from sbot_core.bags.recorder import BagRecorder
from sbot_core.bags.series import read_timeline
from sbot_core.colours import BLUE, GREEN, WHITE

from commands.test_animate import STEPS, T, write_bag
from helpers.ros_process import executable


def write_bag_with_conditions(path):
    """write_bag's trial, its statuses on every step with their conditions: sbot_0 joins at
    step 10 (condition 1), sbot_1 at 30; sbot_1 leaves at 45 (condition 10)."""
    from sbot_core.bags import typestore as bag_types
    header = T['std_msgs/msg/Header']
    point = T['geometry_msgs/msg/Point']
    topics = {'/sim/swarm_state': bag_types.SWARM_STATE}
    topics.update({f'/sbot_{i}/status': 'swarm_interfaces/msg/ControllerStatus'
                   for i in range(3)})
    with BagRecorder().open(path, topics, {'strategy': 'moving', 'robots': 3}) as bag:
        for k in range(STEPS):
            t = k * 100_000_000
            stamp = T['builtin_interfaces/msg/Time'](sec=t // 10**9, nanosec=t % 10**9)
            colours = [BLUE if k >= 11 else WHITE, GREEN if 31 <= k < 46 else WHITE, WHITE]
            poses = [(0.52, 0.0), (0.979, 0.0), (-0.3, -0.3)]
            robots = [T['swarm_interfaces/msg/RobotState'](
                name=f'sbot_{i}', x=x, y=y, yaw=0.0, colour=c, fault=False)
                for i, ((x, y), c) in enumerate(zip(poses, colours))]
            bag.write('/sim/swarm_state', t, T[bag_types.SWARM_STATE](
                header=header(stamp=stamp, frame_id='world'), step=k, robots=robots,
                nest=point(x=0.0, y=0.0, z=0.0), has_prey=False, prey=point(x=0.0, y=0.0, z=0.0)))
            conditions = [1 if k == 10 else 0, {30: 1, 45: 10}.get(k, 0), 0]
            states = [2 if k >= 10 else 0, 2 if 30 <= k < 45 else (1 if k >= 45 else 0), 0]
            for i in range(3):
                bag.write(f'/sbot_{i}/status', t, T['swarm_interfaces/msg/ControllerStatus'](
                    header=header(stamp=stamp, frame_id=''), step=k, state=states[i],
                    colour=colours[i], condition=conditions[i], input_ok=True, fault=''))
    return path


def test_inspect_reports_joins_releases_by_condition(tmp_path, capsys):
    bag = write_bag_with_conditions(tmp_path / 'b')
    t = read_timeline(bag)
    assert t.conditions[10, 0] == 1 and t.conditions[45, 1] == 10
    assert experiment(['inspect', str(bag), '--events']) == 0
    out = capsys.readouterr().out
    assert 'joins 2; releases: left 0, merged 0, link lost 1' in out
    assert 'sbot_1  link lost (condition 10)  green -> white' in out
    assert 'fragments 0' in out


def test_inspect_json_and_picture(tmp_path, capsys):
    bag = write_bag_with_conditions(tmp_path / 'b')
    png = tmp_path / 'timeline.png'
    assert experiment(['inspect', str(bag), '--json', '--picture', str(png)]) == 0
    row = json.loads(capsys.readouterr().out)
    assert row['joins'] == 2 and row['releases']['link lost'] == 1 and row['has_status']
    # sbot_1, 0.98 m out, strays until sbot_0 lights BLUE beside it at step 11; none at the end
    assert row['longest_stray_run'] == 1.1 and row['strays_final'] == 0
    assert png.stat().st_size > 10_000


def test_inspect_a_bag_without_statuses_and_a_missing_bag(tmp_path, capsys):
    bag = write_bag(tmp_path / 'plain', with_status=False)
    assert experiment(['inspect', str(bag)]) == 0
    out = capsys.readouterr().out
    assert 'no /status recorded' in out and 'joins 2' in out
    assert experiment(['inspect', str(tmp_path / 'missing')]) == 2
    assert 'missing' in capsys.readouterr().err


def test_inspect_into_a_closed_pipe_exits_quietly(tmp_path):
    """`experiment inspect BAG --events | head`: the reader leaves before the report is out.
    The command stops with 141 (SIGPIPE's status) and no traceback."""
    bag = write_bag_with_conditions(tmp_path / 'b')
    proc = subprocess.Popen([executable('experiment_manager', 'experiment'), 'inspect',
                             str(bag), '--events'],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    proc.stdout.close()            # before the command has imported anything: nobody reads
    err = proc.stderr.read()
    assert proc.wait(timeout=120) == 141
    assert 'Traceback' not in err and 'BrokenPipeError' not in err
