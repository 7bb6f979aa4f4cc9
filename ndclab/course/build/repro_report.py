"""Gather the labs' reproduction tables into the book's report pages and a README summary.

The book gets a summary page (counts by source and kind, a chart of status per lab) and one
page per lab with its rows; the README's summary block comes from the same counting code.
"""

from __future__ import annotations

import csv
import re
import shutil
from collections import Counter
from pathlib import Path
from typing import TYPE_CHECKING

from ndclab.course.build import differences as diffs
from ndclab.course.coursemap import LABS
from ndclab.course.repro import KINDS, STATUSES
from ndclab.rig.style import styled

if TYPE_CHECKING:
    from matplotlib.axes import Axes

__all__ = ["CHART", "LAB_PAGES", "SOURCES", "differences_markdown", "headline",
           "lab_report_markdown", "lab_title", "load_tables", "main", "plot_status_per_lab",
           "readme_block", "status_per_lab",
           "summary_counts", "summary_markdown", "update_readme", "write_report_pages"]


def load_tables(directory: Path) -> dict[str, list[dict[str, str]]]:
    """Read ``labNN.csv`` files of ``directory`` into ``{"labNN": rows}``, sorted.

    Parameters
    ----------
    directory : pathlib.Path
        Folder of the reproduction tables (normally
        :func:`ndclab.course.repro.reproduction_dir`).

    Returns
    -------
    dict of str to list of dict
        ``{"labNN": rows}`` by lab name, each row a ``{column: text}`` record of the CSV.
    """
    return {p.stem: list(csv.DictReader(p.open(encoding="utf-8")))
            for p in sorted(Path(directory).glob("lab[0-9][0-9].csv"))}


SOURCES = ("ECP manual", "O'Brien & O'Brien 2019")


def _source(name: str) -> str:
    lab = next((lab for lab in LABS if lab.number == int(name[3:5])), None)
    return SOURCES[0] if lab is None or lab.ecp else SOURCES[1]


def summary_counts(tables: dict[str, list[dict[str, str]]]) -> dict[tuple[str, str], Counter]:
    """Count the rows by source and kind, then by status.

    The ECP manual is labs 01–10 and 15–18, the paper labs 11–14 (``Lab.ecp``).

    Parameters
    ----------
    tables : dict of str to list of dict
        ``{"labNN": rows}`` as :func:`load_tables` reads them, each row a CSV record keyed
        by :data:`ndclab.course.repro.COLUMNS`.

    Returns
    -------
    dict of (str, str) to collections.Counter
        ``{(source, kind): counts by status}`` for every source and kind (empty counters
        included).
    """
    out = {(src, kind): Counter() for src in SOURCES for kind in KINDS}
    for name, rows in tables.items():
        for r in rows:
            out[_source(name), r["kind"]][r["status"]] += 1
    return out


def _counts_table(counts: dict[tuple[str, str], Counter]) -> list[str]:
    lines = ["| source | kind | " + " | ".join(STATUSES) + " | total |",
             "|---|---|" + "---|" * (len(STATUSES) + 1)]
    for (src, kind), c in counts.items():
        lines.append(f"| {src} | {kind} | " + " | ".join(str(c[s]) for s in STATUSES)
                     + f" | {sum(c.values())} |")
    return lines


def headline(counts: dict[tuple[str, str], Counter]) -> list[str]:
    """One sentence per source: its printed numbers reproduced / approximate / differing.

    Parameters
    ----------
    counts : dict of (str, str) to collections.Counter
        As :func:`summary_counts` returns.

    Returns
    -------
    list of str
        Markdown bullet lines.
    """
    lines = []
    for src in SOURCES:
        c = counts[src, "printed"]
        n = sum(c.values()) - c["not-determinable"]
        if not n:
            continue
        rep, app, dif = c["reproduced"], c["approximate"], c["differs-explained"]
        noun = "number" if n == 1 else "numbers"
        lines.append(f"- **{src}**: of {n} legible printed {noun}, {rep} reproduced "
                     f"({100 * rep / n:.0f} %), {app} approximate ({100 * app / n:.0f} %), "
                     f"{dif} differ with the reason given; {c['not-determinable']} illegible.")
    return lines


