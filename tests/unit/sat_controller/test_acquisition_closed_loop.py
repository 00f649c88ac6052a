"""Closed loop of the acquisition (in-process driver, the default scenario's plant, sensors,
disturbances and field): from 150 deg off the orbital frame about six axes, nearly at rest as
after a detumble, the default law (the acquisition LQR in orbital axes) reaches the hold within
125 min (measured: 47-119 min), where the same gain in body axes and the capture PD mostly do
not. (It does not check that the box is then kept: before the model-preview fit has its 3000 s
of hold data the hold has only the instantaneous feed-forward; the requirement Monte Carlo
measures the whole mission.)"""
import math

import numpy as np

from satsim_testing import scenario_params
from sat_controller.magnetic_laws import HOLD
from sat_dynamics.attitude import attitude_from_orbital
from sat_dynamics.environment import orbit_state
from sat_sim.analysis import attitude_errors
from sat_sim.driver import InProcessDriver

AXES = np.array([[0.48, -0.6, 0.64], [1, 0, 0], [0, 1, 0], [0, 0, 1], [-0.6, 0.0, 0.8], [0.36, 0.48, -0.8]])


def fly(law, minutes, angle_deg=150.0):
    """(time of the first hold [s] or nan, final max |angle| [deg], final max |rate rel.
    orbital| [deg/s]) per run."""
    n = len(AXES)
    seeds = list(range(3, 3 + n))
    p = scenario_params("default", [("run.duration_s", minutes * 60.0), ("acquire.law", law)])
    d = InProcessDriver(p, seeds)
    axes = AXES / np.linalg.norm(AXES, axis=1, keepdims=True)
    half = math.radians(angle_deg) / 2
    q_bo = np.c_[axes * math.sin(half), np.full(n, math.cos(half))]
    r, v = orbit_state(d.plant, 0.0)
    d.q = np.ascontiguousarray(attitude_from_orbital(q_bo, r, v), dtype=float)
    d.w = np.ascontiguousarray(np.tile(np.radians([0.05, 0.11, -0.03]), (n, 1)), dtype=float)
    first_hold = np.full(n, np.nan)
    last = [None]

    def observe(k, t_s, r, v_body, env, meas, m):
        a, rate = attitude_errors(r, d.q, d.w, v_body)
        last[0] = (np.abs(a).max(1), np.abs(rate).max(1))
        first_hold[np.isnan(first_hold) & (d.controller.mode == HOLD)] = t_s

    d.run(record=False, observer=observe)
    return first_hold, last[0][0], last[0][1]


def test_orbital_axes_acquisition_reaches_the_hold_from_150_deg():
    t_hold, angle_end, rate_end = fly("lqr_orbital", 125.0)
    assert np.all(t_hold < 125 * 60.0), t_hold / 60
    assert np.all(angle_end < 5.0) and np.all(rate_end < 0.01), (angle_end, rate_end)


def test_body_axes_gain_and_capture_pd_mostly_do_not_in_that_time():
    """The contrast that makes the orbital axes the point: the same LQR gain in body axes (it
    reads the field turned by the error) and the slow capture PD reach the hold in at most two
    of the six cases in the same time (measured: 2 and 1)."""
    for law in ("lqr", "pd"):
        t_hold = fly(law, 125.0)[0]
        assert np.sum(t_hold < 125 * 60.0) <= 2, (law, t_hold / 60)
