"""Shared test helpers (a plain module, so imports never depend on which conftest.py pytest
loaded last): paths, the Basilisk reference data file, scenario resolution."""
import os

from sat_controller.protocol import ControllerBase

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
SCENARIOS = os.path.join(ROOT, "ros_ws", "scenarios")
REFERENCE_CSV = os.path.join(ROOT, "tests", "data", "basilisk_bdot_trajectory_dt0.1.csv")


def scenario_params(name, overrides=(), node=None):
    """Resolved parameters of a scenario: merged over all nodes (node=None) or for one node."""
    from sat_sim.scenario import resolve_scenario
    res = resolve_scenario(os.path.join(SCENARIOS, f"{name}.yaml"), list(overrides))
    if node:
        return res[node]
    merged = {}
    for n in ("recorder", "controller", "sensors", "environment", "dynamics"):
        merged.update(res[n])
    return merged


_HELD_DOMAINS = []


def reserve_test_domain():
    """A ROS domain id reserved (flock, `sat_sim.domain`) until this test process ends, so test
    graphs never meet each other nor the graphs of another suite running on the machine."""
    from sat_sim.domain import reserve_domain_id
    r = reserve_domain_id()
    _HELD_DOMAINS.append(r)
    return r.domain_id


def astropy_zero_eop():
    """Context manager making astropy the offline reference of sat_dynamics.timescales: no IERS
    download, and an Earth-orientation table with UT1 - UTC = 0 and zero polar motion (the
    project's convention without EOP data), so astropy's GCRS/ITRS/TEME transforms can be
    compared with ERFA-based code at the millimetre level."""
    import astropy.units as u
    from astropy.table import QTable
    from astropy.utils import iers
    iers.conf.auto_download = False
    iers.conf.auto_max_age = None
    import numpy as np
    mjd = np.arange(36000.0, 90000.0, 1.0)
    zero = np.zeros_like(mjd)
    table = iers.IERS_B(QTable({"MJD": mjd * u.d, "UT1_UTC": zero * u.s, "PM_x": zero * u.arcsec,
                                "PM_y": zero * u.arcsec, "dX_2000A": zero * u.arcsec,
                                "dY_2000A": zero * u.arcsec}))
    return iers.earth_orientation_table.set(table)


def astropy_time(jd_utc1, jd_utc2, t_s):
    """astropy Time of a UTC epoch (two-part JD) + t_s SI seconds, with UT1 - UTC = 0."""
    import numpy as np
    from astropy.time import Time, TimeDelta
    t = Time(jd_utc1, jd_utc2, format="jd", scale="utc") + TimeDelta(np.asarray(t_s, float),
                                                                       format="sec")
    t.delta_ut1_utc = 0.0
    return t


def astropy_transform(r_m, v_m_s, source, target, time):
    """States (M, 3) [m, m/s] from astropy frame class `source` to `target` at `time`
    (use inside `astropy_zero_eop()`); v_m_s None: positions only. Returns (r, v or None)."""
    import astropy.units as u
    from astropy.coordinates import CartesianDifferential, CartesianRepresentation
    if v_m_s is None:
        rep = CartesianRepresentation(r_m.T * u.m)
    else:
        rep = CartesianRepresentation(r_m.T * u.m,
                                      differentials=CartesianDifferential(v_m_s.T * u.m / u.s))
    out = source(rep, obstime=time).transform_to(target(obstime=time))
    r = out.cartesian.xyz.to_value(u.m).T
    return r, (None if v_m_s is None else out.velocity.d_xyz.to_value(u.m / u.s).T)


class ConstantDipoleController(ControllerBase):
    """An in-process stand-in for a third-party controller that commands the same dipole
    (3,) [A m^2] at every tick, whatever it measures (the plant's limits are tested with it);
    a sat_controller.protocol.Controller (no wheel, no program)."""

    required_inputs = ("/sensors/magnetometer",)
    mode_names = {4: "bdot"}

    def __init__(self, n_runs, dipole_Am2):
        import numpy as np
        self.n_runs = n_runs
        self._m = np.tile(np.asarray(dipole_Am2, dtype=float), (n_runs, 1))
        self.mode = np.full(n_runs, 4, dtype=int)

    def step_measurements(self, meas):
        return self._m.copy()
