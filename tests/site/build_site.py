"""Build one edition of the course site from the stored notebook outputs (``make site-test``).

The labs are not re-executed: ``make test`` already checks their stored outputs with strict
nbval. ``ndclab.course.build.edition_site.build_edition`` copies the book source to
``OUT/<edition>/src`` (so ``book/labs`` and the real ``_config.yml`` are never touched),
stages the edition into the copy and builds it with ``-W -n --keep-going`` into
``OUT/<edition>/src/_build/html``; ``ndclab.course.build.check_site`` then checks the result
for that edition.

Usage: ``python tests/site/build_site.py --edition instructor --out book/_build/site``.
"""

from __future__ import annotations

import argparse
import subprocess
import sys
import time
from pathlib import Path

from ndclab.course.build import check_site
from ndclab.course.build.edition_site import build_edition, html_dir

__all__ = ["build_edition", "html_dir", "main"]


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
