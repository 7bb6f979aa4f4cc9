"""Reproduction tables: each number a lab reproduces, next to the source's value."""

from __future__ import annotations

import csv
import math
import os
import re
from dataclasses import dataclass, field
from pathlib import Path

from ndclab import validate
from ndclab.course import _checks

__all__ = ["COLUMNS", "KINDS", "STATUSES", "Comparison", "ReproTable", "classify",
           "printed_half_unit", "reproduction_dir"]

COLUMNS = ("section", "kind", "quantity", "unit", "source_value", "ndclab_value", "rel_diff",
           "status", "basis", "quote", "note")
#: ``printed``: a number printed in the source (section names where); ``derived``: computed
#: by the source's own formula from printed numbers (``basis`` gives the formula); ``claim``:
#: a qualitative statement of the source (``basis`` gives the test that decides it).
KINDS = ("printed", "derived", "claim")
STATUSES = ("reproduced", "approximate", "differs-explained", "not-determinable")
REPRODUCED_RTOL = 0.02
APPROXIMATE_RTOL = 0.10


def printed_half_unit(value: float, printed: str = "") -> float:
    """Half a unit in the last digit of `value` as printed.

    The digits come from `printed` (the OCR text of the number, e.g. ``"Kv = .010"``) when a
    number in it equals `value`, else from the shortest decimal form of `value`, which
    drops trailing zeros (``0.010`` reads as ``0.01``).

    Parameters
    ----------
    value : float
        A number as the source prints it, e.g. ``0.04`` or ``200000``.
    printed : str
        The text that prints it, optional.

    Returns
    -------
    float
        ``0.005`` for ``0.04``, ``0.5`` for ``12`` or ``200000`` (trailing zeros of an
        integer count as printed digits, the conservative reading), ``0.0005`` for
        ``printed=".010"``.

    Examples
    --------
    >>> printed_half_unit(0.04), printed_half_unit(16.13), printed_half_unit(200000)
    (0.005, 0.005, 0.5)
    >>> printed_half_unit(0.01, "Kv = .010")
    0.0005
    """
    validate.real(value, "value")
    validate.text(printed, "printed")
    for token in re.findall(r"\d*\.\d+|\d+", printed.replace(",", "")):
        if abs(float(token) - abs(float(value))) <= 1e-12 * max(1.0, abs(float(value))):
            decimals = len(token.split(".")[1]) if "." in token else 0
            return 0.5 * 10.0 ** (-decimals)
    text = repr(float(value)).lower()
    if "e" in text:
        mant, exp = text.split("e")
        decimals = len(mant.split(".")[1].rstrip("0")) if "." in mant else 0
        return 0.5 * 10.0 ** (int(exp) - decimals)
    decimals = len(text.split(".")[1].rstrip("0")) if "." in text else 0
    return 0.5 * 10.0 ** (-decimals)


def classify(source_value: float | None, ndclab_value: float,
             printed: str = "") -> tuple[float | None, str]:
    """Return the relative difference and status of one comparison, by the course's rules.

    ``reproduced`` within 2 % or within the precision the source prints (half a unit of
    its last digit: 0.044 reproduces a printed 0.04), ``approximate`` within 10 %, otherwise
    ``differs-explained`` (the caller must give the reason); ``not-determinable`` when the
    source value is illegible (``None``).

    Parameters
    ----------
    source_value : float or None
        The source's number; None where it is illegible.
    ndclab_value : float
        The value ndclab computes, finite.
    printed : str
        The OCR text of the source's number, if known: its digits set the precision.

    Returns
    -------
    rel_diff : float or None
        ``(ndclab - source) / |source|`` (``|ndclab|`` when the source value is 0); None when
        the source value is None.
    status : str
        One of :data:`STATUSES`.

    Examples
    --------
    >>> rel, status = classify(17.4, 17.41)
    >>> print(f"{rel:.5f} {status}")
    0.00057 reproduced
    >>> classify(0.04, 0.044)[1], classify(12, 12.4)[1], classify(12, 13.0)[1]
    ('reproduced', 'reproduced', 'approximate')
    >>> classify(None, 3.0)
    (None, 'not-determinable')
    """
    validate.text(printed, "printed")
    if source_value is not None:
        validate.real(source_value, "source_value")
    validate.real(ndclab_value, "ndclab_value")
    if source_value is None:
        return None, "not-determinable"
    if not math.isfinite(ndclab_value):
        raise ValueError(f"{ndclab_value=} must be finite")
    if source_value == 0:
        rel = abs(ndclab_value)
    else:
        rel = (ndclab_value - source_value) / abs(source_value)
    if abs(rel) <= REPRODUCED_RTOL or (
            abs(ndclab_value - source_value)
            <= printed_half_unit(source_value, printed) * (1 + 1e-9)):
        return rel, "reproduced"
    if abs(rel) <= APPROXIMATE_RTOL:
        return rel, "approximate"
    return rel, "differs-explained"


