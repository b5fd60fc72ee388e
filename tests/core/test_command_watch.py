"""Who may command a robot: its controller, and nothing else (command_watch.py)."""

from sbot_core.command_watch import (
    command_topics, CommandWatch, Endpoint, UNKNOWN_NAME, UNKNOWN_NAMESPACE)


def test_only_the_robots_controller_may_publish_its_commands():
    watch = CommandWatch(2)
    assert watch.topics == ['/sbot_0/wheel_speeds', '/sbot_0/led', '/sbot_1/wheel_speeds',
                            '/sbot_1/led']
    own = Endpoint('controller', '/sbot_0', 'aa')
    assert watch.update('/sbot_0/wheel_speeds', [own], step=0) == []
    injector = Endpoint('injector', '/', 'bb')
    found = watch.update('/sbot_0/wheel_speeds', [own, injector], step=7)
    assert [(i.endpoint, i.step) for i in found] == [(injector, 7)]
    assert 'is not /sbot_0/controller' in found[0].reason
    # Reported once, however often it is seen.
    assert watch.update('/sbot_0/wheel_speeds', [own, injector], step=8) == []
    # A node posing as the controller (the right name, another endpoint) is an intruder too,
    # and so is the right name in the wrong robot's namespace.
    poser = Endpoint('controller', '/sbot_0', 'cc')
    assert [i.endpoint for i in watch.update('/sbot_0/wheel_speeds', [own, poser], 9)] == \
        [poser]
    wrong_robot = Endpoint('controller', '/sbot_0', 'dd')
    assert watch.update('/sbot_1/led', [wrong_robot], 9)[0].reason.startswith('/sbot_0/')
    assert len(watch.intruders) == 3
    assert '"node": "injector"' in watch.intruders[0].to_json()


def test_command_topics_name_each_robots_namespace():
    assert command_topics(1) == [('/sbot_0/wheel_speeds', '/sbot_0'), ('/sbot_0/led', '/sbot_0')]


def test_a_publisher_of_a_node_not_yet_known_is_judged_once_it_is():
    # The graph lists an endpoint before its node for a moment (seen in trials of a loaded
    # host: the robot's own controller, reported as an intruder).
    watch = CommandWatch(1, unknown_grace=3)
    topic = '/sbot_0/wheel_speeds'
    early = Endpoint(UNKNOWN_NAME, UNKNOWN_NAMESPACE, 'aa')
    assert watch.update(topic, [early], 0) == []
    assert watch.update(topic, [early], 1) == []
    assert watch.update(topic, [Endpoint('controller', '/sbot_0', 'aa')], 2) == []
    assert watch.intruders == []
    # One that never names its node (a bare DDS participant) is reported after the grace,
    # once, and the count starts again for one that comes and goes.
    bare = Endpoint(UNKNOWN_NAME, UNKNOWN_NAMESPACE, 'bb')
    own = Endpoint('controller', '/sbot_0', 'aa')
    assert watch.update(topic, [own, bare], 3) == []
    assert watch.update(topic, [own], 4) == []
    assert watch.update(topic, [own, bare], 5) == []
    assert watch.update(topic, [own, bare], 6) == []
    (found,) = watch.update(topic, [own, bare], 7)
    assert found.endpoint == bare and 'stays unknown' in found.reason
    assert watch.update(topic, [own, bare], 8) == []
