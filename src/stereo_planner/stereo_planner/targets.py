"""Target list files for the stereo planner (issue 17, item 3's input): CSV or GeoJSON.

CSV (``.csv``): a header row with the columns ``name, lat_deg, lon_deg, height_m`` and optionally
``strip_azimuth_deg, strip_length_m`` (any order; blank lines and lines starting with ``#`` are
skipped). A row with both strip fields is a strip given by its centre, azimuth (clockwise from
north) and length; with both empty, a point target (the planner then chooses the strip along
the track, as the paper does).

GeoJSON (``.geojson`` or ``.json``, RFC 7946): a FeatureCollection (or one Feature) whose
features are a ``Point`` (the target, or a strip centre with the properties
``strip_azimuth_deg`` and ``strip_length_m``) or a ``LineString`` of exactly two positions (the
strip's two ends). Positions are ``[longitude, latitude]`` or ``[longitude, latitude, height]``
in degrees and metres (WGS-84, as RFC 7946 defines them); ``properties.name`` is required,
``properties.height_m`` may replace the third coordinate.

Coordinates are geodetic WGS-84 as given: this module converts degrees to radians and checks
ranges, it does no geodesy (the ellipsoid geometry is `stereo_planner`'s WGS-84 module, issue 17
item 1). Errors: a file that cannot be read as a whole raises `TargetFileError` (one line); a
bad row or feature is rejected with one line naming it and the problem, and the rest of the
list is kept (`TargetList.rejected`).
"""
from __future__ import annotations

import csv
import json
import math
import os
from dataclasses import dataclass

from .errors import StereoInputError
from .planner import MIN_LENGTH_M, _finite

__all__ = ["Target", "TargetList", "TargetFileError", "read_targets", "parse_targets_csv",
           "parse_targets_geojson", "HEIGHT_RANGE_M"]

#: Accepted target heights above the ellipsoid [m] (Dead Sea shore to above Everest).
HEIGHT_RANGE_M = (-500.0, 9000.0)

_CSV_REQUIRED = ("name", "lat_deg", "lon_deg", "height_m")
_CSV_OPTIONAL = ("strip_azimuth_deg", "strip_length_m")


class TargetFileError(StereoInputError):
    """The target file as a whole is unusable (one line naming the file and the problem)."""


class _RowError(ValueError):
    pass


@dataclass(frozen=True)
class Target:
    """One target of a list (SI units and radians; geodetic WGS-84).

    Parameters
    ----------
    name : str
        Unique name in its list.
    latitude_rad, longitude_rad : float
        Geodetic latitude in [-pi/2, pi/2] and longitude in [-pi, pi] [rad] of the point target
        or the strip centre; for a strip given by its ends (``strip_end`` set), of the first end.
    height_m : float
        Height above the WGS-84 ellipsoid [m].
    strip_azimuth_rad : float or None
        Strip direction at its centre, clockwise from north, in [0, 2 pi) [rad].
    strip_length_m : float or None
        Strip length [m] (>= 300 m, the planner's 3 lines).
    strip_end : tuple or None
        ``(latitude_rad, longitude_rad, height_m)`` of the second end (GeoJSON LineString).
    source : str
        Where it came from, ``file:line`` (CSV) or ``file:feature N`` (GeoJSON).
    """

    name: str
    latitude_rad: float
    longitude_rad: float
    height_m: float = 0.0
    strip_azimuth_rad: float | None = None
    strip_length_m: float | None = None
    strip_end: tuple | None = None
    source: str = ""

    @property
    def kind(self) -> str:
        """"point", "strip" (centre, azimuth, length) or "strip_ends" (two ends)."""
        if self.strip_end is not None:
            return "strip_ends"
        return "point" if self.strip_length_m is None else "strip"

    def to_dict(self) -> dict:
        """Degrees at this edge (JSON listing of a target).

        Returns
        -------
        dict
            name, kind, lat_deg, lon_deg, height_m, source; strip_azimuth_deg and strip_length_m
            for a strip; end_lat_deg, end_lon_deg, end_height_m for a strip given by its ends.
        """
        d = {"name": self.name, "kind": self.kind, "lat_deg": math.degrees(self.latitude_rad),
             "lon_deg": math.degrees(self.longitude_rad), "height_m": self.height_m,
             "source": self.source}
        if self.strip_length_m is not None:
            d["strip_azimuth_deg"] = math.degrees(self.strip_azimuth_rad)
            d["strip_length_m"] = self.strip_length_m
        if self.strip_end is not None:
            d["end_lat_deg"], d["end_lon_deg"] = (math.degrees(v) for v in self.strip_end[:2])
            d["end_height_m"] = self.strip_end[2]
        return d


@dataclass(frozen=True)
class TargetList:
    """Result of reading a target file: the valid targets in file order, and one line per
    rejected row or feature.

    Parameters
    ----------
    targets : tuple of Target
        The valid targets in file order.
    rejected : tuple of str
        One line per rejected row or feature (where, name, why).
    path : str, optional
        The file read.
    """

    targets: tuple
    rejected: tuple
    path: str = ""


