"""Browser tests of the built site: clean offline page loads, math, figures, links, dropdowns.

Run by ``make site-test`` (which builds the site and sets ``NDCLAB_SITE``), never by
``make unit``. Chromium is driven headless through the DevTools protocol (see
``site_browser.py`` for why CDP rather than WebDriver). Pages are discovered from the build,
so a new lab is tested as soon as it is in the table of contents.
"""

from __future__ import annotations

import base64
import copy
import hashlib
import html as htmllib
import html.parser
import mimetypes
import os
import re
import shutil
import struct
import subprocess
import sys
import zlib
from pathlib import Path
from urllib.parse import unquote, urlsplit

import nbformat
import pytest
import yaml
from site_browser import redirect_target, serve

LABS = Path(os.environ.get("NDCLAB_LABS", "labs"))
EDITION = os.environ.get("NDCLAB_EDITION", "instructor")
LOCAL_SCHEMES = ("data:", "blob:", "about:")


# -- every page: console, network, math, figures ---------------------------------------------
def test_site_has_lab_pages(site):
    lab_pages = sorted((site / "labs").glob("[0-9][0-9]_*.html"))
    notebooks = sorted(LABS.glob("[0-9][0-9]_*.ipynb"))
    assert lab_pages, f"no lab page in {site / 'labs'}"
    assert [p.stem for p in lab_pages] == [n.stem for n in notebooks]


# Errors that come from an upstream bug no setting of ours can avoid: text -> why it is harmless.
KNOWN_UPSTREAM_ERRORS = {
    "exception: SyntaxError: Identifier 'THEBE_JS_URL' has already been declared": (
        "Sphinx < 8.2 writes the inline sphinx-thebe config script twice (sphinx-doc/sphinx"
        "#13402, fixed in 8.2); jupyter-book 1.x needs sphinx~=7.0. The first copy defines the "
        "constant, so only the duplicate fails."),
}


def test_no_console_errors(visit, base_url, page):
    rep = visit(page)
    # Chromium asks for /favicon.ico by itself when a page declares no icon; the site has none.
    favicon = base_url + "favicon.ico"
    errors = [e for e in rep.console_errors
              if e not in KNOWN_UPSTREAM_ERRORS and not e.endswith(" " + favicon)]
    assert errors == [], f"{page}: {errors}"
    assert len(rep.console_errors) - len(errors) <= len(KNOWN_UPSTREAM_ERRORS) + 1
    failed = [f for f in rep.failed_requests if not f.startswith(favicon + ":")]
    assert failed == [], f"{page}: {failed}"


def test_no_request_leaves_localhost(visit, base_url, page):
    rep = visit(page)
    assert rep.requests, f"{page}: no request was recorded at all"
    outside = [u for u in rep.requests if not u.startswith(base_url)
               and not u.startswith(LOCAL_SCHEMES)]
    assert outside == [], f"{page} requested {outside}"


def test_math_is_rendered(visit, site, page):
    rep = visit(page)
    source = (site / page).read_text(encoding="utf-8")
    if 'class="math' not in source:  # no math on this page, and none may appear
        assert rep.math_total == 0, f"{page}: {rep.math_total} math elements not in the HTML"
        return
    assert rep.math_rendered == rep.math_total, (
        f"{page}: {rep.math_total - rep.math_rendered} of {rep.math_total} math elements "
        "not typeset by MathJax")
    assert rep.math_errors == 0, f"{page}: {rep.math_errors} MathJax TeX errors"


def _figure_outputs(lab_page: str) -> int:
    """Number of image outputs the lab notebook shows in the book (not in removed cells, nor in
    solutions for the student edition)."""
    nb = nbformat.read(LABS / (Path(lab_page).stem + ".ipynb"), as_version=4)
    hidden = {"remove-cell", "remove-output"} | ({"solution"} if EDITION == "student" else set())
    return sum(1 for c in nb.cells if c.cell_type == "code"
               and not hidden & set(c.metadata.get("tags", []))
               for o in c.get("outputs", [])
               if {"image/png", "image/svg+xml", "image/jpeg"} & set(o.get("data", {})))


