"""Check a built book: offline assets only, one page per lab, no solution leaks (student)."""

from __future__ import annotations

import argparse
import re
import sys
from pathlib import Path

import nbformat

from ndclab.course.edition import is_solution, solution_texts

__all__ = ["external_assets", "main", "missing_lab_pages", "solution_leaks"]

_ASSET = re.compile(
    r"""<(script|link|img|iframe)\b[^>]*\b(src|href)\s*=\s*["'](https?:)?//[^"']+["']""",
    re.IGNORECASE,
)
_CSS_IMPORT = re.compile(r"""@import\s+(url\()?["']?(https?:)?//""", re.IGNORECASE)


def external_assets(html_dir: Path) -> list[str]:
    """Return ``file: tag`` for every script, stylesheet, image or frame loaded from the web.

    Plain hyperlinks (``<a href="https://...">``) are allowed: they load nothing.

    Parameters
    ----------
    html_dir : pathlib.Path
        Root of the built HTML site (e.g. ``book/_build/html``).

    Returns
    -------
    list of str
        One entry per web-loaded asset, ``"<file relative to html_dir>: <tag>"`` (the tag cut
        at 120 characters), plus one per CSS file with an ``@import`` from the web.
    """
    found = []
    for f in sorted(html_dir.rglob("*.html")):
        text = f.read_text(encoding="utf-8", errors="replace")
        for m in _ASSET.finditer(text):
            tag = m.group(0)
            if m.group(1).lower() == "link" and not re.search(
                r"""rel\s*=\s*["']?(stylesheet|preload|modulepreload|icon)""", tag, re.I
            ):
                continue
            found.append(f"{f.relative_to(html_dir)}: {tag[:120]}")
    for f in sorted(html_dir.rglob("*.css")):
        if _CSS_IMPORT.search(f.read_text(encoding="utf-8", errors="replace")):
            found.append(f"{f.relative_to(html_dir)}: @import from the web")
    return found


def missing_lab_pages(html_dir: Path, labs_dir: Path) -> list[str]:
    """Return the lab notebooks in ``labs_dir`` that have no page in the built site.

    Parameters
    ----------
    html_dir : pathlib.Path
        Root of the built HTML site (e.g. ``book/_build/html``).
    labs_dir : pathlib.Path
        Folder of the lab notebook sources (``NN_*.ipynb``).

    Returns
    -------
    list of str
        Stems of the notebooks without ``labs/<stem>.html`` under `html_dir`, sorted.
    """
    return [nb.stem for nb in sorted(labs_dir.glob("[0-9][0-9]_*.ipynb"))
            if not (html_dir / "labs" / f"{nb.stem}.html").is_file()]


def solution_leaks(html_dir: Path, labs_dir: Path) -> list[str]:
    """Return the solution lines from the lab sources that appear in the built HTML.

    Lines shared with non-solution cells of any lab, and probes shorter than 20 characters
    after stripping Markdown markup, are not counted.

    Parameters
    ----------
    html_dir : pathlib.Path
        Root of the built HTML site (e.g. ``book/_build/html``).
    labs_dir : pathlib.Path
        Folder of the lab notebook sources (``NN_*.ipynb``).

    Returns
    -------
    list of str
        ``"<notebook> -> <page>: <line>"`` for each leaked line (its first page only).
    """
    pages = {p: p.read_text(encoding="utf-8", errors="replace")
             for p in html_dir.rglob("*.html")}
    notebooks = {p: nbformat.read(p, as_version=4)
                 for p in sorted(labs_dir.glob("[0-9][0-9]_*.ipynb"))}
    shared = {ln.strip() for nb in notebooks.values() for cell in nb.cells
              if not is_solution(cell) for ln in cell.source.splitlines()}
    def norm(text: str) -> str:  # what survives markdown rendering
        return re.sub(r"[`*_$\\]", "", text)

    shared_norm = {norm(ln)[:60] for ln in shared}
    leaks = []
    for nb_path, nb in notebooks.items():
        for line in solution_texts(nb, shared=shared):
            probe = norm(line)[:60]
            if len(probe) < 20 or probe in shared_norm:
                continue
            for page, text in pages.items():
                if probe in re.sub(r"<[^>]+>", "", text):
                    leaks.append(f"{nb_path.name} -> {page.relative_to(html_dir)}: {probe}")
                    break
    return leaks


def main(argv: list[str] | None = None) -> int:
    """Run ``python -m ndclab.course.build.check_site book/_build/html --edition instructor``.

    Prints every problem found (missing ``index.html``, external assets, labs without a page
    and, for the student edition, solution leaks) and a count.

    Parameters
    ----------
    argv : list of str or None
        Command-line arguments without the program name; None reads ``sys.argv[1:]``.

    Returns
    -------
    int
        The exit status: 0 when the site has no problem, 1 otherwise.
    """
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("html_dir", type=Path)
    parser.add_argument("--labs", type=Path, default=Path("labs"))
    parser.add_argument("--edition", default="instructor", choices=["instructor", "student"])
    args = parser.parse_args(argv)
    problems = []
    if not (args.html_dir / "index.html").is_file():
        problems.append(f"{args.html_dir}/index.html is missing")
    problems += [f"external asset: {a}" for a in external_assets(args.html_dir)]
    problems += [f"no page for lab {s}" for s in missing_lab_pages(args.html_dir, args.labs)]
    if args.edition == "student":
        problems += [f"solution leak: {s}" for s in solution_leaks(args.html_dir, args.labs)]
    for p in problems:
        print(p)
    print(f"site check ({args.edition}): {len(problems)} problem(s)")
    return 1 if problems else 0


if __name__ == "__main__":
    sys.exit(main())
