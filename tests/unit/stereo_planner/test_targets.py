"""Target list files (issue 17 item 3's input): CSV and GeoJSON, per-row errors, file errors."""
import json
import math

import pytest

from stereo_planner.targets import (TargetFileError, parse_targets_csv, parse_targets_geojson,
                                    read_targets)

GOOD_CSV = """# stereo targets
name, lat_deg, lon_deg, height_m, strip_azimuth_deg, strip_length_m
Toulouse, 43.6045, 1.4440, 146, ,
Etna, 37.751, 14.9934, 3000, 190, 60000

Atacama, -23.5, -68.25, 2400.5, -10, 300
"""


def test_csv_targets_in_radians_and_si():
    tl = parse_targets_csv(GOOD_CSV, "t.csv")
    assert tl.rejected == ()
    assert [t.name for t in tl.targets] == ["Toulouse", "Etna", "Atacama"]
    tou, etna, ata = tl.targets
    assert tou.latitude_rad == math.radians(43.6045) and tou.longitude_rad == math.radians(1.4440)
    assert tou.height_m == 146.0 and tou.kind == "point" and tou.strip_length_m is None
    assert etna.kind == "strip" and etna.strip_azimuth_rad == math.radians(190.0)
    assert etna.strip_length_m == 60000.0
    assert ata.strip_azimuth_rad == pytest.approx(math.radians(350.0), abs=1e-15)   # -10 deg
    assert (tou.source, ata.source) == ("t.csv:3", "t.csv:6")                      # file lines
    assert tou.to_dict()["lat_deg"] == pytest.approx(43.6045, abs=1e-12)


@pytest.mark.parametrize("row, message", [
    ("Bad, 91, 0, 0,,", "latitude 91 deg outside [-90, 90]"),
    ("Bad, -90.5, 0, 0,,", "latitude -90.5 deg outside"),
    ("Bad, 10, 181, 0,,", "longitude 181 deg outside [-180, 180]"),
    ("Bad, 10, abc, 0,,", "longitude must be a number (got 'abc')"),
    ("Bad, , 10, 0,,", "missing latitude"),
    ("Bad, 10, 10, nan,,", "height_m must be finite"),
    ("Bad, 10, 10, 12000,,", "height 12000 m outside"),
    ("Bad, 10, 10, 0, 45,", "must be given together (missing strip_length_m)"),
    ("Bad, 10, 10, 0, , 5000", "(missing strip_azimuth_deg)"),
    ("Bad, 10, 10, 0, 45, 100", "strip length 100 m below 300 m"),
    ("Bad, 10, 10, 0, 400, 5000", "strip azimuth 400 deg outside"),
    ("Bad, 10, 10", "3 fields, the header has 6"),
    (", 10, 10, 0,,", "missing name"),
    ("Toulouse, 10, 10, 0,,", "duplicate name, first at t.csv:3"),
])
def test_csv_bad_row_is_rejected_rest_kept(row, message):
    tl = parse_targets_csv(GOOD_CSV + row + "\n", "t.csv")
    assert [t.name for t in tl.targets] == ["Toulouse", "Etna", "Atacama"]
    (line,) = tl.rejected
    assert message in line and "\n" not in line and line.startswith("t.csv:7")
    if row.startswith("Bad"):
        assert "(name 'Bad')" in line


@pytest.mark.parametrize("text, message", [
    ("", "no header row"),
    ("# only a comment\n", "no header row"),
    ("name, lat_deg, lon_deg\nA, 1, 2\n", "header lacks column(s) height_m"),
    ("name, lat_deg, lon_deg, height_m, colour\nA, 1, 2, 0, red\n", "unknown column(s) colour"),
    ("name, lat_deg, lon_deg, height_m, name\n", "repeated column"),
    ("name, lat_deg, lon_deg, height_m\n", "no target rows"),
])
def test_csv_malformed_file(text, message):
    with pytest.raises(TargetFileError) as info:
        parse_targets_csv(text, "t.csv")
    assert message in str(info.value) and "\n" not in str(info.value)


def _fc(*features):
    return json.dumps({"type": "FeatureCollection", "features": list(features)})


def _point(name, lon, lat, *h, **props):
    return {"type": "Feature", "geometry": {"type": "Point", "coordinates": [lon, lat, *h]},
            "properties": {"name": name, **props}}


