"""Re-execute lab notebooks in place, top to bottom in a fresh kernel (``make notebooks``)."""

from __future__ import annotations

import argparse
import os
import sys
import time
from pathlib import Path

import nbformat
from nbclient import NotebookClient

from ndclab.course.progress import PROGRESS_ENV

__all__ = ["execute_notebook", "main"]


def execute_notebook(path: Path, *, timeout_s: int = 600, kernel_name: str = "python3") -> float:
    """Execute one notebook in place in a fresh kernel and return the wall time in seconds.

    The working directory is the notebook's folder, as under nbval. nbclient records
    per-cell timing metadata, which the hygiene test uses for the time budget.

    Parameters
    ----------
    path : pathlib.Path
        The notebook; its outputs are cleared and rewritten, also when a cell fails.
    timeout_s : int
        Longest time (s) a single cell may run.
    kernel_name : str
        Jupyter kernel to execute in.

    Returns
    -------
    float
        Wall time of the execution (s).

    Raises
    ------
    ValueError
        If `path` is not a file.
    """
    path = Path(path)
    if not path.is_file():
        raise ValueError(f"{str(path)=} is not a notebook file")
    nb = nbformat.read(path, as_version=4)
    for cell in nb.cells:
        if cell.cell_type == "code":
            cell.outputs = []
            cell.execution_count = None
    client = NotebookClient(nb, timeout=timeout_s, kernel_name=kernel_name,
                            resources={"metadata": {"path": str(path.parent)}},
                            record_timing=True)
    t0 = time.perf_counter()
    try:
        client.execute()
    finally:  # keep the outputs, including a failing cell's traceback, for inspection
        nbformat.write(nb, path)
    return time.perf_counter() - t0


def main(argv: list[str] | None = None) -> int:
    """Run the command line ``python -m ndclab.course.build.run_notebooks labs [more paths]``.

    Each path is a notebook or a folder, whose ``NN_*.ipynb`` are run in name order.

    Parameters
    ----------
    argv : list of str or None
        Command-line arguments without the program name; None reads ``sys.argv[1:]``.

    Returns
    -------
    int
        The exit status, 0 (a failing notebook raises).
    """
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("paths", nargs="+", type=Path, help="notebooks or folders of notebooks")
    args = parser.parse_args(argv)
    os.environ.pop("MPLBACKEND", None)  # the kernel must use the inline backend
    os.environ.setdefault("PYTHONHASHSEED", "0")
    os.environ["NDCLAB_WRITE_REPRO"] = "1"  # the reproduction tables are written by this tool
    os.environ[PROGRESS_ENV] = "0"  # no progress bars in the stored outputs
    notebooks: list[Path] = []
    for p in args.paths:
        notebooks += sorted(p.glob("[0-9][0-9]_*.ipynb")) if p.is_dir() else [p]
    from tqdm import tqdm

    with tqdm(notebooks, desc="executing", unit="notebook") as bar:
        for nb in bar:
            bar.set_postfix_str(nb.name)
            bar.write(f"{nb}: {execute_notebook(nb):.1f} s")
    return 0


if __name__ == "__main__":
    sys.exit(main())
