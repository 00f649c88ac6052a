"""Rigid-body attitude dynamics, orbit, geomagnetic field and disturbance torques (core + dynamics and environment nodes)."""