def _number(text, what):
    if text is None or (isinstance(text, str) and not text.strip()):
        raise _RowError(f"missing {what}")
    if isinstance(text, bool):
        raise _RowError(f"{what} must be a number (got {text!r})")
    try:
        return _finite(what, text)
    except StereoInputError as exc:
        raise _RowError(str(exc)) from None


def _position(lat_deg, lon_deg, height_m):
    lat = _number(lat_deg, "latitude")
    lon = _number(lon_deg, "longitude")
    h = _number(height_m, "height_m")
    if not -90.0 <= lat <= 90.0:
        raise _RowError(f"latitude {lat:g} deg outside [-90, 90]")
    if not -180.0 <= lon <= 180.0:
        raise _RowError(f"longitude {lon:g} deg outside [-180, 180]")
    if not HEIGHT_RANGE_M[0] <= h <= HEIGHT_RANGE_M[1]:
        raise _RowError(f"height {h:g} m outside [{HEIGHT_RANGE_M[0]:g}, {HEIGHT_RANGE_M[1]:g}]")
    return math.radians(lat), math.radians(lon), h


def _strip(az_deg, length_m):
    given = [v is not None and str(v).strip() != "" for v in (az_deg, length_m)]
    if not any(given):
        return None, None
    if not all(given):
        raise _RowError("strip_azimuth_deg and strip_length_m must be given together "
                        f"(missing {'strip_length_m' if given[0] else 'strip_azimuth_deg'})")
    az = _number(az_deg, "strip_azimuth_deg")
    length = _number(length_m, "strip_length_m")
    if not -360.0 <= az <= 360.0:
        raise _RowError(f"strip azimuth {az:g} deg outside [-360, 360]")
    if length < MIN_LENGTH_M:
        raise _RowError(f"strip length {length:g} m below {MIN_LENGTH_M:g} m (3 lines)")
    return math.radians(az % 360.0), length


def _name(value):
    if not isinstance(value, str) or not value.strip():
        raise _RowError("missing name")
    return value.strip()


class _Collector:
    """Keeps the accepted targets, rejects duplicates, formats rejections."""

    def __init__(self):
        self.targets, self.rejected, self.first = [], [], {}

    def add(self, where, label, build):
        try:
            t = build()
        except _RowError as exc:
            self.rejected.append(f"{where}{label}: {exc}")
            return
        if t.name in self.first:
            self.rejected.append(f"{where} (name {t.name!r}): duplicate name, first at {self.first[t.name]}")
            return
        self.first[t.name] = where
        self.targets.append(t)


def parse_targets_csv(text: str, source: str = "<csv>") -> TargetList:
    """Targets from CSV text (see the module docstring); ``source`` names the file in messages.

    Parameters
    ----------
    text : str
        The file's text.
    source : str, optional
        Name of the file in messages (``source:line``, ``source:feature N``).

    Returns
    -------
    TargetList
        The valid targets in file order and one line per rejected row.

    Raises
    ------
    TargetFileError
        No header, a required column missing, an unknown column, or no target rows.
    """
    lines = text.splitlines()
    numbered = [(k, ln) for k, ln in enumerate(lines, start=1)
                if ln.strip() and not ln.lstrip().startswith("#")]
    if not numbered:
        raise TargetFileError(f"{source}: no header row (expected {', '.join(_CSV_REQUIRED)})")
    rows = list(csv.reader([ln for _, ln in numbered], skipinitialspace=True))
    header = [h.strip() for h in rows[0]]
    missing = [c for c in _CSV_REQUIRED if c not in header]
    if missing:
        raise TargetFileError(f"{source}:{numbered[0][0]}: header lacks column(s) {', '.join(missing)} "
                              f"(got {', '.join(header)})")
    unknown = [c for c in header if c not in _CSV_REQUIRED + _CSV_OPTIONAL]
    if unknown:
        raise TargetFileError(f"{source}:{numbered[0][0]}: unknown column(s) {', '.join(unknown)} "
                              f"(allowed: {', '.join(_CSV_REQUIRED + _CSV_OPTIONAL)})")
    if len(set(header)) != len(header):
        raise TargetFileError(f"{source}:{numbered[0][0]}: repeated column in the header")
    if len(rows) == 1:
        raise TargetFileError(f"{source}: no target rows after the header")
    col = {c: k for k, c in enumerate(header)}
    out = _Collector()
    for (lineno, _), row in zip(numbered[1:], rows[1:]):
        where = f"{source}:{lineno}"
        label = f" (name {row[col['name']].strip()!r})" if len(row) > col["name"] and row[col["name"]].strip() else ""

        def build(row=row, where=where):
            if len(row) != len(header):
                raise _RowError(f"{len(row)} fields, the header has {len(header)}")
            get = lambda c: row[col[c]] if c in col else None  # noqa: E731
            lat, lon, h = _position(get("lat_deg"), get("lon_deg"), get("height_m"))
            az, length = _strip(get("strip_azimuth_deg"), get("strip_length_m"))
            return Target(_name(get("name")), lat, lon, h, az, length, None, where)
        out.add(where, label, build)
    return TargetList(tuple(out.targets), tuple(out.rejected), source)


