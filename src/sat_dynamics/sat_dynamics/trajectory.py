"""Trajectory tables: how the real-world models reach the propagator and the environment.

Everything of the truth world that depends on position and time only, not on the attitude (the
orbit, the geomagnetic field along it, the Sun, the illuminated fraction, the atmospheric
density), is evaluated once per run before the run, at uniform nodes t_j = j h (h =
`trajectory.node_step_s`) from t = 0 to past the run's end, by *providers*: plain numpy
functions, free to be as expensive as SGP4, a degree-13 field model or NRLMSIS. The RK4 loop
(sat_dynamics.rigid_body) and the environment's tick evaluation (sat_dynamics.environment)
interpolate the tables with numba kernels (sat_dynamics.kernels): cubic Hermite position and its
derivative from the (r, v) nodes, 4-point cubic Lagrange for the field, the Sun and the density.

Provider signatures (p: resolved parameters; epoch_utc: the run's t = 0, ISO 8601 UTC; t_s (M,)
node times since that epoch [s]):

    orbit:   fn(p, epoch_utc, t_s) -> (r_eci_m (M, 3), v_eci_m_s (M, 3))
    field:   fn(p, epoch_utc, t_s, r_eci_m) -> field_eci_T (M, 3)
    sun:     fn(p, epoch_utc, t_s) -> sun_eci_m (M, 3)        (Earth -> Sun position)
    shadow:  fn(p, r_eci_m, sun_eci_m) -> lit_fraction (M,)   (0 umbra .. 1 full Sun)
    density: fn(p, epoch_utc, t_s, r_eci_m) -> rho_kg_m3 (M,)

A provider is chosen by the parameter named in `SELECTORS[kind]` and registered with
`register_provider(kind, name, fn)`. The providers here are the papers' analytic models, so the
table mode can be checked against the analytic mode now.
"""
from dataclasses import dataclass, field as dc_field
import datetime
import math

import numpy as np
from numba import njit

from . import kernels as K
from .analytic_models import field_model, orbit_elements
from .constants import AU_M
from .environment import density_kg_m3, sun_direction_eci, sunlit
from .kernels import JIT

KINDS = ("orbit", "field", "sun", "shadow", "density")
# the channels each kind fills
CHANNELS = {"orbit": ("r_eci_m", "v_eci_m_s"), "field": ("field_eci_T",), "sun": ("sun_eci_m",),
            "shadow": ("lit_fraction",), "density": ("density_kg_m3",)}
SCALAR = ("lit_fraction", "density_kg_m3")


# ------------------------------------------------------------------------------------- kernels
@njit(**JIT)
def _state_batch(r, v, rows, t_s, h_s, out_r, out_v):
    for i in range(rows.shape[0]):
        (out_r[i, 0], out_r[i, 1], out_r[i, 2],
         out_v[i, 0], out_v[i, 1], out_v[i, 2]) = K.hermite_state(r, v, rows[i], t_s, h_s)


@njit(**JIT)
def _vector_batch(tab, rows, t_s, h_s, out):
    for i in range(rows.shape[0]):
        out[i, 0], out[i, 1], out[i, 2] = K.lagrange_vector(tab, rows[i], t_s, h_s)


@njit(**JIT)
def _scalar_batch(tab, rows, t_s, h_s, out):
    for i in range(rows.shape[0]):
        out[i] = K.lagrange_scalar(tab, rows[i], t_s, h_s)


@njit(**JIT)
def _circular_orbit_times(el, t_s, out_r, out_v):
    for j in range(t_s.shape[0]):
        (out_r[j, 0], out_r[j, 1], out_r[j, 2],
         out_v[j, 0], out_v[j, 1], out_v[j, 2]) = K.circular_orbit(t_s[j], el[0], el[1], el[2],
                                                                    el[3], el[4])


