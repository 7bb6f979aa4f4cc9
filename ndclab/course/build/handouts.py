"""Print handouts: one PDF per lab of the student edition, and a lab-report template per lab.

``make handouts`` runs ``python -m ndclab.course.build.handouts --out handouts``: it builds the
student edition of the site from the stored outputs (or takes one already built, ``--site``),
prints each lab page to ``handouts/NN_topic.pdf`` with headless Chromium (Debian's package,
as the site test uses; offline, from ``file://``), and writes the lab-report templates
``handouts/NN_report.ipynb`` (:mod:`ndclab.course.build.report_template`).

The page size is 210 mm x 279.4 mm, the width of A4 and the height of US Letter: one PDF that
prints on either paper at 100 % without clipping or scaling. The layout for print is
``book/_static/ndclab-print.css``: long code and output lines wrap, the bookkeeping the
student edition drops stays out (and the live-widget cells and the web-only links go), and
figures keep their stored resolution, never enlarged.
"""

from __future__ import annotations

import argparse
import os
import re
import shutil
import subprocess
import sys
import tempfile
import time
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

__all__ = ["CHROMIUM_FLAGS", "PAGE_MM", "PRINT_FLAGS", "chromium_binary", "lab_pages", "main",
           "page_count", "print_pdf", "write_handouts"]

#: Width and height of a handout page in mm: A4's width, Letter's height (fits both).
PAGE_MM = (210.0, 279.4)
#: Chromium command-line flags of every headless use (the browser tests of the site too):
#: no sandbox (CI runs as root), no network activity of its own, no first-run dialogs.
CHROMIUM_FLAGS = (
    "--headless",
    "--no-sandbox",
    "--disable-gpu",
    "--disable-dev-shm-usage",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
    "--disable-default-apps",
    "--disable-extensions",
    "--no-first-run",
    "--no-default-browser-check",
    "--mute-audio",
)
#: Chromium command-line flags for printing a page offline.
PRINT_FLAGS = (
    *CHROMIUM_FLAGS,
    "--no-pdf-header-footer",
    "--run-all-compositor-stages-before-draw",
    "--virtual-time-budget=30000",  # MathJax typesets before the page is printed
)


def chromium_binary() -> str | None:
    """Return the Chromium executable: ``$NDCLAB_CHROMIUM``, Debian's binary, or ``chromium``.

    Returns
    -------
    str or None
        The path, or None when no Chromium is installed (``make site-test`` installs
        Debian's ``chromium`` package).
    """
    for candidate in (os.environ.get("NDCLAB_CHROMIUM"), "/usr/lib/chromium/chromium",
                      "/usr/bin/chromium"):
        if candidate and os.access(candidate, os.X_OK):
            return candidate
    return shutil.which("chromium")


def lab_pages(html_dir: str | Path) -> list[Path]:
    """Return the lab pages ``labs/NN_*.html`` of a built site, in lab order.

    Parameters
    ----------
    html_dir : str or pathlib.Path
        Root of the built HTML site.

    Returns
    -------
    list of pathlib.Path
        The pages.
    """
    return sorted((Path(html_dir) / "labs").glob("[0-9][0-9]_*.html"))


def print_pdf(page: str | Path, pdf: str | Path, chromium: str | None = None,
              timeout: float = 180.0) -> Path:
    """Print one HTML file to ``pdf`` with headless Chromium and return the PDF's path.

    Parameters
    ----------
    page : str or pathlib.Path
        The HTML file (opened as a ``file://`` URL: nothing is fetched from the web).
    pdf : str or pathlib.Path
        The PDF to write (replaced).
    chromium : str or None
        The Chromium executable; None uses :func:`chromium_binary`.
    timeout : float
        Seconds before Chromium is given up.

    Returns
    -------
    pathlib.Path
        `pdf`.

    Raises
    ------
    FileNotFoundError
        If no Chromium is installed.
    RuntimeError
        If Chromium fails or writes no PDF.
    """
    binary = chromium or chromium_binary()
    if binary is None:
        raise FileNotFoundError("Chromium is missing: as root, apt-get install -y "
                                "--no-install-recommends chromium")
    pdf = Path(pdf).resolve()
    pdf.unlink(missing_ok=True)
    with tempfile.TemporaryDirectory(prefix="ndclab-print-") as profile:
        cmd = [binary, *PRINT_FLAGS, f"--user-data-dir={profile}", f"--print-to-pdf={pdf}",
               Path(page).resolve().as_uri()]
        proc = subprocess.run(cmd, capture_output=True, text=True, timeout=timeout,
                              stdin=subprocess.DEVNULL)
    if proc.returncode != 0 or not pdf.is_file() or pdf.stat().st_size == 0:
        raise RuntimeError(f"Chromium did not print {page} (exit {proc.returncode}): "
                           f"{proc.stderr.strip()[-600:]}")
    return pdf


