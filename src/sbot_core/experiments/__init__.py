"""The source's experiments without ROS: the trial specification, the headless runner, scoring
from ground truth, inspection of what a trial did, hand-made scenes, and parameter sweeps.

A headless Dask worker needs only this package (`pip install src`), not a ROS workspace.
"""
