"""Lab-report templates: one plain-Jupyter notebook per lab, generated from the lab itself.

A template (``NN_report.ipynb``, written by ``make handouts`` next to the lab's PDF) has the
lab's title and a line for the student's name and unit, a **results table** with one row per
answer of every graded exercise, one cell per **figure** of the procedure to paste the
student's own figure into, the lab's **questions** (text of the lab, without the solutions),
each followed by an answer cell, and a closing *Conclusions* cell. It holds markdown cells
only: it needs no kernel and runs nothing.
"""

from __future__ import annotations

import re
from pathlib import Path

import nbformat
from nbformat import NotebookNode

from ndclab.course.edition import DROPPED_TAGS, is_solution
from ndclab.course.exercises import exercises, is_exercise
from ndclab.course.myst import equation_numbers, to_jupyter_markdown

__all__ = ["REPORT_SUFFIX", "TEMPLATE_TAG", "lab_questions", "report_template",
           "write_report_templates"]

#: File name of a lab's template: ``02_report.ipynb`` for ``02_rigid_body_pd_pid.ipynb``.
REPORT_SUFFIX = "_report.ipynb"
#: Tag of every cell of a template (and ``metadata.ndclab.report_template`` is the lab).
TEMPLATE_TAG = "report-template"
_QUESTIONS_HEADING = re.compile(r"^##\s+Questions\b", re.M)
_START = re.compile(r"^\*\*(?:Optional exercise [A-Z0-9]{1,2}|Question(?: [A-Z0-9]{1,2})?"
                    r"|[A-Z0-9]{1,2})[.):]", re.M)
_HEADING = re.compile(r"^(#{2,4})\s+(.+)$", re.M)


def _tags(cell) -> set[str]:
    return set(cell.get("metadata", {}).get("tags", []))


def _cell(source: str) -> NotebookNode:
    cell = nbformat.v4.new_markdown_cell(source)
    cell.metadata["tags"] = [TEMPLATE_TAG]
    return cell


def _title(nb: NotebookNode, lab: int) -> str:
    for cell in nb.cells:
        m = re.search(r"^#\s+(.+)$", cell.source, re.M) if cell.cell_type == "markdown" else None
        if m:
            return m.group(1).strip()
    return f"Lab {lab:02d}"


def lab_questions(nb: NotebookNode, lab: int) -> list[str]:
    """Return the lab's questions, one Markdown text each, as plain Jupyter markdown.

    The questions are the markdown cells of the section "Questions and exercises" that are
    neither solutions nor left out of the student edition, split where a question starts
    (``**A.**``, ``**Question.**``, ``**Optional exercise B: ...**``); a text before the
    first question (an introduction) is kept as an item of its own. MyST is turned into
    Jupyter markdown with the lab's equation numbers.

    Parameters
    ----------
    nb : nbformat.NotebookNode
        An instructor notebook from ``labs/``.
    lab : int
        The lab number (for equation numbers ``(lab.n)``).

    Returns
    -------
    list of str
        The questions in order; empty for a lab without a questions section.
    """
    numbers = equation_numbers([c.source for c in nb.cells if c.cell_type == "markdown"], lab)
    texts, inside = [], False
    for cell in nb.cells:
        if cell.cell_type != "markdown":
            continue
        heading = re.match(r"^##\s", cell.source)
        if heading:
            inside = bool(_QUESTIONS_HEADING.match(cell.source))
        if not inside or is_solution(cell) or DROPPED_TAGS & _tags(cell):
            continue
        body = "\n".join(ln for ln in cell.source.splitlines() if not ln.startswith("## "))
        body = to_jupyter_markdown(body, numbers).strip()
        cuts = [m.start() for m in _START.finditer(body)]
        parts = [body[a:b].strip() for a, b in zip([0, *cuts], [*cuts, len(body)], strict=True)]
        texts += [p for p in parts if p]
    return texts


def _figure_sections(nb: NotebookNode) -> list[str]:
    """Return the section heading above each figure that the student's procedure draws."""
    sections, current = [], ""
    for cell in nb.cells:
        if cell.cell_type == "markdown":
            found = _HEADING.findall(cell.source)
            if found:
                current = found[-1][1].strip()
            continue
        if is_solution(cell) or is_exercise(cell) or (DROPPED_TAGS | {"widget"}) & _tags(cell):
            continue
        for out in cell.get("outputs", []):
            if {"image/png", "image/svg+xml", "image/jpeg"} & set(out.get("data", {})):
                sections.append(current)
    return sections


