"""Build one edition of the course site from the stored notebook outputs (``make site-test``).

The labs are not re-executed: ``make test`` already checks their stored outputs with strict
nbval. The book source is copied to ``OUT/<edition>/src`` (so ``book/labs`` and the real
``_config.yml`` are never touched), the edition is staged into the copy with
``course.build.stage_book``, the copy's ``_config.yml`` gets ``execute_notebooks: "off"``, and
Jupyter Book builds it with ``-W -n --keep-going`` into ``OUT/<edition>/src/_build/html``.
``ndclab.course.build.check_site`` then checks the result for that edition.

Usage: ``python tests/site/build_site.py --edition instructor --out book/_build/site``.
"""

from __future__ import annotations

import argparse
import shutil
import subprocess
import sys
import time
from pathlib import Path

import yaml

from ndclab.course.build import check_site, stage_book

__all__ = ["build_edition", "html_dir", "main"]


def _skip(book: Path):
    """``copytree`` filter: the book's own build output and staged labs, and checkpoints."""
    def ignore(folder: str, names: list[str]) -> set[str]:
        top = Path(folder).resolve() == Path(book).resolve()
        return {n for n in names
                if n == ".ipynb_checkpoints" or (top and n in ("_build", "labs"))}
    return ignore


def html_dir(out: Path, edition: str) -> Path:
    """Folder that holds the built HTML of ``edition`` under ``out``."""
    return Path(out) / edition / "src" / "_build" / "html"


def build_edition(book: Path, labs: Path, out: Path, edition: str) -> Path:
    """Copy ``book``, stage ``labs`` as ``edition``, build it unexecuted; return the HTML dir.

    Raises ``subprocess.CalledProcessError`` if Jupyter Book reports any warning or error.
    """
    if edition not in ("instructor", "student"):
        raise ValueError(f"{edition=} must be 'instructor' or 'student'")
    src = Path(out) / edition / "src"
    if src.exists():
        shutil.rmtree(src)
    shutil.copytree(book, src, ignore=_skip(book))
    stage_book.main(["--edition", edition, str(labs), str(src / "labs")])
    config_path = src / "_config.yml"
    config = yaml.safe_load(config_path.read_text(encoding="utf-8"))
    config.setdefault("execute", {})["execute_notebooks"] = "off"
    config_path.write_text(yaml.safe_dump(config, sort_keys=False), encoding="utf-8")
    jb = Path(sys.executable).with_name("jupyter-book")
    subprocess.run([str(jb), "build", str(src), "-W", "-n", "--keep-going", "-q"], check=True)
    return html_dir(out, edition)


def main(argv: list[str] | None = None) -> int:
    """``python tests/site/build_site.py --edition instructor --out book/_build/site``."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--edition", default="instructor", choices=["instructor", "student"])
    parser.add_argument("--book", type=Path, default=Path("book"))
    parser.add_argument("--labs", type=Path, default=Path("labs"))
    parser.add_argument("--out", type=Path, default=Path("book/_build/site"))
    args = parser.parse_args(argv)
    start = time.perf_counter()
    try:
        html = build_edition(args.book, args.labs, args.out, args.edition)
    except subprocess.CalledProcessError as err:
        print(f"site build ({args.edition}) failed: {err}")
        return 1
    print(f"built {args.edition} edition in {time.perf_counter() - start:.1f} s: {html}")
    return check_site.main([str(html), "--labs", str(args.labs), "--edition", args.edition])


if __name__ == "__main__":
    sys.exit(main())