_INTRO = (
    "Every number a lab reproduces, next to the source's value. Kinds: `printed`, a number "
    "printed in the source (the *where* column says where); `derived`, the source's own "
    "formula evaluated on its printed numbers (the note gives the formula); `claim`, a "
    "qualitative statement (the note gives the test that decides it). Status: `reproduced`, "
    "within 2 % or within the printed precision (half a unit of the last printed digit); "
    "`approximate`, within 10 %; `differs-explained`, the note gives the reason; "
    "`not-determinable`, the source value is illegible. The labs write these tables when "
    "they run (`data/reproduction/labNN.csv`).")
#: Folder (under the book's ``course/``) of the per-lab report pages, and the chart's file.
LAB_PAGES = "reproduction"
CHART = "reproduction_status.png"
#: Bar colours of the statuses, in :data:`ndclab.course.repro.STATUSES` order.
_STATUS_COLORS = ("#2e7d32", "#9ccc65", "#ef6c00", "#9e9e9e")


def lab_title(name: str) -> str:
    """Return ``"Lab 02: Rigid-body PD and PID control"`` for the table name ``"lab02"``.

    Parameters
    ----------
    name : str
        A table name ``labNN``.

    Returns
    -------
    str
        The lab's number and title (from :data:`ndclab.course.coursemap.LABS`); the number
        alone for a lab the course map does not list.
    """
    lab = {f"lab{lab.number:02d}": lab for lab in LABS}.get(name)
    return f"Lab {name[3:5]}: {lab.title}" if lab else f"Lab {name[3:5]}"


def status_per_lab(tables: dict[str, list[dict[str, str]]]) -> dict[str, Counter]:
    """Count each lab's rows by status.

    Parameters
    ----------
    tables : dict of str to list of dict
        ``{"labNN": rows}`` as :func:`load_tables` reads them.

    Returns
    -------
    dict of str to collections.Counter
        ``{"labNN": counts by status}``, in the order of `tables`.
    """
    return {name: Counter(r["status"] for r in rows) for name, rows in tables.items()}


@styled
def plot_status_per_lab(tables: dict[str, list[dict[str, str]]], ax: Axes | None = None) -> Axes:
    """Draw one horizontal bar per lab, stacked by status, and return the Axes.

    Parameters
    ----------
    tables : dict of str to list of dict
        ``{"labNN": rows}`` as :func:`load_tables` reads them.
    ax : matplotlib.axes.Axes or None
        Axes to draw on; None draws on a new 7.2 x 4.4 inch figure.

    Returns
    -------
    matplotlib.axes.Axes
        The Axes drawn on (Lab 01 at the top).
    """
    import matplotlib.pyplot as plt

    if ax is None:
        _, ax = plt.subplots(figsize=(7.2, 4.4))
    counts = status_per_lab(tables)
    names = list(counts)
    y = list(range(len(names)))
    left = [0] * len(names)
    for status, color in zip(STATUSES, _STATUS_COLORS, strict=True):
        widths = [counts[n][status] for n in names]
        ax.barh(y, widths, left=left, color=color, label=status, height=0.7)
        for i, w in enumerate(widths):
            if w >= 3:
                ax.text(left[i] + w / 2, i, str(w), ha="center", va="center",
                        color="white" if status != "approximate" else "black")
        left = [a + b for a, b in zip(left, widths, strict=True)]
    ax.set_yticks(y, [f"Lab {n[3:5]}" for n in names])
    ax.invert_yaxis()
    ax.set_xlabel("rows of the reproduction table")
    ax.set_xlim(0, max(left, default=1) * 1.02)
    ax.legend(loc="lower right", frameon=False)
    ax.set_title("Status of every reproduced number, per lab")
    for side in ("top", "right"):
        ax.spines[side].set_visible(False)
    return ax