def test_geojson_point_strip_and_line():
    line = {"type": "Feature", "properties": {"name": "Strip"},
            "geometry": {"type": "LineString", "coordinates": [[2.0, 48.0, 35.0], [2.5, 47.6, 40.0]]}}
    tl = parse_targets_geojson(_fc(_point("P", 1.444, 43.6045, 146.0),
                                   _point("C", 14.99, 37.75, strip_azimuth_deg=10, strip_length_m=2e4,
                                          height_m=3000), line), "t.geojson")
    assert tl.rejected == ()
    p, c, s = tl.targets
    assert (p.latitude_rad, p.longitude_rad, p.height_m) == (math.radians(43.6045), math.radians(1.444), 146.0)
    assert c.kind == "strip" and c.height_m == 3000.0 and c.strip_length_m == 2e4
    assert s.kind == "strip_ends" and s.latitude_rad == math.radians(48.0)
    assert s.strip_end == (math.radians(47.6), math.radians(2.5), 40.0)
    assert s.source == "t.geojson:feature 3"
    single = parse_targets_geojson(json.dumps(_point("One", 0, 0)))
    assert single.targets[0].height_m == 0.0


@pytest.mark.parametrize("feature, message", [
    (_point("Bad", 0.0, 95.0), "latitude 95 deg outside"),
    (_point("Bad", -200.0, 5.0), "longitude -200 deg outside"),
    (_point("Bad", "x", 5.0), "longitude must be a number"),
    (_point("Bad", True, 5.0), "longitude must be a number"),
    ({"type": "Feature", "geometry": {"type": "Point", "coordinates": [1.0]}, "properties": {"name": "Bad"}},
     "must be [lon, lat]"),
    ({"type": "Feature", "geometry": {"type": "Polygon", "coordinates": []}, "properties": {"name": "Bad"}},
     "geometry type 'Polygon' not supported"),
    ({"type": "Feature", "geometry": {"type": "LineString", "coordinates": [[0, 0], [1, 1], [2, 2]]},
      "properties": {"name": "Bad"}}, "exactly 2 positions"),
    ({"type": "Feature", "geometry": {"type": "LineString", "coordinates": [[1, 1], [1, 1]]},
      "properties": {"name": "Bad"}}, "ends coincide"),
    ({"type": "Feature", "geometry": None, "properties": {"name": "Bad"}}, "missing geometry"),
    ({"type": "Feature", "geometry": {"type": "Point", "coordinates": [0, 0]}, "properties": {}},
     "missing name"),
    (_point("Bad", 0.0, 5.0, strip_length_m=1000.0), "must be given together"),
    (_point("P", 3.0, 5.0), "duplicate name, first at t.geojson:feature 1"),
    ("just a string", "not a Feature"),
])
def test_geojson_bad_feature_is_rejected_rest_kept(feature, message):
    tl = parse_targets_geojson(_fc(_point("P", 1.0, 2.0), feature, _point("Q", 3.0, 4.0)), "t.geojson")
    assert [t.name for t in tl.targets] == ["P", "Q"]
    (line,) = tl.rejected
    assert message in line and "\n" not in line and line.startswith("t.geojson:feature 2")


@pytest.mark.parametrize("text, message", [
    ("{not json", "not valid JSON"),
    ('{"type": "Point", "coordinates": [0, 0]}', "not a GeoJSON FeatureCollection or Feature"),
    ('[1, 2]', "not a GeoJSON FeatureCollection"),
    ('{"type": "FeatureCollection"}', "without a 'features' list"),
    ('{"type": "FeatureCollection", "features": []}', "no features"),
])
def test_geojson_malformed_file(text, message):
    with pytest.raises(TargetFileError) as info:
        parse_targets_geojson(text, "t.geojson")
    assert message in str(info.value) and "\n" not in str(info.value)


def test_read_targets_by_extension(tmp_path):
    (tmp_path / "a.csv").write_text(GOOD_CSV)
    (tmp_path / "b.geojson").write_text(_fc(_point("P", 1.0, 2.0)))
    assert len(read_targets(tmp_path / "a.csv").targets) == 3
    assert read_targets(tmp_path / "b.geojson").targets[0].name == "P"
    with pytest.raises(TargetFileError, match="unknown target file type '.txt'"):
        read_targets(tmp_path / "c.txt")
    with pytest.raises(TargetFileError, match="cannot read"):
        read_targets(tmp_path / "missing.csv")
    (tmp_path / "bin.csv").write_bytes(b"\xff\xfe\x00name")
    with pytest.raises(TargetFileError, match="cannot read"):
        read_targets(tmp_path / "bin.csv")
