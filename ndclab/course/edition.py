"""Instructor and student editions of the lab notebooks, from one source.

The instructor notebooks in ``labs/`` are the source: executed, with every worked solution and
the bookkeeping of the reproduction. The **student edition** of a lab is a plain-Jupyter
worksheet for one unit: no stored outputs, no hidden asserts or reproduction cells, MyST
turned into Jupyter markdown, ``UNIT = <unit>`` written in, every graded exercise reduced to
its prompt, answer lines and check, and every other solution replaced by a prompt.
"""

from __future__ import annotations

import copy
import os
import re
from pathlib import Path

import nbformat
from nbformat import NotebookNode

from ndclab import validate
from ndclab.course import _checks
from ndclab.course.exercises import UNIT_LINE, is_exercise, parse_exercise, student_source
from ndclab.course.myst import equation_numbers, to_jupyter_markdown

__all__ = [
    "DROPPED_TAGS",
    "EXERCISE_PROMPT_TAG",
    "SOLUTION_TAG",
    "EditionError",
    "instructor_edition",
    "is_solution",
    "namespace_equations",
    "solution_texts",
    "student_edition",
    "write_edition",
]

SOLUTION_TAG = "solution"
#: Tag of the visible prompt the instructor edition writes above each exercise's dropdown.
EXERCISE_PROMPT_TAG = "exercise-prompt"
#: Cells the student edition leaves out: hidden asserts and the reproduction bookkeeping.
DROPPED_TAGS = frozenset({"remove-cell", "repro"})
_CHECK_MARK = "# check:"
_QUESTION = re.compile(
    r"^\s*\*\*(?P<label>(?:Optional exercise |Question )?[A-Z0-9]{1,2})[.):]", re.M)


class EditionError(ValueError):
    """A notebook or a folder that an edition cannot be made from or written to."""


def is_solution(cell: NotebookNode | dict) -> bool:
    """Return True if a notebook cell is tagged as a worked solution.

    Parameters
    ----------
    cell : nbformat.NotebookNode
        A notebook cell.

    Returns
    -------
    bool
        Whether the cell has the ``solution`` tag.
    """
    if not isinstance(cell, dict):
        raise TypeError(f"cell must be a notebook cell (a dict), got {type(cell).__name__}")
    return SOLUTION_TAG in cell.get("metadata", {}).get("tags", [])


def _tags(cell) -> list[str]:
    return list(cell.get("metadata", {}).get("tags", []))


def _edition_of(nb) -> str | None:
    return nb.metadata.get("ndclab", {}).get("edition")


def _escape_markdown(text: str) -> str:
    """Backslash-escape Markdown/MyST punctuation outside inline code spans."""
    parts = re.split(r"(`[^`]*`)", text)
    return "".join(p if p.startswith("`") else re.sub(r"([\\*_\[\]<>|#$~{}&!])", r"\\\1", p)
                   for p in parts)


def _exercise_prompt(cell) -> NotebookNode:
    """Return an exercise's prompt as a visible markdown cell (its code goes in a dropdown)."""
    ex = parse_exercise(cell.source)
    lines = [re.sub(r"^\s*#\s?", "", ln) for ln in ex.prompt.splitlines()]
    first = re.sub(r"^Exercise\s+\d+\.\d+\s*[:.]?\s*", "", lines[0]) if lines else ""
    text = " ".join(ln.strip() for ln in [first, *lines[1:]] if ln.strip())
    text = text[:1].upper() + text[1:]
    md = nbformat.v4.new_markdown_cell(f"**Exercise {ex.id}.** {_escape_markdown(text)}")
    md.metadata["tags"] = [EXERCISE_PROMPT_TAG]
    return md


def _hide_cell(cell, show: str) -> None:
    """Tag a code cell so that MyST-NB puts its input and all its outputs in one dropdown."""
    cell.metadata["tags"] = [t for t in _tags(cell) if t not in ("hide-input", "hide-output")] \
        + ["hide-cell"]
    cell.metadata["mystnb"] = {**cell.metadata.get("mystnb", {}), "code_prompt_show": show,
                               "code_prompt_hide": "Hide the solution"}


