"""`experiment trial`'s options are made from the TrialSpec fields (sbot_core.fields), and each
does what it says: --headless --config --picture --r-init in a headless run, the ROS graph's
own (--free-running --record-sensors ...) in the processes a trial starts."""

import json
from pathlib import Path

import numpy as np
from PIL import Image
import yaml

from experiment_manager.cli import build_parser, main as experiment
from experiment_manager.graph.files import TrialFiles
from experiment_manager.graph.processes import by_role, RECORDER, SIM, TrialGraph
from experiment_manager.trial_cmd import spec_from_args
from sbot_core.bags.series import read_swarm_states
from sbot_core.experiments.bag_scoring import score_bag
from sbot_core.experiments.headless import run_headless
from sbot_core.experiments.trial_spec import TrialSpec
from sbot_core.fields import settings


def test_trial_options_are_the_fields_options():
    trial = _trial_parser()
    options = {a.dest: a.option_strings[0] for a in trial._actions if a.option_strings}
    for f, meta in settings(TrialSpec):
        if meta.option:
            assert options[f.name] == f'--{meta.option}'
    args = trial.parse_args(['--free-running', '--robots', '4', '--prey-distance', '2.25'])
    spec = spec_from_args(args)
    assert (spec.lockstep, spec.robots, spec.prey_distance) == (False, 4, 2.25)


def _trial_parser():
    return build_parser()._subparsers._group_actions[0].choices['trial']


def test_a_headless_trial_from_a_config_with_options_on_top_and_its_picture(tmp_path, capsys):
    """--config gives the spec, the options given change it, --picture draws the trial beside
    its bag, --r-init places the robots."""
    config = tmp_path / 'trial.yaml'
    config.write_text(yaml.safe_dump({'robots': 4, 'seed': 5, 'duration': 5.0,
                                      'strategy': 'aligning', 'r_init': 0.9}))
    bag = tmp_path / 'run'
    assert experiment(['trial', '--headless', '--config', str(config), '--seed', '7',
                       '--r-init', '0.3', '--picture', '--bag', str(bag), '--json']) == 0
    row = json.loads(capsys.readouterr().out)
    spec = TrialSpec(robots=4, seed=7, duration=5.0, strategy='aligning', r_init=0.3)
    assert TrialSpec.from_yaml(bag / 'trial.yaml') == spec
    run = run_headless(spec, record=True)
    assert score_bag(bag) == run.score and row['mode'] == 'headless'
    start = read_swarm_states(bag).positions[0]
    assert np.hypot(start[:, 0], start[:, 1]).max() <= 0.3
    picture = Path(row['picture'])
    assert picture == tmp_path / 'run.png'
    with Image.open(picture) as image:
        assert image.format == 'PNG' and min(image.size) > 100
        assert len(image.getcolors(1 << 16) or ()) > 3        # a drawing, not a blank


def test_the_ros_graph_options_reach_its_processes():
    """--free-running, --record-sensors, --r-init and --real-time-factor are what the sim and
    the recorder are started with; left out, the defaults."""
    files = TrialFiles(Path('/data/bags/t'), Path('/data/bags/t_logs'))
    args = _trial_parser().parse_args(['--free-running', '--record-sensors', '--r-init', '0.7',
                                       '--real-time-factor', '2'])
    table = TrialGraph().processes(spec_from_args(args), files)
    (sim,), (recorder,) = by_role(table, SIM), by_role(table, RECORDER)
    assert (sim.parameters['lockstep'], sim.parameters['r_init'],
            sim.parameters['real_time_factor']) == (False, 0.7, 2.0)
    assert recorder.parameters['record_sensors'] is True
    table = TrialGraph().processes(spec_from_args(_trial_parser().parse_args([])), files)
    (sim,), (recorder,) = by_role(table, SIM), by_role(table, RECORDER)
    assert (sim.parameters['lockstep'], sim.parameters['r_init']) == (True, TrialSpec().r_init)
    assert recorder.parameters['record_sensors'] is False
