"""The command line behind ``python -m ndclab``: student and instructor editions."""

from __future__ import annotations

import argparse
import sys

from ndclab.course.edition import write_edition

__all__ = ["main"]


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m ndclab", description=__doc__)
    sub = parser.add_subparsers(dest="command", required=True)
    for name in ("student-edition", "instructor-edition"):
        p = sub.add_parser(name, help=f"write the {name.split('-')[0]} notebooks")
        p.add_argument("src", help="folder with the lab notebooks, e.g. labs/")
        p.add_argument("out", help="output folder")
    args = parser.parse_args(argv)
    edition = args.command.split("-")[0]
    for path in write_edition(args.src, args.out, edition):
        print(path)
    return 0


if __name__ == "__main__":
    sys.exit(main())