@njit(**JIT)
def _field_times(t_s, r, fld, r_ref_m, mode, out):
    for j in range(t_s.shape[0]):
        out[j, 0], out[j, 1], out[j, 2] = K.field_eci(t_s[j], r[j, 0], r[j, 1], r[j, 2], fld[0],
                                                      fld[1], fld[2], fld[3], fld[4], r_ref_m, mode)


# ------------------------------------------------------------------- the analytic providers
def parse_epoch_utc(epoch_utc):
    """A timezone-aware datetime of an ISO 8601 UTC epoch ('Z' accepted; naive means UTC).

    Parameters
    ----------
    epoch_utc : str
        The epoch.

    Returns
    -------
    datetime.datetime
        The epoch, UTC.
    """
    e = datetime.datetime.fromisoformat(str(epoch_utc).replace("Z", "+00:00"))
    return e if e.tzinfo else e.replace(tzinfo=datetime.timezone.utc)


def epoch_offset_s(p, epoch_utc):
    """Seconds from the scenario's `epoch_utc` to a run's epoch (the analytic models' elements and
    Earth rotation angle are given at the scenario's epoch).

    Parameters
    ----------
    p : dict
        One scenario's resolved dynamics parameters.
    epoch_utc : str
        The run's epoch, ISO 8601 UTC.

    Returns
    -------
    float
        Offset [s].
    """
    return (parse_epoch_utc(epoch_utc) - parse_epoch_utc(p["epoch_utc"])).total_seconds()


def circular_orbit_provider(p, epoch_utc, t_s):
    """The papers' circular orbit (`kernels.circular_orbit` of the scenario's mean elements,
    [A, eq. (10), A-9]) at times after the run's epoch.

    Parameters
    ----------
    p : dict
        One scenario's resolved dynamics parameters.
    epoch_utc : str
        The run's epoch, ISO 8601 UTC.
    t_s : array_like, shape (M,)
        Times after the run's epoch [s].

    Returns
    -------
    r : ndarray, shape (M, 3)
        Position in ECI [m].
    v : ndarray, shape (M, 3)
        Velocity in ECI [m/s].
    """
    t = np.asarray(t_s, dtype=float) + epoch_offset_s(p, epoch_utc)
    r = np.empty((len(t), 3))
    v = np.empty((len(t), 3))
    _circular_orbit_times(orbit_elements(p), t, r, v)
    return r, v


def dipole_field_provider(p, epoch_utc, t_s, r_eci_m):
    """The scenario's dipole field (`field.model`: paper_dipole [A, eq. (10)], igrf2020_dipole,
    frozen_eci) through `kernels.field_eci`, the Earth rotating from the epoch's angle.

    Parameters
    ----------
    p : dict
        One scenario's resolved dynamics parameters.
    epoch_utc : str
        The run's epoch, ISO 8601 UTC.
    t_s : array_like, shape (M,)
        Times after the run's epoch [s].
    r_eci_m : array_like, shape (M, 3)
        Positions in ECI (GCRS) at those times [m].

    Returns
    -------
    ndarray, shape (M, 3)
        Field in ECI [T].
    """
    fm = field_model(p)
    t = np.asarray(t_s, dtype=float) + epoch_offset_s(p, epoch_utc)
    out = np.empty((len(t), 3))
    _field_times(t, np.ascontiguousarray(r_eci_m, dtype=float), fm.row(), fm.r_ref_m, fm.mode, out)
    return out


def analytic_sun_provider(p, epoch_utc, t_s):
    """Earth -> Sun position: `environment.sun_direction_eci` (Astronomical Almanac low-precision
    ephemeris) times 1 AU (the distance's +-1.7 % annual variation is ignored, as the constant
    light pressure of [A, sec. 4.5] does).

    Parameters
    ----------
    p : dict
        One scenario's resolved dynamics parameters.
    epoch_utc : str
        The run's epoch, ISO 8601 UTC.
    t_s : array_like, shape (M,)
        Times after the run's epoch [s].

    Returns
    -------
    ndarray, shape (M, 3)
        Sun position in ECI [m].
    """
    return sun_direction_eci(epoch_utc, np.asarray(t_s, dtype=float)) * AU_M