def _cell_text(text: str) -> str:
    """Escape Markdown/MyST punctuation, so that a CSV field shows as typed in a table cell."""
    out = re.sub(r"([\\`*_\[\]<>$|{}~#!&])", r"\\\1", text.strip())
    out = re.sub(r"^([-+])(?=\s)", r"\\\1", out)  # not a list item
    return re.sub(r"^(\d+)([.)])(?=\s)", r"\1\\\2", out)


def _row_cells(r: dict[str, str]) -> list[str]:
    """Return the six cells of one table row: kind, where, source, ndclab, status, note."""
    unit = f" {r['unit']}" if r["unit"] else ""
    where = f"**{_cell_text(r['quantity'])}**\\\n{_cell_text(r['section'])}"
    source = _cell_text(r["source_value"] + unit) if r["source_value"] else "–"
    ndclab = _cell_text(r["ndclab_value"] + unit)
    if r["rel_diff"]:
        ndclab += f"\\\n({100 * float(r['rel_diff']):+.1f} %)"
    label = {"derived": "formula", "claim": "test"}.get(r["kind"], "basis")
    notes = [f"{label}: {r['basis']}" if r["basis"] else "",
             f"OCR: '{r['quote']}'" if r["quote"] else "", r["note"]]
    note = "\\\n".join(_cell_text(x) for x in notes if x.strip())
    return [r["kind"], where, source, ndclab, r["status"], note]


def lab_report_markdown(name: str, rows: list[dict[str, str]]) -> str:
    """Return the report page of one lab: its counts and one readable table of its rows.

    The table (a ``list-table`` of class ``repro-table``) has the columns kind, where
    (quantity and section), source value, ndclab value (with the relative difference),
    status and note (basis, OCR quote and note); ``ndclab.css`` makes it fit the column
    and wrap every cell.

    Parameters
    ----------
    name : str
        The table name ``labNN``.
    rows : list of dict
        Its rows, CSV records keyed by :data:`ndclab.course.repro.COLUMNS`.

    Returns
    -------
    str
        The Markdown page, for ``course/reproduction/labNN.md``.
    """
    lab = {f"lab{lab.number:02d}": lab for lab in LABS}.get(name)
    title = lab_title(name)
    counts = Counter(r["status"] for r in rows)
    link = f"[{title}](../../labs/{lab.slug}.ipynb)" if lab else title
    where = f" of {lab.source}" if lab else ""
    tally = ", ".join(f"{counts[s]} {s}" for s in STATUSES if counts[s])
    lines = [f"# Lab {name[3:5]} reproduction", "",
             f"The numbers{where} that {link} reproduces, with ndclab's value for the manual's "
             f"apparatus: {len(rows)} rows, {tally}. Kinds and statuses are explained in the "
             "[reproduction report](../reproduction.md); the rows come from "
             f"`data/reproduction/{name}.csv`.", "",
             "```{list-table}", ":header-rows: 1", ":class: repro-table",
             ":widths: 9 20 12 14 12 33", "",
             "* - kind", "  - where", "  - source", "  - ndclab", "  - status", "  - note"]
    for r in rows:
        first, *rest = _row_cells(r)
        lines.append(f"* - {first}")
        for cell in rest:
            lines.append("  - " + cell.replace("\n", "\n    "))
    lines += ["```", ""]
    return "\n".join(lines)


def _why_lines(tables: dict[str, list[dict[str, str]]],
               differences: list[dict[str, str]] | None) -> list[str]:
    if not differences:
        return []
    ecp = {name for name in tables if _source(name) == SOURCES[0]}
    return [diffs.counts_line(differences, tables, ecp)]


