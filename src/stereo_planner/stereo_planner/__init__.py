"""Stereo-imaging maneuver planner (paper B) and the planner node."""
