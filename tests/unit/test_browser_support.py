"""tests/browser_support.py's Range server (Foxglove's remote-file source needs one): answers
checked with urllib against the file's bytes, and the Range parser against RFC 9110 examples."""
import os
import subprocess
import urllib.error
import urllib.request

import pytest

from browser_support import parse_range, serve
from satsim_testing import ROOT


@pytest.mark.parametrize("header, expect", [
    (None, None), ("bytes=0-499", (0, 499)), ("bytes=500-999", (500, 999)), ("bytes=-500", (9500, 9999)),
    ("bytes=9500-", (9500, 9999)), ("bytes=9500-20000", (9500, 9999)), ("bytes=10000-", "unsatisfiable"),
    ("bytes=5-4", "unsatisfiable"), ("bytes=-0", "unsatisfiable"), ("bytes=0-1,5-6", None), ("items=0-1", None)])
def test_parse_range(header, expect):
    assert parse_range(header, 10_000) == expect


def test_server_answers_ranges_with_accept_ranges(tmp_path):
    data = bytes(range(256)) * 40                      # 10,240 bytes
    (tmp_path / "run.mcap").write_bytes(data)
    with serve(tmp_path) as (base, not_found):
        with urllib.request.urlopen(base + "run.mcap") as r:
            assert r.status == 200 and r.headers["Accept-Ranges"] == "bytes"
            assert int(r.headers["Content-Length"]) == len(data) and r.read() == data
        req = urllib.request.Request(base + "run.mcap", headers={"Range": "bytes=1000-1099"})
        with urllib.request.urlopen(req) as r:
            assert r.status == 206 and r.headers["Content-Range"] == f"bytes 1000-1099/{len(data)}"
            assert r.read() == data[1000:1100]
        req = urllib.request.Request(base + "run.mcap", headers={"Range": "bytes=-10"})
        with urllib.request.urlopen(req) as r:
            assert r.read() == data[-10:]
        with pytest.raises(urllib.error.HTTPError) as e:
            urllib.request.urlopen(urllib.request.Request(base + "run.mcap", headers={"Range": "bytes=20000-"}))
        assert e.value.code == 416 and e.value.headers["Content-Range"] == f"bytes */{len(data)}"
        with pytest.raises(urllib.error.HTTPError) as e:
            urllib.request.urlopen(base + "nothing.js")
        assert e.value.code == 404 and not_found == ["/nothing.js"]


def test_a_failing_setup_fails_the_test_with_one_line(tmp_path, monkeypatch):
    """scripts/browser_env.sh with an npm that cannot fetch: exit 1, one line naming the package
    and npm's reason; browser_env() turns it into a test failure (never a skip) with that line."""
    from browser_support import browser_env
    bin_dir = tmp_path / "bin"
    bin_dir.mkdir()
    npm = bin_dir / "npm"
    npm.write_text("#!/bin/sh\necho 'npm error 404 Not Found - GET @foxglove/studio-base' >&2\nexit 1\n")
    npm.chmod(0o755)
    monkeypatch.setenv("PATH", f"{bin_dir}{os.pathsep}{os.environ['PATH']}")
    monkeypatch.setenv("SATSIM_BROWSER_CACHE", str(tmp_path / "cache"))
    monkeypatch.setenv("SATSIM_CHROMIUM", "/bin/true")
    script = os.path.join(ROOT, "scripts", "browser_env.sh")
    p = subprocess.run(["bash", script], capture_output=True, text=True, timeout=60)
    assert p.returncode == 1 and p.stdout == ""
    err = [ln for ln in p.stderr.splitlines() if "error" in ln]
    assert err == ["browser_env: error: npm pack @foxglove/studio-base@1.48.0 failed: npm error 404 Not Found - "
                   "GET @foxglove/studio-base"], p.stderr
    with pytest.raises(pytest.fail.Exception) as e:
        browser_env()
    assert str(e.value) == "browser setup failed: " + err[0]
    assert not list((tmp_path / "cache").glob("studio-base-*"))     # nothing half-unpacked is kept
