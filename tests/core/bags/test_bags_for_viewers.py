"""A bag opens in Foxglove, or any MCAP reader, with nothing of ours: every message of the
example bags decodes with the mcap library's ROS 2 decoder from the schemas in the file alone,
and the bags hold what a 3D panel draws (markers, poses in `world`)."""

from collections import Counter

from mcap.reader import make_reader
from mcap_ros2.decoder import DecoderFactory
import pytest
import yaml

from helpers.ros_process import REPO

EXAMPLES = sorted((REPO / 'bags' / 'examples').glob('goal_search_*'))


@pytest.mark.parametrize('bag', EXAMPLES, ids=lambda p: p.name)
def test_every_message_decodes_from_the_files_own_schemas(bag):
    counts = Counter()
    with open(next(bag.glob('*.mcap')), 'rb') as f:
        reader = make_reader(f, decoder_factories=[DecoderFactory()])
        for schema, channel, message, decoded in reader.iter_decoded_messages():
            counts[schema.name] += 1
            if schema.name == 'visualization_msgs/msg/MarkerArray':
                assert decoded.markers[0].action == 3          # DELETEALL first
                assert {m.header.frame_id for m in decoded.markers} == {'world'}
            elif schema.name == 'geometry_msgs/msg/PoseArray':
                assert decoded.header.frame_id == 'world' and len(decoded.poses) == 10
    meta = yaml.safe_load((bag / 'metadata.yaml').read_text())['rosbag2_bagfile_information']
    assert sum(counts.values()) == meta['message_count']
    assert counts['visualization_msgs/msg/MarkerArray'] and counts['geometry_msgs/msg/PoseArray']
    assert meta['ros_distro'] == 'jazzy'
    offered = {t['topic_metadata']['name']: t['topic_metadata']['offered_qos_profiles']
               for t in meta['topics_with_message_count']}
    assert offered['/sim/swarm_state'][0]['reliability'] == 'reliable'
