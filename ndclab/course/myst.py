"""MyST-only markdown of the book turned into what plain Jupyter renders (student notebooks)."""

from __future__ import annotations

import re

from ndclab import validate

__all__ = ["MYST_ONLY", "equation_numbers", "myst_leftovers", "to_jupyter_markdown"]

#: Patterns of MyST syntax that plain Jupyter shows as raw text.
MYST_ONLY = (
    re.compile(r"\{[a-z-]+\}`"),  # roles: {eq}`x`, {ref}`x`, {doc}`x`
    re.compile(r"^\s*\([\w-]+\)=\s*$", re.M),  # target labels (label)=
    re.compile(r"^\s*(`{3,}|:{3,})\s*\{", re.M),  # directive fences ```{note}
    re.compile(r"\$\$\s*\((eq-[\w-]+)\)"),  # labelled display math $$ ... $$ (eq-x)
)

_EQ_DEF = re.compile(r"\$\$(?P<body>.*?)\$\$[ \t]*\n?[ \t]*\((?P<label>eq-[\w-]+)\)", re.S)
_EQ_REF = re.compile(r"\{eq\}`(?P<label>eq-[\w-]+)`")
_ROLE = re.compile(r"\{(?:ref|doc|numref|term)\}`(?P<text>[^`<]*?)\s*(?:<[^`]*>)?`")
_FENCE = re.compile(
    r"^(?P<fence>`{3,}|:{3,})\{(?P<name>[a-z-]+)\}[ \t]*(?P<arg>[^\n]*)\n"
    r"(?P<body>.*?)^(?P=fence)[ \t]*$",
    re.S | re.M)
_TARGET = re.compile(r"^\s*\([\w-]+\)=\s*\n", re.M)
_TITLES = {"note": "Note", "important": "Important", "warning": "Warning", "tip": "Tip",
           "hint": "Hint", "caution": "Caution", "attention": "Attention", "seealso": "See also"}


def equation_numbers(sources: list[str], lab: int) -> dict[str, str]:
    """Return the numbers of the labelled equations of one lab, ``(lab.n)`` in order.

    Parameters
    ----------
    sources : list of str
        The markdown cells of the lab, in order.
    lab : int
        The lab number (``2`` gives ``(2.1)``, ``(2.2)``...).

    Returns
    -------
    dict
        ``{label: "(lab.n)"}``.

    Examples
    --------
    >>> equation_numbers(["$$ a $$ (eq-a) and $$ b $$ (eq-b)"], 2)
    {'eq-a': '(2.1)', 'eq-b': '(2.2)'}
    """
    if isinstance(sources, str) or not isinstance(sources, list | tuple):
        raise TypeError(f"sources must be a list of markdown sources, got {type(sources).__name__}")
    for src in sources:
        validate.text(src, "sources item")
    validate.integer(lab, "lab", 0)
    out: dict[str, str] = {}
    for src in sources:
        for m in _EQ_DEF.finditer(src):
            out.setdefault(m.group("label"), f"({lab}.{len(out) + 1})")
    return out


def _directive(m: re.Match) -> str:
    name, arg, body = m.group("name"), m.group("arg").strip(), m.group("body")
    lines = [ln for ln in body.splitlines() if not re.match(r"^:[a-z-]+:", ln.strip())]
    body = "\n".join(lines).strip()
    if name == "math":
        return f"$$\n{body}\n$$"
    if name == "figure":
        return f"![{body}]({arg})"
    if name in ("code-block", "code"):
        return f"```{arg}\n{body}\n```"
    title = arg if name == "admonition" and arg else _TITLES.get(name, name.capitalize())
    quoted = "\n".join("> " + ln if ln else ">" for ln in body.splitlines())
    return f"> **{title}.**\n>\n{quoted}" if body else f"> **{title}.**"


def to_jupyter_markdown(source: str, numbers: dict[str, str]) -> str:
    r"""Rewrite one markdown cell from MyST to plain Jupyter markdown.

    Labelled equations get ``\tag{...}`` (MathJax numbers them), references become the
    number in text, admonitions become block quotes with a bold title, ``{math}`` becomes
    ``$$``, ``{figure}`` an image, other roles their text, and ``(label)=`` targets go.

    Parameters
    ----------
    source : str
        The cell's markdown.
    numbers : dict
        Equation numbers of the lab, from :func:`equation_numbers`.

    Returns
    -------
    str
        Markdown without MyST-only syntax.

    Examples
    --------
    >>> to_jupyter_markdown("$$ x $$ (eq-a) see {eq}`eq-a`", {"eq-a": "(1.1)"})
    '$$ x \\tag{1.1} $$ see (1.1)'
    >>> print(to_jupyter_markdown("```{important}\nRead me.\n```", {}))
    > **Important.**
    >
    > Read me.
    """
    validate.text(source, "source")
    if not isinstance(numbers, dict):
        raise TypeError(f"numbers must be a dict {{label: number}}, got {type(numbers).__name__}")
    def eq_def(m: re.Match) -> str:
        tag = numbers.get(m.group("label"), "").strip("()")
        body = m.group("body").rstrip()
        return f"$${body} \\tag{{{tag}}} $$" if tag else f"$${body}$$"

    out = _EQ_DEF.sub(eq_def, source)
    out = _EQ_REF.sub(lambda m: numbers.get(m.group("label"), "(?)"), out)
    for _ in range(3):  # nested directives, innermost last
        new = _FENCE.sub(_directive, out)
        if new == out:
            break
        out = new
    out = _ROLE.sub(lambda m: m.group("text").strip(), out)
    return _TARGET.sub("", out)


def myst_leftovers(source: str) -> list[str]:
    """Return the MyST-only fragments left in a markdown text (empty: plain Jupyter).

    Parameters
    ----------
    source : str
        Markdown text.

    Returns
    -------
    list of str
        The offending fragments.

    Examples
    --------
    >>> myst_leftovers("see {eq}`eq-a`")
    ['{eq}`']
    """
    validate.text(source, "source")
    return [m.group(0) for pat in MYST_ONLY for m in pat.finditer(source)]