def instructor_edition(nb: NotebookNode) -> NotebookNode:
    """Return a copy of ``nb`` with each solution shown in a closed dropdown.

    Reproduction-table cells (tag ``repro``) get ``remove-cell``: their rows are on the lab's
    reproduction page. Markdown solutions are wrapped in a ``dropdown`` admonition. Code
    solutions, and exercise cells (whose code between ``### BEGIN SOLUTION`` and
    ``### END SOLUTION`` is the worked answer and whose outputs are its numbers), get the
    MyST-NB tag ``hide-cell``: their input
    **and every output** (printed text, figures, the check's verdict) sit in one closed
    dropdown. An exercise's prompt stays visible, as a markdown cell tagged
    ``exercise-prompt`` just before the dropdown. The argument is not modified, and a
    notebook that is already an instructor edition is returned unchanged (no double wrapping).

    Parameters
    ----------
    nb : nbformat.NotebookNode
        An instructor notebook from ``labs/``.

    Returns
    -------
    nbformat.NotebookNode
        The edition for the book.

    Examples
    --------
    >>> import nbformat
    >>> nb = nbformat.v4.new_notebook()
    >>> cell = nbformat.v4.new_markdown_cell("The answer is 42.")
    >>> cell.metadata["tags"] = ["solution"]
    >>> nb.cells.append(cell)
    >>> code = nbformat.v4.new_code_cell("print(6 * 7)")
    >>> code.metadata["tags"] = ["solution"]
    >>> nb.cells.append(code)
    >>> out = instructor_edition(nb)
    >>> print(out.cells[0].source.splitlines()[0])
    ::::{admonition} Solution
    >>> out.cells[1].metadata["tags"]
    ['solution', 'hide-cell']
    """
    _checks.notebook(nb)
    out = copy.deepcopy(nb)
    if _edition_of(out) == "instructor":
        return out
    if _edition_of(out) == "student":
        raise EditionError("this notebook is a student edition; make editions from labs/")
    cells = []
    for cell in out.cells:
        if is_solution(cell) and cell.cell_type == "markdown":
            cell.source = (
                "::::{admonition} Solution\n:class: dropdown\n\n" + cell.source + "\n::::"
            )
        elif is_solution(cell) and cell.cell_type == "code":
            _hide_cell(cell, "Solution: code and output")
        elif is_exercise(cell):
            cells.append(_exercise_prompt(cell))
            _hide_cell(cell, f"Exercise {parse_exercise(cell.source).id}: worked solution "
                             "and check")
        elif "repro" in _tags(cell) and "remove-cell" not in _tags(cell):
            # bookkeeping: the rows are on the lab's reproduction page, not on the lab page
            # (the cell stays in the notebook, so a downloaded edition still runs)
            cell.metadata["tags"] = _tags(cell) + ["remove-cell"]
        cells.append(cell)
    out.cells = cells
    out.metadata.setdefault("ndclab", {})["edition"] = "instructor"
    return out


def _question_label(cells: list, i: int) -> str | None:
    for j in range(i - 1, -1, -1):
        c = cells[j]
        if c.cell_type == "markdown" and not is_solution(c):
            labels = _QUESTION.findall(c.source)
            return labels[-1] if labels else None
    return None


def _prompt(cell, label: str | None):
    what = f"question {label}" if label else "the question above"
    if cell.cell_type == "code":
        src = f"# Your code for {what}.\n" + _check_lines(cell.source)
        stub = nbformat.v4.new_code_cell(src)
    else:
        stub = nbformat.v4.new_markdown_cell(
            f"**Your answer to {what}.** *Write it here (double-click to edit); give the "
            "numbers you measured on your unit and the reasoning.*")
    stub.metadata["tags"] = [t for t in _tags(cell) if t != SOLUTION_TAG] + ["student-prompt"]
    return stub


