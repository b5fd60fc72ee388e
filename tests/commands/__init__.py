"""Sweeps, plots, replay and animation (issue 6)."""