@dataclass(frozen=True)
class Comparison:
    """One reproduced quantity.

    Attributes
    ----------
    section, quantity, unit : str
        Where the source states it (section and step, equation, figure or table), what it
        is, and its unit.
    source_value : float or None
        The source's number; None where it is illegible.
    ndclab_value : float
        The value ndclab computes.
    rel_diff : float or None
        ``(ndclab - source) / |source|``.
    status : str
        One of :data:`STATUSES`.
    note : str
        The reason for a difference, or a remark.
    kind : str
        One of :data:`KINDS`.
    basis : str
        For ``derived``, the source's formula; for ``claim``, the test that decides it.
    quote : str
        For a ``printed`` number that the OCR text does not show literally, the text it
        does show at that place (e.g. ``"10.4x104"``); the note gives the reading.
    """

    section: str
    quantity: str
    unit: str
    source_value: float | None
    ndclab_value: float
    rel_diff: float | None
    status: str
    note: str = ""
    kind: str = "printed"
    basis: str = ""
    quote: str = ""

    def line(self) -> str:
        """Return a one-line, fixed-precision summary for printing in a lab.

        Returns
        -------
        str
            Quantity, ndclab value and unit, source value (``illegible`` or ``(claim)`` when
            there is none), relative difference in % when known, and the status.
        """
        if self.source_value is not None:
            src = f"{self.source_value:.4g}"
        else:
            src = "illegible" if self.status == "not-determinable" else "(claim)"
        rel = "" if self.rel_diff is None else f", {100 * self.rel_diff:+.1f} %"
        tag = "" if self.kind == "printed" else f" {self.kind}"
        return (f"{self.quantity:<28} ndclab {self.ndclab_value:>10.4g} {self.unit:<10} "
                f"source {src:>9}{rel}  [{self.status}{tag}]")


