"""Browser tests of the built site: clean offline page loads, math, figures, links, dropdowns.

Run by ``make site-test`` (which builds the site and sets ``NDCLAB_SITE``), never by
``make unit``. Chromium is driven headless through the DevTools protocol (see
``site_browser.py`` for why CDP rather than WebDriver). Pages are discovered from the build,
so a new lab is tested as soon as it is in the table of contents.
"""

from __future__ import annotations

import html.parser
import os
import subprocess
import sys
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


def _solution_cells(lab_page: str) -> list:
    from ndclab.course.edition import is_solution  # imported late: importing ndclab takes seconds

    nb = nbformat.read(LABS / (Path(lab_page).stem + ".ipynb"), as_version=4)
    return [c for c in nb.cells if is_solution(c)]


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


def _build_fixture_site(root: Path, book: Path) -> Path:
    """Build a one-lab book whose lab has a markdown and a code solution (instructor edition)."""
    from ndclab.course.edition import instructor_edition

    nb = nbformat.v4.new_notebook()
    nb.metadata["kernelspec"] = {"name": "python3", "display_name": "Python 3",
                                 "language": "python"}
    nb.cells.append(nbformat.v4.new_markdown_cell("# Fixture lab\n\nWhat is $6 \\times 7$?"))
    md = nbformat.v4.new_markdown_cell("The answer is 42, worked out in the fixture.")
    code = nbformat.v4.new_code_cell("answer_from_fixture = 6 * 7\nprint(answer_from_fixture)")
    code.outputs = [nbformat.v4.new_output("stream", name="stdout", text="42\n")]
    code.execution_count = 1
    for cell in (md, code):
        cell.metadata["tags"] = ["solution"]
        nb.cells.append(cell)
    (root / "labs").mkdir(parents=True)
    nbformat.write(instructor_edition(nb), root / "labs" / "99_fixture.ipynb")
    (root / "intro.md").write_text("# Fixture\n\nA one-lab book for the dropdown test.\n")
    (root / "_toc.yml").write_text("format: jb-book\nroot: intro\nchapters:\n"
                                   "  - file: labs/99_fixture\n")
    config = yaml.safe_load((book / "_config.yml").read_text(encoding="utf-8"))
    config["execute"]["execute_notebooks"] = "off"
    (root / "_config.yml").write_text(yaml.safe_dump(config, sort_keys=False))
    jb = Path(sys.executable).with_name("jupyter-book")
    subprocess.run([str(jb), "build", str(root), "-W", "-n", "--keep-going", "-q"], check=True,
                   stdout=subprocess.DEVNULL)
    return root / "_build" / "html"


def test_fixture_solution_dropdowns_open(browser, tmp_path_factory):
    if EDITION == "student":
        pytest.skip("student edition: the dropdown mechanism is tested on the instructor build")
    if any(_solution_cells(p.name) for p in LABS.glob("[0-9][0-9]_*.ipynb")):
        pytest.skip("real lab solutions exist: test_lab_solution_dropdowns_open covers them")
    html = _build_fixture_site(tmp_path_factory.mktemp("fixture_book"), Path("book"))
    server = serve(html)
    try:
        url = f"http://127.0.0.1:{server.server_address[1]}/labs/99_fixture.html"
        session = browser.open(url)
        texts = _check_dropdowns(url, browser.open_dropdowns(session))
        browser.close_tab(session)
    finally:
        server.shutdown()
        server.server_close()
    assert len(texts) == 2
    assert "The answer is 42" in texts[0]
    assert "answer_from_fixture = 6 * 7" in texts[1]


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
