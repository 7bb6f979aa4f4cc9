"""Progress bars for the loops a student waits on, and none in automated runs.

A lab cell or a command that runs longer than about 2 s shows a tqdm bar (a widget in
JupyterLab, text in a terminal). Automated executions (``make notebooks``, nbval in
``make test``, the grader) set ``NDCLAB_PROGRESS=0`` for their kernels, so the stored outputs
stay identical from run to run (a bar's text carries timings).
"""

from __future__ import annotations

import os
from collections.abc import Iterable, Iterator
from typing import TypeVar

__all__ = ["PROGRESS_ENV", "progress", "progress_enabled"]

#: environment variable that switches the bars off when set to 0 (or "off", "false", "no")
PROGRESS_ENV = "NDCLAB_PROGRESS"

T = TypeVar("T")


def progress_enabled() -> bool:
    """Return False when ``NDCLAB_PROGRESS`` is set to 0, off, false or no.

    Returns
    -------
    bool
        Whether `progress` shows bars in this process.
    """
    return os.environ.get(PROGRESS_ENV, "1").strip().lower() not in ("0", "off", "false", "no")


def progress(iterable: Iterable[T], desc: str, *, total: int | None = None,
             unit: str = "it") -> Iterator[T]:
    """Iterate over `iterable` with a progress bar (``tqdm.auto``) unless switched off.

    Parameters
    ----------
    iterable : iterable
        The items of the long loop.
    desc : str
        What is being done, shown left of the bar ("identifying", "grading").
    total : int or None
        Number of items, when `iterable` has no length.
    unit : str
        Name of one item.

    Returns
    -------
    iterator
        The items of `iterable`, in order.

    Examples
    --------
    >>> list(progress(range(3), "counting"))  # the bar goes to stderr
    [0, 1, 2]
    """
    if not isinstance(iterable, Iterable):
        raise TypeError(f"iterable={iterable!r} must be iterable")
    if not isinstance(desc, str):
        raise TypeError(f"desc={desc!r} must be a str")
    if total is not None:
        if isinstance(total, bool) or not isinstance(total, int):
            raise TypeError(f"total={total!r} must be an int or None")
        if total < 0:
            raise ValueError(f"{total=} must be non-negative")
    if not progress_enabled():
        return iter(iterable)
    from tqdm.auto import tqdm

    return iter(tqdm(iterable, desc=desc, total=total, unit=unit, leave=False))