@dataclass
class ReproTable:
    """Collects a lab's comparisons and writes ``data/reproduction/<lab>.csv``.

    Attributes
    ----------
    lab : str
        Table name, e.g. ``"lab01"``.
    rows : list of Comparison
        The comparisons added so far.

    Examples
    --------
    >>> t = ReproTable("lab99")
    >>> print(t.add("§6.1i", "khw", "", 17.4, 17.41).line())
    khw                          ndclab      17.41            source      17.4, +0.1 %  [reproduced]
    """

    lab: str
    rows: list[Comparison] = field(default_factory=list)

    def __post_init__(self):
        if not validate.text(self.lab, "lab", blank_ok=False).isidentifier():
            raise ValueError(f"lab={self.lab!r} must be a file stem like 'lab02'")

    def add(self, section: str, quantity: str, unit: str, source_value: float | None,
            ndclab_value: float, note: str = "", *, kind: str = "printed", basis: str = "",
            quote: str = "") -> Comparison:
        """Add one comparison with a number of the source; beyond 10 % it needs a ``note``.

        Parameters
        ----------
        section : str
            Where the source prints the number: section and step, equation, figure or table
            (e.g. ``"§6.1i Eq. 6.1-4i"``).
        quantity : str
            What the quantity is.
        unit : str
            Its unit (``""`` if dimensionless).
        source_value : float or None
            The source's number; None where it is illegible.
        ndclab_value : float
            The value ndclab computes (never an input echoed back).
        note : str
            The reason for a difference, or a remark.
        kind : str
            ``"printed"`` (default) or ``"derived"`` (see :data:`KINDS`; claims go through
            :meth:`claim`).
        basis : str
            For ``derived``, the source's formula that gives `source_value` from printed
            numbers; required there.
        quote : str
            The OCR text at that place when it does not show `source_value` literally.

        Returns
        -------
        Comparison
            The row added, classified by :func:`classify`.

        Raises
        ------
        ValueError
            If the difference is beyond 10 % and `note` is blank, if `kind` is not
            printed/derived, or a derived row has no `basis`.
        """
        for name, val in (("section", section), ("quantity", quantity), ("unit", unit),
                          ("note", note), ("basis", basis), ("quote", quote)):
            validate.text(val, name)
        if source_value is not None:
            validate.real(source_value, "source_value")
        validate.real(ndclab_value, "ndclab_value")
        if kind not in ("printed", "derived"):
            raise ValueError(f"kind={kind!r} must be 'printed' or 'derived' (claims: .claim)")
        if kind == "derived" and not basis.strip():
            raise ValueError(f"{quantity=} is derived: give the source's formula in basis=")
        rel, status = classify(source_value, float(ndclab_value), quote)
        if status == "differs-explained" and not note.strip():
            raise ValueError(
                f"{quantity=} differs from the source by {100 * rel:+.1f} %; give the reason "
                "in note= (OCR damage, a slip in the source, a modelling difference)")
        row = Comparison(section, quantity, unit, source_value, float(ndclab_value), rel,
                         status, note, kind, basis, quote)
        self.rows.append(row)
        return row

    def derived(self, section: str, quantity: str, unit: str, source_value: float,
                ndclab_value: float, formula: str, note: str = "") -> Comparison:
        """Add a value the source's own formula gives from its printed numbers.

        Parameters
        ----------
        section : str
            Where the formula and its inputs are printed.
        quantity : str
            What the quantity is.
        unit : str
            Its unit.
        source_value : float
            The formula evaluated on the printed numbers.
        ndclab_value : float
            The value ndclab measures or computes independently.
        formula : str
            The formula, e.g. ``"kp khw = 0.025 x 17.4"``.
        note : str
            The reason for a difference, or a remark.

        Returns
        -------
        Comparison
            The row added (kind ``derived``).
        """
        validate.real(source_value, "source_value")
        validate.text(formula, "formula", blank_ok=False)
        return self.add(section, quantity, unit, source_value, ndclab_value, note,
                        kind="derived", basis=formula)

    def claim(self, section: str, quantity: str, ndclab_value: float, holds: bool,
              note: str, test: str = "") -> Comparison:
        """Add a qualitative claim of the source, checked on the model.

        ``holds`` says whether the model confirms the claim; ``note`` states the claim.

        Parameters
        ----------
        section : str
            Where the source makes the claim.
        quantity : str
            What the claim is about.
        ndclab_value : float
            The model's number that supports or refutes the claim.
        holds : bool
            Whether the model confirms the claim (status ``reproduced``, else
            ``differs-explained``).
        note : str
            The claim, in words; must not be blank.
        test : str
            The test that decides it, in words or as the condition (e.g. ``"1 < f < 2 Hz"``).

        Returns
        -------
        Comparison
            The row added (kind ``claim``; no unit, source value or relative difference).
        """
        for name, val in (("section", section), ("quantity", quantity), ("note", note),
                          ("test", test)):
            validate.text(val, name)
        validate.real(ndclab_value, "ndclab_value")
        validate.flag(holds, "holds")
        if not note.strip():
            raise ValueError(f"{note=} must state the claim")
        status = "reproduced" if holds else "differs-explained"
        row = Comparison(section, quantity, "", None, float(ndclab_value), None, status, note,
                         "claim", test)
        self.rows.append(row)
        return row

    def text(self) -> str:
        """Return all rows, one line each.

        Returns
        -------
        str
            The :meth:`Comparison.line` of every row, joined by newlines.
        """
        return "\n".join(r.line() for r in self.rows)

    def write(self, directory: str | Path | None = None) -> Path | None:
        """Write the table as CSV (columns :data:`COLUMNS`) and return its path.

        Running a lab writes no tracked file: into the default folder the table is written
        only when the environment variable ``NDCLAB_WRITE_REPRO`` is ``1`` (``make
        notebooks`` sets it); otherwise nothing is written and None is returned.

        Parameters
        ----------
        directory : str or pathlib.Path or None
            Output folder (created if missing); None is :func:`reproduction_dir`.

        Returns
        -------
        pathlib.Path or None
            ``<directory>/<lab>.csv``, or None when nothing was written.
        """
        if directory is not None:
            _checks.path(directory, "directory")
        if directory is None and os.environ.get("NDCLAB_WRITE_REPRO") != "1":
            return None
        out_dir = Path(directory) if directory is not None else reproduction_dir()
        out_dir.mkdir(parents=True, exist_ok=True)
        path = out_dir / f"{self.lab}.csv"
        with path.open("w", newline="", encoding="utf-8") as f:
            w = csv.writer(f, lineterminator="\n")
            w.writerow(COLUMNS)
            for r in self.rows:
                w.writerow([r.section, r.kind, r.quantity, r.unit, _fmt(r.source_value),
                            _fmt(r.ndclab_value), _fmt(r.rel_diff), r.status, r.basis,
                            r.quote, r.note])
        return path


def _fmt(x: float | None) -> str:
    return "" if x is None else f"{x:.6g}"


def reproduction_dir() -> Path:
    """Return ``data/reproduction`` of the source checkout (or of the working directory).

    Returns
    -------
    pathlib.Path
        ``<checkout>/data/reproduction`` when the package runs from a source checkout (a
        ``pyproject.toml`` and a ``data`` folder next to it), else ``./data/reproduction``.
    """
    root = Path(__file__).resolve().parents[2]
    if (root / "pyproject.toml").is_file() and (root / "data").is_dir():
        return root / "data" / "reproduction"
    return Path.cwd() / "data" / "reproduction"