def _geo_position(pos, what):
    if not isinstance(pos, list) or len(pos) not in (2, 3):
        raise _RowError(f"{what} must be [lon, lat] or [lon, lat, height] (got {json.dumps(pos)[:40]})")
    return pos[0], pos[1], (pos[2] if len(pos) == 3 else None)


def parse_targets_geojson(text: str, source: str = "<geojson>") -> TargetList:
    """Targets from GeoJSON text (see the module docstring).

    Parameters
    ----------
    text : str
        The file's text.
    source : str, optional
        Name of the file in messages (``source:line``, ``source:feature N``).

    Returns
    -------
    TargetList
        The valid targets in file order and one line per rejected feature.

    Raises
    ------
    TargetFileError
        Not JSON, not a FeatureCollection or Feature, or no features.
    """
    try:
        doc = json.loads(text)
    except json.JSONDecodeError as exc:
        raise TargetFileError(f"{source}:{exc.lineno}: not valid JSON ({exc.msg})") from None
    if isinstance(doc, dict) and doc.get("type") == "Feature":
        features = [doc]
    elif isinstance(doc, dict) and doc.get("type") == "FeatureCollection":
        features = doc.get("features")
        if not isinstance(features, list):
            raise TargetFileError(f"{source}: FeatureCollection without a 'features' list")
    else:
        raise TargetFileError(f"{source}: not a GeoJSON FeatureCollection or Feature "
                              f"(type {doc.get('type') if isinstance(doc, dict) else type(doc).__name__!r})")
    if not features:
        raise TargetFileError(f"{source}: no features")
    out = _Collector()
    for k, feat in enumerate(features, start=1):
        where = f"{source}:feature {k}"
        props = feat.get("properties") if isinstance(feat, dict) else None
        props = props if isinstance(props, dict) else {}
        label = f" (name {props['name']!r})" if isinstance(props.get("name"), str) else ""

        def build(feat=feat, props=props, where=where):
            if not isinstance(feat, dict) or feat.get("type") != "Feature":
                raise _RowError("not a Feature")
            geom = feat.get("geometry")
            if not isinstance(geom, dict):
                raise _RowError("missing geometry")
            name = _name(props.get("name"))
            gtype, coords = geom.get("type"), geom.get("coordinates")
            if gtype == "Point":
                lon, lat, h3 = _geo_position(coords, "Point coordinates")
                h = props.get("height_m", 0.0 if h3 is None else h3)
                lat, lon, h = _position(lat, lon, h)
                az, length = _strip(props.get("strip_azimuth_deg"), props.get("strip_length_m"))
                return Target(name, lat, lon, h, az, length, None, where)
            if gtype == "LineString":
                if not isinstance(coords, list) or len(coords) != 2:
                    raise _RowError("LineString must have exactly 2 positions (the strip's ends)")
                ends = []
                for j, pos in enumerate(coords, start=1):
                    lon, lat, h3 = _geo_position(pos, f"end {j}")
                    ends.append(_position(lat, lon, props.get("height_m", 0.0 if h3 is None else h3)))
                if ends[0][:2] == ends[1][:2]:
                    raise _RowError("LineString ends coincide")
                return Target(name, *ends[0], None, None, ends[1], where)
            raise _RowError(f"geometry type {gtype!r} not supported (Point or LineString)")
        out.add(where, label, build)
    return TargetList(tuple(out.targets), tuple(out.rejected), source)


def read_targets(path) -> TargetList:
    """Read a target file, CSV or GeoJSON by its extension.

    Parameters
    ----------
    path : str or os.PathLike
        ``.csv``, ``.geojson`` or ``.json``.

    Returns
    -------
    TargetList
        The valid targets and one line per rejected row/feature.

    Raises
    ------
    TargetFileError
        The file cannot be read, has another extension, or is malformed as a whole.
    """
    p = os.fspath(path)
    ext = os.path.splitext(p)[1].lower()
    if ext not in (".csv", ".geojson", ".json"):
        raise TargetFileError(f"{p}: unknown target file type {ext or '(none)'!r} (.csv, .geojson or .json)")
    try:
        with open(p, encoding="utf-8-sig") as fh:
            text = fh.read()
    except (OSError, UnicodeDecodeError) as exc:
        raise TargetFileError(f"{p}: cannot read ({exc.__class__.__name__}: {exc})") from None
    return parse_targets_csv(text, p) if ext == ".csv" else parse_targets_geojson(text, p)