def cylindrical_shadow_provider(p, r_eci_m, sun_eci_m):
    """`environment.sunlit`: 1 in sunlight, 0 in the Earth's cylindrical shadow.

    Parameters
    ----------
    p : dict
        One scenario's resolved dynamics parameters.
    r_eci_m : array_like, shape (M, 3)
        Positions in ECI (GCRS) at those times [m].
    sun_eci_m : array_like, shape (M, 3)
        Sun positions in ECI [m].

    Returns
    -------
    ndarray, shape (M,)
        Lit fraction.
    """
    s = np.asarray(sun_eci_m, dtype=float)
    return sunlit(r_eci_m, s / np.linalg.norm(s, axis=-1, keepdims=True))


def exponential_density_provider(p, epoch_utc, t_s, r_eci_m):
    """`environment.density_kg_m3`: exponential atmosphere with the diurnal bulge (the
    `aerodynamic.*` parameters of the environment schema).

    Parameters
    ----------
    p : dict
        One scenario's resolved dynamics parameters.
    epoch_utc : str
        The run's epoch, ISO 8601 UTC.
    t_s : array_like, shape (M,)
        Times after the run's epoch [s].
    r_eci_m : array_like, shape (M, 3)
        Positions in ECI (GCRS) at those times [m].

    Returns
    -------
    ndarray, shape (M,)
        Density [kg/m^3].
    """
    sun = sun_direction_eci(epoch_utc, np.asarray(t_s, dtype=float))
    return density_kg_m3(r_eci_m, sun, p["aerodynamic.density_kg_m3"],
                         p["aerodynamic.reference_altitude_m"], p["aerodynamic.scale_height_m"],
                         p["aerodynamic.diurnal_amplitude"])


PROVIDERS = {
    "orbit": {"circular": circular_orbit_provider},
    "field": {"paper_dipole": dipole_field_provider, "igrf2020_dipole": dipole_field_provider,
              "frozen_eci": dipole_field_provider},
    "sun": {"analytic": analytic_sun_provider},
    "shadow": {"cylindrical": cylindrical_shadow_provider},
    "density": {"exponential": exponential_density_provider},
}
# kind -> (parameter that names its provider, name used while that parameter does not exist)
SELECTORS = {"orbit": ("orbit.source", "circular"), "field": ("field.model", "igrf2020_dipole"),
             "sun": ("sun.model", "analytic"), "shadow": ("eclipse.model", "cylindrical"),
             "density": ("atmosphere.model", "exponential")}


def register_provider(kind, name, fn, parameter=None):
    """Make `fn` the provider of `kind` when the selecting parameter has the value `name`.

    Parameters
    ----------
    kind : str
        Provider kind, one of `KINDS` ("orbit", "field", "sun", "shadow", "density").
    name : str
        Value of the selecting parameter that chooses `fn`.
    fn : callable
        The provider (the signature of the kind's analytic provider).
    parameter : str, optional
        Parameter that selects the kind's provider from now on (default: SELECTORS[kind][0]).
    """
    if kind not in PROVIDERS:
        raise ValueError(f"unknown provider kind {kind!r} (known: {', '.join(KINDS)})")
    PROVIDERS[kind][name] = fn
    if parameter is not None:
        SELECTORS[kind] = (parameter, SELECTORS[kind][1])


def provider_name(p, kind):
    """Name of the provider of `kind` that the parameters select.

    Parameters
    ----------
    p : dict
        One scenario's resolved dynamics parameters.
    kind : str
        Provider kind.

    Returns
    -------
    str
        Value of the selecting parameter, or the kind's default while it does not exist.
    """
    param, default = SELECTORS[kind]
    return p.get(param, default)


