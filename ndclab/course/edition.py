"""Instructor and student editions of the lab notebooks, from one source."""

from __future__ import annotations

import copy
import re
from pathlib import Path

import nbformat

__all__ = [
    "SOLUTION_TAG",
    "instructor_edition",
    "is_solution",
    "namespace_equations",
    "solution_texts",
    "student_edition",
    "write_edition",
]

SOLUTION_TAG = "solution"

_STUDENT_MARKDOWN = (
    "```{admonition} Your answer\n"
    "Write your answer here. Check your numbers with the `ndl.check` functions where the "
    "lab offers one.\n```"
)
_STUDENT_CODE = "# Your solution here.\n"
_CHECK_MARK = "# check:"


def is_solution(cell) -> bool:
    """Return True if a notebook cell is tagged as a worked solution."""
    return SOLUTION_TAG in cell.get("metadata", {}).get("tags", [])


def _tags(cell) -> list[str]:
    return list(cell.get("metadata", {}).get("tags", []))


def instructor_edition(nb):
    """Return a copy of ``nb`` with each solution shown in a closed dropdown.

    Markdown solutions are wrapped in a ``dropdown`` admonition; code solutions keep their
    output and get a ``hide-input`` toggle. The argument is not modified.

    Examples
    --------
    >>> import nbformat
    >>> nb = nbformat.v4.new_notebook()
    >>> cell = nbformat.v4.new_markdown_cell("The answer is 42.")
    >>> cell.metadata["tags"] = ["solution"]
    >>> nb.cells.append(cell)
    >>> print(instructor_edition(nb).cells[0].source.splitlines()[0])
    ::::{admonition} Solution
    """
    out = copy.deepcopy(nb)
    for cell in out.cells:
        if not is_solution(cell):
            continue
        if cell.cell_type == "markdown":
            cell.source = (
                "::::{admonition} Solution\n:class: dropdown\n\n" + cell.source + "\n::::"
            )
        elif cell.cell_type == "code":
            cell.metadata["tags"] = _tags(cell) + ["hide-input"]
    return out


def student_edition(nb):
    """Return a copy of ``nb`` in which every solution cell becomes a prompt stub.

    Everything that is not a solution is kept as it is. Code stubs have no output and no
    execution count, so a student runs them fresh.

    Examples
    --------
    >>> import nbformat
    >>> nb = nbformat.v4.new_notebook()
    >>> cell = nbformat.v4.new_code_cell("kp = 0.1")
    >>> cell.metadata["tags"] = ["solution"]
    >>> nb.cells.append(cell)
    >>> student_edition(nb).cells[0].source
    '# Your solution here.\\n'
    """
    out = copy.deepcopy(nb)
    cells = []
    for cell in out.cells:
        if not is_solution(cell):
            cells.append(cell)
            continue
        tags = [t for t in _tags(cell) if t != SOLUTION_TAG] + ["student-prompt"]
        if cell.cell_type == "code":
            stub = nbformat.v4.new_code_cell(_STUDENT_CODE + _check_lines(cell.source))
        else:
            stub = nbformat.v4.new_markdown_cell(_STUDENT_MARKDOWN)
        stub.metadata["tags"] = tags
        cells.append(stub)
    out.cells = cells
    return out


def _check_lines(source: str) -> str:
    """The answer-check calls a solution cell announces with ``# check: <call>`` lines.

    They are kept in the student stub as comments, ready to run once the student has
    computed the names they use, e.g. ``# print(ndl.check.pd_gains(kp, kd, ...))``.
    """
    calls = [ln.strip()[len(_CHECK_MARK):].strip() for ln in source.splitlines()
             if ln.strip().startswith(_CHECK_MARK)]
    if not calls:
        return ""
    return ("# When you have your numbers, check them (remove the '# '):\n"
            + "".join(f"# {c}\n" for c in calls))


def solution_texts(nb, *, min_chars: int = 25, shared: set[str] | None = None) -> list[str]:
    """Distinctive lines of the solution cells, for leak checks of a student edition.

    Lines that also occur in a cell that is not a solution (a shared plotting call, say), or
    in ``shared`` (such lines of the other labs), are not distinctive and are left out.
    """
    shared = set(shared or ()) | {ln.strip() for cell in nb.cells if not is_solution(cell)
                                  for ln in cell.source.splitlines()}
    lines = []
    for cell in nb.cells:
        if is_solution(cell):
            lines += [ln.strip() for ln in cell.source.splitlines()
                      if len(ln.strip()) >= min_chars and ln.strip() not in shared
                      and not ln.strip().startswith(_CHECK_MARK)]
    return lines


_EQ_LABEL = re.compile(r"(\$\$\s*\(|\{eq\}`|\{ref\}`)(eq-)(?!\d\d-)([\w-]+)")


def namespace_equations(nb, prefix: str):
    """Return a copy of ``nb`` whose equation labels ``eq-x`` become ``eq-<prefix>-x``.

    Labels must be unique across the whole book; labs are written independently, so two labs
    may both define ``eq-khw``. Definitions ``$$ ... $$ (eq-x)`` and references
    ``{eq}`eq-x``` are rewritten together.

    Examples
    --------
    >>> import nbformat
    >>> nb = nbformat.v4.new_notebook()
    >>> nb.cells.append(nbformat.v4.new_markdown_cell("$$ k $$ (eq-khw) see {eq}`eq-khw`"))
    >>> namespace_equations(nb, "01").cells[0].source
    '$$ k $$ (eq-01-khw) see {eq}`eq-01-khw`'
    """
    out = copy.deepcopy(nb)
    for cell in out.cells:
        if cell.cell_type == "markdown":
            # MyST needs the label on the line of the closing $$
            cell.source = re.sub(r"\$\$[ \t]*\n[ \t]*\((eq-[\w-]+)\)", r"$$ (\1)", cell.source)
            cell.source = _EQ_LABEL.sub(lambda m: f"{m.group(1)}eq-{prefix}-{m.group(3)}",
                                        cell.source)
    return out


def write_edition(src_dir: str | Path, out_dir: str | Path, edition: str) -> list[Path]:
    """Write the ``edition`` ("instructor" or "student") of every lab in ``src_dir``.

    Returns the written paths. ``out_dir`` is created if it is missing.
    """
    makers = {"instructor": instructor_edition, "student": student_edition}
    if edition not in makers:
        raise ValueError(f"{edition=} must be one of {sorted(makers)}")
    src_dir, out_dir = Path(src_dir), Path(out_dir)
    if not src_dir.is_dir():
        raise ValueError(f"{str(src_dir)=} is not a folder")
    out_dir.mkdir(parents=True, exist_ok=True)
    written = []
    for src in sorted(src_dir.glob("[0-9][0-9]_*.ipynb")):
        nb = nbformat.read(src, as_version=4)
        dst = out_dir / src.name
        nbformat.write(namespace_equations(makers[edition](nb), src.name[:2]), dst)
        written.append(dst)
    return written