def report_template(nb: NotebookNode, lab: int, worksheet: str = "") -> NotebookNode:
    """Return the lab-report template of one lab (markdown cells only).

    Parameters
    ----------
    nb : nbformat.NotebookNode
        An instructor notebook from ``labs/`` (its stored outputs tell which cells draw
        figures).
    lab : int
        The lab number.
    worksheet : str
        File name of the lab's worksheet, named in the introduction.

    Returns
    -------
    nbformat.NotebookNode
        The template: title and student line, results table, figures, questions with
        answer cells, conclusions. ``metadata.ndclab.report_template`` is `lab`.
    """
    title = _title(nb, lab)
    numbers = equation_numbers([c.source for c in nb.cells if c.cell_type == "markdown"], lab)
    of = f" `{worksheet}`" if worksheet else ""
    m = re.match(r"Lab (\d+):\s*(.+)", title)
    heading = f"Lab {m.group(1)} report: {m.group(2)}" if m else f"Report: {title}"
    cells = [_cell(f"# {heading}\n\n**Student:** \n\n**Unit:** \n\n**Date:** \n\n"
                   f"Fill this template in after working through the lab's worksheet{of}: "
                   "copy the values your worksheet printed into the results table, paste your "
                   "figures, and answer the questions with your unit's numbers. Double-click "
                   "a cell to edit it.")]
    rows = [f"| {ex.id} | `{name}` | | |" for ex in exercises(nb) for name in ex.answers]
    head = ["| exercise | answer | your value | unit, remark |", "|---|---|---|---|"]
    if rows:
        intro = ("One row per answer of the lab's graded exercises, in the worksheet's "
                 "order (the check line of each exercise says which answer is which).")
    else:
        intro = "This lab has no graded exercise: note the numbers you measured."
        rows = ["| | | | |"] * 3
    cells.append(_cell("## Results\n\n" + intro + "\n\n" + "\n".join(head + rows)))
    sections = _figure_sections(nb)
    cells.append(_cell("## Figures\n\n" + (
        f"The worksheet draws {len(sections)} figures. Paste each of yours into its cell "
        "(in edit mode, paste a copied image or drag a PNG file onto the cell) and say in a "
        "sentence what it shows." if sections else "The worksheet draws no figure.")))
    for k, section in enumerate(sections, 1):
        where = f" ({to_jupyter_markdown(section, numbers)})" if section else ""
        cells.append(_cell(f"**Figure {k}**{where}. *Paste your figure here.*\n\n"
                           "*What it shows:*"))
    questions = lab_questions(nb, lab)
    cells.append(_cell("## Questions\n\n" + (
        "The lab's questions, each followed by a cell for your answer: give the numbers "
        "you measured on your unit and the reasoning." if questions else
        "This lab has no questions section: note what surprised you in each part.")))
    for q in questions:
        cells.append(_cell(q))
        if _START.match(q):
            cells.append(_cell("**Your answer.** *Write it here.*"))
    cells.append(_cell("## Conclusions\n\n*What did the lab show? Three or four sentences, "
                       "each with the numbers that support it.*"))
    out = nbformat.v4.new_notebook()
    out.cells = cells
    out.metadata["kernelspec"] = {"name": "python3", "display_name": "Python 3",
                                  "language": "python"}
    out.metadata["ndclab"] = {"report_template": lab}
    return out


def write_report_templates(labs_dir: str | Path, out_dir: str | Path) -> list[Path]:
    """Write ``NN_report.ipynb`` for every lab ``NN_*.ipynb`` of ``labs_dir`` into ``out_dir``.

    Parameters
    ----------
    labs_dir : str or pathlib.Path
        Folder of the instructor notebooks (``labs/``).
    out_dir : str or pathlib.Path
        Output folder, created if missing; templates already there are replaced.

    Returns
    -------
    list of pathlib.Path
        The written templates, in lab order.
    """
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    written = []
    for path in sorted(Path(labs_dir).glob("[0-9][0-9]_*.ipynb")):
        lab = int(path.name[:2])
        nb = nbformat.read(path, as_version=4)
        dst = out_dir / f"{path.name[:2]}{REPORT_SUFFIX}"
        nbformat.write(report_template(nb, lab, worksheet=path.name), dst)
        written.append(dst)
    return written
