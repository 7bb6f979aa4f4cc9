"""The coverage table: every step, question, figure and suggestion of the sources -> lab and cell.

``data/coverage.csv`` lists each item of the ECP manual's chapter 6i (procedure steps,
questions, figures, optional experiments, the §6.11i suggestions) and of the paper (claims,
figures), with the lab that covers it and an *anchor*: a piece of text that occurs in that
lab's notebook (a heading, "Step 7", "Exercise 2.3"...), so that a reader finds the cell and a
test finds a stale row. Items a lab does not cover say why. The book page is generated from
the file, so a gap is visible.
"""

from __future__ import annotations

import csv
import json
from collections import Counter
from dataclasses import dataclass
from pathlib import Path

from ndclab.course.coursemap import LABS

__all__ = ["COLUMNS", "KINDS", "STATUSES", "CoverageRow", "coverage_markdown", "load_coverage",
           "stale_anchors"]

#: Columns of ``data/coverage.csv``, in order.
COLUMNS = ("source", "section", "kind", "item", "what", "lab", "anchor", "status", "reason")
#: What an item of the source is.
KINDS = ("step", "question", "figure", "optional", "suggestion", "claim")
#: How far a lab covers it.
STATUSES = ("covered", "partial", "not covered")
_SOURCES = ("ECP", "paper")


@dataclass(frozen=True)
class CoverageRow:
    """One item of a source and where the course covers it.

    Attributes
    ----------
    source : str
        ``"ECP"`` (the Model 205 supplement) or ``"paper"`` (O'Brien & O'Brien 2019).
    section : str
        Section of the source, e.g. ``"6.2i"`` or ``"§4.2"``.
    kind : str
        One of :data:`KINDS`.
    item : str
        The item as the source names it: ``"Step 3"``, ``"Question B"``, ``"Fig. 6.2-1i"``.
    what : str
        What the item asks or shows, in a few words.
    lab : int or None
        Number of the lab that covers it; None when no lab does.
    anchor : str
        Text that occurs in the lab's notebook where the item is done (empty without a lab).
    status : str
        One of :data:`STATUSES`.
    reason : str
        Why an item is partial or not covered (required then), or a remark.
    """

    source: str
    section: str
    kind: str
    item: str
    what: str
    lab: int | None
    anchor: str
    status: str
    reason: str

    def __post_init__(self) -> None:
        where = f"{self.section} {self.item}"
        if self.source not in _SOURCES:
            raise ValueError(f"{where}: source={self.source!r} must be one of {_SOURCES}")
        if self.kind not in KINDS:
            raise ValueError(f"{where}: kind={self.kind!r} must be one of {KINDS}")
        if self.status not in STATUSES:
            raise ValueError(f"{where}: status={self.status!r} must be one of {STATUSES}")
        if self.lab is not None and self.lab not in {lab.number for lab in LABS}:
            raise ValueError(f"{where}: lab={self.lab!r} is not a lab of the course")
        if self.status != "not covered" and (self.lab is None or not self.anchor):
            raise ValueError(f"{where}: status={self.status!r} needs a lab and an anchor")
        if self.status != "covered" and not self.reason:
            raise ValueError(f"{where}: status={self.status!r} needs a reason")


def load_coverage(path: str | Path) -> list[CoverageRow]:
    """Read and validate ``data/coverage.csv``.

    Parameters
    ----------
    path : str or pathlib.Path
        The CSV file, with the header :data:`COLUMNS`.

    Returns
    -------
    list of CoverageRow
        The rows in file order.

    Raises
    ------
    ValueError
        If the header differs from :data:`COLUMNS` or a row is invalid (the message names
        the section and item).
    """
    with Path(path).open(encoding="utf-8", newline="") as f:
        reader = csv.DictReader(f)
        if tuple(reader.fieldnames or ()) != COLUMNS:
            raise ValueError(f"{path}: header {reader.fieldnames!r} must be {COLUMNS!r}")
        rows = []
        for r in reader:
            lab = r["lab"].strip()
            rows.append(CoverageRow(
                r["source"].strip(), r["section"].strip(), r["kind"].strip(), r["item"].strip(),
                r["what"].strip(), int(lab) if lab else None, r["anchor"].strip(),
                r["status"].strip(), r["reason"].strip()))
    return rows


