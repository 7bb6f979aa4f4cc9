"""Check reproduction rows against the sources' OCR text (the seeds, kept outside the repo).

A ``printed`` row claims that its source value is printed in the source at its section. This
module finds the section's span in the OCR text of the ECP supplement (the paper is searched
whole: its section headings are not reliable in the OCR) and looks for the number in the
forms a printer uses (``0.025``, ``.025``, ``200,000``), or for the row's ``quote``.
"""

from __future__ import annotations

import re
from pathlib import Path

__all__ = ["ECP_ANCHORS", "SEED_FILES", "number_forms", "printed_in", "section_span",
           "seed_dir"]

#: The seed files (OCR text of the sources), by source: the ECP instructor's supplement and
#: the O'Brien & O'Brien 2019 paper.
SEED_FILES = {"ecp": "001_ee95c16aefd6585b.txt", "paper": "000_7f204f99d5518834.txt"}

#: Where each part of the ECP supplement starts in its OCR text (the text is damaged: the
#: §6.2i heading reads "6.21", §6.6i's heading is lost, so its first sentence is used).
ECP_ANCHORS = (
    ("§6.1i", "6.1i System Identification"),
    ("§6.2i", "6.21 Rigid Body"),
    ("§6.3i", "6.3i Disturbance Rejection"),
    ("§6.4i", "6.4i Collocated"),
    ("§6.5i", "6.5i Noncollocated"),
    ("§6.6i", "This approach has the advantage that by closing"),
    ("§6.7i", "6.71 LQR Control"),
    ("§6.8i", "6.8i Practical Control"),
    ("§6.9i", "6.9i Sensitivity To Parameter"),
    ("§6.10i", "6.10i Effect Of Output"),
    ("§6.11i", "6.111 Suggestions"),
    ("A.1i", "Appendix Ai. Useful Scripts"),
    ("A.2i", "A.2i Notch"),
    ("A.3i", "A.3i Successive"),
    ("A.4i", "A.2i LOR Synthesis"),
)


def seed_dir(checkout: Path) -> Path:
    """Return ``../shared/seeds`` next to the checkout `checkout` (it may not exist).

    Parameters
    ----------
    checkout : pathlib.Path
        The repository root.

    Returns
    -------
    pathlib.Path
        The folder where the seeds are kept on the developers' machines.
    """
    return Path(checkout).resolve().parent / "shared" / "seeds"


def section_span(text: str, section: str) -> tuple[int, int]:
    """Return the span of the ECP supplement's OCR `text` that holds `section`.

    Parameters
    ----------
    text : str
        The OCR text of the ECP supplement.
    section : str
        A row's section, starting with its part (``"§6.2i Step 3"`` or ``"A.4i ..."``).

    Returns
    -------
    tuple of int
        ``(start, end)`` character offsets: from the part's anchor to the next anchor.

    Raises
    ------
    ValueError
        If the section names no known part, or its anchor is not in `text`.
    """
    m = re.match(r"(§6\.\d+i|A\.\di)", section.strip())
    if not m:
        raise ValueError(f"section={section!r} names no part of the ECP supplement")
    starts = {}
    for name, anchor in ECP_ANCHORS:
        pos = text.find(anchor)
        if pos < 0:
            raise ValueError(f"anchor {anchor!r} of {name} is not in the OCR text")
        starts[name] = pos
    if m.group(1) not in starts:
        raise ValueError(f"section={section!r}: unknown part {m.group(1)!r}")
    start = starts[m.group(1)]
    later = [p for p in starts.values() if p > start]
    return start, min(later) if later else len(text)


def number_forms(value: float, shortest_only: bool = False) -> list[str]:
    """Return the ways `value` can be printed (sign dropped: OCR often loses it).

    Parameters
    ----------
    value : float
        The number.
    shortest_only : bool
        Only the shortest decimal form (no trailing zeros added).

    Returns
    -------
    list of str
        Decimal forms that equal `value` (``"0.025"``, ``".025"``, and with up to two
        trailing zeros, ``"0.0250"``), with thousands separators for large integers.

    Examples
    --------
    >>> number_forms(0.025)[:2], number_forms(1.6)[1]
    (['0.025', '.025'], '1.60')
    >>> "200,000" in number_forms(200000)
    True
    """
    v = abs(float(value))
    forms = []
    for d in range(0, 7):
        s = f"{v:.{d}f}"
        if abs(float(s) - v) <= 1e-9 * max(1.0, v):
            for extra in range(1 if shortest_only else 3):  # trailing zeros: 1.6, 1.60
                t = f"{v:.{d + extra}f}"
                forms.append(t)
                if t.startswith("0."):
                    forms.append(t[1:])
            break
    if v >= 1000 and v == int(v):
        forms += [f"{int(v):,}", f"{int(v):,}".replace(",", " "), f"{int(v):,}".replace(",", ".")]
    return forms


def printed_in(text: str, value: float, shortest_only: bool = False) -> bool:
    """Whether `value` appears in `text` as a number (not inside a longer number).

    Parameters
    ----------
    text : str
        The OCR text to search.
    value : float
        The number.
    shortest_only : bool
        Only its shortest form counts (see :func:`number_forms`).

    Returns
    -------
    bool
        True if one of :func:`number_forms` occurs with no digit glued on either side.

    Examples
    --------
    >>> printed_in("kp = 0.025 and 12.5 Hz", 0.025), printed_in("12.5 Hz", 12)
    (True, False)
    """
    for form in number_forms(value, shortest_only):
        if re.search(r"(?<![\d.])" + re.escape(form) + r"(?!\.?\d)", text):
            return True
    return False
