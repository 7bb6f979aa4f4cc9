"""Fixtures for the browser tests of the built site; collected only when ``NDCLAB_SITE`` is set.

``make site-test`` builds the site and sets ``NDCLAB_SITE`` to its HTML folder. ``make unit``
(``pytest tests``) leaves it unset, so nothing in this folder is collected there. With only
``NDCLAB_HANDOUTS`` set (a folder of handout PDFs), only ``test_handouts.py`` is collected.
"""

from __future__ import annotations

import os
from pathlib import Path

import pytest
from site_browser import Chromium, chromium_binary, redirect_target, serve

if not os.environ.get("NDCLAB_SITE"):
    # the handout checks need only the PDFs (NDCLAB_HANDOUTS), not a built site
    collect_ignore_glob = (["test_site.py", "build_site.py"] if os.environ.get("NDCLAB_HANDOUTS")
                           else ["*.py"])

SKIP_PAGES = ("_static", "_sources", "_images")


def site_root() -> Path:
    """The built HTML folder named by ``NDCLAB_SITE``."""
    return Path(os.environ["NDCLAB_SITE"]).resolve()


def html_pages(root: Path) -> list[str]:
    """Every HTML page of the site (not assets or redirects), as paths relative to ``root``."""
    return sorted(p.relative_to(root).as_posix() for p in root.rglob("*.html")
                  if p.relative_to(root).parts[0] not in SKIP_PAGES and not redirect_target(p))


def pytest_generate_tests(metafunc: pytest.Metafunc) -> None:
    """Parametrize ``page`` over every page (labs only, for the student edition) and
    ``lab_page`` over ``labs/NN_*.html``."""
    if "page" not in metafunc.fixturenames and "lab_page" not in metafunc.fixturenames:
        return
    pages = html_pages(site_root())
    labs = [p for p in pages if p.startswith("labs/") and p[5:7].isdigit()]
    if "page" in metafunc.fixturenames:
        # The student edition differs from the instructor one only in its lab pages.
        metafunc.parametrize("page", labs if os.environ.get("NDCLAB_EDITION") == "student"
                             else pages)
    if "lab_page" in metafunc.fixturenames:
        metafunc.parametrize("lab_page", labs or [pytest.param(None, marks=pytest.mark.skip(
            reason="the built site has no lab page labs/NN_*.html"))])


@pytest.fixture(scope="session")
def site() -> Path:
    root = site_root()
    assert (root / "index.html").is_file(), f"{root}/index.html is missing: run make site-test"
    return root


@pytest.fixture(scope="session")
def base_url(site):
    server = serve(site)
    yield f"http://127.0.0.1:{server.server_address[1]}/"
    server.shutdown()
    server.server_close()


@pytest.fixture(scope="session")
def browser():
    binary = chromium_binary()
    if binary is None:
        pytest.fail("Chromium is missing: `make site-test` installs Debian's chromium package")
    with Chromium(binary) as chrome:
        yield chrome


@pytest.fixture(scope="session")
def visit(browser, base_url):
    """``visit(page)`` loads a page once per session and returns its PageReport (for a lab
    page also its ``hidden`` snapshot and, instructor edition, its opened ``dropdowns``)."""
    cache = {}

    def _visit(page: str):
        if page not in cache:
            url = base_url + page
            session = browser.open(url)
            try:
                cache[page] = browser.report(session, url)
                if page.startswith("labs/"):
                    cache[page].hidden = browser.hidden_snapshot(session)  # before any click
                if page.startswith("labs/") and os.environ.get("NDCLAB_EDITION") != "student":
                    cache[page].dropdowns = browser.open_dropdowns(session)
            finally:
                browser.close_tab(session)
        return cache[page]

    return _visit


@pytest.fixture(scope="session")
def artifacts() -> Path:
    out = Path(os.environ.get("NDCLAB_SITE_ARTIFACTS", "test-artifacts/site"))
    out.mkdir(parents=True, exist_ok=True)
    return out
