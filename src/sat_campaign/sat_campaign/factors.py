"""Random factors of paper A (Table 2, Table 3's first column) for the two models.

Each factor has a bound (the Table 2 value) and says how it enters the model (A-21). The budget
runs every factor at +bound and at -bound, one at a time; the Monte Carlo draws all of them
together within their bounds. The number of factors changes M and sigma of eq. (12), so the two
lists are stated here and in docs/campaigns.md.
"""
from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class Factor:
    """A random factor of the pitch model (Table 3's first column).

    Parameters
    ----------
    name : str
        Column / case name.
    case : int
        Table 3 case number.
    bound : float
        Table 2 value, in `unit`.
    unit : str
        Unit of the bound ("rel", "m", "deg", "deg/s").
    enters : str
        How the factor enters the model (A-21).
    """

    name: str         # column / case name
    case: int         # Table 3 case number (pitch model) or running number (three-axis)
    bound: float      # Table 2 value, in `unit`
    unit: str
    enters: str       # how the factor enters the model


# The pitch model's 12 cases of spec sec. 11.1 (Table 3, first column); deltas in these units.
PITCH_FACTORS = (
    Factor("dIx", 1, 0.10, "rel", "plant I_x -> (1 +- 0.1) I_x in the gravity gradient (16)"),
    Factor("dIy", 2, 0.10, "rel", "plant I_y -> (1 +- 0.1) I_y in the equation of motion (13)"),
    Factor("dIz", 3, 0.10, "rel", "plant I_z -> (1 +- 0.1) I_z in the gravity gradient (16)"),
    Factor("dMa", 4, 0.20, "rel", "M_y^a -> (1 +- 0.2) M_y^a in (13)"),
    Factor("dMc", 5, 0.20, "rel", "M_y^c -> (1 +- 0.2) M_y^c in (13)"),
    Factor("dBx", 6, 0.10, "rel", "B_x,meas = (1 +- 0.1) B_x,true in the control law (14)-(15) only"),
    Factor("dBy", 7, 0.10, "rel", "B_y,meas = (1 +- 0.1) B_y,true, enters only through B^2 of (15)"),
    Factor("dBz", 8, 0.10, "rel", "B_z,meas = (1 +- 0.1) B_z,true in the control law only"),
    Factor("dr", 9, 5000.0, "m", "r -> r +- 5000 m in the field (10) and in omega_0 = sqrt(mu/r^3) "
           "(orbit_error='environment'; 'onboard': only the controller's omega_0)"),
    Factor("di", 10, 1.0, "deg", "i -> i +- 1 deg in the field (10) ('onboard': no effect, the "
           "pitch law uses no onboard inclination)"),
    Factor("dtheta", 11, 0.1, "deg", "theta_meas = theta +- 0.1 deg (constant bias) in (14)"),
    Factor("domega", 12, 0.001, "deg/s", "omega_y,meas = omega_y +- 0.001 deg/s (constant bias) in (14)"),
)

# The three-axis simulation: Table 2 rows mapped onto the simulation's parameters, one factor
# per component (20 factors). `param` is the bound parameter; the factor sets its distribution
# to 'max' with the bound on one component only (signed), every other bound to 0.
@dataclass(frozen=True)
class SimFactor:
    """A random factor of the three-axis simulation: one component of a Table 2 row.

    Parameters
    ----------
    name : str
        Case name.
    case : int
        Running number.
    table2 : int
        Table 2 row.
    param : str
        Bound parameter of the simulation.
    dist : str
        Its distribution parameter.
    component : int
        Component index (-1: scalar).
    bound : float
        Table 2 value, in `unit`.
    unit : str
        Unit of the bound.
    enters : str
        How the factor enters the model (A-21).
    """

    name: str
    case: int
    table2: int       # Table 2 row
    param: str        # bound parameter of the simulation
    dist: str         # its distribution parameter
    component: int    # component index (-1: scalar)
    bound: float
    unit: str
    enters: str