def provider(p, kind):
    """The registered provider function of `kind` selected by the parameters.

    Parameters
    ----------
    p : dict
        One scenario's resolved dynamics parameters.
    kind : str
        Provider kind.

    Returns
    -------
    callable
        The provider; a one-line ValueError when none is registered under that name.
    """
    name = provider_name(p, kind)
    try:
        return PROVIDERS[kind][name]
    except KeyError:
        raise ValueError(f"parameter '{SELECTORS[kind][0]}': no {kind} provider {name!r} "
                         f"(registered: {', '.join(sorted(PROVIDERS[kind]))})") from None


# orbit provider name -> fn(p) -> orbital period [s] (run.orbits counts these periods)
PERIODS = {}


def orbital_period_s(p):
    """The period `run.orbits` counts: of the real orbit's mean motion when the orbit source
    registered one in PERIODS (the TLE's mean motion, the state vector's osculating semi-major
    axis), else of the papers' circular orbit (2 pi / n of the mean elements).

    Parameters
    ----------
    p : dict
        One scenario's resolved dynamics parameters.

    Returns
    -------
    float
        Period [s].
    """
    fn = PERIODS.get(provider_name(p, "orbit")) if "orbit.source" in p else None
    if fn is not None:
        return float(fn(p))
    from .analytic_models import mean_motion_rad_s
    return 2.0 * math.pi / mean_motion_rad_s(p)


def check_trajectory_parameters(p):
    """Cross-parameter checks: a real orbit source needs the table mode; in the table mode the orbit
    and field providers must be registered; the real-world inputs
    (`sat_dynamics.real_world.check_real_world_parameters`).

    Parameters
    ----------
    p : dict
        One scenario's resolved dynamics parameters.

    Returns
    -------
    str or None
        A one-line error text, or None when consistent.
    """
    if p.get("orbit.source", "circular") != "circular" and p.get("trajectory.mode") != "table":
        return f"parameter 'orbit.source': {p['orbit.source']} needs trajectory.mode: table"
    from .real_world import check_real_world_parameters
    msg = check_real_world_parameters(p)
    if msg:
        return msg
    if p.get("trajectory.mode") == "table":
        for kind in ("orbit", "field"):
            if provider_name(p, kind) not in PROVIDERS[kind]:
                return (f"parameter '{SELECTORS[kind][0]}': no {kind} provider "
                        f"{provider_name(p, kind)!r} for trajectory.mode: table")
    return None