def test_figures_load(visit, lab_page):
    rep = visit(lab_page)
    n_figures = _figure_outputs(lab_page)
    assert len(rep.images) >= n_figures, (
        f"{lab_page}: the notebook has {n_figures} figures, the page shows {len(rep.images)}")
    broken = [i["src"] for i in rep.images if not (i["complete"] and i["naturalWidth"] > 0)]
    assert broken == [], f"{lab_page}: images that did not load: {broken}"


def test_every_image_loads(visit, page):
    rep = visit(page)
    broken = [i["src"] for i in rep.images if not (i["complete"] and i["naturalWidth"] > 0)]
    assert broken == [], f"{page}: images that did not load: {broken}"


def test_page_checks_catch_faults(browser, tmp_path):
    """The detectors above flag a console error, an exception, a broken image, a request to
    another server and untypeset math on a deliberately broken page."""
    (tmp_path / "bad.html").write_text(
        '<html><body><span class="math notranslate">\\(x\\)</span>'
        '<img src="missing.png"><img src="http://127.0.0.1:9/elsewhere.png">'
        '<script>console.error("boom")</script><script>throw new Error("bang")</script>'
        '</body></html>')
    server = serve(tmp_path)
    try:
        base = f"http://127.0.0.1:{server.server_address[1]}/"
        session = browser.open(base + "bad.html")
        rep = browser.report(session, base + "bad.html")
        browser.close_tab(session)
    finally:
        server.shutdown()
        server.server_close()
    assert "console.error: boom" in rep.console_errors
    assert any("bang" in e for e in rep.console_errors if e.startswith("exception:"))
    assert f"{base}missing.png: HTTP 404" in rep.failed_requests
    assert "http://127.0.0.1:9/elsewhere.png" in rep.requests
    assert [i["naturalWidth"] for i in rep.images] == [0, 0]
    assert (rep.math_total, rep.math_rendered) == (1, 0)


# -- internal links ---------------------------------------------------------------------------
class _LinkParser(html.parser.HTMLParser):
    """Collect element ids and the relative URLs of every href/src in one HTML file."""

    ATTRS = {"href", "src"}

    def __init__(self):
        super().__init__(convert_charrefs=True)
        self.ids: set[str] = set()
        self.links: list[str] = []

    def handle_starttag(self, tag, attrs):
        if tag == "meta" and (dict(attrs).get("http-equiv") or "").lower() == "refresh":
            content = dict(attrs).get("content") or ""
            if "url=" in content.lower():
                self.links.append(content[content.lower().index("url=") + 4:].strip())
        for name, value in attrs:
            if value is None:
                continue
            if name == "id" or (tag == "a" and name == "name"):
                self.ids.add(value)
            elif name in self.ATTRS:
                self.links.append(value)


def _parse(path: Path) -> _LinkParser:
    parser = _LinkParser()
    parser.feed(path.read_text(encoding="utf-8", errors="replace"))
    return parser


def broken_links(root: Path) -> list[str]:
    """``page: link (reason)`` for every relative link or fragment that does not resolve."""
    files = [p for p in root.rglob("*.html") if p.relative_to(root).parts[0] != "_static"]
    parsed = {p.resolve(): _parse(p) for p in files}
    broken = []
    for page, info in sorted(parsed.items()):
        for link in info.links:
            parts = urlsplit(link)
            if parts.scheme or parts.netloc or link.startswith(("javascript:", "//")):
                continue
            target = (page.parent / unquote(parts.path)).resolve() if parts.path else page
            if target.is_dir():
                target = target / "index.html"
            rel = page.relative_to(root.resolve())
            if not target.is_file():
                broken.append(f"{rel}: {link} (no file {target})")
            elif parts.fragment and target.suffix == ".html":
                ids = parsed[target].ids if target in parsed else _parse(target).ids
                if unquote(parts.fragment) not in ids:
                    broken.append(f"{rel}: {link} (no id {parts.fragment!r})")
    return broken


def test_no_broken_internal_links(site):
    assert broken_links(site) == []


