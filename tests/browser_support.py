"""Helpers of the browser tests (issue 15, items 3 and 5): the cached browser environment
(scripts/browser_env.sh), a local HTTP server that answers Range requests (Foxglove's
remote-file source refuses one without `Accept-Ranges: bytes`, and python's http.server has
none), headless Debian chromium under Playwright, and pixel statistics of screenshots.

A plain module like satsim_testing.py. Nothing here reaches the network: the server binds
127.0.0.1, the page loads only what the server serves.
"""
import contextlib
import http.server
import io
import os
import re
import shutil
import subprocess
import threading

import numpy as np
import pytest

from satsim_testing import ROOT

CHROMIUM_ARGS = ("--use-angle=swiftshader", "--enable-unsafe-swiftshader", "--no-sandbox",
                 "--disable-dev-shm-usage", "--no-first-run", "--disable-background-networking")
_RANGE = re.compile(r"^bytes=(\d*)-(\d*)$")


def browser_env():
    """Runs scripts/browser_env.sh (installs chromium and the pinned npm packages once, cached)
    and returns its KEY=VALUE line as a dict: CHROMIUM, FOXGLOVE, REACT, REACT_DOM. A setup that
    fails fails the calling test with the script's one-line reason (never a skip)."""
    script = os.path.join(ROOT, "scripts", "browser_env.sh")
    try:
        p = subprocess.run(["bash", script], capture_output=True, text=True, timeout=900)
    except subprocess.TimeoutExpired:
        pytest.fail("browser setup: scripts/browser_env.sh took more than 900 s", pytrace=False)
    if p.returncode != 0:
        lines = [ln for ln in p.stderr.splitlines() if ln.strip()]
        pytest.fail(f"browser setup failed: {lines[-1] if lines else 'exit ' + str(p.returncode)}", pytrace=False)
    last = p.stdout.strip().splitlines()[-1]
    return dict(kv.split("=", 1) for kv in last.split())


def parse_range(header, size):
    """(first, last) byte of a single `Range: bytes=a-b` / `a-` / `-n` request on a file of
    `size` bytes (inclusive, RFC 9110 sec. 14.1.2), None when the header is absent or not a
    single byte range (answer with the whole file), or "unsatisfiable" (answer 416)."""
    if not header:
        return None
    m = _RANGE.match(header.strip())
    if not m or (m.group(1) == "" and m.group(2) == ""):
        return None
    a, b = m.group(1), m.group(2)
    if a == "":                                   # suffix: the last n bytes
        n = int(b)
        if n == 0 or size == 0:
            return "unsatisfiable"
        return max(0, size - n), size - 1
    first = int(a)
    last = size - 1 if b == "" else min(int(b), size - 1)
    if first >= size or last < first:
        return "unsatisfiable"
    return first, last


class RangeRequestHandler(http.server.SimpleHTTPRequestHandler):
    """Static files with `Accept-Ranges: bytes` and 206 partial answers, CORS open, no caching,
    silent log, and a client that hangs up mid-file (Foxglove aborts its first GET) is not an
    error."""

    extensions_map = {**http.server.SimpleHTTPRequestHandler.extensions_map,
                      ".wasm": "application/wasm", ".js": "text/javascript", ".mcap": "application/octet-stream"}

    def log_message(self, format, *args):  # noqa: A002 - the base class's signature
        pass

    def end_headers(self):
        self.send_header("Access-Control-Allow-Origin", "*")
        self.send_header("Access-Control-Expose-Headers", "Accept-Ranges, Content-Range, Content-Length")
        self.send_header("Cache-Control", "no-store")
        super().end_headers()

    def _serve(self, body):
        path = self.translate_path(self.path)
        if os.path.isdir(path):
            path = os.path.join(path, "index.html")
        if not os.path.isfile(path):
            self.server.not_found.append(self.path)
            self.send_error(404, "not found")
            return
        size = os.path.getsize(path)
        rng = parse_range(self.headers.get("Range"), size)
        if rng == "unsatisfiable":
            self.send_response(416)
            self.send_header("Content-Range", f"bytes */{size}")
            self.send_header("Content-Length", "0")
            self.end_headers()
            return
        first, last = (0, size - 1) if rng is None else rng
        self.send_response(200 if rng is None else 206)
        self.send_header("Content-Type", self.guess_type(path))
        self.send_header("Accept-Ranges", "bytes")
        self.send_header("Content-Length", str(last - first + 1))
        if rng is not None:
            self.send_header("Content-Range", f"bytes {first}-{last}/{size}")
        self.end_headers()
        if not body:
            return
        try:
            with open(path, "rb") as f:
                f.seek(first)
                left = last - first + 1
                while left > 0:
                    chunk = f.read(min(left, 1 << 20))
                    if not chunk:
                        break
                    self.wfile.write(chunk)
                    left -= len(chunk)
        except (BrokenPipeError, ConnectionResetError):
            pass

    def do_GET(self):  # noqa: N802 - the base class's name
        self._serve(True)

    def do_HEAD(self):  # noqa: N802
        self._serve(False)


