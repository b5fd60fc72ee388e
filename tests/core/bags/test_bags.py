"""rosbag2/MCAP recording and reading with rosbags, the SwarmState fast parser, bad bags, and
recovery of recordings that were killed."""

import dataclasses
import json
import os
from pathlib import Path
import signal
import subprocess
import sys
import textwrap

import numpy as np
import pytest
import yaml

from mcap.records import Chunk
from mcap.stream_reader import StreamReader
from rosbags.rosbag2 import Reader, StoragePlugin, Writer
from rosbags.typesys import Stores, get_types_from_msg, get_typestore

from sbot_core.bags import folder
from sbot_core.bags import typestore as bag_types
from sbot_core.bags.errors import BagError
from sbot_core.bags.recorder import BagRecorder
from sbot_core.bags.swarm_state_cdr import CdrError, decode_swarm_states
from sbot_core.bags.reader import iter_messages
from sbot_core.bags.series import read_swarm_states
from sbot_core.bags.recovery import recover_bag
from sbot_core.experiments.bag_scoring import score_bag
from sbot_core.bags.typestore import SWARM_STATE, SWARM_STATE_TOPIC
from sbot_core.colours import BLUE, GREEN, RED, WHITE

REPO = Path(__file__).resolve().parents[3]
TS = bag_types.swarm_typestore()
T = TS.types