def test_link_checker_finds_broken_links(tmp_path):
    (tmp_path / "sub").mkdir()
    (tmp_path / "sub" / "a.html").write_text('<p id="here">x</p><a href="#here">ok</a>'
                                             '<a href="../index.html#top">ok</a>'
                                             '<a href="https://example.org/x">web</a>')
    (tmp_path / "index.html").write_text('<h1 id="top">t</h1><a href="sub/a.html#gone">bad</a>'
                                         '<img src="missing.png"><a href="sub/">dir</a>')
    (tmp_path / "redirect.html").write_text('<meta http-equiv="Refresh" '
                                            'content="0; url=nope.html" />')
    assert broken_links(tmp_path) == [
        "index.html: sub/a.html#gone (no id 'gone')",
        f"index.html: missing.png (no file {tmp_path.resolve() / 'missing.png'})",
        f"index.html: sub/ (no file {tmp_path.resolve() / 'sub' / 'index.html'})",
        f"redirect.html: nope.html (no file {tmp_path.resolve() / 'nope.html'})",
    ]


# -- solution dropdowns -----------------------------------------------------------------------
def _check_dropdowns(url: str, states: list[dict]) -> list[str]:
    """Assert every dropdown was hidden before its click and shown after; return the texts."""
    closed_before = [i for i, s in enumerate(states) if s["before"]]
    assert closed_before == [], f"{url}: dropdowns {closed_before} were open before any click"
    still_hidden = [i for i, s in enumerate(states) if not s["after"]]
    assert still_hidden == [], f"{url}: dropdowns {still_hidden} still hidden after a click"
    return [s["text"] for s in states]


def _notebook(lab_page: str):
    return nbformat.read(LABS / (Path(lab_page).stem + ".ipynb"), as_version=4)


def _solution_cells(lab_page: str) -> list:
    from ndclab.course.edition import is_solution  # imported late: importing ndclab takes seconds

    return [c for c in _notebook(lab_page).cells if is_solution(c)]


def test_lab_solution_dropdowns_open(visit, lab_page):
    if EDITION == "student":
        pytest.skip("student edition: solutions are prompts (check_site checks for leaks)")
    solutions = _solution_cells(lab_page)
    if not solutions:
        pytest.skip(f"{LABS / Path(lab_page).stem}.ipynb has no cell tagged 'solution', "
                    "so its page has no solution dropdown")
    texts = _check_dropdowns(lab_page, visit(lab_page).dropdowns)
    assert len(texts) >= len(solutions), (
        f"{lab_page}: {len(solutions)} solution cells but {len(texts)} dropdowns")


# Each stored output of a solution is found on the page by its content: a line of its text, or
# for a figure the file name MyST-NB gives the image (the sha256 of its bytes).
_ANSI = re.compile(r"\x1b\[[0-9;?]*[A-Za-z]")
#: Shortest text probe that counts as seen when it shows openly (shorter ones, "42", occur
#: anywhere); inside the dropdown every probe must be found.
MIN_OPEN_PROBE = 8


def _norm(text: str) -> str:
    return " ".join(text.split())


def _text_probes(text: str) -> list[tuple[str, str]]:
    lines = (_norm(_ANSI.sub("", ln)) for ln in text.replace("\r", "\n").splitlines())
    return [("text", ln) for ln in lines if ln]


def output_probes(output) -> list[tuple[str, str]]:
    """``(kind, value)`` pairs that identify one stored output on the rendered page.

    MyST-NB renders the richest MIME type of an output (widget, HTML, SVG, PNG, JPEG, plain
    text, in that order); images are written to ``_images/<sha256 of the bytes><ext>``.
    """
    if output.output_type == "stream":
        return _text_probes(output.text)
    if output.output_type == "error":
        return _text_probes(f"{output.ename}: {output.evalue}")
    data = output.get("data", {})
    if "application/vnd.jupyter.widget-view+json" in data:
        return []
    if "text/html" in data:
        return _text_probes(htmllib.unescape(re.sub(r"<[^>]+>", "", data["text/html"])))
    for mime in ("image/svg+xml", "image/png", "image/jpeg", "image/gif"):
        if mime in data:
            raw = data[mime]
            blob = (os.linesep.join(raw.splitlines()).encode() if mime == "image/svg+xml"
                    else base64.b64decode(raw))
            return [("image", hashlib.sha256(blob).hexdigest() + mimetypes.guess_extension(mime))]
    return _text_probes(data.get("text/plain", ""))


