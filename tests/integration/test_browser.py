"""Issue 15, items 3 and 5, in a real browser: a run's bag opened in the open-source Foxglove
core, and the HTML reports of a run, a requirement Monte Carlo and the accuracy campaign.

A short default run over DDS (`run_dds`, the launcher run_sim.sh uses: real node processes, the
recorder writes the bag) is served with its layout (viewer/foxglove_layout.json) by a local HTTP
server that answers Range requests; @foxglove/studio-base 1.48.0's web bundle, hosted by
tests/integration/browser/foxglove_host.html, opens it with its remote-file data source
(`?ds=remote-file&ds.url=...&layoutId=satsim&time=...`) in headless Debian chromium (Playwright,
SwiftShader WebGL). Asserted: the data-source sidebar lists the bag's topics with their message
counts; the plot panels draw their series (pixels of the series colours in each chart); the 3D
panel draws the scene (the Earth, the body, the B / Sun / m arrows and their labels: pixels of
each marker colour, and a picture that is far from blank); no page error, no console error.

The reports: analysis.html of the same run (`analyse_bag`), montecarlo.html of a tiny
requirement Monte Carlo, campaign.html of a tiny accuracy-campaign budget and report.html of a
tiny accuracy-campaign report (their command lines), each
opened over HTTP: no page or console error, no request but the page itself, every image loaded
with a non-zero natural size, the requirement tables present.

Setup (chromium, the npm packages) is scripts/browser_env.sh, cached; a setup that fails fails
the test with its one-line reason. SATSIM_REGENERATE_DOCS_IMAGES=1 also writes the 3D panel's
picture to docs/img/foxglove_3d.png (CI never sets it, so the tree stays clean).
"""
import datetime
import os
import shutil
import subprocess
import sys
import time

import numpy as np
import pytest

from browser_support import (browser_env, chromium, colour_fraction, copy_or_link, png_pixels, self_contained, serve,
                             watch_errors)
from integration.conftest import run_dds
from satsim_testing import ROOT, reserve_test_domain

DURATION_S = 300.0
VIEW_AT_S = 240.0                      # the moment shown: detumbling, B / Sun / m arrows drawn
HOST = os.path.join(ROOT, "tests", "integration", "browser", "foxglove_host.html")
LAYOUT = os.path.join(ROOT, "viewer", "foxglove_layout.json")
DOCS_IMAGE = os.path.join(ROOT, "docs", "img", "foxglove_3d.png")
# the marker colours of sat_sim.viewer_stream.COLORS as 8-bit RGB (the arrow labels are unlit)
MARKERS = {"field": (230, 51, 230), "sun": (255, 217, 26), "dipole": (26, 230, 230), "earth": (38, 89, 191)}
# Foxglove's plot palette: the first three series (roll/x, pitch/y, yaw/z)
SERIES = {"first": (78, 152, 226), "second": (245, 119, 77), "third": (247, 223, 113)}
PLOTS = ("Plot!angles", "Plot!dipole", "Plot!torque_gravity_gradient")


@pytest.fixture(scope="module")
def env():
    return browser_env()


@pytest.fixture(scope="module")
def run(tmp_path_factory):
    d = tmp_path_factory.mktemp("browser")
    os.environ["ROS_DOMAIN_ID"] = str(reserve_test_domain())
    os.environ.setdefault("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")
    _, result = run_dds(d / "run", "default", [("run.duration_s", DURATION_S)])
    return result


def site_for(env, bag_mcap, folder):
    """The folder the server serves: the host page, the layout, the bundle and React (linked
    from the cache) and the run's .mcap."""
    os.makedirs(folder, exist_ok=True)
    shutil.copy(HOST, os.path.join(folder, "index.html"))
    shutil.copy(LAYOUT, os.path.join(folder, "layout.json"))
    for key, name in (("FOXGLOVE", "foxglove"), ("REACT", "react"), ("REACT_DOM", "react-dom")):
        copy_or_link(env[key], os.path.join(folder, name))
    copy_or_link(bag_mcap, os.path.join(folder, "run.mcap"))
    return folder


