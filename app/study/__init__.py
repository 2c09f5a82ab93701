"""Simulation → Study…: the dialog, its sliced work, and its commands."""
