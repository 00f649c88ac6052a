"""sat_common.html_report, the one HTML writer of the reports (issue 15 item 5): cells, escaping,
inlined images, the page shell, the requirement rows and margins, against hand-written values."""
import base64
import re

import pytest

from browser_support import self_contained
from sat_common import html_report as H


def test_cell_text():
    assert [H.cell_text(v) for v in (True, False, None, float("nan"), float("inf"), 0.123456, 12, "x")] == \
        ["yes", "no", "-", "-", "-", "0.1235", "12", "x"]


def test_table_escapes_and_marks_pass_fail():
    t = H.html_table([{"a": "<b>", "ok": "pass"}, {"a": 1.5, "ok": "FAIL"}], caption="x & y")
    assert "<caption>x &amp; y</caption>" in t and "<td>&lt;b&gt;</td>" in t and "<b>" not in t
    assert '<td class="pass">pass</td>' in t and '<td class="fail">FAIL</td>' in t and "<td>1.5</td>" in t
    assert t.count("<tr>") == 3 and "<th>a</th><th>ok</th>" in t


def test_img_inlines_the_png_bytes(tmp_path):
    raw = b"\x89PNG\r\n\x1a\n" + bytes(range(256))
    p = tmp_path / "plot.png"
    p.write_bytes(raw)
    tag = H.img_tag(str(p))
    data = re.search(r'src="data:image/png;base64,([^"]+)"', tag).group(1)
    assert base64.b64decode(data) == raw and 'alt="plot.png"' in tag


def test_page_is_one_self_contained_document(tmp_path):
    path = H.write_page(str(tmp_path / "r.html"), "a <title>", ["<p>body</p>"])
    page = open(path, encoding="utf-8").read()
    assert page.startswith("<!DOCTYPE html>") and page.endswith("</html>")
    assert "<title>a &lt;title&gt;</title>" in page and "<style>" in page and "<p>body</p>" in page
    assert self_contained(page)


def test_requirement_rows_are_the_papers_R1_to_R3():
    rows = H.requirement_rows()
    assert [(r["id"], r["limit"]) for r in rows] == [("R1", "+-5 deg"), ("R2", "+-0.01 deg/s"), ("R3", "250 min")]


@pytest.mark.parametrize("value, limit, margin, verdict", [
    (4.5, 5.0, "+10%", "pass"), (0.008, 0.01, "+20%", "pass"), (5.0, 5.0, "+0%", "pass"),
    (5.2, 5.0, "-4%", "FAIL"), (100.0, 250.0, "+60%", "pass"), (None, 250.0, None, "FAIL")])
def test_margin_cells(value, limit, margin, verdict):
    assert H.margin_cells(value, limit) == {"margin": margin, "pass": verdict}


@pytest.mark.parametrize("bad", ['<img src="https://example.org/a.png">', '<img src="a.png">',
                                 '<link rel="stylesheet" href="s.css">', "<script>1</script>",
                                 "<style>body{background:url(b.png)}</style>"])
def test_the_self_contained_check_sees_external_references(bad):
    assert self_contained('<img src="data:image/png;base64,AA"><a href="#x">x</a>')
    assert not self_contained(bad)
