"""Build one edition of the course site in a copy of the book, from the stored outputs.

Used by ``make site-test`` (``tests/site/build_site.py``) and ``make handouts``: the book
source is copied to ``OUT/<edition>/src`` (so ``book/labs`` and the real ``_config.yml`` are
never touched), the edition is staged into the copy with
:mod:`ndclab.course.build.stage_book`, the copy's ``_config.yml`` gets
``execute_notebooks: "off"``, and Jupyter Book builds it with ``-W -n --keep-going`` into
``OUT/<edition>/src/_build/html``.
"""

from __future__ import annotations

import shutil
import subprocess
import sys
from pathlib import Path

import yaml

from ndclab.course.build import stage_book

__all__ = ["build_edition", "html_dir"]


def _skip(book: Path):
    """``copytree`` filter: the book's own build output and staged labs, and checkpoints."""
    def ignore(folder: str, names: list[str]) -> set[str]:
        top = Path(folder).resolve() == Path(book).resolve()
        return {n for n in names
                if n == ".ipynb_checkpoints" or (top and n in ("_build", "labs"))}
    return ignore


def html_dir(out: str | Path, edition: str) -> Path:
    """Return the folder that holds the built HTML of ``edition`` under ``out``.

    Parameters
    ----------
    out : str or pathlib.Path
        The output folder given to :func:`build_edition`.
    edition : str
        ``"instructor"`` or ``"student"``.

    Returns
    -------
    pathlib.Path
        ``out/<edition>/src/_build/html``.
    """
    return Path(out) / edition / "src" / "_build" / "html"


def build_edition(book: str | Path, labs: str | Path, out: str | Path, edition: str,
                  quiet: bool = True) -> Path:
    """Copy ``book``, stage ``labs`` as ``edition``, build it unexecuted; return the HTML dir.

    Parameters
    ----------
    book : str or pathlib.Path
        The book source (``book/``).
    labs : str or pathlib.Path
        The instructor notebooks (``labs/``).
    out : str or pathlib.Path
        Output folder; ``out/<edition>/src`` is replaced.
    edition : str
        ``"instructor"`` or ``"student"``.
    quiet : bool
        Pass ``-q`` to Jupyter Book.

    Returns
    -------
    pathlib.Path
        :func:`html_dir` of the build.

    Raises
    ------
    ValueError
        For an unknown edition.
    subprocess.CalledProcessError
        If Jupyter Book reports any warning or error.
    """
    if edition not in ("instructor", "student"):
        raise ValueError(f"{edition=} must be 'instructor' or 'student'")
    book = Path(book)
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
    subprocess.run([str(jb), "build", str(src), "-W", "-n", "--keep-going",
                    *(["-q"] if quiet else [])], check=True)
    return html_dir(out, edition)
