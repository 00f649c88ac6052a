"""tests/browser_support.py's Range server (Foxglove's remote-file source needs one): answers
checked with urllib against the file's bytes, and the Range parser against RFC 9110 examples."""
import urllib.error
import urllib.request

import pytest

from browser_support import parse_range, serve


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
