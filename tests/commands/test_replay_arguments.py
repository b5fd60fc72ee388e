"""`experiment replay`'s argument checks, which need no ROS graph."""

from experiment_manager.cli import main as experiment

from helpers.replay_bag import write_bag


def test_replay_refuses_unknown_topics_and_bad_rates(tmp_path, capsys):
    bag = write_bag(tmp_path / 'b')
    assert experiment(['replay', str(bag), '--topics', '/nope']) == 2
    assert 'has no topic /nope' in capsys.readouterr().err
    assert experiment(['replay', str(bag), '--rate', '0']) == 2
    assert experiment(['replay', str(tmp_path / 'missing')]) == 2
    assert 'no such bag' in capsys.readouterr().err