def solution_code_cells(nb) -> list[tuple[str, str, list[list[tuple[str, str]]]]]:
    """``(label, source, probes of each output)`` of every code solution and exercise cell."""
    from ndclab.course.edition import is_solution
    from ndclab.course.exercises import is_exercise, parse_exercise

    cells = []
    for i, c in enumerate(nb.cells):
        if c.cell_type == "code" and (is_solution(c) or is_exercise(c)):
            what = (f"exercise {parse_exercise(c.source).id}" if is_exercise(c) else "solution")
            cells.append((f"cell {i} ({what})", c.source,
                          [output_probes(o) for o in c.get("outputs", [])]))
    return cells


def open_probes(nb) -> set[str]:
    """Probe values the notebook also shows outside its solutions (seeing those is no leak)."""
    from ndclab.course.edition import is_solution
    from ndclab.course.exercises import is_exercise

    shown = set()
    for c in nb.cells:
        if is_solution(c) or is_exercise(c):
            continue
        shown |= {v for _, v in _text_probes(c.source)}
        for o in c.get("outputs", []):
            shown |= {v for _, v in output_probes(o)}
    return shown


def dropdown_problems(cells, hidden: dict, shown_elsewhere: set[str]) -> list[str]:
    """What of the solution cells ``cells`` a page shows outside their closed dropdowns.

    ``hidden`` is ``Chromium.hidden_snapshot`` of the page before any click. A cell's dropdown
    is the closed ``<details>`` (the smallest) whose text contains the cell's code; each of
    its outputs' probes must be in that dropdown (text: besides the code), and none may be
    seen openly (a visible image, or visible text of at least MIN_OPEN_PROBE characters that
    the notebook does not also show outside its solutions).
    """
    problems = []
    for label, source, outputs in cells:
        code = _norm(source)
        homes = sorted((d for d in hidden["closed"] if code in d["text"]),
                       key=lambda d: len(d["text"]))
        if not homes:
            problems.append(f"{label}: its code is not inside a closed dropdown")
        home = homes[0] if homes else {"text": "", "images": []}
        rest = home["text"].replace(code, "", 1)
        for n, probes in enumerate(outputs, 1):
            for kind, value in probes:
                if kind == "image":
                    inside = value in home["images"]
                    seen = value in hidden["visible_images"] and value not in shown_elsewhere
                else:
                    inside = value in rest
                    seen = (len(value) >= MIN_OPEN_PROBE and value not in shown_elsewhere
                            and value in hidden["visible_text"])
                if homes and not inside:
                    problems.append(f"{label}: output {n} ({kind} {value[:60]!r}) is not in "
                                    "the closed dropdown that holds its code")
                if seen:
                    problems.append(f"{label}: output {n} ({kind} {value[:60]!r}) shows "
                                    "without opening a dropdown")
    return problems


def test_solution_outputs_inside_dropdowns(visit, lab_page):
    """Every solution and exercise cell: its code and every output in one closed dropdown
    (instructor edition); none of its outputs anywhere on the page (student edition)."""
    nb = _notebook(lab_page)
    cells = solution_code_cells(nb)
    n_probes = sum(len(p) for _, _, outputs in cells for p in outputs)
    if not cells:
        pytest.skip(f"{lab_page}: no solution or exercise code cell")
    hidden = visit(lab_page).hidden
    if EDITION == "student":
        shown = open_probes(nb)
        leaked = [f"{label}: {value[:60]!r}" for label, _, outputs in cells for p in outputs
                  for kind, value in p if value not in shown and (
                      value in hidden["all_images"] if kind == "image" else
                      len(value) >= MIN_OPEN_PROBE and value in hidden["all_text"])]
        assert leaked == [], f"{lab_page}: solution outputs in the student page: {leaked}"
        return
    assert n_probes > 0, f"{lab_page}: its solution cells have no stored output to look for"
    assert dropdown_problems(cells, hidden, open_probes(nb)) == []


def _tiny_png() -> bytes:
    """An 8x8 grey PNG (a stand-in figure for the fixture)."""
    def chunk(kind: bytes, data: bytes) -> bytes:
        return (struct.pack(">I", len(data)) + kind + data
                + struct.pack(">I", zlib.crc32(kind + data) & 0xFFFFFFFF))
    rows = b"".join(b"\x00" + b"\x80\x80\x80" * 8 for _ in range(8))
    return (b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", 8, 8, 8, 2, 0, 0, 0))
            + chunk(b"IDAT", zlib.compress(rows)) + chunk(b"IEND", b""))


