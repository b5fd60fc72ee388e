"""`experiment trial`'s options are made from the TrialSpec fields (sbot_core.fields)."""

from experiment_manager.cli import build_parser
from experiment_manager.trial_cmd import spec_from_args
from sbot_core.experiments.trial_spec import TrialSpec
from sbot_core.fields import settings


def test_trial_options_are_the_fields_options():
    trial = build_parser()._subparsers._group_actions[0].choices['trial']
    options = {a.dest: a.option_strings[0] for a in trial._actions if a.option_strings}
    for f, meta in settings(TrialSpec):
        if meta.option:
            assert options[f.name] == f'--{meta.option}'
    args = trial.parse_args(['--free-running', '--robots', '4', '--prey-distance', '2.25'])
    spec = spec_from_args(args)
    assert (spec.lockstep, spec.robots, spec.prey_distance) == (False, 4, 2.25)
