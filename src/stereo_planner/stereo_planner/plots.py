"""PNG plots equivalent to paper B's figures (matplotlib imported lazily, Agg backend).

Degrees, km and seconds at this edge only.
"""
from __future__ import annotations


import numpy as np

__all__ = ["plot_program", "plot_max_length_map", "plot_roll_vs_offset", "plot_footprints_map"]


def _plt():
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    return plt


def plot_program(plan, path, step_s=0.5):
    """Fig. 3-5 (and the roll/yaw channels): angle, rate, acceleration vs time over the pass.

    Parameters
    ----------
    plan : StereoPlan
        A plan with a timeline.
    path : str or os.PathLike
        Output PNG file.
    step_s : float, optional
        Sample step of the programme [s].

    Returns
    -------
    str or os.PathLike
        ``path``.
    """
    plt = _plt()
    prog = plan.program(step_s)
    tl = plan.timeline
    fig, axes = plt.subplots(3, 3, figsize=(13, 9), sharex=True)
    names = ("pitch", "roll", "yaw")
    rows = (("angle [deg]", prog.angles_rad), ("rate [deg/s]", prog.rates_rad_s),
            ("acceleration [deg/s$^2$]", prog.accels_rad_s2))
    for i, (label, data) in enumerate(rows):
        for c in range(3):
            ax = axes[i, c]
            ax.plot(prog.t_s, np.degrees(data[:, c]), lw=1.2)
            for t in (tl.t_k1_s, tl.t_n2_s):
                ax.axvline(t, color="0.6", lw=0.8, ls="--")
            ax.grid(alpha=0.3)
            if i == 0:
                ax.set_title(f"programmed {names[c]}")
            if c == 0:
                ax.set_ylabel(label)
            if i == 2:
                ax.set_xlabel("time from t = 0 [s]")
    fig.suptitle(f"Stereo pair programme ({plan.options.method}); Fig. 3-5 of paper B = pitch column")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def plot_max_length_map(latitudes_rad, offsets_m, lengths_m, path, criterion=""):
    """Fig. 1: maximum strip length [km] vs latitude [deg], one curve per offset p [km].

    Parameters
    ----------
    latitudes_rad : array_like, shape (L,)
        Latitudes [rad].
    offsets_m : array_like, shape (P,)
        Offsets p [m].
    lengths_m : array_like, shape (P, L)
        Maximum strip lengths [m] (`maps.max_strip_length_map`).
    path : str or os.PathLike
        Output PNG file.
    criterion : str, optional
        Text naming the criterion, for the title.

    Returns
    -------
    str or os.PathLike
        ``path``.
    """
    plt = _plt()
    fig, ax = plt.subplots(figsize=(8, 5))
    for p, row in zip(offsets_m, lengths_m):
        ax.plot(np.degrees(latitudes_rad), np.asarray(row) / 1e3, marker=".", ms=3,
                label=f"p = {p / 1e3:.0f} km")
    ax.set_xlabel("latitude of the strip centre [deg]")
    ax.set_ylabel("maximum strip length [km]")
    import textwrap
    ax.set_title("\n".join(textwrap.wrap(f"Fig. 1: maximum stereo strip length (criterion: {criterion})",
                                         100)), fontsize=9)
    ax.grid(alpha=0.3)
    ax.legend()
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def plot_roll_vs_offset(offsets_m, roll1_rad, roll2_rad, path):
    """Fig. 2: roll of image 1 and image 2 [deg] vs offset p [km] (- right, + left of the track).

    Parameters
    ----------
    offsets_m : array_like, shape (P,)
        Offsets p [m].
    roll1_rad, roll2_rad : array_like, shape (P,)
        Roll of the centre line in image 1 and image 2 [rad] (`maps.roll_vs_offset`).
    path : str or os.PathLike
        Output PNG file.

    Returns
    -------
    str or os.PathLike
        ``path``.
    """
    plt = _plt()
    fig, ax = plt.subplots(figsize=(8, 5))
    ax.plot(np.asarray(offsets_m) / 1e3, np.degrees(roll1_rad), label="image 1 (forward look)")
    ax.plot(np.asarray(offsets_m) / 1e3, np.degrees(roll2_rad), "--", label="image 2 (backward look)")
    ax.set_xlabel("offset p of the strip centre [km] (+ left, - right of the ground track)")
    ax.set_ylabel("programmed roll (centre line) [deg]")
    ax.set_title("Fig. 2: roll of the first and second image vs offset")
    ax.grid(alpha=0.3)
    ax.legend()
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def plot_footprints_map(geojson_text, path, title=""):
    """Map of an acquisition: the images' ground footprints and the strip over longitude/latitude.

    Parameters
    ----------
    geojson_text : str
        `footprints.footprints_geojson` of the plan (Polygons per image, the strip's LineString).
    path : str or os.PathLike
        Output PNG file.
    title : str, optional
        Figure title.

    Returns
    -------
    str or os.PathLike
        ``path``.
    """
    import json
    plt = _plt()
    fig, ax = plt.subplots(figsize=(7, 6))
    colours = ("tab:blue", "tab:orange", "tab:green")
    feats = json.loads(geojson_text)["features"]

    def parts(g):          # the geometry's point lists (a part per side of a cut at +-180 deg)
        c = g["coordinates"]
        return {"Polygon": lambda: [c[0]], "MultiPolygon": lambda: [p[0] for p in c],
                "LineString": lambda: [c], "MultiLineString": lambda: c}[g["type"]]()

    lons = np.concatenate([np.asarray(x)[:, 0] for f in feats for x in parts(f["geometry"])])
    wrap = np.ptp(lons) > 180.0          # across the antimeridian: plot longitudes in [0, 360)
    for f in feats:
        g, p = f["geometry"], f["properties"]
        for j, part in enumerate(parts(g)):
            xy = np.asarray(part, dtype=float)
            if wrap:
                xy[:, 0] = np.mod(xy[:, 0], 360.0)
            first = j == 0
            if g["type"].endswith("Polygon"):
                k = int(p["image"]) - 1
                ax.fill(xy[:, 0], xy[:, 1], alpha=0.25, color=colours[k % 3])
                ax.plot(xy[:, 0], xy[:, 1], color=colours[k % 3],
                        label=(f"image {p['image']} footprint ({p['start_utc'][11:19]} UTC, "
                               f"look <= {p['max_look_angle_deg']:.1f} deg)") if first else None)
            else:
                ax.plot(xy[:, 0], xy[:, 1], "k-", lw=2,
                        label=f"strip ({p['length_m'] / 1e3:.1f} km)" if first else None)
                if first:
                    ax.plot(xy[:1, 0], xy[:1, 1], "ko", ms=4)
    lat_mid = float(np.mean(ax.get_ylim()))
    ax.set_aspect(1.0 / max(np.cos(np.radians(lat_mid)), 0.05))   # locally true distances
    ax.set_xlabel("longitude [deg east, 0-360]" if wrap else "longitude [deg]")
    ax.set_ylabel("geodetic latitude [deg] (WGS-84)")
    ax.grid(True, alpha=0.4)
    ax.legend(fontsize=8, loc="upper center", bbox_to_anchor=(0.5, -0.1))
    ax.set_title(title, fontsize=9)
    fig.savefig(path, dpi=110, bbox_inches="tight")
    plt.close(fig)
    return path