def _fixture_notebook():
    """A lab with a question, its markdown and code solutions, and a graded exercise."""
    nb = nbformat.v4.new_notebook()
    nb.metadata["kernelspec"] = {"name": "python3", "display_name": "Python 3",
                                 "language": "python"}
    nb.cells.append(nbformat.v4.new_markdown_cell("# Fixture lab\n\nWhat is $6 \\times 7$?"))
    md = nbformat.v4.new_markdown_cell("The answer is 42, worked out in the fixture.")
    code = nbformat.v4.new_code_cell("answer_from_fixture = 6 * 7\n"
                                     "print(f'answer from the fixture: {answer_from_fixture}')")
    code.outputs = [
        nbformat.v4.new_output("stream", name="stdout", text="answer from the fixture: 42\n"),
        nbformat.v4.new_output("display_data", data={
            "image/png": base64.b64encode(_tiny_png()).decode(), "text/plain": "<Figure>"})]
    code.execution_count = 1
    for cell in (md, code):
        cell.metadata["tags"] = ["solution"]
        nb.cells.append(cell)
    ex = nbformat.v4.new_code_cell(
        "# Exercise 99.1: multiply six by seven and give the product.\n"
        "### BEGIN SOLUTION\nproduct = 6 * 7\n"
        "print(f'the product from the fixture exercise is {product}')\n### END SOLUTION\n"
        'ndl.check.exercise("99.1", product=product, unit=UNIT)')
    ex.outputs = [
        nbformat.v4.new_output("stream", name="stdout",
                               text="the product from the fixture exercise is 42\n"),
        nbformat.v4.new_output("execute_result", data={"text/plain": "PASS  product: exact"},
                               execution_count=2)]
    ex.execution_count = 2
    ex.metadata["tags"] = ["exercise"]
    nb.cells.append(ex)
    return nb


def _old_tagging(nb):
    """The instructor edition as it was before issue #17: code solutions got ``hide-input``
    only (their outputs rendered outside the dropdown), exercise cells nothing."""
    from ndclab.course.edition import is_solution

    out = copy.deepcopy(nb)
    for cell in out.cells:
        if is_solution(cell) and cell.cell_type == "markdown":
            cell.source = "::::{admonition} Solution\n:class: dropdown\n\n" + cell.source + "\n::::"
        elif is_solution(cell):
            cell.metadata["tags"] = [*cell.metadata["tags"], "hide-input"]
    return out


def _build_fixture_site(root: Path, book: Path) -> Path:
    """Build a two-lab book: ``99_fixture`` (instructor edition), ``98_old`` (old tagging)."""
    from ndclab.course.edition import instructor_edition

    nb = _fixture_notebook()
    (root / "labs").mkdir(parents=True)
    nbformat.write(instructor_edition(nb), root / "labs" / "99_fixture.ipynb")
    nbformat.write(_old_tagging(nb), root / "labs" / "98_old.ipynb")
    for folder in ("_ext", "_static"):  # the book's local extensions and CSS
        if (book / folder).is_dir():
            shutil.copytree(book / folder, root / folder)
    (root / "intro.md").write_text("# Fixture\n\nA two-lab book for the dropdown test.\n")
    (root / "_toc.yml").write_text("format: jb-book\nroot: intro\nchapters:\n"
                                   "  - file: labs/98_old\n  - file: labs/99_fixture\n")
    config = yaml.safe_load((book / "_config.yml").read_text(encoding="utf-8"))
    config["execute"]["execute_notebooks"] = "off"
    (root / "_config.yml").write_text(yaml.safe_dump(config, sort_keys=False))
    jb = Path(sys.executable).with_name("jupyter-book")
    subprocess.run([str(jb), "build", str(root), "-W", "-n", "--keep-going", "-q"], check=True,
                   stdout=subprocess.DEVNULL)
    return root / "_build" / "html"


