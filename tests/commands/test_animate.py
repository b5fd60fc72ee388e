"""`experiment animate BAG OUT`: a GIF with one frame every N steps and the last,
drawn from /sim/swarm_state with the robots' /status; MP4 refused clearly without ffmpeg."""

import shutil
from pathlib import Path

from PIL import Image
import pytest

from experiment_manager.animate_cmd import frame_indices
from experiment_manager.cli import main as experiment
from sbot_core.bags import typestore as bag_types
from sbot_core.bags.recorder import BagRecorder
from sbot_core.bags.series import read_statuses, read_swarm_states
from sbot_core.colours import BLUE, GREEN, WHITE

TS = bag_types.swarm_typestore()
T = TS.types
STEPS = 53     # messages 0..52: with --every 10 the frames are 0, 10, ..., 50 and 52


def _time(ns: int):
    return T['builtin_interfaces/msg/Time'](sec=ns // 1_000_000_000, nanosec=ns % 1_000_000_000)


def write_bag(path: Path, with_status: bool = True) -> Path:
    """Three s-bots: sbot_0 joins the nest as BLUE at step 10, sbot_1 follows as GREEN at 30;
    the prey sits 1.8 m away."""
    topics = {'/sim/swarm_state': bag_types.SWARM_STATE}
    if with_status:
        topics.update({f'/sbot_{i}/status': 'swarm_interfaces/msg/ControllerStatus'
                       for i in range(3)})
    header = T['std_msgs/msg/Header']
    point = T['geometry_msgs/msg/Point']
    spec = {'strategy': 'moving', 'robots': 3, 'prey_distance': 1.8, 'seed': 4,
            'p_expl_to_chain': 0.01, 'p_chain_to_expl': 0.001}
    with BagRecorder().open(path, topics, spec) as bag:
        for k in range(STEPS):
            t = k * 100_000_000
            colours = [BLUE if k >= 10 else WHITE, GREEN if k >= 30 else WHITE, WHITE]
            poses = [(0.45, 0.0), (0.9 if k >= 30 else 0.2 + 0.01 * k, 0.05), (-0.3, -0.3)]
            robots = [T['swarm_interfaces/msg/RobotState'](
                name=f'sbot_{i}', x=x, y=y, yaw=0.1 * k, colour=c, fault=False)
                for i, ((x, y), c) in enumerate(zip(poses, colours))]
            bag.write('/sim/swarm_state', t, T[bag_types.SWARM_STATE](
                header=header(stamp=_time(t), frame_id='world'), step=k, robots=robots,
                nest=point(x=0.0, y=0.0, z=0.0), has_prey=True, prey=point(x=1.8, y=0.0, z=0.0)))
            if with_status and k % 2 == 0:     # statuses on even steps only: forward filled
                for i, c in enumerate(colours):
                    state = (2 if i == 1 or k < 30 else 3) if c != WHITE else 0
                    bag.write(f'/sbot_{i}/status', t, T['swarm_interfaces/msg/ControllerStatus'](
                        header=header(stamp=_time(t), frame_id=''), step=k, state=state,
                        colour=c, condition=0, input_ok=True, fault=''))
    return path


def test_frame_indices_include_the_last_step():
    assert frame_indices(53, 10) == [0, 10, 20, 30, 40, 50, 52]
    assert frame_indices(51, 10) == [0, 10, 20, 30, 40, 50]
    assert frame_indices(1, 10) == [0]
    assert frame_indices(5, 1) == [0, 1, 2, 3, 4]


def test_states_come_from_the_status_topics_forward_filled(tmp_path):
    bag = write_bag(tmp_path / 'b')
    series = read_swarm_states(bag)
    states, conditions = read_statuses(bag, series)
    assert conditions.shape == (STEPS, 3) and not conditions.any()
    assert states.shape == (STEPS, 3)
    assert states[9].tolist() == [0, 0, 0]         # all forward explorers
    assert states[11].tolist() == [2, 0, 0]        # step 11 has no status: step 10's
    assert states[52].tolist() == [3, 2, 0]        # not last, last, explorer
    assert read_statuses(write_bag(tmp_path / 'plain', with_status=False),
                         read_swarm_states(tmp_path / 'plain')) is None


@pytest.mark.slow
def test_animate_writes_a_gif_with_the_right_frame_count(tmp_path, capsys):
    bag = write_bag(tmp_path / 'trial')
    out = tmp_path / 'anim' / 'trial.gif'
    assert experiment(['animate', str(bag), str(out), '--every', '10', '--fps', '10']) == 0
    assert '7 frames' in capsys.readouterr().out
    with Image.open(out) as gif:
        assert gif.format == 'GIF'
        assert gif.n_frames == len(frame_indices(STEPS, 10)) == 7
        assert gif.info['duration'] == 100
        assert gif.width >= 500 and gif.height >= 500
        gif.seek(6)
        last = gif.convert('RGB')
    # the last frame shows the BLUE and GREEN chain members (colours of picture.RGB)
    pixels = set(last.get_flattened_data())
    assert (0x1f, 0x4f, 0xff) in pixels and (0x1f, 0xb3, 0x3a) in pixels
    assert not list(out.parent.glob('.*partial*'))


def test_animate_without_status_topics_and_whole_tracks(tmp_path):
    bag = write_bag(tmp_path / 'plain', with_status=False)
    out = tmp_path / 'plain.gif'
    assert experiment(['animate', str(bag), str(out), '--every', '25', '--trail', '-1']) == 0
    with Image.open(out) as gif:
        assert gif.n_frames == 4      # 0, 25, 50, 52


def test_animate_refuses_what_it_cannot_write(tmp_path, capsys):
    bag = write_bag(tmp_path / 'b')
    assert experiment(['animate', str(bag), str(tmp_path / 'x.avi')]) == 2
    assert 'must end in .gif or .mp4' in capsys.readouterr().err
    assert experiment(['animate', str(tmp_path / 'missing'), str(tmp_path / 'x.gif')]) == 2
    assert 'no such bag' in capsys.readouterr().err
    assert experiment(['animate', str(bag), str(tmp_path / 'x.gif'), '--every', '0']) == 2
    if shutil.which('ffmpeg') is None:
        assert experiment(['animate', str(bag), str(tmp_path / 'x.mp4')]) == 2
        assert 'MP4 needs ffmpeg' in capsys.readouterr().err
        assert not (tmp_path / 'x.mp4').exists()
    else:
        pytest.skip('ffmpeg is installed: MP4 is written (not covered here)')
