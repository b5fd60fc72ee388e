"""Who may command a robot: its controller, and nothing else (command_watch.py)."""

from sbot_core.command_watch import command_topics, CommandWatch, Endpoint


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