class _QuietServer(http.server.ThreadingHTTPServer):
    daemon_threads = True
    not_found = None                              # the paths answered 404 (a list per server)

    def handle_error(self, request, client_address):
        pass                                      # aborted transfers; the test sees page errors


@contextlib.contextmanager
def serve(directory):
    """Serves `directory` (symbolic links followed) on 127.0.0.1, a free port; yields the base
    URL ('http://127.0.0.1:PORT/') and the list of the paths it answered 404. The server thread
    ends with the context."""
    handler = lambda *a, **kw: RangeRequestHandler(*a, directory=str(directory), **kw)  # noqa: E731
    server = _QuietServer(("127.0.0.1", 0), handler)
    server.not_found = []
    thread = threading.Thread(target=server.serve_forever, name="range-server", daemon=True)
    thread.start()
    try:
        yield f"http://127.0.0.1:{server.server_address[1]}/", server.not_found
    finally:
        server.shutdown()
        server.server_close()
        thread.join(10)


@contextlib.contextmanager
def chromium(env, viewport=(1600, 1000)):
    """A headless Debian chromium under Playwright (software WebGL through SwiftShader); yields
    a new page. `env` is `browser_env()`."""
    from playwright.sync_api import sync_playwright
    with sync_playwright() as pw:
        browser = pw.chromium.launch(executable_path=env["CHROMIUM"], headless=True, args=list(CHROMIUM_ARGS))
        try:
            ctx = browser.new_context(viewport={"width": viewport[0], "height": viewport[1]})
            yield ctx.new_page()
        finally:
            browser.close()


def watch_errors(page):
    """Lists that fill with the page's uncaught errors and console errors."""
    errors = {"page": [], "console": []}
    page.on("pageerror", lambda e: errors["page"].append(str(e)))
    page.on("console", lambda m: errors["console"].append(m.text) if m.type == "error" else None)
    return errors


def png_pixels(png_bytes):
    """RGB array (h, w, 3) uint8 of a PNG (matplotlib's reader: no extra dependency)."""
    import matplotlib.image as mpimg
    a = mpimg.imread(io.BytesIO(png_bytes), format="png")
    if a.dtype != np.uint8:
        a = np.round(a * 255).astype(np.uint8)
    return a[..., :3]


def colour_fraction(rgb, colour, tol=40):
    """Fraction of the pixels within `tol` (max abs per channel) of `colour` (r, g, b 0-255)."""
    d = np.abs(rgb.astype(int) - np.asarray(colour, dtype=int)).max(axis=2)
    return float((d <= tol).mean())


def self_contained(page):
    """True when an HTML page needs nothing but itself: every src/href a data: URL or a fragment,
    no script, no CSS url() or @import."""
    refs = re.findall(r'(?:src|href)\s*=\s*["\']([^"\']*)', page)
    return (all(r.startswith(("data:", "#")) for r in refs) and "<script" not in page
            and "url(" not in page.replace("url(data:", "") and "@import" not in page)


def copy_or_link(src, dst):
    """Symbolic link dst -> src (the cached 170 MB bundle is never copied); a copy where links
    are not possible."""
    try:
        os.symlink(src, dst)
    except OSError:
        (shutil.copytree if os.path.isdir(src) else shutil.copy)(src, dst)