def _sim_factors():
    out = []
    k = 1

    def add(name, row, param, dist, comp, bound, unit, enters):
        nonlocal k
        out.append(SimFactor(name, k, row, param, dist, comp, bound, unit, enters))
        k += 1

    add("dr", 1, "orbit_knowledge.radius_error_bound_m", "orbit_knowledge.error_distribution", -1,
        5000.0, "m", "onboard orbit estimate |r| + dr on /sensors/orbit (truth unchanged)")
    add("di", 2, "orbit_knowledge.inclination_error_bound_deg", "orbit_knowledge.error_distribution",
        -1, 1.0, "deg", "onboard orbit estimate rotated by di about the line of nodes")
    for c, ax in enumerate(("roll", "pitch", "yaw")):
        add(f"datt_{ax}", 3, "attitude.error_bound_deg", "attitude.error_distribution", c, 0.1, "deg",
            f"attitude determination: body-axis rotation error about {'xyz'[c]} on /sensors/attitude")
    for c in range(3):
        add(f"dgyro_{'xyz'[c]}", 4, "gyro.bias_bound_deg_s", "gyro.bias_distribution", c, 0.001,
            "deg/s", f"gyro bias on omega_{'xyz'[c]} on /sensors/gyro")
    for c in range(3):
        add(f"dB_{'xyz'[c]}", 5, "magnetometer.scale_error_bound", "magnetometer.scale_error_distribution",
            c, 0.10, "rel", f"magnetometer scale error on B_{'xyz'[c]} on /sensors/magnetometer")
    for c in range(3):
        add(f"dI_{'xyz'[c]}", 6, "plant.inertia_spread_bound", "plant.inertia_spread_distribution", c,
            0.10, "rel", f"true principal moment I_{'xyz'[c]} -> (1 + d) I (dynamics and gravity gradient)")
    for c in range(3):
        add(f"dMa_{'xyz'[c]}", 7, "aerodynamic.spread_bound", "aerodynamic.spread_distribution", c,
            0.20, "rel", f"aerodynamic coefficients, component {'xyz'[c]}, scaled by (1 + d)")
    for c in range(3):
        add(f"dMc_{'xyz'[c]}", 8, "solar.spread_bound", "solar.spread_distribution", c, 0.20, "rel",
            f"solar-pressure coefficients, component {'xyz'[c]}, scaled by (1 + d)")
    return tuple(out)


SIM_FACTORS = _sim_factors()

# every (bound, distribution) pair of the simulation the factors touch
SIM_BOUND_PARAMS = tuple(dict.fromkeys((f.param, f.dist) for f in SIM_FACTORS))


def sim_nominal_overrides(params):
    """Parameters of the nominal three-axis case: every Table 2 draw off ('none').

    Parameters
    ----------
    params : dict
        The simulation's resolved parameters.

    Returns
    -------
    dict
        {distribution parameter: "none"}.
    """
    return {dist: "none" for _, dist in SIM_BOUND_PARAMS}


def sim_factor_overrides(params, factor, sign):
    """Parameters of one budget case: `factor` at sign * bound ('max' draw), all others off.

    Parameters
    ----------
    params : dict
        The simulation's resolved parameters.
    factor : SimFactor
        The factor.
    sign : float
        +1 or -1.

    Returns
    -------
    dict
        Overrides.
    """
    over = sim_nominal_overrides(params)
    for param, dist in SIM_BOUND_PARAMS:
        if param == factor.param:
            over[dist] = "max"
            if factor.component < 0:
                over[param] = sign * factor.bound
            else:
                v = [0.0, 0.0, 0.0]
                v[factor.component] = sign * factor.bound
                over[param] = v
            # the other quantity drawn with the same distribution parameter is set to 0
            for other, odist in SIM_BOUND_PARAMS:
                if odist == dist and other != param:
                    over[other] = 0.0 if np.ndim(params[other]) == 0 else [0.0] * len(params[other])
    return over


def sim_montecarlo_overrides(params, distribution="uniform"):
    """All Table 2 factors drawn together per run seed, each within its Table 2 bound.

    Parameters
    ----------
    params : dict
        The simulation's resolved parameters.
    distribution : str, optional
        Distribution of every draw ("uniform", ...).

    Returns
    -------
    dict
        Overrides.
    """
    over = {}
    for f in SIM_FACTORS:
        over[f.dist] = distribution
        if f.component < 0:
            over[f.param] = f.bound
        else:
            over.setdefault(f.param, [0.0, 0.0, 0.0])
            over[f.param] = list(over[f.param])
            over[f.param][f.component] = f.bound
    return over