# ----------------------------------------------------------------------------------- the table
@dataclass
class Trajectory:
    """Per-run tables at nodes t_j = j node_step_s, j = 0 .. n_nodes - 1 [s since the run's
    epoch].

    Runs with the same epoch share a table row: row `run_row[i]` of every channel is run i's;
    channels are (U, M, 3) or (U, M) arrays (U distinct epochs, M nodes), None while not built
    (`require` names what is missing). Built by `build_trajectory`.

    Parameters
    ----------
    p : dict
        Resolved dynamics parameters the providers are called with.
    node_step_s : float
        Node spacing h [s].
    n_nodes : int
        Number of nodes M.
    epochs_utc : tuple of str
        The U distinct epochs (ISO UTC), one per table row.
    run_row : ndarray of int, shape (N,)
        Table row of every run.
    r_eci_m : ndarray, shape (U, M, 3)
        Position in ECI (GCRS) [m].
    v_eci_m_s : ndarray, shape (U, M, 3)
        Velocity in ECI [m/s].
    field_eci_T : ndarray, shape (U, M, 3), optional
        Geomagnetic field in ECI [T].
    sun_eci_m : ndarray, shape (U, M, 3), optional
        Earth -> Sun position in ECI [m].
    lit_fraction : ndarray, shape (U, M), optional
        Fraction of the solar disc seen [-] (1 sunlit, 0 umbra).
    density_kg_m3 : ndarray, shape (U, M), optional
        Atmospheric density [kg/m^3].
    sources : dict, optional
        {channel kind: provider name} of the channels built.
    """

    p: dict
    node_step_s: float
    n_nodes: int
    epochs_utc: tuple
    run_row: np.ndarray
    r_eci_m: np.ndarray
    v_eci_m_s: np.ndarray
    field_eci_T: np.ndarray = None
    sun_eci_m: np.ndarray = None
    lit_fraction: np.ndarray = None
    density_kg_m3: np.ndarray = None
    sources: dict = dc_field(default_factory=dict)     # kind -> provider name

    @property
    def n_runs(self):
        return self.run_row.shape[0]

    @property
    def t_nodes_s(self):
        return np.arange(self.n_nodes) * self.node_step_s

    @property
    def end_s(self):
        """Last time the 4-point stencils stay inside the table [s]."""
        return (self.n_nodes - 3) * self.node_step_s

    def check_covers(self, t_s):
        """Raise ValueError unless the 4-point stencils at t_s stay inside the table.

        Parameters
        ----------
        t_s : float
            Time [s since the run's epoch].
        """
        if t_s > self.end_s + 1e-9:
            raise ValueError(f"trajectory table ends at {self.end_s} s; asked for t = {t_s} s")

    def require(self, kind):
        """The table of `kind`'s channel (the first, for the orbit); a clear error if not built.

        Parameters
        ----------
        kind : str
            A channel kind of KINDS ("orbit", "field", "sun", "shadow", "density").

        Returns
        -------
        ndarray, shape (U, M, 3) or (U, M)
            The channel's table (ValueError naming what is built if it is not).
        """
        tab = getattr(self, CHANNELS[kind][0])
        if tab is None:
            raise ValueError(f"trajectory table has no {kind} channel (built: "
                             f"{', '.join(sorted(self.sources))}); the consumer needs it")
        return tab

    def add(self, kinds, p=None):
        """Evaluate the providers of `kinds` (orbit first, as the others need r) at the nodes of
        every row, unless already built, with parameters p (default: those the table was built
        with; the environment passes its own, which hold the atmosphere's).

        Parameters
        ----------
        kinds : iterable of str
            Channel kinds of KINDS to build.
        p : dict, optional
            Parameters for the providers (default: the table's `p`, which they replace).

        Returns
        -------
        Trajectory
            self, with the channels built.
        """
        if p is not None:
            self.p = p
        t = self.t_nodes_s
        for kind in sorted(set(kinds) - set(self.sources), key=KINDS.index):
            fn, name = provider(self.p, kind), provider_name(self.p, kind)
            rows = []
            for u, epoch in enumerate(self.epochs_utc):
                if kind == "orbit":
                    out = fn(self.p, epoch, t)
                elif kind == "shadow":
                    out = (fn(self.p, self.r_eci_m[u], self.require("sun")[u]),)
                elif kind == "sun":
                    out = (fn(self.p, epoch, t),)
                else:
                    out = (fn(self.p, epoch, t, self.r_eci_m[u]),)
                rows.append(out)
            for c, channel in enumerate(CHANNELS[kind]):
                tab = np.ascontiguousarray(np.stack([np.asarray(r[c], dtype=float) for r in rows]))
                want = (len(self.epochs_utc), self.n_nodes) + (() if channel in SCALAR else (3,))
                if tab.shape != want:
                    raise ValueError(f"{kind} provider {name!r} returned {channel} of shape "
                                     f"{tab.shape[1:]} per run, expected {want[1:]}")
                if not np.all(np.isfinite(tab)):
                    raise ValueError(f"{kind} provider {name!r} returned non-finite {channel}")
                setattr(self, channel, tab)
            self.sources[kind] = name
        return self

    # interpolation at one time t_s for every run ((N, ...) arrays)
    def state(self, t_s):
        """Position and velocity of every run: cubic Hermite of the (r, v) nodes.

        Parameters
        ----------
        t_s : float
            Time [s since the run's epoch].

        Returns
        -------
        r_eci_m : ndarray, shape (N, 3)
            Position [m].
        v_eci_m_s : ndarray, shape (N, 3)
            Velocity [m/s].
        """
        r = np.empty((self.n_runs, 3))
        v = np.empty((self.n_runs, 3))
        _state_batch(self.r_eci_m, self.v_eci_m_s, self.run_row, float(t_s), self.node_step_s, r, v)
        return r, v

    def _vector(self, kind, t_s):
        out = np.empty((self.n_runs, 3))
        _vector_batch(self.require(kind), self.run_row, float(t_s), self.node_step_s, out)
        return out

    def field_eci(self, t_s):
        """Geomagnetic field along the run's orbit [T] (N, 3), 4-point Lagrange.

        Parameters
        ----------
        t_s : float
            Time [s since the run's epoch].

        Returns
        -------
        ndarray, shape (N, 3)
            Field in ECI [T].
        """
        return self._vector("field", t_s)

    def sun_eci(self, t_s):
        """Earth -> Sun position [m] (N, 3), 4-point Lagrange.

        Parameters
        ----------
        t_s : float
            Time [s since the run's epoch].

        Returns
        -------
        ndarray, shape (N, 3)
            Earth -> Sun in ECI [m].
        """
        return self._vector("sun", t_s)

    def density(self, t_s):
        """Atmospheric density at the run's position [kg/m^3] (N,), 4-point Lagrange.

        Parameters
        ----------
        t_s : float
            Time [s since the run's epoch].

        Returns
        -------
        ndarray, shape (N,)
            Density [kg/m^3].
        """
        out = np.empty(self.n_runs)
        _scalar_batch(self.require("density"), self.run_row, float(t_s), self.node_step_s, out)
        return out

    def lit_fraction_at(self, r_eci_m, sun_eci_m):
        """The shadow provider evaluated at given positions (the environment calls it at the
        tick's exact position: a node table would smear the penumbra over a node step).

        Parameters
        ----------
        r_eci_m : ndarray, shape (N, 3)
            Spacecraft positions in ECI [m].
        sun_eci_m : ndarray, shape (N, 3)
            Earth -> Sun positions in ECI [m].

        Returns
        -------
        ndarray, shape (N,)
            Lit fraction [-].
        """
        return np.asarray(provider(self.p, "shadow")(self.p, r_eci_m, sun_eci_m), dtype=float)


