"""Products (issue 17 item 4): AEM round trip and malformed AEMs, programme CSV, stereo metrics."""
import csv
import datetime
import io
import json
import math

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from stereo_planner import products as P
from stereo_planner.attitude import body_quaternion
from stereo_planner.planner import sample_program

EPOCH = "2026-03-20T12:00:00Z"


@pytest.fixture(scope="module")
def aem(fig35_exact):
    return P.aem_text(fig35_exact, EPOCH, 1.0, object_name="SAT A", object_id="2026-001A",
                      creation_date="2026-12-17T00:00:00")


def test_aem_round_trip(fig35_exact, aem):
    """The AEM the planner writes parses back into the same programme: quaternions to 1e-12,
    times to 1 us."""
    msg = P.parse_aem(aem)
    assert msg.header == {"CCSDS_AEM_VERS": "1.0", "CREATION_DATE": "2026-12-17T00:00:00",
                          "ORIGINATOR": "SATSIM"}
    (seg,) = msg.segments
    prog = sample_program(fig35_exact, 1.0)
    assert len(seg.epochs_utc) == prog.t_s.size
    q_ob = seg.rotation_orbital_from_body()
    np.testing.assert_allclose(q_ob, body_quaternion(prog.angles_rad), rtol=0, atol=1e-12)
    np.testing.assert_allclose(seg.t_s(EPOCH), prog.t_s, rtol=0, atol=1e-6)
    md = seg.metadata
    assert md["OBJECT_NAME"] == "SAT A" and md["OBJECT_ID"] == "2026-001A"
    assert (md["TIME_SYSTEM"], md["ATTITUDE_TYPE"], md["QUATERNION_TYPE"]) == ("UTC", "QUATERNION", "LAST")
    assert md["START_TIME"] == seg.epochs_utc[0] and md["STOP_TIME"] == seg.epochs_utc[-1]
    # plan t of the first sample after 12:00:00 UTC (no leap second in between), by datetime
    first = datetime.datetime(2026, 3, 20, 12) + datetime.timedelta(seconds=float(prog.t_s[0]))
    assert md["START_TIME"] == first.strftime("%Y-%m-%dT%H:%M:%S.%f")