def test_fixture_solution_dropdowns_open(browser, tmp_path_factory):
    """On a built fixture, the instructor edition passes the dropdown checks and the old
    tagging (outputs outside the dropdown, exercises open) is flagged by them."""
    if EDITION == "student":
        pytest.skip("student edition: the dropdown mechanism is tested on the instructor build")
    html = _build_fixture_site(tmp_path_factory.mktemp("fixture_book"), Path("book"))
    nb = _fixture_notebook()
    cells, shown = solution_code_cells(nb), open_probes(nb)
    assert [len(p) for _, _, outputs in cells for p in outputs] == [1, 1, 1, 1]
    server = serve(html)
    try:
        base = f"http://127.0.0.1:{server.server_address[1]}/labs/"
        snaps = {}
        for name in ("99_fixture", "98_old"):
            session = browser.open(base + name + ".html")
            try:
                snaps[name] = browser.hidden_snapshot(session)
                if name == "99_fixture":
                    texts = _check_dropdowns(name, browser.open_dropdowns(session))
            finally:
                browser.close_tab(session)
    finally:
        server.shutdown()
        server.server_close()
    new, old = snaps["99_fixture"], snaps["98_old"]
    assert dropdown_problems(cells, new, shown) == []
    assert len(texts) == 3
    assert "The answer is 42" in texts[0]
    assert "answer from the fixture: 42" in texts[1] and "answer_from_fixture = 6 * 7" in texts[1]
    assert "the product from the fixture exercise is 42" in texts[2]
    assert "PASS product: exact" in _norm(texts[2])
    assert "Exercise 99.1. Multiply six by seven" in new["visible_text"]  # the prompt shows
    image = cells[0][2][1][0][1]
    assert image in new["all_images"] and image not in new["visible_images"]

    flagged = dropdown_problems(cells, old, shown)
    assert any(p.startswith("cell 2 (solution): output 1 (text 'answer from the fixture: 42')"
                            " is not in the closed dropdown") for p in flagged), flagged
    assert any(p.startswith("cell 2 (solution): output 1") and p.endswith("shows without "
                            "opening a dropdown") for p in flagged), flagged
    assert any(p.startswith("cell 2 (solution): output 2 (image") and "not in the closed"
               in p for p in flagged), flagged
    assert "cell 3 (exercise 99.1): its code is not inside a closed dropdown" in flagged
    assert any(p.startswith("cell 3 (exercise 99.1): output 1") and p.endswith("shows without "
                            "opening a dropdown") for p in flagged), flagged


# -- equations --------------------------------------------------------------------------------
_EQNO = re.compile(r'<div class="math[^"]*" id="equation-([^"]+)">\s*'
                   r'<span class="eqno">\(([^)<]*)\)')
_EQREF = re.compile(r'<a class="reference internal" href="#equation-([^"]+)">\(([^)<]*)\)</a>')


def test_equation_numbers_per_lab(site):
    """A lab's equations read (lab.n) in order, as in its student notebook and its exercises'
    "Eq. (2.2)"; other pages restart at (1); every reference shows its equation's number."""
    from ndclab.course.myst import equation_numbers

    numbers = {}
    for page in sorted(site.rglob("*.html")):
        rel = page.relative_to(site).as_posix()
        if rel.split("/")[0] in ("_static", "_sources", "_images"):
            continue
        found = _EQNO.findall(page.read_text(encoding="utf-8"))
        numbers.update(found)
        if not found:
            continue
        if rel.startswith("labs/") and rel[5:7].isdigit():
            nb = _notebook(rel)
            want = list(equation_numbers([c.source for c in nb.cells
                                          if c.cell_type == "markdown"], int(rel[5:7])).values())
            assert [f"({n})" for _, n in found] == want, rel
        else:
            assert [n for _, n in found] == [str(i) for i in range(1, len(found) + 1)], rel
    assert numbers, "no numbered equation in the site"
    wrong = [f"{page.name}: {label} reads ({n}), its equation ({numbers.get(label)})"
             for page in site.rglob("*.html") if page.relative_to(site).parts[0] != "_static"
             for label, n in _EQREF.findall(page.read_text(encoding="utf-8"))
             if numbers.get(label) != n]
    assert wrong == []


_EQUATION_BOXES = """
(() => [...document.querySelectorAll('div.math')].map(d => {
  const m = d.querySelector('mjx-container'), e = d.querySelector(':scope > .eqno');
  const box = el => { const r = el.getBoundingClientRect();
                      return {l: r.left, r: r.right, t: r.top, b: r.bottom}; };
  return {id: d.id, math: m ? box(m) : null, eqno: e ? box(e) : null, div: box(d),
          divWidth: d.clientWidth, scrollWidth: m ? m.scrollWidth : 0,
          clientWidth: m ? m.clientWidth : 0, overflow: m ? getComputedStyle(m).overflowX : '',
          viewport: document.documentElement.clientWidth};
}))()
"""


