"""Sweeps of ROS-graph trials: one trial through the graph, in a ROS domain of its own, with a
bag per trial; the results row is the headless sweeps' (sbot_core.experiments.sweep)."""

from pathlib import Path
import shutil
import time

from sbot_core.experiments.sweep import base_row, error_row, finished_row
from sbot_core.experiments.trial_spec import TrialSpec


def run_ros_trial_row(spec_dict: dict, bags: str) -> dict:
    """Run one trial through the ROS graph and return its results row; the bag is
    `<bags>/<trial id>`. Never raises for a trial that fails (the row says why)."""
    from experiment_manager.graph import run_ros_trial
    started = time.perf_counter()
    try:
        spec = TrialSpec.from_dict(dict(spec_dict))
        row = base_row(spec.to_dict(), 'ros')
        bag = Path(bags) / row['trial_id']
        # a bag left by an interrupted earlier attempt of this trial: start afresh
        shutil.rmtree(bag, ignore_errors=True)
        shutil.rmtree(bag.with_name(bag.name + '_logs'), ignore_errors=True)
        result = run_ros_trial(spec, bag)
        row['bag'] = str(bag)
        row['command_faults'] = int(result.faults)
        # publishers of the robots' commands other than their controllers (the trial went on)
        row['intruders'] = len(result.intruders)
        return finished_row(row, result.score, started)
    except Exception as exc:  # recorded, never raised: one bad trial must not stop a sweep
        return error_row(spec_dict, 'ros', exc, time.perf_counter() - started)
