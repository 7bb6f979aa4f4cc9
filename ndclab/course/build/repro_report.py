"""Gather every lab's reproduction table into one book page and a README summary."""

from __future__ import annotations

import csv
from collections import Counter
from pathlib import Path

from ndclab.course.coursemap import LABS
from ndclab.course.repro import KINDS, STATUSES

__all__ = ["SOURCES", "headline", "load_tables", "main", "readme_block", "report_markdown",
           "summary_counts", "update_readme"]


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
    return SOURCES[0] if int(name[3:5]) <= 10 else SOURCES[1]


def summary_counts(tables: dict[str, list[dict[str, str]]]) -> dict[tuple[str, str], Counter]:
    """Count the rows by source and kind, then by status.

    The ECP manual is labs 01–10, the paper labs 11–14.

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


def report_markdown(tables: dict[str, list[dict[str, str]]]) -> str:
    """Return the book page: overall counts, then one table per lab linking back to the lab.

    Parameters
    ----------
    tables : dict of str to list of dict
        ``{"labNN": rows}`` as :func:`load_tables` reads them, each row a CSV record keyed
        by :data:`ndclab.course.repro.COLUMNS`.

    Returns
    -------
    str
        The Markdown page "Reproduction report".
    """
    slugs = {f"lab{lab.number:02d}": lab for lab in LABS}
    lines = ["# Reproduction report", "",
             "Every number a lab reproduces, next to the source's value. Kinds: `printed`, a "
             "number printed in the source (the section column says where); `derived`, the "
             "source's own formula evaluated on its printed numbers (basis: the formula); "
             "`claim`, a qualitative statement (basis: the test that decides it). Status: "
             "`reproduced`, within 2 % or within the printed precision (half a unit of the "
             "last printed digit); `approximate`, within 10 %; `differs-explained`, the note "
             "gives the reason; `not-determinable`, the source value is illegible. The labs "
             "write these tables when they run (`data/reproduction/labNN.csv`).", ""]
    counts = summary_counts(tables)
    lines += headline(counts) + [""] + _counts_table(counts) + [""]
    for name, rows in tables.items():
        lab = slugs.get(name)
        title = f"Lab {name[3:5]}: {lab.title}" if lab else name
        link = f"[{title}](../labs/{lab.slug}.ipynb)" if lab else title
        lines += [f"## {link}", "",
                  "| where | kind | quantity | unit | source | ndclab | rel. diff | status | "
                  "note |",
                  "|---|---|---|---|---|---|---|---|---|"]
        for r in rows:
            rel = f"{100 * float(r['rel_diff']):+.1f} %" if r["rel_diff"] else ""
            extra = [f"{r['kind']}: {r['basis']}" if r["basis"] else "",
                     f"OCR: '{r['quote']}'" if r["quote"] else "", r["note"]]
            note = "; ".join(x for x in extra if x).replace("|", "/")
            lines.append(f"| {r['section']} | {r['kind']} | {r['quantity']} | {r['unit']} | "
                         f"{r['source_value']} | {r['ndclab_value']} | {rel} | {r['status']} | "
                         f"{note} |")
        lines.append("")
    return "\n".join(lines)


README_START = "<!-- reproduction-summary:start -->"
README_END = "<!-- reproduction-summary:end -->"


def readme_block(tables: dict[str, list[dict[str, str]]]) -> str:
    """Return the README's summary: counts by status for the manual and the paper.

    Parameters
    ----------
    tables : dict of str to list of dict
        ``{"labNN": rows}`` as :func:`load_tables` reads them, each row a CSV record keyed
        by :data:`ndclab.course.repro.COLUMNS`.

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
    lines += headline(counts) + [""] + _counts_table(counts) + ["", README_END]
    return "\n".join(lines)


def update_readme(readme: Path, tables: dict[str, list[dict[str, str]]]) -> bool:
    """Rewrite the summary block of ``readme`` in place; return True if it changed.

    Parameters
    ----------
    readme : pathlib.Path
        The README; it must hold a :data:`README_START` ... :data:`README_END` block.
    tables : dict of str to list of dict
        ``{"labNN": rows}`` as :func:`load_tables` reads them, each row a CSV record keyed
        by :data:`ndclab.course.repro.COLUMNS`.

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
    new = head + readme_block(tables) + tail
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
    changed = update_readme(args.readme, load_tables(reproduction_dir()))
    print(f"{args.readme}: reproduction summary {'updated' if changed else 'unchanged'}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