def equation_layout_problems(boxes: list[dict]) -> list[str]:
    """Display equations that leave their column or the screen, that their number covers, or
    that overflow without scrolling in their own box at the column's width."""
    problems = []
    for b in boxes:
        m, e, d = b["math"], b["eqno"], b["div"]
        name = b["id"] or "an unlabelled equation"
        if m is None:
            problems.append(f"{name}: not typeset")
            continue
        if m["l"] < d["l"] - 1 or m["r"] > d["r"] + 1 or m["r"] > b["viewport"] + 1:
            problems.append(f"{name}: leaves its column ({m['l']:.0f}-{m['r']:.0f} px)")
        if e and not (e["r"] <= m["l"] or e["l"] >= m["r"] or e["b"] <= m["t"]
                      or e["t"] >= m["b"]):
            problems.append(f"{name}: its number covers it")
        if b["scrollWidth"] > b["clientWidth"] + 1:
            if b["overflow"] not in ("auto", "scroll"):
                problems.append(f"{name}: wider than its box and does not scroll")
            if b["clientWidth"] < 0.9 * b["divWidth"]:
                problems.append(f"{name}: scrolls in a box of {b['clientWidth']} of "
                                f"{b['divWidth']} px (its number takes the rest)")
    return problems


@pytest.mark.parametrize("width", [400, 1280])
def test_equations_fit_their_box(browser, base_url, site, page, width):
    if '<div class="math' not in (site / page).read_text(encoding="utf-8"):
        pytest.skip(f"{page}: no display equation")
    session = browser.open(base_url + page, width=width)
    try:
        boxes = browser.evaluate(session, _EQUATION_BOXES)
    finally:
        browser.close_tab(session)
    assert boxes, f"{page}: no div.math found in the browser"
    assert equation_layout_problems(boxes) == [], f"{page} at {width} px"


def test_equation_checks_catch_faults():
    ok = {"id": "e", "math": {"l": 16, "r": 380, "t": 40, "b": 80}, "eqno": {"l": 330, "r": 384,
          "t": 10, "b": 30}, "div": {"l": 16, "r": 384, "t": 10, "b": 80}, "divWidth": 368,
          "scrollWidth": 600, "clientWidth": 364, "overflow": "auto", "viewport": 400}
    assert equation_layout_problems([ok]) == []
    covered = {**ok, "eqno": {"l": 330, "r": 384, "t": 50, "b": 70}}
    squeezed = {**ok, "math": {"l": 16, "r": 313, "t": 40, "b": 80}, "clientWidth": 297}
    clipped = {**ok, "overflow": "hidden"}
    outside = {**ok, "math": {"l": 16, "r": 620, "t": 40, "b": 80}}
    assert [len(equation_layout_problems([b])) for b in (covered, squeezed, clipped, outside)] \
        == [1, 1, 1, 1]


# -- screenshots ------------------------------------------------------------------------------
def _screenshot_pages(site: Path) -> dict[str, str]:
    """Artifact name -> page: the landing page (index.html's redirect target), a lab, a theory."""
    pages = {"index": redirect_target(site / "index.html") or "index.html"}
    labs = sorted(p.name for p in (site / "labs").glob("[0-9][0-9]_*.html"))
    theory = sorted(p.name for p in (site / "theory").glob("*.html"))
    if labs:
        pages["lab__" + labs[0][:-5]] = f"labs/{labs[0]}"
    if theory:
        pages["theory__" + theory[0][:-5]] = f"theory/{theory[0]}"
    return pages


def test_screenshots(browser, base_url, site, artifacts):
    pages = _screenshot_pages(site)
    assert len(pages) == 3, f"expected index, a lab and a theory page; found {pages}"
    for name, page in pages.items():
        session = browser.open(base_url + page)
        try:
            out = browser.screenshot(session, artifacts / f"{name}.png")
        finally:
            browser.close_tab(session)
        assert out.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
        assert out.stat().st_size > 10_000, f"{out} is suspiciously small (blank page?)"
