"""The RViz2 config and the Foxglove layout show what the sim publishes and bags record: every
topic they name is one of the sim's viewer topics, recorded by the recorder and present, with
the type the display draws, in the example bags; the fixed frame is the markers' frame."""

import json
from pathlib import Path

from mcap.reader import make_reader
import pytest
import yaml

from helpers.ros_process import REPO

pytestmark = pytest.mark.ros

RVIZ = REPO / 'experiment_manager' / 'rviz' / 'swarm.rviz'
FOXGLOVE = REPO / 'experiment_manager' / 'foxglove' / 'swarm_layout.json'
#: RViz2 display class -> the message type it draws.
RVIZ_TYPES = {'rviz_default_plugins/MarkerArray': 'visualization_msgs/msg/MarkerArray',
              'rviz_default_plugins/PoseArray': 'geometry_msgs/msg/PoseArray'}


def _bag_topics(bag: Path) -> dict[str, str]:
    """Topic -> schema name of a bag's MCAP file, as a viewer reads it."""
    (path,) = bag.glob('*.mcap')
    with path.open('rb') as stream:
        summary = make_reader(stream).get_summary()
    return {c.topic: summary.schemas[c.schema_id].name for c in summary.channels.values()}


def _rviz_topics() -> dict[str, str]:
    config = yaml.safe_load(RVIZ.read_text())
    displays = config['Visualization Manager']['Displays']
    return {d['Topic']['Value']: RVIZ_TYPES[d['Class']] for d in displays if 'Topic' in d}


def test_rviz_shows_the_markers_and_poses_in_the_world_frame():
    from sbot_sim.markers import MARKERS_TOPIC, POSES_TOPIC, WORLD_FRAME
    config = yaml.safe_load(RVIZ.read_text())
    assert config['Visualization Manager']['Global Options']['Fixed Frame'] == WORLD_FRAME
    assert _rviz_topics() == {MARKERS_TOPIC: 'visualization_msgs/msg/MarkerArray',
                              POSES_TOPIC: 'geometry_msgs/msg/PoseArray'}


def test_the_foxglove_layout_has_a_3d_panel_on_the_viewer_topics_in_world():
    from sbot_sim.markers import MARKERS_TOPIC, POSES_TOPIC, WORLD_FRAME
    layout = json.loads(FOXGLOVE.read_text())
    panels = layout['configById']
    three_d = [config for key, config in panels.items() if key.startswith('3D!')]
    assert len(three_d) == 1
    assert three_d[0]['followTf'] == WORLD_FRAME
    assert {t for t, v in three_d[0]['topics'].items() if v.get('visible')} == \
        {MARKERS_TOPIC, POSES_TOPIC}
    shown = _layout_panel_ids(layout['layout'])
    assert shown == set(panels), 'every configured panel is in the layout and no other'


def _layout_panel_ids(node) -> set[str]:
    if isinstance(node, str):
        return {node}
    return _layout_panel_ids(node['first']) | _layout_panel_ids(node['second'])


def _foxglove_topics() -> set[str]:
    layout = json.loads(FOXGLOVE.read_text())
    topics = set()
    for config in layout['configById'].values():
        topics |= set(config.get('topics', {}))
        if 'topicPath' in config:
            topics.add(config['topicPath'].split('.')[0])
    return topics


def test_what_the_viewers_show_is_recorded_by_the_recorder_with_that_type():
    from experiment_manager.recorder_node import trial_topics
    recorded = {topic: name for topic, (_, name) in trial_topics(3, False).items()}
    for topic, kind in _rviz_topics().items():
        assert recorded.get(topic) == kind, topic
    assert _foxglove_topics() <= set(recorded)


EXAMPLE_BAGS = sorted(p for p in (REPO / 'bags' / 'examples').iterdir() if p.is_dir())


@pytest.mark.parametrize('bag', EXAMPLE_BAGS, ids=[p.name for p in EXAMPLE_BAGS])
def test_what_the_viewers_show_is_in_the_example_bags(bag):
    topics = _bag_topics(bag)
    for topic, kind in _rviz_topics().items():
        assert topics.get(topic) == kind, (bag.name, topic)
    assert _foxglove_topics() <= set(topics), bag.name
