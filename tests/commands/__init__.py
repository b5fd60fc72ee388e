"""Sweeps, plots, replay and animation."""