def student_edition(nb: NotebookNode, *, unit: int | None = None,
                    lab: int | None = None, book: bool = False) -> NotebookNode:
    r"""Return the student edition of ``nb`` for `unit` (the argument is not modified).

    Parameters
    ----------
    nb : nbformat.NotebookNode
        An instructor notebook from ``labs/``.
    unit : int or None
        The student's unit, written into the notebook's ``UNIT = ...`` line.
    lab : int, optional
        Lab number for the equation numbers ``(lab.n)`` (default 0).
    book : bool
        The flavour for the student *site*: MyST kept (the book renders it) and the stored
        outputs of the procedure kept (the site is built from them), but not those of the
        exercises, the solutions or the dropped cells.

    Returns
    -------
    nbformat.NotebookNode
        The worksheet.

    Raises
    ------
    EditionError
        If `nb` is already an edition, or `unit` is not an int or None.

    Examples
    --------
    >>> import nbformat
    >>> nb = nbformat.v4.new_notebook()
    >>> cell = nbformat.v4.new_code_cell("kp = 0.1")
    >>> cell.metadata["tags"] = ["solution"]
    >>> nb.cells.append(cell)
    >>> student_edition(nb).cells[0].source
    '# Your code for the question above.\n'
    """
    _checks.notebook(nb)
    if unit is not None and (isinstance(unit, bool) or not isinstance(unit, int) or unit < 0):
        raise EditionError(f"unit={unit!r} must be a non-negative int or None")
    if lab is not None:
        validate.integer(lab, "lab", 0)
    validate.flag(book, "book")
    if _edition_of(nb) is not None:
        raise EditionError(f"this notebook is already a {_edition_of(nb)} edition; "
                           "make editions from the instructor notebooks in labs/")
    src = copy.deepcopy(nb)
    numbers = equation_numbers([c.source for c in src.cells if c.cell_type == "markdown"],
                               0 if lab is None else lab)
    cells = []
    unit_written = False
    for i, cell in enumerate(src.cells):
        if DROPPED_TAGS & set(_tags(cell)):
            continue
        if is_solution(cell):
            cell = _prompt(cell, _question_label(src.cells, i))
        elif is_exercise(cell):
            cell.source = student_source(cell.source)
        if cell.cell_type == "markdown" and not book:
            cell.source = to_jupyter_markdown(cell.source, numbers)
        elif cell.cell_type == "code":
            if not book or is_exercise(cell) or "student-prompt" in _tags(cell):
                cell.outputs = []
                cell.execution_count = None
                cell.metadata.pop("execution", None)
            if not unit_written and UNIT_LINE.search(cell.source):
                cell.source = UNIT_LINE.sub(f"UNIT = {unit!r}  # your unit", cell.source,
                                             count=1)
                unit_written = True
        cells.append(cell)
    src.cells = cells
    src.metadata.setdefault("ndclab", {}).update(edition="student", unit=unit)
    return src


def _check_lines(source: str) -> str:
    """Return the answer-check calls a solution cell announces with ``# check: <call>`` lines."""
    calls = [ln.strip()[len(_CHECK_MARK):].strip() for ln in source.splitlines()
             if ln.strip().startswith(_CHECK_MARK)]
    if not calls:
        return ""
    return ("# When you have your numbers, check them (remove the '# '):\n"
            + "".join(f"# {c}\n" for c in calls))


def solution_texts(nb: NotebookNode, *, min_chars: int = 25,
                   shared: set[str] | None = None) -> list[str]:
    """Distinctive lines of the solution cells, for leak checks of a student edition.

    Lines that also occur in a cell that is not a solution (a shared plotting call, say), or
    in ``shared`` (such lines of the other labs), are not distinctive and are left out.

    Parameters
    ----------
    nb : nbformat.NotebookNode
        An instructor notebook.
    min_chars : int
        Shortest line considered distinctive.
    shared : set of str, optional
        Lines to ignore (e.g. lines the other labs show outside their solutions).

    Returns
    -------
    list of str
        The distinctive solution lines (stripped).
    """
    _checks.notebook(nb)
    validate.integer(min_chars, "min_chars", 0)
    if shared is not None and not isinstance(shared, set | frozenset):
        raise TypeError(f"shared={shared!r} must be a set of lines or None")
    shared = set(shared or ()) | {ln.strip() for cell in nb.cells
                                  if not is_solution(cell) and not is_exercise(cell)
                                  for ln in cell.source.splitlines()}
    lines = []
    for cell in nb.cells:
        if is_solution(cell):
            body = cell.source
        elif is_exercise(cell):
            body = parse_exercise(cell.source).solution
        else:
            continue
        lines += [ln.strip() for ln in body.splitlines()
                  if len(ln.strip()) >= min_chars and ln.strip() not in shared
                  and not ln.strip().startswith(_CHECK_MARK)]
    return lines


_EQ_LABEL = re.compile(r"(\$\$\s*\(|\{eq\}`|\{ref\}`)(eq-)(?!\d\d-)([\w-]+)")