def _lab_text(path: Path) -> str:
    nb = json.loads(path.read_text(encoding="utf-8"))
    return "\n".join("".join(c["source"]) for c in nb["cells"])


def stale_anchors(rows: list[CoverageRow], labs_dir: str | Path) -> list[str]:
    """Return one message per row whose anchor text is not in its lab's notebook.

    Parameters
    ----------
    rows : list of CoverageRow
        Rows as :func:`load_coverage` reads them.
    labs_dir : str or pathlib.Path
        Folder of the lab notebooks (``labs/``).

    Returns
    -------
    list of str
        ``"<section> <item>: anchor '<text>' not in labs/NN_x.ipynb"`` messages; empty when
        every anchor is found.
    """
    slugs = {lab.number: lab.slug for lab in LABS}
    texts: dict[int, str] = {}
    bad = []
    for r in rows:
        if r.lab is None:
            continue
        path = Path(labs_dir) / f"{slugs[r.lab]}.ipynb"
        if r.lab not in texts:
            texts[r.lab] = _lab_text(path) if path.exists() else ""
        if r.anchor not in texts[r.lab]:
            bad.append(f"{r.section} {r.item}: anchor {r.anchor!r} not in {path}")
    return bad


def _cell(text: str) -> str:
    return text.replace("|", "\\|").replace("\n", " ")


def coverage_markdown(rows: list[CoverageRow]) -> str:
    """Return the book page "Coverage of the sources".

    A summary (items by source and kind, how many covered, partial, not covered), then one
    table per section: item, what, lab (linked) and the anchor to look for, status, reason.

    Parameters
    ----------
    rows : list of CoverageRow
        Rows as :func:`load_coverage` reads them.

    Returns
    -------
    str
        The Markdown page, ending with a newline.
    """
    slugs = {lab.number: lab.slug for lab in LABS}
    lines = ["# Coverage of the sources", "",
             "Every procedure step, question, figure and optional experiment of the ECP "
             "manual's chapter 6i, the suggestions of its §6.11i and the paper's claims and "
             "figures, with the lab that covers each and the text to look for in it. Generated "
             "from `data/coverage.csv`; a test checks that every anchor is still in its lab.",
             "", "| source | kind | items | covered | partial | not covered |",
             "|---|---|---|---|---|---|"]
    counts: dict[tuple[str, str], Counter] = {}
    for r in rows:
        counts.setdefault((r.source, r.kind), Counter())[r.status] += 1
    for (source, kind), c in sorted(counts.items(), key=lambda kv: (
            _SOURCES.index(kv[0][0]), KINDS.index(kv[0][1]))):
        total = sum(c.values())
        lines.append(f"| {source} | {kind} | {total} | {c['covered']} | {c['partial']} | "
                     f"{c['not covered']} |")
    sections: dict[tuple[str, str], list[CoverageRow]] = {}
    for r in rows:
        sections.setdefault((r.source, r.section), []).append(r)
    for (source, section), items in sections.items():
        title = f"ECP manual §{section.lstrip('§')}" if source == "ECP" else f"Paper {section}"
        lines += ["", f"## {title}", "", "| item | what | lab | look for | status | reason |",
                  "|---|---|---|---|---|---|"]
        for r in items:
            lab = (f"[{r.lab:02d}](../labs/{slugs[r.lab]}.ipynb)" if r.lab is not None
                   else "-")
            anchor = f"“{_cell(r.anchor)}”" if r.anchor else "-"
            lines.append(f"| {_cell(r.item)} | {_cell(r.what)} | {lab} | {anchor} | "
                         f"{r.status} | {_cell(r.reason) or '-'} |")
    return "\n".join(lines) + "\n"
