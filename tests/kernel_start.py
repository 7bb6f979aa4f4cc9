"""Starting an nbval kernel again when it died before it replied.

jupyter_client picks free TCP ports, then the kernel binds them; when the other xdist
worker's kernels start at the same moment one of them can take a port in between, and the
kernel dies before it replies ("Kernel died before replying to kernel_info"; seen once in
about ten ``make test`` runs, when a whole lab's cells errored). A kernel that never started
ran no cell, so starting it again changes no check.
"""

from __future__ import annotations

from collections.abc import Callable

#: Attempts at starting one kernel.
KERNEL_START_ATTEMPTS = 3


def start_kernel_with_retry(start: Callable) -> Callable:
    """Wrap nbval's ``start_new_kernel`` so that a failed start is tried again."""
    def start_new_kernel(*args, **kwargs):
        for _ in range(KERNEL_START_ATTEMPTS - 1):
            try:
                return start(*args, **kwargs)
            except RuntimeError:
                pass
        return start(*args, **kwargs)  # the last attempt's error is the test's

    return start_new_kernel