def namespace_equations(nb: NotebookNode, prefix: str) -> NotebookNode:
    """Return a copy of ``nb`` whose equation labels ``eq-x`` become ``eq-<prefix>-x``.

    Labels must be unique across the whole book; labs are written independently, so two labs
    may both define ``eq-khw``. Definitions ``$$ ... $$ (eq-x)`` and references
    ``{eq}`eq-x``` are rewritten together.

    Parameters
    ----------
    nb : nbformat.NotebookNode
        A notebook.
    prefix : str
        The lab's two-digit number.

    Returns
    -------
    nbformat.NotebookNode
        The copy.

    Examples
    --------
    >>> import nbformat
    >>> nb = nbformat.v4.new_notebook()
    >>> nb.cells.append(nbformat.v4.new_markdown_cell("$$ k $$ (eq-khw) see {eq}`eq-khw`"))
    >>> namespace_equations(nb, "01").cells[0].source
    '$$ k $$ (eq-01-khw) see {eq}`eq-01-khw`'
    """
    _checks.notebook(nb)
    validate.text(prefix, "prefix", blank_ok=False)
    out = copy.deepcopy(nb)
    for cell in out.cells:
        if cell.cell_type == "markdown":
            # MyST needs the label on the line of the closing $$
            cell.source = re.sub(r"\$\$[ \t]*\n[ \t]*\((eq-[\w-]+)\)", r"$$ (\1)", cell.source)
            cell.source = _EQ_LABEL.sub(lambda m: f"{m.group(1)}eq-{prefix}-{m.group(3)}",
                                        cell.source)
    return out


def _check_folders(src: Path, out: Path, force: bool) -> None:
    s, o = Path(os.path.realpath(src)), Path(os.path.realpath(out))
    if o == s or s in o.parents or o in s.parents:
        raise EditionError(f"output folder out_dir={str(out)!r} is, contains or lies inside the "
                           f"input folder src_dir={str(src)!r}; choose a separate folder")
    if o.exists() and not o.is_dir():
        raise EditionError(f"output out_dir={str(out)!r} exists and is not a folder")
    if o.is_dir() and any(o.glob("*.ipynb")) and not force:
        raise EditionError(f"output folder {str(out)!r} already holds notebooks; pass "
                           "--force (force=True) to overwrite them")


def _read(path: Path):
    try:
        return nbformat.read(path, as_version=4)
    except Exception as exc:  # noqa: BLE001 - any unreadable notebook is reported by name
        raise EditionError(f"{path} is not a readable notebook: {type(exc).__name__}: "
                           f"{exc}"[:400]) from None


def write_edition(src_dir: str | Path, out_dir: str | Path, edition: str, *,
                  unit: int | None = None, force: bool = False,
                  keep_existing: bool = False, book: bool = False) -> list[Path]:
    """Write the ``edition`` ("instructor" or "student") of every lab in ``src_dir``.

    Parameters
    ----------
    src_dir : str or pathlib.Path
        Folder of the instructor notebooks (``labs/``).
    out_dir : str or pathlib.Path
        Output folder, created if missing. It may not be, contain or lie inside `src_dir`.
    edition : str
        ``"instructor"`` or ``"student"``.
    unit : int or None
        The student's unit (student edition only).
    force : bool
        Overwrite notebooks already in `out_dir`.
    keep_existing : bool
        Leave notebooks already in `out_dir` as they are and write only the missing ones
        (what ``make lab`` does, so that a student's work is never overwritten).
    book : bool
        Write the book flavour (for ``make book``): MyST kept, equation labels namespaced,
        the procedure's stored outputs kept (see :func:`student_edition`).

    Returns
    -------
    list of pathlib.Path
        The written paths (not the kept ones).

    Raises
    ------
    EditionError
        On a bad folder, an unreadable notebook (named), or existing output without `force`.
    """
    if edition not in ("instructor", "student"):
        raise ValueError(f"{edition=} must be one of ['instructor', 'student']")
    src_dir, out_dir = _checks.path(src_dir, "src_dir"), _checks.path(out_dir, "out_dir")
    for name, val in (("force", force), ("keep_existing", keep_existing), ("book", book)):
        validate.flag(val, name)
    if not src_dir.is_dir():
        raise EditionError(f"{str(src_dir)=} is not a folder")
    _check_folders(src_dir, out_dir, force or keep_existing)
    sources = sorted(src_dir.glob("[0-9][0-9]_*.ipynb"))
    books = [(p, _read(p)) for p in sources]  # read all first: no half-written output
    out_dir.mkdir(parents=True, exist_ok=True)
    written = []
    for src, nb in books:
        dst = out_dir / src.name
        if keep_existing and dst.exists():
            continue
        if edition == "student":
            new = student_edition(nb, unit=unit, lab=int(src.name[:2]), book=book)
            if book:
                new = namespace_equations(new, src.name[:2])
        else:
            new = namespace_equations(instructor_edition(nb), src.name[:2])
        nbformat.write(new, dst)
        written.append(dst)
    return written