def page_count(pdf: str | Path) -> int:
    """Return the number of pages of a PDF that Chromium wrote (page objects counted).

    Parameters
    ----------
    pdf : str or pathlib.Path
        The PDF.

    Returns
    -------
    int
        The number of ``/Type /Page`` objects (Chromium's PDFs keep them uncompressed).
    """
    return len(re.findall(rb"/Type\s*/Page(?![a-zA-Z])", Path(pdf).read_bytes()))


def write_handouts(html_dir: str | Path, out: str | Path, labs: str | Path = "labs",
                   chromium: str | None = None, jobs: int = 2) -> list[Path]:
    """Print every lab page of a built student site to ``out/NN_topic.pdf``; write templates.

    Parameters
    ----------
    html_dir : str or pathlib.Path
        Root of a built **student** site (``make book EDITION=student`` or
        :func:`ndclab.course.build.edition_site.build_edition`).
    out : str or pathlib.Path
        Output folder, created if missing; PDFs and templates already there are replaced.
    labs : str or pathlib.Path
        The instructor notebooks, for the lab-report templates.
    chromium : str or None
        The Chromium executable; None uses :func:`chromium_binary`.
    jobs : int
        Pages printed at once.

    Returns
    -------
    list of pathlib.Path
        The PDFs, in lab order, then the templates ``NN_report.ipynb``.

    Raises
    ------
    ValueError
        If the site has no lab page or is not the student edition.
    """
    from ndclab.course.build.report_template import write_report_templates

    pages = lab_pages(html_dir)
    if not pages:
        raise ValueError(f"{html_dir} has no lab page labs/NN_*.html: build the student site")
    edition = (Path(html_dir) / "_sources" / "labs" / f"{pages[0].stem}.ipynb")
    if edition.is_file() and '"edition": "student"' not in edition.read_text(encoding="utf-8"):
        raise ValueError(f"{html_dir} is not the student edition: handouts hold no solution")
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    with ThreadPoolExecutor(max_workers=max(1, jobs)) as pool:
        pdfs = list(pool.map(lambda p: print_pdf(p, out / f"{p.stem}.pdf", chromium), pages))
    return pdfs + write_report_templates(labs, out)


def main(argv: list[str] | None = None) -> int:
    """Run ``python -m ndclab.course.build.handouts --out handouts [--site HTML]``.

    Without ``--site``, builds the student edition of the site first (into
    ``book/_build/handouts``, from the stored outputs); prints one line per PDF with its
    page count, and the time taken.

    Parameters
    ----------
    argv : list of str or None
        Command-line arguments without the program name; None reads ``sys.argv[1:]``.

    Returns
    -------
    int
        The exit status: 0, or 1 if Chromium is missing or the site does not build.
    """
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=Path("handouts"))
    parser.add_argument("--site", type=Path, default=None,
                        help="HTML folder of a built student site (default: build one)")
    parser.add_argument("--book", type=Path, default=Path("book"))
    parser.add_argument("--labs", type=Path, default=Path("labs"))
    parser.add_argument("--work", type=Path, default=Path("book/_build/handouts"))
    parser.add_argument("--jobs", type=int, default=2)
    args = parser.parse_args(argv)
    start = time.perf_counter()
    binary = chromium_binary()
    if binary is None:
        print("handouts: Chromium is missing; as root run: apt-get install -y "
              "--no-install-recommends chromium", file=sys.stderr)
        return 1
    html = args.site
    if html is None:
        from ndclab.course.build.edition_site import build_edition

        try:
            html = build_edition(args.book, args.labs, args.work, "student")
        except subprocess.CalledProcessError as err:
            print(f"handouts: the student site did not build: {err}", file=sys.stderr)
            return 1
        print(f"built the student site in {time.perf_counter() - start:.0f} s: {html}")
    printed = time.perf_counter()
    written = write_handouts(html, args.out, args.labs, binary, args.jobs)
    pdfs = [p for p in written if p.suffix == ".pdf"]
    for pdf in pdfs:
        print(f"{pdf}: {page_count(pdf)} pages")
    print(f"printed {len(pdfs)} PDFs in {time.perf_counter() - printed:.0f} s and wrote "
          f"{len(written) - len(pdfs)} report templates into {args.out} "
          f"({time.perf_counter() - start:.0f} s in all)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