def test_aem_quaternion_is_the_orbital_to_body_transform(fig35_exact, aem):
    """A2B, A = orbital frame, B = body: v_B = q v_A q*; against the attitude built from the
    angles by hand, R_OB = Ry(pitch) Rx(roll) Rz(yaw) (B-4), so v_B = R_OB^T v_A."""
    seg = P.parse_aem(aem).segments[0]
    prog = sample_program(fig35_exact, 1.0)
    for k in (0, prog.t_s.size // 2, -1):
        p, r, y = prog.angles_rad[k]
        ry = np.array([[math.cos(p), 0, math.sin(p)], [0, 1, 0], [-math.sin(p), 0, math.cos(p)]])
        rx = np.array([[1, 0, 0], [0, math.cos(r), -math.sin(r)], [0, math.sin(r), math.cos(r)]])
        rz = np.array([[math.cos(y), -math.sin(y), 0], [math.sin(y), math.cos(y), 0], [0, 0, 1]])
        r_ob = ry @ rx @ rz
        v_a = np.array([0.3, -0.5, 0.81])
        np.testing.assert_allclose(Rotation.from_quat(seg.quaternions[k]).apply(v_a), r_ob.T @ v_a,
                                   atol=1e-12)


def test_aem_quaternion_type_first_and_b2a_are_read(aem, fig35_exact):
    """A B2A file with the scalar first (written by hand from the A2B one) gives the same R_OB."""
    lines, out, data = aem.splitlines(), [], False
    for ln in lines:
        if ln == "DATA_START":
            data = True
        elif ln == "DATA_STOP":
            data = False
        elif data:
            t, *q = ln.split()
            x, y, z, w = (float(v) for v in q)
            ln = f"{t} {w!r} {-x!r} {-y!r} {-z!r}"         # inverse, scalar first
        ln = ln.replace("QUATERNION_TYPE = LAST", "QUATERNION_TYPE = FIRST")
        ln = ln.replace("ATTITUDE_DIR = A2B", "ATTITUDE_DIR = B2A")
        out.append(ln)
    seg = P.parse_aem("\n".join(out)).segments[0]
    ref = P.parse_aem(aem).segments[0]
    np.testing.assert_allclose(seg.rotation_orbital_from_body(), ref.rotation_orbital_from_body(),
                               atol=1e-15)


def _edit(aem, old, new):
    assert old in aem
    return aem.replace(old, new, 1)


def _data_line(aem, k=0):
    lines = aem.splitlines()
    data = lines[lines.index("DATA_START") + 1:lines.index("DATA_STOP")]
    return data[k]


@pytest.mark.parametrize("mutate, message", [
    (lambda a: "", "no CCSDS_AEM_VERS"),
    (lambda a: a.replace("CCSDS_AEM_VERS = 1.0\n", ""), "header lacks CCSDS_AEM_VERS"),
    (lambda a: _edit(a, "ORIGINATOR = SATSIM\n", ""), "header lacks ORIGINATOR"),
    (lambda a: _edit(a, "CCSDS_AEM_VERS = 1.0", "CCSDS_AEM_VERS = 3.1"), "not supported"),
    (lambda a: _edit(a, "OBJECT_ID = 2026-001A\n", ""), "metadata lacks OBJECT_ID"),
    (lambda a: _edit(a, "CENTER_NAME = EARTH", "CENTRE_NAME = EARTH"), "unknown metadata keyword CENTRE_NAME"),
    (lambda a: _edit(a, "ATTITUDE_TYPE = QUATERNION", "ATTITUDE_TYPE = SPIN"), "SPIN not supported"),
    (lambda a: _edit(a, "TIME_SYSTEM = UTC", "TIME_SYSTEM = TAI"), "TAI not supported"),
    (lambda a: _edit(a, "QUATERNION_TYPE = LAST\n", ""), "QUATERNION_TYPE must be FIRST or LAST"),
    (lambda a: _edit(a, "META_STOP\n", ""), "DATA_START out of order"),
    (lambda a: a[:a.index("DATA_STOP")], "incomplete message"),
    (lambda a: _edit(a, _data_line(a), _data_line(a).rsplit(" ", 1)[0]), "got 4 fields"),
    (lambda a: _edit(a, _data_line(a), _data_line(a).rsplit(" ", 1)[0] + " 0.9x"), "non-numeric"),
    (lambda a: _edit(a, _data_line(a), _data_line(a).rsplit(" ", 1)[0] + " 0.5"), "not unit"),
    (lambda a: _edit(a, _data_line(a, -1), "2026-03-20T13:00:00 " + _data_line(a, -1).split(" ", 1)[1]),
     "outside START_TIME..STOP_TIME"),
    (lambda a: _edit(a, _data_line(a, 1), _data_line(a, 0)), "not after the previous"),
    (lambda a: _edit(a, _data_line(a), "2026-03-20/12:18:21.5 0 0 0 1"), "not YYYY-MM-DD"),
    (lambda a: _edit(a, "DATA_START\n", "DATA_START\nSTEP = 1\n"), "got 3 fields"),
    (lambda a: _edit(a, "META_START\n", "META_START\nwhat is this\n"), "not a KEYWORD = value"),
])
def test_malformed_aem_one_line_error(aem, mutate, message):
    with pytest.raises(P.AemFormatError) as info:
        P.parse_aem(mutate(aem), "f.aem")
    text = str(info.value)
    assert message in text and "\n" not in text and text.startswith("f.aem:")


def test_read_aem_missing_file(tmp_path):
    with pytest.raises(P.AemFormatError, match="cannot read AEM"):
        P.read_aem(tmp_path / "none.aem")


def test_write_and_read_aem_file(tmp_path, fig35_exact):
    path = P.write_aem(tmp_path / "p.aem", fig35_exact, EPOCH, step_s=10.0)
    seg = P.read_aem(path).segments[0]
    prog = sample_program(fig35_exact, 10.0)
    np.testing.assert_allclose(seg.t_s(EPOCH), prog.t_s, atol=1e-6, rtol=0)


def test_program_csv(fig35_exact):
    text = P.program_csv_text(fig35_exact, EPOCH, 2.0)
    rows = list(csv.DictReader(io.StringIO(text)))
    prog = sample_program(fig35_exact, 2.0)
    assert len(rows) == prog.t_s.size
    assert [r["phase"] for r in (rows[0], rows[-1])] == ["image1", "image2"]
    assert {r["phase"] for r in rows} == {"image1", "retarget", "image2"}
    k = len(rows) // 2
    assert float(rows[k]["t_s"]) == prog.t_s[k]
    assert float(rows[k]["pitch_deg"]) == pytest.approx(math.degrees(prog.angles_rad[k, 0]), abs=1e-12)
    q = [float(rows[k][c]) for c in ("q_ob_x", "q_ob_y", "q_ob_z", "q_ob_w")]
    np.testing.assert_allclose(q, body_quaternion(prog.angles_rad[k]), atol=1e-15)
    assert rows[0]["utc"].startswith("2026-03-20T12:18:21.") and rows[0]["utc"].endswith("Z")
    assert P.program_csv_text(fig35_exact, None, 2.0).splitlines()[1].split(",")[1] == ""


def test_pair_metrics_symmetric_case_by_hand():
    """Ground point on the x axis, two positions at height h, +-d along y: convergence
    2 atan(d / h), B/H = 2 d / h, incidence atan(d / h), GSD = slant x pitch / f."""
    re, h, d = 6371e3, 650e3, 400e3
    g = np.array([re, 0.0, 0.0])
    m = P.pair_metrics(g + [h, d, 0.0], g + [h, -d, 0.0], g, focal_length_m=10.0, pixel_pitch_m=10e-6)
    assert m["convergence_angle_deg"] == pytest.approx(2 * math.degrees(math.atan(d / h)), abs=1e-12)
    assert m["base_to_height"] == pytest.approx(2 * d / h, rel=1e-14)
    assert m["height_m"] == pytest.approx(h, rel=1e-14)
    assert m["incidence_1_deg"] == pytest.approx(math.degrees(math.atan(d / h)), abs=1e-12)
    slant = math.hypot(h, d)
    assert m["gsd_1_m"] == pytest.approx(slant * 1e-6, rel=1e-14)
    assert m["gsd_ground_2_m"] == pytest.approx(slant * 1e-6 / (h / slant), rel=1e-12)
    assert "gsd_1_m" not in P.pair_metrics(g + [h, d, 0], g + [h, -d, 0], g)


def test_stereo_metrics_of_the_paper_case(fig35_exact, tmp_path):
    m = P.stereo_metrics(fig35_exact, EPOCH, 12.9, 13e-6)
    # the two boresights meet at the centre line (exact method, ray cast misses < 1 mm)
    assert m["ground_point_separation_m"] < 1e-3
    # look angles: the Fig. 3-5 programme needs 35.2 deg (docs/stereo_planner.md)
    assert 35.0 < max(m["look_angle_1_deg"], m["look_angle_2_deg"]) < 35.3
    # pitch 2x = 65 deg between the looks: convergence a little more (incidence > look on a sphere)
    assert 65.0 < m["convergence_angle_deg"] < 75.0
    assert m["base_to_height"] == pytest.approx(m["base_m"] / m["height_m"])
    pc, pj = P.write_metrics(tmp_path, m)
    assert json.load(open(pj))["convergence_angle_deg"] == m["convergence_angle_deg"]
    rows = dict(csv.reader(open(pc)))
    assert float(rows["base_to_height"]) == m["base_to_height"]


def test_aem_across_a_leap_second(fig35_exact):
    """2016-12-31T23:59:60 was a leap second: a programme that spans it is labelled with it
    (23:59:60.x), parses back in order and the offsets count it (times still to 1 us)."""
    prog = sample_program(fig35_exact, 1.0)
    epoch = "2016-12-31T23:40:00Z"                      # t_n1 ~ 1101.5 s later: 23:58:21.5 UTC
    seg = P.parse_aem(P.aem_text(fig35_exact, epoch, 1.0)).segments[0]
    labels = seg.epochs_utc
    assert any(lab.startswith("2016-12-31T23:59:60.") for lab in labels)
    assert any(lab.startswith("2017-01-01T00:00:00.") for lab in labels)
    np.testing.assert_allclose(seg.t_s(epoch), prog.t_s, rtol=0, atol=1e-6)
    # a UTC label after the leap second is one second behind epoch + t
    k = next(i for i, lab in enumerate(labels) if lab.startswith("2017"))
    naive = datetime.datetime(2016, 12, 31, 23, 40) + datetime.timedelta(seconds=float(prog.t_s[k]))
    label = datetime.datetime.strptime(labels[k], "%Y-%m-%dT%H:%M:%S.%f")
    assert (naive - label).total_seconds() == pytest.approx(1.0, abs=1e-6)


def test_second_60_outside_a_leap_second_is_an_error(aem):
    lines = aem.splitlines()
    data = lines[lines.index("DATA_START") + 1:lines.index("DATA_STOP")]
    last = data[-1].split()[0]                      # also STOP_TIME
    bad = aem.replace(last, last[:17] + "60.9")     # hh:mm:60.9, not a leap second
    assert bad.count(last[:17] + "60.9") >= 2
    seg = P.parse_aem(bad).segments[0]              # the format allows second 60 ...
    with pytest.raises(P.AemFormatError, match="past the end of that UTC day|leap second"):
        seg.t_s(EPOCH)                              # ... only a real leap second is a time


def test_aem_of_a_real_plan_parses_back_into_its_programme(tmp_path):
    """The real-geometry planner's programme (`RealStereoPlan.program`, t = 0 at its ephemeris
    epoch) goes through the same writer: the AEM parses back into the same programme, and at the
    first line of image 1 and the last of image 2 the quaternion is the planner's own body -> orbital attitude
    (`RealImage.q_body_to_orbital`, built from the line-of-sight frame, not from the angles)."""
    from real_cases import paper_pair
    plan = paper_pair()
    epoch = plan.ephemeris.epoch
    prog = plan.program(2.0)
    path = P.write_aem(tmp_path / "real.aem", plan, epoch, program=prog, object_id="2026-001A")
    seg = P.read_aem(path).segments[0]
    assert seg.t_s(epoch) == pytest.approx(prog.t_s, abs=1e-6)
    q = seg.rotation_orbital_from_body()
    ref = Rotation.from_euler("YXZ", prog.angles_rad)                  # B-4, independent of the writer
    assert np.max((Rotation.from_quat(q) * ref.inv()).magnitude()) < 1e-12
    for k, q_plan in ((0, plan.images[0].q_body_to_orbital[0]), (-1, plan.images[1].q_body_to_orbital[-1])):
        err = (Rotation.from_quat(q[k]) * Rotation.from_quat(q_plan).inv()).magnitude()
        assert err < 1e-9                                              # first and last line
    assert prog.t_s[[0, -1]] == pytest.approx([plan.timeline.t_n1_s, plan.timeline.t_k2_s], abs=1e-9)
    assert "on the real orbit" in path.read_text().splitlines()[1]
