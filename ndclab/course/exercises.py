"""Graded exercise cells: the worked solution, the student's stub, and the answer key.

An exercise is a code cell tagged ``exercise`` whose source reads::

    # Exercise 2.1: the prompt, specific to the question (comment lines)
    ### BEGIN SOLUTION
    ...the worked solution, assigning the answer names...
    ### END SOLUTION
    ndl.check.pd_gains(kp, kd, wn_hz=2.0, zeta=1.0, unit=UNIT)

The last statement is the answer check. Its free names other than ``ndl``, ``np`` and
``UNIT`` are the **answers** the student assigns. The instructor edition runs the solution;
the student edition replaces the solution block by ``name = None  # your answer`` lines and
keeps the prompt and the check. The grader re-evaluates the same check expression, taken from
the instructor's notebook, on the values a submission produced.
"""

from __future__ import annotations

import ast
import re
from dataclasses import dataclass
from typing import TYPE_CHECKING

from ndclab import validate
from ndclab.course import _checks

if TYPE_CHECKING:
    from nbformat import NotebookNode

__all__ = ["BEGIN", "END", "UNIT_LINE", "EXERCISE_TAG", "CONTEXT_NAMES", "Exercise", "exercises",
           "is_exercise", "parse_exercise", "student_source"]

EXERCISE_TAG = "exercise"
BEGIN = "### BEGIN SOLUTION"
END = "### END SOLUTION"
#: Names a check expression may use besides the answers.
CONTEXT_NAMES = frozenset({"ndl", "np", "UNIT", "True", "False", "None"})

#: The line of a lab that sets the student's unit (the editions and the grader rewrite it).
UNIT_LINE = re.compile(r"^UNIT\s*=.*$", re.M)
_ID = re.compile(r"^#\s*Exercise\s+(?P<id>\d+\.\d+)\b")


@dataclass(frozen=True)
class Exercise:
    """One graded exercise of a lab.

    Attributes
    ----------
    id : str
        ``"lab.n"``, e.g. ``"2.1"``, from the cell's first line ``# Exercise 2.1: ...``.
    prompt : str
        The comment lines before the solution (what the student is asked to do).
    solution : str
        The worked solution (the lines between the markers).
    check : str
        The answer-check expression (the cell's last statement).
    answers : tuple of str
        The names the student assigns, in the order they appear in `check`.
    index : int
        Position of the cell in its notebook.
    """

    id: str
    prompt: str
    solution: str
    check: str
    answers: tuple[str, ...]
    index: int


def is_exercise(cell: dict) -> bool:
    """Return True if a notebook cell is tagged as a graded exercise.

    Parameters
    ----------
    cell : dict
        A notebook cell (nbformat node or plain dict).

    Returns
    -------
    bool
        Whether the cell has the ``exercise`` tag.
    """
    if not isinstance(cell, dict):
        raise TypeError(f"cell must be a notebook cell (a dict), got {type(cell).__name__}")
    return cell.get("cell_type") == "code" and \
        EXERCISE_TAG in cell.get("metadata", {}).get("tags", [])


def _free_names(expr: ast.AST) -> list[str]:
    names: list[str] = []
    for node in ast.walk(expr):
        if isinstance(node, ast.Name) and node.id not in names:
            names.append(node.id)
    return names


def parse_exercise(source: str, index: int = 0) -> Exercise:
    r"""Split the source of an exercise cell into prompt, solution and check.

    Parameters
    ----------
    source : str
        The instructor's cell source.
    index : int
        Position of the cell in its notebook (kept in the result).

    Returns
    -------
    Exercise
        The parsed exercise.

    Raises
    ------
    ValueError
        If the cell lacks the ``# Exercise N.n`` line, the markers, or a final check call,
        or if the check uses names that are not answers, ``ndl``, ``np`` or ``UNIT``.

    Examples
    --------
    >>> src = ("# Exercise 2.1: gains.\n### BEGIN SOLUTION\nkp, kd = 0.1, 0.016\n"
    ...        "### END SOLUTION\nndl.check.pd_gains(kp, kd, wn_hz=2.0, zeta=1.0, unit=UNIT)")
    >>> ex = parse_exercise(src)
    >>> ex.id, ex.answers
    ('2.1', ('kp', 'kd'))
    """
    validate.text(source, "source")
    validate.integer(index, "index", 0)
    lines = source.splitlines()
    m = _ID.match(lines[0].strip()) if lines else None
    if m is None:
        raise ValueError(f"source of exercise cell {index} must start with "
                         f"'# Exercise N.n: ...', got {lines[:1]!r}")
    try:
        b, e = lines.index(BEGIN), lines.index(END)
    except ValueError:
        raise ValueError(f"source of exercise {m.group('id')} needs the lines {BEGIN!r} and "
                         f"{END!r}") from None
    tree = ast.parse(source)
    last = tree.body[-1] if tree.body else None
    if not isinstance(last, ast.Expr) or not isinstance(last.value, ast.Call) \
            or last.lineno <= e + 1:
        raise ValueError(f"exercise {m.group('id')} must end with its check call after {END!r}")
    check = ast.get_source_segment(source, last)
    answers = tuple(n for n in _free_names(last.value) if n not in CONTEXT_NAMES)
    if not answers:
        raise ValueError(f"exercise {m.group('id')}: the check {check!r} uses no answer name")
    prompt = "\n".join(ln for ln in lines[:b] if ln.strip().startswith("#"))
    return Exercise(m.group("id"), prompt, "\n".join(lines[b + 1:e]), check, answers, index)


def exercises(nb: NotebookNode) -> list[Exercise]:
    """Every exercise of a notebook, in order.

    Parameters
    ----------
    nb : nbformat.NotebookNode
        An instructor notebook.

    Returns
    -------
    list of Exercise
        One per cell tagged ``exercise``.

    Raises
    ------
    ValueError
        If two exercises share an id (see also :func:`parse_exercise`).
    """
    _checks.notebook(nb)
    out = [parse_exercise(c.source, i) for i, c in enumerate(nb.cells) if is_exercise(c)]
    ids = [x.id for x in out]
    dup = sorted({i for i in ids if ids.count(i) > 1})
    if dup:
        raise ValueError(f"exercise ids {dup} are used twice")
    return out


def student_source(source: str) -> str:
    r"""Return the student's stub of an exercise cell (the solution becomes answer lines).

    Parameters
    ----------
    source : str
        The instructor's cell source.

    Returns
    -------
    str
        The same cell with ``name = None  # your answer`` in place of the solution.

    Examples
    --------
    >>> src = ("# Exercise 2.1: gains.\n### BEGIN SOLUTION\nkp, kd = 0.1, 0.016\n"
    ...        "### END SOLUTION\nndl.check.pd_gains(kp, kd, wn_hz=2.0, zeta=1.0, unit=UNIT)")
    >>> print(student_source(src))
    # Exercise 2.1: gains.
    kp = None  # your answer
    kd = None  # your answer
    ndl.check.pd_gains(kp, kd, wn_hz=2.0, zeta=1.0, unit=UNIT)
    """
    ex = parse_exercise(source)
    lines = source.splitlines()
    b, e = lines.index(BEGIN), lines.index(END)
    stub = [f"{name} = None  # your answer" for name in ex.answers]
    return "\n".join(lines[:b] + stub + lines[e + 1:])
