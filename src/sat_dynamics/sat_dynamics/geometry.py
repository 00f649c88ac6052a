"""Faceted spacecraft geometry: the flat plates (`Facets`), their ``geometry.facet_*`` parameters
and the papers' spacecraft as a box with two solar wings (`default_papers_geometry`).

Each facet i is a one-sided flat plate: area A_i [m^2], outward unit normal n_i (body axes),
centre of pressure r_i (body axes, from the centre of mass) [m], drag coefficient Cd_i and the
optical coefficients rho_s (specular), rho_d (diffuse), rho_a = 1 - rho_s - rho_d (absorbed).
The forces and torques on the plates are sat_dynamics.facets'. This module holds no numba
kernel, so that the parameter schemas, the scenario resolution and the viewer can use the
geometry without loading numba. SI units throughout.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np


NORMAL_TOLERANCE = 1e-6

PARAMETER_KEYS = ("geometry.facet_areas_m2", "geometry.facet_normals", "geometry.facet_centers_m",
                  "geometry.facet_specular", "geometry.facet_diffuse",
                  "geometry.facet_drag_coefficient")


@dataclass(frozen=True)
class Facets:
    """A set of F flat plates (see the module docstring for the model).

    Parameters
    ----------
    areas_m2 : ndarray (F,)
        Plate areas [m^2].
    normals : ndarray (F, 3)
        Outward unit normals, body axes.
    centers_m : ndarray (F, 3)
        Centres of pressure relative to the centre of mass, body axes [m].
    specular, diffuse : ndarray (F,)
        rho_s and rho_d; the absorbed fraction is 1 - rho_s - rho_d.
    drag_coefficient : ndarray (F,)
        Cd of each plate (2.2 is the usual free-molecular flat-plate value).
    """

    areas_m2: np.ndarray
    normals: np.ndarray
    centers_m: np.ndarray
    specular: np.ndarray
    diffuse: np.ndarray
    drag_coefficient: np.ndarray

    @property
    def n_facets(self):
        return self.areas_m2.shape[0]

    @classmethod
    def from_lists(cls, areas_m2, normals, centers_m, specular, diffuse, drag_coefficient,
                   prefix="geometry.facet_"):
        """Build and validate a facet set from plain (flat) lists, as a scenario carries them.

        ``normals`` and ``centers_m`` are flat lists of 3 numbers per facet (or (F, 3) nested).

        Parameters
        ----------
        areas_m2 : sequence of float, length F
            Plate areas [m^2].
        normals : sequence of float, length 3 F (or F x 3)
            Outward unit normals, body axes.
        centers_m : sequence of float, length 3 F (or F x 3)
            Centres of pressure relative to the centre of mass, body axes [m].
        specular, diffuse : sequence of float, length F
            rho_s and rho_d of each plate, in [0, 1], rho_s + rho_d <= 1.
        drag_coefficient : sequence of float, length F
            Cd of each plate, >= 0.
        prefix : str, optional
            Parameter-name prefix used in the error messages.

        Returns
        -------
        Facets
            The validated set (contiguous float64 arrays).

        Raises
        ------
        ValueError
            One line naming the parameter, the facet (0-based) and the problem: mismatched
            lengths, a zero or negative area, a normal whose norm differs from 1 by more than
            1e-6, a coefficient outside [0, 1], rho_s + rho_d > 1, a negative drag coefficient,
            or a non-finite value.
        """
        def arr(name, v, width=None):
            try:
                a = np.asarray(v, dtype=np.float64)
            except (TypeError, ValueError):
                raise ValueError(f"{prefix}{name}: not a list of numbers") from None
            a = a.reshape(-1)
            if not np.all(np.isfinite(a)):
                raise ValueError(f"{prefix}{name}: non-finite value at facet "
                                 f"{int(np.argmax(~np.isfinite(a))) // (width or 1)}")
            if width is not None:
                if a.size % width:
                    raise ValueError(f"{prefix}{name}: {a.size} numbers, not {width} per facet")
                a = a.reshape(-1, width)
            return a

        A = arr("areas_m2", areas_m2)
        n = arr("normals", normals, 3)
        r = arr("centers_m", centers_m, 3)
        rs = arr("specular", specular)
        rd = arr("diffuse", diffuse)
        cd = arr("drag_coefficient", drag_coefficient)
        f = A.shape[0]
        if f == 0:
            raise ValueError(f"{prefix}areas_m2: no facets")
        for name, a in (("normals", n), ("centers_m", r), ("specular", rs), ("diffuse", rd),
                        ("drag_coefficient", cd)):
            if a.shape[0] != f:
                raise ValueError(f"{prefix}{name}: {a.shape[0]} facets, but {prefix}areas_m2 has {f}")
        i = np.flatnonzero(A <= 0.0)
        if i.size:
            raise ValueError(f"{prefix}areas_m2: facet {i[0]} has area {A[i[0]]:g} m^2 (must be > 0)")
        err = np.abs(np.linalg.norm(n, axis=1) - 1.0)
        i = np.flatnonzero(err > NORMAL_TOLERANCE)
        if i.size:
            raise ValueError(f"{prefix}normals: facet {i[0]} normal {n[i[0]].tolist()} is not unit "
                             f"(| |n| - 1 | = {err[i[0]]:.3g} > {NORMAL_TOLERANCE:g})")
        for name, a in (("specular", rs), ("diffuse", rd)):
            i = np.flatnonzero((a < 0.0) | (a > 1.0))
            if i.size:
                raise ValueError(f"{prefix}{name}: facet {i[0]} coefficient {a[i[0]]:g} outside [0, 1]")
        i = np.flatnonzero(rs + rd > 1.0)
        if i.size:
            raise ValueError(f"{prefix}specular + {prefix}diffuse: facet {i[0]} has "
                             f"{rs[i[0]]:g} + {rd[i[0]]:g} > 1")
        i = np.flatnonzero(cd < 0.0)
        if i.size:
            raise ValueError(f"{prefix}drag_coefficient: facet {i[0]} has Cd {cd[i[0]]:g} (must be >= 0)")
        return cls(A, np.ascontiguousarray(n), np.ascontiguousarray(r), rs, rd, cd)

    @classmethod
    def from_parameters(cls, p):
        """Facet set from a parameter dict holding the ``geometry.facet_*`` keys (PARAMETER_KEYS).

        Parameters
        ----------
        p : Mapping[str, list]
            Parameters with every key of PARAMETER_KEYS (ValueError naming a missing one).

        Returns
        -------
        Facets
            As `from_lists`.
        """
        missing = [k for k in PARAMETER_KEYS if k not in p]
        if missing:
            raise ValueError(f"{missing[0]}: missing (a faceted geometry needs {', '.join(PARAMETER_KEYS)})")
        return cls.from_lists(*(p[k] for k in PARAMETER_KEYS))

    def to_parameters(self):
        """The ``geometry.facet_*`` flat lists of this facet set (the inverse of from_parameters).

        Returns
        -------
        dict
            {PARAMETER_KEYS name: list of float}.
        """
        vals = (self.areas_m2, self.normals.reshape(-1), self.centers_m.reshape(-1), self.specular,
                self.diffuse, self.drag_coefficient)
        return {k: [float(x) for x in v] for k, v in zip(PARAMETER_KEYS, vals)}


# ---- the papers' spacecraft as a box with two solar wings -------------------------------------
PAPER_INERTIA_KG_M2 = (14.151, 15.200, 12.454)      # [A, sec. 10.2], principal axes
PAPER_AREA_M2 = 0.580                               # A_k [A, sec. 4.4]
# Optical properties (assumed, typical values): body white paint / MLI mix, cell side of the
# wings mostly absorbing, back side of the wings a painted substrate. Cd = 2.2 everywhere.
BODY_OPTICAL = (0.2, 0.3)       # rho_s, rho_d
CELL_OPTICAL = (0.05, 0.05)
WING_BACK_OPTICAL = (0.1, 0.2)
DRAG_COEFFICIENT = 2.2


def _box_from_inertia(inertia_kg_m2, ram_area_m2):
    """Mass and edges (a, b, c) along (x, y, z) of the homogeneous box whose principal inertia
    is ``inertia_kg_m2`` and whose face normal to x (the ram face in the orbital hold) has area
    ``ram_area_m2``: I_x = m (b^2 + c^2) / 12 etc. give a^2 = 6 (I_y + I_z - I_x) / m, ... and
    b c = A fixes m."""
    ix, iy, iz = inertia_kg_m2
    ka, kb, kc = 6.0 * (iy + iz - ix), 6.0 * (ix + iz - iy), 6.0 * (ix + iy - iz)
    m = np.sqrt(kb * kc) / ram_area_m2
    return m, np.sqrt(ka / m), np.sqrt(kb / m), np.sqrt(kc / m)


def default_papers_geometry(wing_span_m=1.2, wing_areal_density_kg_m2=1.5,
                            cm_offset_m=(0.02, -0.02, -0.15), details=False):
    """Faceted geometry of the papers' spacecraft: a box with two flat solar wings.

    Construction (docs/environment_models.md, "Spacecraft geometry (facets)"):

    * two wings of span ``wing_span_m`` (along y) and chord equal to the box's x edge, hinged on
      the top (+z) edges of the +y and -y faces, cells facing zenith (+z in the orbital hold);
      their inertia (thin plates of ``wing_areal_density_kg_m2``, about the box centre) is
      subtracted from the paper's inertia;
    * the box is the homogeneous box with the remaining inertia and a ram face (normal x) equal
      to the paper's characteristic area A_k = 0.580 m^2 (:func:`_box_from_inertia`); the
      symmetric wings add no product of inertia, so the paper's principal axes stay principal;
    * the centre of mass sits ``cm_offset_m`` from the box centre (a non-uniform internal layout,
      e.g. the camera low in the box): the lever of every centre of pressure, r_i = c_i - offset.

    Parameters
    ----------
    wing_span_m : float, optional
        Span of each wing [m].
    wing_areal_density_kg_m2 : float, optional
        Areal density of the wings [kg/m^2].
    cm_offset_m : sequence of float, optional
        Centre of mass from the box centre, body axes [m] (3 values).
    details : bool, optional
        Also return the derived masses and dimensions.

    Returns
    -------
    Facets or tuple
        The 10 plates (6 box faces, 2 x 2 wing sides), or (Facets, dict of the derived masses and
        dimensions) with ``details=True``.
    """
    d = np.asarray(cm_offset_m, dtype=np.float64)
    span, rho_w = float(wing_span_m), float(wing_areal_density_kg_m2)
    # the wings' chord is the box's x edge, which depends on the wings' inertia: fixed point
    m_b, a, b, c = _box_from_inertia(PAPER_INERTIA_KG_M2, PAPER_AREA_M2)
    for _ in range(200):
        m_w = rho_w * span * a
        y_c, z_c = b / 2.0 + span / 2.0, c / 2.0
        dI = 2.0 * m_w * np.array([y_c ** 2 + z_c ** 2 + span ** 2 / 12.0,
                                   z_c ** 2 + a ** 2 / 12.0,
                                   y_c ** 2 + (span ** 2 + a ** 2) / 12.0])
        box = _box_from_inertia(np.subtract(PAPER_INERTIA_KG_M2, dI), PAPER_AREA_M2)
        if not np.all(np.isfinite(box)):
            raise ValueError(f"wing_span_m = {span:g}: the wings alone exceed the paper's inertia")
        done = max(abs(x - y) for x, y in zip(box, (m_b, a, b, c))) < 1e-12
        m_b, a, b, c = box
        if done:
            break
    areas, normals, centres, optical = [], [], [], []
    for axis, (area, half) in enumerate(((b * c, a / 2), (a * c, b / 2), (a * b, c / 2))):
        for sign in (1.0, -1.0):
            n = np.zeros(3)
            n[axis] = sign
            areas.append(area)
            normals.append(n)
            centres.append(n * half - d)
            optical.append(BODY_OPTICAL)
    for side in (1.0, -1.0):
        ctr = np.array([0.0, side * (b / 2.0 + span / 2.0), c / 2.0]) - d
        for n, opt in ((np.array([0.0, 0.0, 1.0]), CELL_OPTICAL), (np.array([0.0, 0.0, -1.0]), WING_BACK_OPTICAL)):
            areas.append(a * span)
            normals.append(n)
            centres.append(ctr)
            optical.append(opt)
    opt = np.array(optical)
    f = Facets.from_lists(areas, np.ravel(normals), np.ravel(centres), opt[:, 0], opt[:, 1],
                          np.full(len(areas), DRAG_COEFFICIENT))
    if not details:
        return f
    return f, {"box_mass_kg": float(m_b), "box_edges_m": (float(a), float(b), float(c)),
               "wing_mass_kg": float(m_w), "wing_span_m": span, "wing_chord_m": float(a),
               "wing_inertia_kg_m2": tuple(float(x) for x in dI),
               "total_mass_kg": float(m_b + 2 * m_w), "cm_offset_m": tuple(float(x) for x in d)}
