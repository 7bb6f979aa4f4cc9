"""Command line: ``python -m ndclab COMMAND`` (see ``python -m ndclab --help``)."""

import sys

from ndclab.course.cli import main

if __name__ == "__main__":
    sys.exit(main())