def build_trajectory(p, epochs_utc, duration_s, channels=KINDS):
    """Trajectory tables for runs with the given epochs, with nodes every `trajectory.node_step_s`
    from 0 to at least `duration_s` plus the 4-point stencil's two nodes.

    Parameters
    ----------
    p : dict
        One scenario's resolved dynamics parameters.
    epochs_utc : sequence of str
        One ISO 8601 UTC epoch per run.
    duration_s : float
        Time the tables must cover [s].
    channels : sequence of str, optional
        Provider kinds to tabulate (the orbit is always built).

    Returns
    -------
    Trajectory
        The tables (one row per distinct epoch).
    """
    h = float(p["trajectory.node_step_s"])
    m = max(int(math.ceil(duration_s / h - 1e-9)) + 3, 4)
    epochs = tuple(dict.fromkeys(str(e) for e in epochs_utc))
    run_row = np.array([epochs.index(str(e)) for e in epochs_utc], dtype=np.int64)
    traj = Trajectory(p=p, node_step_s=h, n_nodes=m, epochs_utc=epochs, run_row=run_row,
                      r_eci_m=None, v_eci_m_s=None)
    return traj.add(("orbit",) + tuple(channels))


# the real-world providers register themselves (kept last: real_world imports this module)
from . import real_world  # noqa: E402,F401
