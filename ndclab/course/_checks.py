"""The course's own argument checks: unit seeds, paths and notebooks.

The generic checks (real, integer, flag, array, text...) are in :mod:`ndclab.validate`.
"""

from __future__ import annotations

import os
from pathlib import Path

from ndclab.validate import integer, show

__all__ = ["notebook", "path", "unit"]


def unit(value: object, name: str = "unit") -> int | None:
    """Return `value` after checking it is None or a non-negative int (a unit's seed)."""
    return None if value is None else integer(value, name, 0)


def path(value: object, name: str) -> Path:
    """Return `value` as a Path after checking it is a str or an os.PathLike."""
    if not isinstance(value, str | os.PathLike):
        raise TypeError(f"{name}={show(value)} must be a path (str or pathlib.Path)")
    return Path(value)


def notebook(value: object, name: str = "nb") -> object:
    """Return `value` after checking it is an nbformat NotebookNode with cells."""
    from nbformat import NotebookNode

    if not isinstance(value, NotebookNode) or "cells" not in value:
        raise TypeError(f"{name} must be an nbformat NotebookNode, got {type(value).__name__}")
    return value
