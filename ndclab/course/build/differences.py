"""Why each differing printed number differs: the table ``data/reproduction/differences.csv``.

Every ``printed`` row of a lab's reproduction table whose status is ``differs-explained`` has
one entry here with its cause:

* ``source-inconsistent``: the source's printed numbers contradict each other. The entry
  gives two arithmetic expressions on printed numbers, what the differing number says
  (``source_says``) and what other printed numbers of the source say of the same quantity
  (``source_also_says``); they must differ by more than :data:`CONTRADICTION_RTOL`, so no
  model reproduces both.
* ``hardware``: an observation on the real unit that no modelled mechanism reconciles with
  the manual's other observations (the book's *Calibration* page has the evidence).
* ``model``: the model, built from the source's printed design, computes another value than
  the source states or reads off a plot; the evidence gives the computation.

The reproduction report counts the causes, so the headline says how much of what differs
could be reproduced at all.
"""

from __future__ import annotations

import ast
import csv
import operator
from collections import Counter
from pathlib import Path

from ndclab import validate

__all__ = ["CAUSES", "COLUMNS", "CONTRADICTION_RTOL", "FILE", "check", "counts_line",
           "evaluate", "load"]

#: The table's file name, beside the labs' ``labNN.csv``.
FILE = "differences.csv"
COLUMNS = ("table", "section", "quantity", "cause", "source_says", "source_also_says",
           "evidence")
CAUSES = ("source-inconsistent", "hardware", "model")
#: Two readings of one quantity contradict each other when they differ by more than this:
#: larger than the rounding of the two-digit numbers the manual prints (at most 2.5 %).
CONTRADICTION_RTOL = 0.05

_OPS = {ast.Add: operator.add, ast.Sub: operator.sub, ast.Mult: operator.mul,
        ast.Div: operator.truediv}


def evaluate(expression: str) -> float:
    """Evaluate an arithmetic expression of numbers (``+ - * /``, parentheses, unary minus).

    Parameters
    ----------
    expression : str
        For example ``"1000*1.33/129"``.

    Returns
    -------
    float
        Its value.

    Raises
    ------
    ValueError
        If `expression` is empty or holds anything but numbers and those operators.

    Examples
    --------
    >>> round(evaluate("1000*1.33/129"), 2)
    10.31
    >>> evaluate("-20*(4 - 1)")
    -60.0
    """
    validate.text(expression, "expression")

    def value(node: ast.AST) -> float:
        if isinstance(node, ast.Constant) and type(node.value) in (int, float):
            return float(node.value)
        if isinstance(node, ast.UnaryOp) and isinstance(node.op, ast.USub):
            return -value(node.operand)
        if isinstance(node, ast.BinOp) and type(node.op) in _OPS:
            return _OPS[type(node.op)](value(node.left), value(node.right))
        raise ValueError(f"{expression=} may hold only numbers, + - * / and parentheses")

    try:
        tree = ast.parse(expression.strip(), mode="eval")
    except SyntaxError as err:
        raise ValueError(f"{expression=} is not an arithmetic expression") from err
    return value(tree.body)


def load(path: Path) -> list[dict[str, str]]:
    """Read the differences table.

    Parameters
    ----------
    path : pathlib.Path
        ``data/reproduction/differences.csv``.

    Returns
    -------
    list of dict
        One ``{column: text}`` record per row, keyed by :data:`COLUMNS`.

    Raises
    ------
    ValueError
        If the header is not :data:`COLUMNS`.
    """
    with Path(path).open(encoding="utf-8", newline="") as f:
        reader = csv.DictReader(f)
        if tuple(reader.fieldnames or ()) != COLUMNS:
            raise ValueError(f"{path}: columns {reader.fieldnames}, expected {list(COLUMNS)}")
        return list(reader)


def _key(table: str, r: dict[str, str]) -> tuple[str, str, str]:
    return table, r["section"], r["quantity"]


def check(tables: dict[str, list[dict[str, str]]], rows: list[dict[str, str]]) -> list[str]:
    """Return the problems of the differences table against the labs' tables (empty: none).

    Each printed ``differs-explained`` row needs exactly one entry, and each entry such a
    row; the cause is one of :data:`CAUSES` with its evidence; a ``source-inconsistent``
    entry's two expressions differ by more than :data:`CONTRADICTION_RTOL`, the others
    have none.

    Parameters
    ----------
    tables : dict of str to list of dict
        ``{"labNN": rows}`` as ``repro_report.load_tables`` reads them.
    rows : list of dict
        The differences table, as :func:`load` reads it.

    Returns
    -------
    list of str
        One line per problem.
    """
    differing = {_key(name, r) for name, rs in tables.items() for r in rs
                 if r["kind"] == "printed" and r["status"] == "differs-explained"}
    seen = Counter(_key(r["table"], r) for r in rows)
    problems = [f"{k}: printed and differing, but not in {FILE}" for k in sorted(differing)
                if k not in seen]
    problems += [f"{k}: {n} entries" for k, n in seen.items() if n > 1]
    for r in rows:
        k = _key(r["table"], r)
        if k not in differing:
            problems.append(f"{k}: no printed differs-explained row of that name")
        if r["cause"] not in CAUSES:
            problems.append(f"{k}: cause {r['cause']!r} not in {CAUSES}")
        if not r["evidence"].strip():
            problems.append(f"{k}: no evidence")
        exprs = (r["source_says"].strip(), r["source_also_says"].strip())
        if r["cause"] != "source-inconsistent":
            if any(exprs):
                problems.append(f"{k}: only a source-inconsistent entry has expressions")
            continue
        try:
            a, b = (evaluate(e) for e in exprs)
        except ValueError as err:
            problems.append(f"{k}: {err}")
            continue
        if abs(a - b) <= CONTRADICTION_RTOL * max(abs(a), abs(b)):
            problems.append(f"{k}: {exprs[0]} = {a:.4g} and {exprs[1]} = {b:.4g} agree "
                            f"within {CONTRADICTION_RTOL:.0%}: no contradiction")
    return problems


def counts_line(rows: list[dict[str, str]], tables: dict[str, list[dict[str, str]]],
                ecp: set[str]) -> str:
    """Return one sentence: the causes of the ECP manual's differing printed numbers.

    Parameters
    ----------
    rows : list of dict
        The differences table.
    tables : dict of str to list of dict
        The labs' tables (for the count of legible printed numbers).
    ecp : set of str
        Names ``labNN`` of the manual's tables.

    Returns
    -------
    str
        A Markdown bullet line.
    """
    c = Counter(r["cause"] for r in rows if r["table"] in ecp)
    legible = [r for name in ecp for r in tables.get(name, [])
               if r["kind"] == "printed" and r["status"] != "not-determinable"]
    n = len(legible)
    ok = sum(r["status"] in ("reproduced", "approximate") for r in legible)
    others = sum(c[x] for x in CAUSES if x != "source-inconsistent")
    best = ok + others
    return (f"- Why the manual's {sum(c.values())} differ: {c['source-inconsistent']} "
            "contradict other printed numbers of the manual by its own arithmetic (no model "
            f"reproduces both), {c['hardware']} are observations of the real unit that no "
            f"modelled mechanism reconciles with its others, {c['model']} are values the model "
            "computes otherwise than the manual states for its own design. A model that keeps "
            "the numbers the first contradict reproduces at most "
            f"{best} of the {n} ({100 * best / n:.0f} %), and only if it reproduces all "
            f"{others} others.")