def differences_markdown(rows: list[dict[str, str]]) -> list[str]:
    """Return the report section *Why printed numbers differ*, one table row per entry.

    Parameters
    ----------
    rows : list of dict
        The differences table (:func:`ndclab.course.build.differences.load`).

    Returns
    -------
    list of str
        Markdown lines (a ``list-table`` of class ``repro-table``); a ``source-inconsistent``
        entry shows its two expressions with their values.
    """
    lines = ["## Why printed numbers differ", "",
             f"Every differing printed number, with its cause (`data/reproduction/{diffs.FILE}`, "
             "checked by the tests): `source-inconsistent` shows two of the source's own "
             "readings of one quantity that differ, `hardware` observations are discussed on "
             "the Calibration page, `model` rows give the computation.", "",
             "```{list-table}", ":header-rows: 1", ":class: repro-table",
             ":widths: 10 22 16 52", "",
             "* - lab", "  - where", "  - cause", "  - evidence"]
    for r in rows:
        evidence = _cell_text(r["evidence"])
        if r["cause"] == "source-inconsistent":
            a, b = (diffs.evaluate(r[k]) for k in ("source_says", "source_also_says"))
            evidence += (f"\\\n`{r['source_says']}` = {a:.4g} against "
                         f"`{r['source_also_says']}` = {b:.4g}")
        where = f"**{_cell_text(r['quantity'])}**\\\n{_cell_text(r['section'])}"
        lines += [f"* - {r['table']}", *(f"  - {c}".replace("\n", "\n    ")
                                         for c in (where, r["cause"], evidence))]
    return lines + ["```", ""]


def summary_markdown(tables: dict[str, list[dict[str, str]]], chart: str | None = CHART,
                     differences: list[dict[str, str]] | None = None) -> str:
    """Return the summary page: counts by source and kind, the chart, one line per lab.

    The headline sentences and the counts table are those of :func:`readme_block` (the same
    code), so the README and the book agree.

    Parameters
    ----------
    tables : dict of str to list of dict
        ``{"labNN": rows}`` as :func:`load_tables` reads them, each row a CSV record keyed
        by :data:`ndclab.course.repro.COLUMNS`.
    chart : str or None
        File name of the status chart next to the page (:func:`plot_status_per_lab`);
        None leaves it out.
    differences : list of dict or None
        The causes of the differing printed numbers
        (:func:`ndclab.course.build.differences.load`); None leaves their line and section
        out.

    Returns
    -------
    str
        The Markdown page "Reproduction report", for ``course/reproduction.md``.
    """
    counts = summary_counts(tables)
    lines = ["# Reproduction report", "", _INTRO + " Each lab has a page with all of its rows.",
             "", *headline(counts), *_why_lines(tables, differences), "",
             "```{container} repro-counts", "",
             *_counts_table(counts), "```", "",
             "## Status per lab", ""]
    if chart:
        lines += [f"```{{figure}} {chart}", ":width: 720px",
                  ":alt: one bar per lab, its rows stacked by status", "",
                  "Rows of each lab's reproduction table by status.", "```", ""]
    lines += ["```{container} repro-counts repro-labs", "",
              "| lab | rows | " + " | ".join(STATUSES) + " |",
              "|---|---|" + "---|" * len(STATUSES)]
    for name, c in status_per_lab(tables).items():
        lines.append(f"| [{lab_title(name)}]({LAB_PAGES}/{name}.md) | {sum(c.values())} | "
                     + " | ".join(str(c[s]) for s in STATUSES) + " |")
    lines += ["```", ""]
    if differences:
        lines += differences_markdown(differences)
    return "\n".join(lines)


