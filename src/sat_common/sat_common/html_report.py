"""Self-contained HTML pages of the reports (issue 15 item 5, issue 16): one file, the PNG plots
inlined as base64 data URLs, no script, no external URL, so a page can be mailed, archived or
opened offline. The one HTML writer of the project: the run analysis (`sat_sim.run_report`), the
requirement Monte Carlo and the accuracy campaign (`sat_campaign.report`) build their pages from
these pieces. No templating dependency: every text goes through `html.escape`.
"""
import base64
import html
import math
import os

from .requirement import REQUIREMENT

__all__ = ["CSS", "cell_text", "html_table", "img_tag", "page", "write_page", "requirement_rows",
           "margin_cells"]

CSS = ("body{font-family:sans-serif;max-width:1200px;margin:auto;font-size:13px}"
       "table{border-collapse:collapse;margin:8px 0}td,th{border:1px solid #999;padding:2px 5px;"
       "text-align:right}th{background:#eee}td.fail{background:#f99}td.pass{background:#cfc}"
       "caption{text-align:left;font-weight:bold}.warn{color:#a00}@media print{img{max-width:100%}}")


def cell_text(v):
    """The text of one table cell: yes/no for booleans, 4 significant digits for numbers, '-'
    for None and non-finite numbers, other values as `str`.

    Parameters
    ----------
    v : object
        The value.

    Returns
    -------
    str
        The cell's text (not escaped yet).
    """
    if isinstance(v, bool):
        return "yes" if v else "no"
    if v is None or (isinstance(v, float) and not math.isfinite(v)):
        return "-"
    if isinstance(v, float):
        return f"{v:.4g}"
    return str(v)


def html_table(rows, columns=None, caption=None):
    """An HTML table of `rows` (dicts; `columns` default: the first row's keys). Cells reading
    'FAIL' are shaded red, 'pass' green.

    Parameters
    ----------
    rows : list of dict
        The rows.
    columns : sequence of str, optional
        The columns, in order (default: the first row's keys).
    caption : str, optional
        The table's caption.

    Returns
    -------
    str
        The table's HTML (every text escaped).
    """
    cols = columns or list(rows[0].keys())
    out = ["<table>"]
    if caption:
        out.append(f"<caption>{html.escape(caption)}</caption>")
    out.append("<tr>" + "".join(f"<th>{html.escape(c)}</th>" for c in cols) + "</tr>")
    for r in rows:
        cells = []
        for c in cols:
            v = cell_text(r.get(c))
            cls = ' class="fail"' if v == "FAIL" else (' class="pass"' if v == "pass" else "")
            cells.append(f"<td{cls}>{html.escape(v)}</td>")
        out.append("<tr>" + "".join(cells) + "</tr>")
    out.append("</table>")
    return "\n".join(out)


def img_tag(path, alt=None):
    """The PNG file `path` as an <img> with a base64 data URL (the page stays one file).

    Parameters
    ----------
    path : str
        The PNG file.
    alt : str, optional
        Alternative text (default: the file name).

    Returns
    -------
    str
        The <img> in a paragraph.
    """
    with open(path, "rb") as f:
        data = base64.b64encode(f.read()).decode("ascii")
    alt = os.path.basename(path) if alt is None else alt
    return f'<p><img alt="{html.escape(alt)}" src="data:image/png;base64,{data}" style="max-width:100%"></p>'


def page(title, parts):
    """A whole HTML document: `title` (escaped) and the body `parts` (HTML strings, joined).

    Parameters
    ----------
    title : str
        The page title.
    parts : sequence of str
        The body's HTML pieces.

    Returns
    -------
    str
        The document.
    """
    return "\n".join([f"<!DOCTYPE html><html><head><meta charset='utf-8'><title>{html.escape(title)}</title>"
                      "<link rel='icon' href='data:,'>"  # no favicon request
                      f"<style>{CSS}</style></head><body>", *parts, "</body></html>"])


def write_page(path, title, parts):
    """Writes `page(title, parts)` to `path` (UTF-8); returns `path`.

    Parameters
    ----------
    path : str
        The file to write.
    title : str
        The page title.
    parts : sequence of str
        The body's HTML pieces.

    Returns
    -------
    str
        `path`.
    """
    with open(path, "w", encoding="utf-8") as f:
        f.write(page(title, parts))
    return path


def requirement_rows(req=REQUIREMENT):
    """The requirement R1-R3 [A, sec. 2] as table rows: id, what, limit.

    Parameters
    ----------
    req : dict, optional
        The requirement (angle_deg, rate_deg_s, acquisition_s); default sat_common.requirement's.

    Returns
    -------
    list of dict
        Rows R1, R2, R3.
    """
    return [{"id": "R1", "what": "attitude angle relative to the orbital frame", "limit": f"+-{req['angle_deg']:g} deg"},
            {"id": "R2", "what": "body rate relative to the orbital frame (A-1)", "limit": f"+-{req['rate_deg_s']:g} deg/s"},
            {"id": "R3", "what": "damping + acquisition done", "limit": f"{req['acquisition_s'] / 60:g} min"}]


def margin_cells(value, limit):
    """Margin columns of a value against a limit: margin = 1 - value / limit (0 on the limit,
    negative beyond it) and 'pass' / 'FAIL'; '-' and 'FAIL' when the value is missing (never
    reached).

    Parameters
    ----------
    value : float or None
        The figure, in the limit's unit.
    limit : float
        The limit (> 0).

    Returns
    -------
    dict
        'margin' (text, e.g. '+45%', or None) and 'pass' ('pass' or 'FAIL').
    """
    if value is None or (isinstance(value, float) and not math.isfinite(value)):
        return {"margin": None, "pass": "FAIL"}
    return {"margin": f"{1.0 - value / limit:+.0%}", "pass": "pass" if value <= limit else "FAIL"}
