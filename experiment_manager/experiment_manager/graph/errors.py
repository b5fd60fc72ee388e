"""The one error a trial through the ROS graph reports to its caller."""


class TrialFailed(RuntimeError):
    """The trial could not run to its end (a process died, nothing arrived...)."""