def stamp(k):
    return T['std_msgs/msg/Header'](
        stamp=T['builtin_interfaces/msg/Time'](sec=k // 10, nanosec=(k % 10) * 100_000_000),
        frame_id='world')


def point(x=0.0, y=0.0, z=0.0):
    return T['geometry_msgs/msg/Point'](x=float(x), y=float(y), z=float(z))


def robot(name, x, y, yaw=0.0, colour=WHITE, fault=False):
    return T['swarm_interfaces/msg/RobotState'](name=name, x=float(x), y=float(y),
                                                yaw=float(yaw), colour=int(colour),
                                                fault=bool(fault))


def swarm_state(k, robots, prey=None, nest=(0.0, 0.0), header=None):
    return T[SWARM_STATE](header=header or stamp(k), step=k, robots=robots,
                          nest=point(*nest), has_prey=prey is not None,
                          prey=point(*(prey or (0.0, 0.0))))


def cdr(message, typename=SWARM_STATE, little_endian=True):
    return bytes(TS.serialize_cdr(message, typename, little_endian=little_endian))


def random_messages(rng):
    """One random message of every swarm_interfaces message type: (topic, type, message)."""
    h = stamp(int(rng.integers(0, 10_000)))
    k = int(rng.integers(0, 2**40))
    n = int(rng.integers(0, 400))

    def msg(name, **values):
        return T[f'swarm_interfaces/msg/{name}'](header=h, step=k, **values)

    return [
        ('/sbot_0/led', 'swarm_interfaces/msg/LedColour',
         msg('LedColour', colour=int(rng.integers(0, 7)))),
        ('/sbot_0/wheel_speeds', 'swarm_interfaces/msg/WheelSpeeds',
         msg('WheelSpeeds', left=float(np.float32(rng.normal())),
             right=float(np.float32(rng.normal())))),
        ('/sbot_0/status', 'swarm_interfaces/msg/ControllerStatus',
         msg('ControllerStatus', state=int(rng.integers(0, 6)), colour=int(rng.integers(0, 7)),
             condition=int(rng.integers(0, 11)),
             input_ok=bool(rng.integers(0, 2)), fault='late scan' * int(rng.integers(0, 3)))),
        ('/sbot_0/camera_scan', 'swarm_interfaces/msg/CameraScan',
         msg('CameraScan', angle_min=0.0,
             angle_increment=float(np.float32(2 * np.pi / n)) if n else 0.0, range_max=0.5,
             ranges=np.where(rng.random(n) < 0.5, np.inf, rng.random(n)).astype(np.float32),
             colours=rng.integers(0, 7, n).astype(np.uint8))),
        ('/sbot_0/proximity', 'swarm_interfaces/msg/Proximity',
         msg('Proximity', angles=rng.random(16).astype(np.float32),
             activations=rng.random(16).astype(np.float32))),
        ('/debug/robot', 'swarm_interfaces/msg/RobotState',
         robot('sbot_' + 'x' * int(rng.integers(0, 9)), *rng.normal(size=3),
               colour=int(rng.integers(0, 7)), fault=bool(rng.integers(0, 2)))),
        (SWARM_STATE_TOPIC, SWARM_STATE, random_swarm_state(rng, int(rng.integers(0, 5)))),
    ]


def random_swarm_state(rng, n_robots, names=None):
    names = names or [f'sbot_{int(i)}' + 'q' * int(rng.integers(0, 4))
                      for i in rng.permutation(n_robots * 7 + 1)[:n_robots]]
    header = T['std_msgs/msg/Header'](
        stamp=T['builtin_interfaces/msg/Time'](sec=int(rng.integers(-2**31, 2**31)),
                                               nanosec=int(rng.integers(0, 10**9))),
        frame_id='w' * int(rng.integers(0, 9)))
    robots = [robot(name, *rng.normal(size=3) * 3, colour=int(rng.integers(0, 256)),
                    fault=bool(rng.integers(0, 2))) for name in names]
    prey = tuple(rng.normal(size=2)) if rng.random() < 0.5 else None
    return swarm_state(int(rng.integers(0, 2**62)), robots, prey, tuple(rng.normal(size=2)),
                       header)


def assert_same(a, b, where='msg'):
    """Field-for-field equality of rosbags messages (arrays exactly, NaN == NaN)."""
    if dataclasses.is_dataclass(a):
        assert type(a).__name__ == type(b).__name__, where
        for f in dataclasses.fields(a):
            assert_same(getattr(a, f.name), getattr(b, f.name), f'{where}.{f.name}')
    elif isinstance(a, np.ndarray):
        assert a.dtype == b.dtype and np.array_equal(a, b, equal_nan=True), where
    elif isinstance(a, list):
        assert len(a) == len(b), where
        for i, (x, y) in enumerate(zip(a, b)):
            assert_same(x, y, f'{where}[{i}]')
    else:
        assert a == b or (a != a and b != b), f'{where}: {a!r} != {b!r}'


def write_bag(path, states, spec=None, extra_topics=None, recorder=None):
    """A bag of SwarmState messages at log time step * 0.1 s."""
    topics = {SWARM_STATE_TOPIC: SWARM_STATE, **(extra_topics or {})}
    with (recorder or BagRecorder()).open(path, topics, spec) as bag:
        for message in states:
            bag.write_raw(SWARM_STATE_TOPIC, message.step * 100_000_000, cdr(message))
    return path


def growing_chain(steps=30, reach=20, names=('sbot_0', 'sbot_1', 'sbot_2', 'sbot_3')):
    """A chain that reaches a prey at 1.75 m when its RED arrives at step `reach`."""
    chain = [(0.4, BLUE), (0.8, GREEN), (1.2, RED)]
    for k in range(steps):
        robots = [robot(names[-1], 0.1, -0.3, 1.0, WHITE)]
        for i, (x, c) in enumerate(chain):
            here = k >= reach - 2 + i
            robots.append(robot(names[i], x if here else -2.0, 0.0, 0.5, c if here else WHITE))
        yield swarm_state(k, robots, prey=(1.75, 0.0))


# ---------------------------------------------------------------------------------------------
# types


def test_every_custom_type_is_registered_under_its_ros_name():
    names = set(bag_types.swarm_type_names())
    for stem in ('SwarmState', 'RobotState', 'LedColour', 'WheelSpeeds', 'ControllerStatus',
                 'CameraScan', 'Proximity'):
        assert f'swarm_interfaces/msg/{stem}' in names
    assert {'swarm_interfaces/srv/ResetWorld_Request',
            'swarm_interfaces/srv/ResetWorld_Response'} <= names
    assert T['swarm_interfaces/msg/LedColour'].BLUE == BLUE
    request = T['swarm_interfaces/srv/ResetWorld_Request'](seed=5, robot_count=10,
                                                           prey_distance=1.8)
    raw = TS.serialize_cdr(request, 'swarm_interfaces/srv/ResetWorld_Request')
    assert_same(TS.deserialize_cdr(raw, 'swarm_interfaces/srv/ResetWorld_Request'), request)


@pytest.mark.parametrize('typename', [n for n in bag_types.swarm_type_names() if '/msg/' in n])
def test_definition_text_describes_the_type(typename):
    text = bag_types.msg_definition_text(typename)
    assert text.startswith(
        (REPO / 'swarm_interfaces/msg' / (typename.split('/')[-1] + '.msg')).read_text())
    store = get_typestore(Stores.EMPTY)
    parsed = get_types_from_msg(text, typename)
    store.register(parsed)
    assert store.fielddefs[typename] == TS.fielddefs[typename]
    assert store.hash_rihs01(typename) == TS.hash_rihs01(typename)


def test_type_hashes_equal_rosidl_when_the_workspace_is_built():
    share = REPO / 'install/swarm_interfaces/share/swarm_interfaces/msg'
    descriptions = sorted(share.glob('*.json'))
    if not descriptions:
        pytest.skip('swarm_interfaces is not built')
    for description in descriptions:
        data = json.loads(description.read_text())
        expected = next(h['hash_string'] for h in data['type_hashes']
                        if h['type_name'] == f'swarm_interfaces/msg/{description.stem}')
        assert bag_types.type_hash(f'swarm_interfaces/msg/{description.stem}') == expected


def test_find_interface_dir_order(tmp_path, monkeypatch):
    assert bag_types.find_interface_dir() == REPO / 'swarm_interfaces'
    copy = tmp_path / 'copy' / 'swarm_interfaces'
    (copy / 'msg').mkdir(parents=True)
    (copy / 'msg' / 'RobotState.msg').write_text('string name\n')
    assert bag_types.find_interface_dir(copy / 'msg') == copy
    with pytest.raises(bag_types.InterfaceError, match='no swarm_interfaces'):
        bag_types.find_interface_dir(tmp_path)
    monkeypatch.setenv(bag_types.ENV_DIR, str(copy))
    assert bag_types.find_interface_dir() == copy
    # without env var and source tree: an ament prefix
    monkeypatch.delenv(bag_types.ENV_DIR)
    monkeypatch.setattr(bag_types, '_REPO_ROOT', tmp_path / 'nothing')
    prefix = tmp_path / 'prefix'
    (prefix / 'share').mkdir(parents=True)
    os.symlink(copy, prefix / 'share' / 'swarm_interfaces')
    monkeypatch.setenv('AMENT_PREFIX_PATH', f'/nonexistent{os.pathsep}{prefix}')
    assert bag_types.find_interface_dir() == prefix / 'share' / 'swarm_interfaces'
    monkeypatch.setenv('AMENT_PREFIX_PATH', '')
    with pytest.raises(bag_types.InterfaceError, match='SWARM_INTERFACES_DIR'):
        bag_types.find_interface_dir()


# ---------------------------------------------------------------------------------------------
# recording and round trip


def test_round_trip_of_every_custom_message_type(tmp_path):
    rng = np.random.default_rng(3)
    batches = [random_messages(rng) for _ in range(5)]
    topics = {topic: typename for topic, typename, _ in batches[0]}
    spec = {'seed': 12, 'strategy': 'moving', 'duration': 10.0, 'noise': np.float64(0.5),
            'grid': (0.1, 0.2)}
    path = tmp_path / 'bag'
    written = []
    with BagRecorder().open(path, topics, spec) as bag:
        for k, batch in enumerate(batches):
            for topic, typename, message in batch:
                bag.write_raw(topic, 1000 + k, cdr(message, typename))
                written.append((topic, 1000 + k, message))
    read = list(iter_messages(path))
    assert len(read) == len(written)
    key = (lambda item: (item[1], item[0]))
    for (topic, stamp_ns, message), (rtopic, rstamp, rmessage) in zip(
            sorted(written, key=key), sorted(read, key=key)):
        assert (rtopic, rstamp) == (topic, stamp_ns)
        assert_same(message, rmessage, topic)
    only = list(iter_messages(path, ['/sbot_0/led']))
    assert [m[0] for m in only] == ['/sbot_0/led'] * 5

    # MCAP storage, self-describing schemas, spec stored twice
    meta = yaml.safe_load((path / 'metadata.yaml').read_text())['rosbag2_bagfile_information']
    assert meta['storage_identifier'] == 'mcap' and meta['version'] == 9
    assert meta['relative_file_paths'] == ['bag.mcap'] and (path / 'bag.mcap').exists()
    assert meta['message_count'] == len(written)
    stored = yaml.safe_load(meta['custom_data'][folder.CUSTOM_DATA_KEY])
    expected_spec = {'seed': 12, 'strategy': 'moving', 'duration': 10.0, 'noise': 0.5,
                     'grid': [0.1, 0.2]}
    assert stored == expected_spec
    assert yaml.safe_load((path / folder.TRIAL_SPEC_FILE).read_text()) == expected_spec
    with Reader(path / 'bag.mcap') as raw_reader:   # the .mcap alone, without metadata.yaml
        definitions = {c.msgtype: c.msgdef.data for c in raw_reader.connections}
    for typename in topics.values():
        assert definitions[typename] == bag_types.msg_definition_text(typename)
    hashes = {t['topic_metadata']['type']: t['topic_metadata']['type_description_hash']
              for t in meta['topics_with_message_count']}
    assert hashes[SWARM_STATE] == bag_types.type_hash(SWARM_STATE)


def test_sidecar_is_written_at_open(tmp_path):
    path = tmp_path / 'bag'
    bag = BagRecorder().open(path, {SWARM_STATE_TOPIC: SWARM_STATE}, {'seed': 7})
    try:
        assert yaml.safe_load((path / 'trial.yaml').read_text()) == {'seed': 7}
        assert not (path / 'metadata.yaml').exists()
    finally:
        bag.close()
    bag.close()                                        # idempotent
    assert (path / 'metadata.yaml').exists()
    with pytest.raises(BagError, match='not open'):
        bag.write_raw(SWARM_STATE_TOPIC, 0, b'')


def test_recorder_refusals(tmp_path):
    path = tmp_path / 'bag'
    path.mkdir()
    with pytest.raises(BagError, match='already exists'):
        BagRecorder().open(path, {SWARM_STATE_TOPIC: SWARM_STATE})
    with pytest.raises(BagError, match='unknown message type'):
        BagRecorder().open(tmp_path / 'other', {'/x': 'nope_msgs/msg/Nope'})
    with BagRecorder().open(tmp_path / 'third', {SWARM_STATE_TOPIC: SWARM_STATE}) as bag:
        with pytest.raises(BagError, match='not opened for recording'):
            bag.write_raw('/elsewhere', 0, b'\x00\x01\x00\x00')
        with pytest.raises(BagError, match='already recorded'):
            bag.add_topic(SWARM_STATE_TOPIC, SWARM_STATE)
        bag.add_topic('/clock', 'rosgraph_msgs/msg/Clock')   # a standard type, added late
        bag.write('/clock', 5, T['rosgraph_msgs/msg/Clock'](
            clock=T['builtin_interfaces/msg/Time'](sec=1, nanosec=2)))
    (_, stamp_ns, clock), = iter_messages(tmp_path / 'third', '/clock')
    assert stamp_ns == 5 and clock.clock.nanosec == 2


def test_bag_is_finished_when_the_trial_raises(tmp_path):
    path = tmp_path / 'bag'
    states = list(growing_chain(steps=5))
    with pytest.raises(KeyboardInterrupt):
        with BagRecorder().open(path, {SWARM_STATE_TOPIC: SWARM_STATE}) as bag:
            for message in states:
                bag.write_raw(SWARM_STATE_TOPIC, message.step, cdr(message))
            raise KeyboardInterrupt
    assert len(read_swarm_states(path)) == 5


def test_periodic_flush_keeps_the_bag_valid(tmp_path):
    path = write_bag(tmp_path / 'bag', growing_chain(steps=50),
                     recorder=BagRecorder(flush_interval_s=0.0))
    series = read_swarm_states(path)
    assert list(series.steps) == list(range(50))
    with open(path / 'bag.mcap', 'rb') as f:
        chunks = sum(isinstance(r, Chunk) for r in StreamReader(f, emit_chunks=True).records)
    assert chunks >= 50


# ---------------------------------------------------------------------------------------------
# reading and scoring


def test_read_swarm_states_fields(tmp_path):
    states = list(growing_chain(steps=30, reach=20))
    path = write_bag(tmp_path / 'bag', states, {'seed': 5, 'strategy': 'static',
                                                'duration': 1000.0})
    series = read_swarm_states(path)
    assert len(series) == 30 and series.robot_count == 4
    assert series.names == ('sbot_3', 'sbot_0', 'sbot_1', 'sbot_2')
    assert list(series.steps) == list(range(30))
    assert list(series.log_times_ns) == [k * 100_000_000 for k in range(30)]
    assert list(series.stamps_ns) == [k * 100_000_000 for k in range(30)]
    for k, message in enumerate(states):
        for i, r in enumerate(message.robots):
            assert tuple(series.positions[k, i]) == (r.x, r.y)
            assert (series.yaws[k, i], series.colours[k, i], series.faults[k, i]) == \
                (r.yaw, r.colour, r.fault)
    assert series.has_prey.all() and tuple(series.prey[0]) == (1.75, 0.0)
    assert series.spec == {'seed': 5, 'strategy': 'static', 'duration': 1000.0}

    score = score_bag(path)
    assert score.success and score.completion_time == pytest.approx(2.0)
    assert (score.seed, score.strategy, score.t_exp) == (5, 'static', 1000.0)
    assert score.chains == 1 and score.max_distance == pytest.approx(1.2)
    assert score_bag(path, t_exp=50.0, seed=6).to_json_dict()['seed'] == 6


def test_read_reorders_robots_by_name(tmp_path):
    rng = np.random.default_rng(5)
    names = ['a', 'bb', 'ccc', 'dddd']
    states = []
    for k in range(20):
        order = rng.permutation(4) if k else np.arange(4)
        robots = [robot(names[i], i, k, colour=BLUE) for i in order]
        states.append(swarm_state(k, robots))
    series = read_swarm_states(write_bag(tmp_path / 'bag', states))
    assert series.names == tuple(names)
    assert np.array_equal(series.positions[:, :, 0], np.tile(np.arange(4.0), (20, 1)))
    assert np.array_equal(series.positions[:, :, 1], np.tile(np.arange(20.0)[:, None], (1, 4)))
    assert not series.trial_has_prey


def test_robot_set_change_is_an_error(tmp_path):
    states = [swarm_state(0, [robot('a', 0, 0)]), swarm_state(1, [robot('b', 0, 0)])]
    with pytest.raises(BagError, match='robots change'):
        read_swarm_states(write_bag(tmp_path / 'bag', states))


def test_fast_parser_equals_rosbags_deserializer():
    rng = np.random.default_rng(17)
    messages = [random_swarm_state(rng, int(rng.integers(0, 12))) for _ in range(300)]
    # same sizes, different names (structural bytes differ) and a shared layout
    messages += [random_swarm_state(rng, 3, ['ab', 'cd', 'ef']) for _ in range(20)]
    messages += [random_swarm_state(rng, 3, ['xy', 'zw', 'uv']) for _ in range(20)]
    messages[5].robots[0].x = float('nan')
    raws = [cdr(m) for m in messages]
    decoded = {}
    for indices, columns in decode_swarm_states(raws):
        for row, index in enumerate(indices):
            decoded[int(index)] = (row, columns)
    assert sorted(decoded) == list(range(len(raws)))
    for index, raw in enumerate(raws):
        reference = TS.deserialize_cdr(raw, SWARM_STATE)
        row, c = decoded[index]
        assert c.names == tuple(r.name for r in reference.robots)
        assert c.step[row] == reference.step
        assert c.stamp_ns[row] == reference.header.stamp.sec * 10**9 \
            + reference.header.stamp.nanosec
        expected = np.array([[r.x, r.y, r.yaw] for r in reference.robots]).reshape(-1, 3)
        assert np.array_equal(c.xyyaw[row], expected, equal_nan=True)
        assert list(c.colour[row]) == [r.colour for r in reference.robots]
        assert list(c.fault[row]) == [r.fault for r in reference.robots]
        assert tuple(c.nest[row]) == (reference.nest.x, reference.nest.y)
        assert c.has_prey[row] == reference.has_prey
        assert tuple(c.prey[row]) == (reference.prey.x, reference.prey.y)


def test_fast_parser_refuses_malformed_messages():
    raw = cdr(random_swarm_state(np.random.default_rng(1), 4))
    with pytest.raises(CdrError, match='message 1'):
        decode_swarm_states([raw, raw[:len(raw) // 2]])
    with pytest.raises(CdrError, match='left after'):
        decode_swarm_states([raw + bytes(16)])
    with pytest.raises(CdrError, match='little-endian'):
        decode_swarm_states([b'\x00\x00' + raw[2:]])
    # frame_id 'world': stamp 8 + length 4 + 6 bytes, step at 24, robots count at 32
    bad_count = bytearray(cdr(swarm_state(3, [robot('a', 0, 0)])))
    assert bad_count[4 + 32:4 + 36] == (1).to_bytes(4, 'little')
    bad_count[4 + 32:4 + 36] = (10**6).to_bytes(4, 'little')
    with pytest.raises(CdrError, match='cannot fit'):
        decode_swarm_states([bytes(bad_count)])


def test_big_endian_messages_are_read_through_rosbags(tmp_path):
    states = list(growing_chain(steps=10, reach=5))
    path = tmp_path / 'bag'
    with BagRecorder().open(path, {SWARM_STATE_TOPIC: SWARM_STATE}) as bag:
        for message in states:
            bag.write_raw(SWARM_STATE_TOPIC, message.step, cdr(message, little_endian=False))
    series = read_swarm_states(path)
    assert series.positions[-1, 3, 0] == 1.2 and series.colours[-1, 3] == RED
    assert score_bag(path).completion_time == pytest.approx(0.5)


def test_read_and_score_10_robots_10000_messages(tmp_path):
    """Every message read back and scored (how fast: bench/bench_bag_scoring.py)."""
    rng = np.random.default_rng(2)
    template = swarm_state(0, [robot(f'sbot_{i}', 0, 0) for i in range(10)], prey=(2.7, 0.0))
    path = tmp_path / 'big'
    positions = rng.uniform(-1.5, 1.5, (10_000, 10, 2))
    codes = rng.choice([BLUE, GREEN, RED, WHITE], (10_000, 10))
    with BagRecorder().open(path, {SWARM_STATE_TOPIC: SWARM_STATE}, {'duration': 1000.0}) as bag:
        for k in range(10_000):
            template.step = k
            template.header.stamp.sec, template.header.stamp.nanosec = k // 10, k % 10 * 10**8
            for i, r in enumerate(template.robots):
                r.x, r.y = positions[k, i]
                r.colour = int(codes[k, i])
            bag.write_raw(SWARM_STATE_TOPIC, k * 100_000_000, cdr(template))
    score = score_bag(path)
    series = read_swarm_states(path)
    assert np.array_equal(series.positions, positions) and np.array_equal(series.colours, codes)
    assert len(score.time) == 10_000


# ---------------------------------------------------------------------------------------------
# bad bags


def test_missing_and_foreign_bags(tmp_path):
    with pytest.raises(BagError, match='no such bag') as missing:
        read_swarm_states(tmp_path / 'nowhere')
    assert str(tmp_path / 'nowhere') in str(missing.value)
    assert isinstance(missing.value, ValueError)

    (tmp_path / 'empty').mkdir()
    with pytest.raises(BagError, match='not a rosbag2 bag'):
        score_bag(tmp_path / 'empty')

    foreign = tmp_path / 'foreign'
    store = get_typestore(Stores.ROS2_JAZZY)
    with Writer(foreign, version=9, storage_plugin=StoragePlugin.MCAP) as writer:
        connection = writer.add_connection('/chatter', 'std_msgs/msg/String', typestore=store)
        writer.write(connection, 1, store.serialize_cdr(
            store.types['std_msgs/msg/String'](data='hi'), 'std_msgs/msg/String'))
    for call in (read_swarm_states, score_bag, iter_messages):
        with pytest.raises(BagError, match='not a swarm bag.*std_msgs/msg/String') as err:
            call(foreign)
        assert str(foreign) in str(err.value)
    assert [m[2].data for m in iter_messages(foreign, require_swarm=False)] == ['hi']

    no_state = tmp_path / 'no_state'
    with BagRecorder().open(no_state, {'/sbot_0/led': 'swarm_interfaces/msg/LedColour'}):
        pass
    with pytest.raises(BagError, match='has no /sim/swarm_state topic'):
        read_swarm_states(no_state)
    with pytest.raises(BagError, match='has no topic /nope'):
        iter_messages(no_state, ['/nope'])

    empty_topic = tmp_path / 'empty_topic'
    write_bag(empty_topic, [])
    with pytest.raises(BagError, match='has no /sim/swarm_state messages'):
        read_swarm_states(empty_topic)


def test_garbage_mcap_is_a_bag_error(tmp_path):
    path = write_bag(tmp_path / 'bag', growing_chain(steps=5))
    (path / 'bag.mcap').write_bytes(b'this is not an mcap file at all' * 10)
    with pytest.raises(BagError, match=str(path)):
        read_swarm_states(path)
    with pytest.raises(BagError, match='not an MCAP file'):
        recover_bag(path)


def test_truncated_mcap_gives_a_clear_error_and_recovers(tmp_path):
    states = list(growing_chain(steps=400))
    path = write_bag(tmp_path / 'bag', states, {'seed': 3, 'duration': 40.0},
                     recorder=BagRecorder(flush_interval_s=0.0))   # one chunk per message
    full = read_swarm_states(path)
    mcap = path / 'bag.mcap'
    data = mcap.read_bytes()
    mcap.write_bytes(data[:len(data) // 2])
    with pytest.raises(BagError) as err:
        read_swarm_states(path)
    message = str(err.value)
    assert str(path) in message and 'truncated or corrupt' in message \
        and 'experiment score --recover' in message
    with pytest.raises(BagError, match='truncated'):
        iter_messages(path)

    report = recover_bag(path)
    assert report.recovered and 100 < report.messages < 400 and report.dropped_bytes > 0
    assert (path / 'bag.mcap.truncated').read_bytes() == data[:len(data) // 2]
    recovered = read_swarm_states(path)
    n = len(recovered)
    assert n == report.messages == report.topics[SWARM_STATE_TOPIC]
    assert np.array_equal(recovered.positions, full.positions[:n])
    assert np.array_equal(recovered.steps, full.steps[:n])
    assert recovered.spec == {'seed': 3, 'duration': 40.0}
    meta = yaml.safe_load((path / 'metadata.yaml').read_text())['rosbag2_bagfile_information']
    assert 'damaged bytes dropped' in meta['custom_data'][folder.RECOVERY_KEY]
    again = recover_bag(path)                      # now complete: left alone
    assert not again.recovered


def test_recover_a_complete_bag_is_a_no_op(tmp_path):
    path = write_bag(tmp_path / 'bag', growing_chain(steps=5))
    before = sorted(p.name for p in path.iterdir())
    assert not recover_bag(path).recovered
    assert sorted(p.name for p in path.iterdir()) == before


KILLED_RECORDER = textwrap.dedent('''
    import os, signal, sys
    sys.path.insert(0, sys.argv[3])
    sys.path.insert(0, os.path.dirname(sys.argv[4]))
    from pathlib import Path
    from rosbags.rosbag2 import StoragePlugin, Writer
    from sbot_core.bags import BagRecorder
    from sbot_core.bags import typestore as bag_types
    from test_bags import cdr, growing_chain
    mode, path = sys.argv[1], Path(sys.argv[2])
    states = list(growing_chain(steps=320))
    if mode == 'recorder':
        bag = BagRecorder(flush_interval_s=None).open(
            path, {bag_types.SWARM_STATE_TOPIC: bag_types.SWARM_STATE}, {'seed': 8})
        for message in states:
            bag.write_raw(bag_types.SWARM_STATE_TOPIC, message.step * 10**8, cdr(message))
            if message.step == 299:
                bag.flush()
    else:   # the plain rosbags writer: nothing reaches the file before 1 MiB of messages
        writer = Writer(path, version=9, storage_plugin=StoragePlugin.MCAP)
        writer.open()
        connection = writer.add_connection(bag_types.SWARM_STATE_TOPIC, bag_types.SWARM_STATE,
                                           typestore=bag_types.swarm_typestore())
        for message in states:
            writer.write(connection, message.step * 10**8, cdr(message))
    os.kill(os.getpid(), signal.SIGKILL)
''')


def kill_recording(tmp_path, mode):
    path = tmp_path / mode
    done = subprocess.run(
        [sys.executable, '-c', KILLED_RECORDER, mode, str(path), str(REPO / 'src'), __file__],
        capture_output=True, text=True, timeout=120)
    assert done.returncode == -signal.SIGKILL, done.stderr
    return path


@pytest.mark.slow
def test_a_killed_recorder_leaves_a_recoverable_bag(tmp_path):
    path = kill_recording(tmp_path, 'recorder')
    assert not (path / 'metadata.yaml').exists()
    with pytest.raises(BagError, match='interrupted.*experiment score --recover'):
        read_swarm_states(path)
    report = recover_bag(path, keep_original=False)
    assert report.recovered and report.messages == 300     # the 20 unflushed ones are lost
    assert not (path / 'recorder.mcap.truncated').exists()
    series = read_swarm_states(path)
    assert list(series.steps) == list(range(300)) and series.spec == {'seed': 8}
    score = score_bag(path)
    assert score.success and score.completion_time == pytest.approx(2.0)


def test_a_killed_plain_rosbags_writer_leaves_nothing(tmp_path):
    path = kill_recording(tmp_path, 'plain')
    assert (path / 'plain.mcap').stat().st_size == 0    # all of it was still in memory
    with pytest.raises(BagError, match='nothing to recover'):
        recover_bag(path)