def write_report_pages(course_dir: Path, tables: dict[str, list[dict[str, str]]],
                       differences: list[dict[str, str]] | None = None) -> list[Path]:
    """Write the summary page, its chart and one page per lab into the book's ``course/``.

    ``course/reproduction.md``, ``course/reproduction_status.png`` (drawn at 200 dpi: sharp
    at 2x) and ``course/reproduction/labNN.md``; the folder of lab pages is emptied first,
    so a table that is gone leaves no stale page.

    Parameters
    ----------
    course_dir : pathlib.Path
        The book's ``course`` folder.
    tables : dict of str to list of dict
        ``{"labNN": rows}`` as :func:`load_tables` reads them.
    differences : list of dict or None
        The causes of the differing printed numbers, for the summary page.

    Returns
    -------
    list of pathlib.Path
        The written files, the summary page first.
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    course_dir = Path(course_dir)
    pages = course_dir / LAB_PAGES
    if pages.exists():
        shutil.rmtree(pages)
    pages.mkdir(parents=True)
    fig, ax = plt.subplots(figsize=(7.2, 0.8 + 0.3 * len(tables)))
    plot_status_per_lab(tables, ax=ax)
    fig.tight_layout()
    fig.savefig(course_dir / CHART, dpi=200)
    plt.close(fig)
    summary = course_dir / "reproduction.md"
    summary.write_text(summary_markdown(tables, differences=differences), encoding="utf-8")
    written = [summary, course_dir / CHART]
    for name, rows in tables.items():
        page = pages / f"{name}.md"
        page.write_text(lab_report_markdown(name, rows), encoding="utf-8")
        written.append(page)
    return written


README_START = "<!-- reproduction-summary:start -->"
README_END = "<!-- reproduction-summary:end -->"


def readme_block(tables: dict[str, list[dict[str, str]]],
                 differences: list[dict[str, str]] | None = None) -> str:
    """Return the README's summary: counts by status for the manual and the paper.

    Parameters
    ----------
    tables : dict of str to list of dict
        ``{"labNN": rows}`` as :func:`load_tables` reads them, each row a CSV record keyed
        by :data:`ndclab.course.repro.COLUMNS`.
    differences : list of dict or None
        The causes of the differing printed numbers; None leaves their line out.

    Returns
    -------
    str
        The Markdown block, from :data:`README_START` to :data:`README_END`.
    """
    counts = summary_counts(tables)
    lines = [README_START, "",
             "How many of the sources' numbers the labs reproduce (generated from "
             "`data/reproduction/labNN.csv` by `make notebooks`; kinds, rules and every row in "
             "the book's *Reproduction report*). Only `printed` rows are numbers of the "
             "sources; `derived` rows evaluate the source's formulas on its numbers, `claim` "
             "rows test its qualitative statements:", ""]
    lines += (headline(counts) + _why_lines(tables, differences) + [""]
              + _counts_table(counts) + ["", README_END])
    return "\n".join(lines)


def update_readme(readme: Path, tables: dict[str, list[dict[str, str]]],
                  differences: list[dict[str, str]] | None = None) -> bool:
    """Rewrite the summary block of ``readme`` in place; return True if it changed.

    Parameters
    ----------
    readme : pathlib.Path
        The README; it must hold a :data:`README_START` ... :data:`README_END` block.
    tables : dict of str to list of dict
        ``{"labNN": rows}`` as :func:`load_tables` reads them, each row a CSV record keyed
        by :data:`ndclab.course.repro.COLUMNS`.
    differences : list of dict or None
        The causes of the differing printed numbers.

    Returns
    -------
    bool
        Whether the file was rewritten (False: the block was already up to date).

    Raises
    ------
    ValueError
        If `readme` has no summary block.
    """
    text = readme.read_text(encoding="utf-8")
    if README_START not in text or README_END not in text:
        raise ValueError(f"{readme} has no {README_START} ... {README_END} block")
    head, rest = text.split(README_START, 1)
    _, tail = rest.split(README_END, 1)
    new = head + readme_block(tables, differences) + tail
    changed = new != text
    if changed:
        readme.write_text(new, encoding="utf-8")
    return changed


def main(argv: list[str] | None = None) -> int:
    """Run ``python -m ndclab.course.build.repro_report --readme README.md``.

    Updates the README's summary from the tables of
    :func:`ndclab.course.repro.reproduction_dir` and prints whether it changed.

    Parameters
    ----------
    argv : list of str or None
        Command-line arguments without the program name; None reads ``sys.argv[1:]``.

    Returns
    -------
    int
        The exit status, 0.
    """
    import argparse

    from ndclab.course.repro import reproduction_dir

    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--readme", type=Path, required=True)
    args = parser.parse_args(argv)
    folder = reproduction_dir()
    changed = update_readme(args.readme, load_tables(folder), diffs.load(folder / diffs.FILE))
    print(f"{args.readme}: reproduction summary {'updated' if changed else 'unchanged'}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
