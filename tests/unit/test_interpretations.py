"""Every interpretation (A-n, B-n) and paper equation the code cites is defined in the repository.

The code cites the readings it takes of the two source papers as ``A-n`` / ``B-n`` and their
equations as ``[A, eq. (n)]`` / ``[B, eq. (n)]``. docs/interpretations.md defines each reading
(a ``### A-n.`` heading) and restates each cited equation (a row ``| (n) |`` or
``| (n)-(m) |`` of the paper's equation table). These tests scan src/ and scripts/ (*.py, not
__pycache__) and fail naming every citation the file does not define, and every entry defined
twice.
"""
from pathlib import Path
import re

ROOT = Path(__file__).resolve().parents[2]
DOC = ROOT / "docs" / "interpretations.md"
SCANNED = ("src", "scripts")

CITATION = re.compile(r"\b([AB])-(\d+)\b")
DEFINITION = re.compile(r"^### ([AB])-(\d+)\.", re.MULTILINE)
EQ_BRACKET = re.compile(r"\[([AB]),\s*([^\]]*\beqs?\.[^\]]*)\]")
EQ_NUMBERS = re.compile(r"\((\d+)\)(?:\s*-\s*\((\d+)\))?")
EQ_SECTION = re.compile(r"^## Equations of paper ([AB])\b(.*?)(?=^## |\Z)", re.MULTILINE | re.DOTALL)
EQ_ROW = re.compile(r"^\| \((\d+)\)(?:-\((\d+)\))? \|", re.MULTILINE)


def _sources():
    for top in SCANNED:
        for path in sorted((ROOT / top).rglob("*.py")):
            if "__pycache__" not in path.parts:
                yield path


def _expand(first, last):
    lo, hi = int(first), int(last or first)
    return range(lo, hi + 1)


def code_citations():
    """{"A-1": ["src/...py:12", ...], ...} of every A-n / B-n in the scanned files."""
    found = {}
    for path in _sources():
        for lineno, line in enumerate(path.read_text(encoding="utf-8").splitlines(), 1):
            for m in CITATION.finditer(line):
                found.setdefault(f"{m[1]}-{int(m[2])}", []).append(
                    f"{path.relative_to(ROOT)}:{lineno}")
    return found


def code_equation_citations():
    """{("A", 10): ["src/...py:12", ...], ...} of every [A, eq. (n)] / [B, eq. (n)-(m)]."""
    found = {}
    for path in _sources():
        text = path.read_text(encoding="utf-8")
        for m in EQ_BRACKET.finditer(text):
            lineno = text.count("\n", 0, m.start()) + 1
            after_eq = m[2][re.search(r"\beqs?\.", m[2]).end():]
            for n in EQ_NUMBERS.finditer(after_eq):
                for k in _expand(n[1], n[2]):
                    found.setdefault((m[1], k), []).append(f"{path.relative_to(ROOT)}:{lineno}")
    return found


def doc_definitions(text):
    """List of the A-n / B-n defined by headings, in order (duplicates kept)."""
    return [f"{p}-{int(n)}" for p, n in DEFINITION.findall(text)]


def doc_equations(text):
    """List of (paper, n) restated in the equation tables (duplicates kept)."""
    out = []
    for paper, body in EQ_SECTION.findall(text):
        for first, last in EQ_ROW.findall(body):
            out.extend((paper, k) for k in _expand(first, last))
    return out


def _duplicates(items):
    seen, dup = set(), []
    for x in items:
        if x in seen and x not in dup:
            dup.append(x)
        seen.add(x)
    return dup


def test_the_scan_finds_citations():
    """Guard against a scan that silently finds nothing (a wrong root or pattern)."""
    cited = code_citations()
    assert {"A-4", "A-12", "B-7", "B-16"} <= set(cited)
    assert len(cited) >= 30
    assert ("A", 2) in code_equation_citations() and ("B", 11) in code_equation_citations()


def test_every_cited_interpretation_is_defined():
    defined = set(doc_definitions(DOC.read_text(encoding="utf-8")))
    missing = {k: v for k, v in code_citations().items() if k not in defined}
    assert not missing, "cited in the code but not defined in docs/interpretations.md: " + "; ".join(
        f"{k} ({', '.join(v[:3])}{' ...' if len(v) > 3 else ''})" for k, v in sorted(missing.items()))


def test_no_interpretation_is_defined_twice():
    dup = _duplicates(doc_definitions(DOC.read_text(encoding="utf-8")))
    assert not dup, f"defined more than once in docs/interpretations.md: {', '.join(dup)}"


def test_every_cited_equation_is_restated():
    restated = set(doc_equations(DOC.read_text(encoding="utf-8")))
    missing = {k: v for k, v in code_equation_citations().items() if k not in restated}
    assert not missing, "equations cited in the code but not restated in docs/interpretations.md: " \
        + "; ".join(f"[{p}, eq. ({n})] ({', '.join(v[:3])})" for (p, n), v in sorted(missing.items()))


def test_no_equation_is_restated_twice():
    dup = _duplicates(doc_equations(DOC.read_text(encoding="utf-8")))
    assert not dup, "equations restated more than once: " + ", ".join(f"[{p}, eq. ({n})]" for p, n in dup)


def test_parsers_on_a_known_text():
    """The doc parsers read headings and table rows as intended (hand-written input)."""
    text = ("### A-1. x\n### B-2. y\n### A-1. again\n## Equations of paper A\n| eq. | w |\n"
            "| (1) | a |\n| (13)-(15) | b |\n## Equations of paper B\n| (2) | c |\n## Other\n| (9) | d |\n")
    assert doc_definitions(text) == ["A-1", "B-2", "A-1"]
    assert _duplicates(doc_definitions(text)) == ["A-1"]
    assert doc_equations(text) == [("A", 1), ("A", 13), ("A", 14), ("A", 15), ("B", 2)]