def rfc3339(t_ns):
    t = datetime.datetime.fromtimestamp(t_ns // 10**9, datetime.timezone.utc)
    return t.strftime("%Y-%m-%dT%H:%M:%S") + f".{t_ns % 10**9:09d}Z"


def bag_start_ns(mcap_path):
    from mcap.reader import make_reader
    with open(mcap_path, "rb") as f:
        return make_reader(f).get_summary().statistics.message_start_time


def panel_pixels(page, panel_id):
    """RGB pixels of a panel's drawing (its canvas; the panel element if it has none)."""
    panel = page.locator(f'[data-testid="panel-mouseenter-container {panel_id}"]')
    canvas = panel.locator("canvas")
    target = canvas.first if canvas.count() else panel
    return png_pixels(target.screenshot())


def scene_drawn(px):
    """Fractions of the 3D panel's pixels in each marker colour."""
    return {k: colour_fraction(px, c) for k, c in MARKERS.items()}


def scene_ok(frac):
    return frac["earth"] > 0.02 and all(frac[k] > 2e-4 for k in ("field", "sun", "dipole"))


def series_drawn(px):
    return {k: colour_fraction(px, c, tol=30) for k, c in SERIES.items()}


def wait_for(cond, timeout_s, what, errors):
    """Polls `cond()` (a value that is truthy when done) until `timeout_s`; fails with `what`
    and the page's errors so far."""
    t0 = time.monotonic()
    while True:
        v = cond()
        if v:
            return v
        if errors["page"]:
            pytest.fail(f"page error while waiting for {what}: {errors['page'][0]}")
        if time.monotonic() - t0 > timeout_s:
            pytest.fail(f"timed out after {timeout_s:.0f} s waiting for {what}; errors {errors}")
        time.sleep(0.5)


def test_foxglove_core_opens_a_run_with_topics_plots_and_3d_markers(env, run, tmp_path):
    bag_mcap = os.path.join(run["bag"], "bag.mcap")
    assert os.path.isfile(bag_mcap)
    site = site_for(env, bag_mcap, tmp_path / "site")
    t_view = rfc3339(bag_start_ns(bag_mcap) + int(VIEW_AT_S * 1e9))
    with serve(site) as (base, not_found), chromium(env) as page:
        errors = watch_errors(page)
        t0 = time.monotonic()
        page.goto(f"{base}index.html?ds=remote-file&ds.url={base}run.mcap&layoutId=satsim&time={t_view}")

        def counts():
            loc = page.locator('[data-topic-stat="count"]')
            got = {loc.nth(i).get_attribute("data-topic"): loc.nth(i).inner_text() for i in range(loc.count())}
            return got if "/viewer/vectors" in got else None
        listed = wait_for(counts, 240, "the topic list", errors)
        t_listed = time.monotonic() - t0
        ticks = int(DURATION_S) + 1
        for topic in ("/truth/odom", "/attitude/angles", "/attitude/rates", "/tf", "/actuators/dipole_cmd",
                      "/environment/torque/gravity_gradient", "/controller/mode"):
            assert listed.get(topic) == str(ticks), (topic, listed.get(topic))
        assert listed["/tf_static"] == "1" and int(listed["/viewer/scene"]) >= 1
        assert listed["/viewer/vectors"] == str(int(DURATION_S // 10) + 1)

        dismiss = page.locator('button[aria-label="Dismiss"]')      # the 3D panel's first-use hint
        if dismiss.count():
            dismiss.first.click()
        scene = wait_for(lambda: (lambda f: f if scene_ok(f) else None)(scene_drawn(panel_pixels(page, "3D!satsim"))),
                         120, "the 3D panel's markers", errors)
        px3d = panel_pixels(page, "3D!satsim")
        colours = len(np.unique(px3d.reshape(-1, 3), axis=0))
        assert colours > 300, colours                             # a scene, not a blank or flat canvas
        assert px3d.std() > 20.0, px3d.std()
        for pid in PLOTS:
            fr = wait_for(lambda: (lambda f: f if min(f.values()) > 2e-4 else None)(series_drawn(panel_pixels(page, pid))),
                          90, f"the series of {pid}", errors)
            assert min(fr.values()) > 2e-4, (pid, fr)
        t_drawn = time.monotonic() - t0
        assert errors["page"] == [], errors["page"]
        assert errors["console"] == [], (errors["console"], not_found)
        assert not_found == []
        print(f"foxglove: topics listed after {t_listed:.1f} s, 3D and plots drawn after {t_drawn:.1f} s; "
              f"3D marker fractions {scene}")
        if os.environ.get("SATSIM_REGENERATE_DOCS_IMAGES") == "1":
            save_docs_image(page.locator('[data-testid="panel-mouseenter-container 3D!satsim"]').screenshot())


def save_docs_image(png_bytes, width=520):
    """docs/img/foxglove_3d.png: the middle square of the 3D panel (the spacecraft over the
    Earth), scaled to `width` pixels (< 300 KB)."""
    import io

    from PIL import Image
    im = Image.open(io.BytesIO(png_bytes)).convert("RGB")
    side = min(im.size)
    left, top = (im.width - side) // 2, (im.height - side) // 2
    im = im.crop((left, top, left + side, top + side)).resize((width, width), Image.LANCZOS)
    os.makedirs(os.path.dirname(DOCS_IMAGE), exist_ok=True)
    im.save(DOCS_IMAGE, optimize=True)
    assert os.path.getsize(DOCS_IMAGE) < 300_000


def script_env():
    return dict(os.environ, SATSIM_ENV_READY="1", SATSIM_VENV=sys.prefix)


def run_script(args, timeout=300):
    p = subprocess.run([sys.executable, *args], capture_output=True, text=True, env=script_env(), timeout=timeout)
    assert p.returncode in (0, 1), p.stderr[-2000:]          # 1: a campaign that fails the requirement
    return p


def report_pages(run, root):
    """The report pages, made by the code paths a user runs: {name: (folder, file)}."""
    from sat_sim.analysis import analyse_bag
    s = analyse_bag(run["bag"], str(root / "run"))
    run_script([os.path.join(ROOT, "scripts", "requirement_montecarlo.py"), "-n", "3", "--orbits", "0.05",
                "--disturbance", "constant", "--window-start-s", "200", "--chunk", "3", "--out", str(root / "mc")])
    run_script([os.path.join(ROOT, "scripts", "accuracy_campaign.py"), "report", "-n", "4", "--paper-readings", "none",
                "--orbits", "0.3", "--window-start-s", "900", "--workers", "0", "--no-progress", "--out", str(root / "acc")])
    run_script([os.path.join(ROOT, "scripts", "accuracy_campaign.py"), "budget", "--orbits", "0.2",
                "--window-start-s", "600", "--workers", "0", "--no-progress", "--out", str(root / "budget")])
    return {"run": (os.path.dirname(s["outputs"]["html"]), "analysis.html"),
            "budget": (str(root / "budget"), "campaign.html"),
            "montecarlo": (str(root / "mc"), "montecarlo.html"), "campaign": (str(root / "acc"), "report.html")}


def test_html_reports_render_with_every_image_loaded(env, run, tmp_path):
    pages = report_pages(run, tmp_path)
    for name, (folder, file) in pages.items():
        text = open(os.path.join(folder, file), encoding="utf-8").read()
        assert self_contained(text), name
        n_img = text.count("<img ")
        assert n_img >= 1, name
        with serve(folder) as (base, not_found), chromium(env, viewport=(1200, 900)) as page:
            errors = watch_errors(page)
            requests = []
            page.on("request", lambda r: requests.append(r.url))
            page.goto(base + file, wait_until="load")
            images = page.evaluate("Array.from(document.images, i => [i.complete, i.naturalWidth, i.naturalHeight])")
            tables = page.locator("table").count()
            body = page.inner_text("body")
        assert errors == {"page": [], "console": []}, (name, errors)
        assert len(images) == n_img and all(c and w > 0 and h > 0 for c, w, h in images), (name, images)
        assert [u for u in requests if not u.startswith("data:")] == [base + file], (name, requests)
        assert not_found == [], (name, not_found)
        assert tables >= 2 and "R1" in body and "R3" in body and "250 min" in body, name
