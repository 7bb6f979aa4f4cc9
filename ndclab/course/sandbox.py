"""A Jupyter kernel with resource limits, for executing untrusted (student) notebooks.

``python -m ndclab.course.sandbox --workdir DIR --mem-mb 4096 --cpu-s 600 -f CONNECTION_FILE``
moves to its working folder, limits itself (``RLIMIT_AS`` address space, ``RLIMIT_CPU`` CPU
seconds, ``RLIMIT_FSIZE`` largest file written) and then runs the ordinary IPython kernel; the
limits apply to everything the notebook does. Started as root inside ``unshare --mount`` (the
grader does this when it runs as root), it first hides the ``--hide`` folders under empty
tmpfs mounts (the instructor labs, the roster), makes the ``--readonly`` folders read-only
(the course files and the library), and drops the capability to undo either (``setpriv``).
"""

from __future__ import annotations

import argparse
import os
import resource
import subprocess
import sys

__all__ = ["apply_limits", "isolate", "main"]


def apply_limits(mem_mb: int, cpu_s: int, fsize_mb: int = 64) -> None:
    """Limit this process and its children: memory, CPU time and file size.

    Parameters
    ----------
    mem_mb : int
        Address-space limit in MiB.
    cpu_s : int
        CPU-time limit in seconds (SIGXCPU, then SIGKILL 5 s later).
    fsize_mb : int
        Largest file the process may write, MiB.
    """
    mem = int(mem_mb) * 2**20
    resource.setrlimit(resource.RLIMIT_AS, (mem, mem))
    resource.setrlimit(resource.RLIMIT_CPU, (int(cpu_s), int(cpu_s) + 5))
    fsize = int(fsize_mb) * 2**20
    resource.setrlimit(resource.RLIMIT_FSIZE, (fsize, fsize))


def isolate(hide: list[str], readonly: list[str], workdir: str | None = None) -> None:
    """Hide and write-protect folders in this (private) mount namespace.

    Parameters
    ----------
    hide : list of str
        Folders covered by an empty read-only tmpfs.
    readonly : list of str
        Folders bind-mounted read-only onto themselves (``"/"``: the whole file system but
        for `workdir` and the kernel's own mounts such as ``/dev/shm``).
    workdir : str, optional
        The notebook's folder, which stays writable.

    Raises
    ------
    subprocess.CalledProcessError
        If a mount fails (not root, or not in a private mount namespace).
    """
    if workdir:
        subprocess.run(["mount", "--bind", workdir, workdir], check=True)
    for path in readonly:
        subprocess.run(["mount", "--bind", path, path], check=True)
        subprocess.run(["mount", "-o", "remount,bind,ro", path], check=True)
    for path in hide:
        subprocess.run(["mount", "-t", "tmpfs", "-o", "ro,size=1k", "ndclab-hidden", path],
                       check=True)


def main(argv: list[str] | None = None) -> None:
    """Isolate (as root), limit, then start an IPython kernel with the remaining arguments.

    Parameters
    ----------
    argv : list of str, optional
        Command-line arguments (default ``sys.argv[1:]``).
    """
    argv = sys.argv[1:] if argv is None else argv
    parser = argparse.ArgumentParser(prog="python -m ndclab.course.sandbox")
    parser.add_argument("--mem-mb", type=int, default=4096)
    parser.add_argument("--cpu-s", type=int, default=600)
    parser.add_argument("--workdir", default=None)
    parser.add_argument("--hide", action="append", default=[])
    parser.add_argument("--readonly", action="append", default=[])
    args, rest = parser.parse_known_args(argv)
    if args.hide or args.readonly:
        isolate(args.hide, args.readonly, args.workdir)
        again = [a for a in argv if not a.startswith(("--hide", "--readonly"))]
        # drop the capability to unmount, then run this module again, without the mounts
        os.execvp("setpriv", ["setpriv", "--bounding-set", "-sys_admin,-sys_ptrace,-sys_module",
                              sys.executable, "-m", "ndclab.course.sandbox", *again])
    if args.workdir:
        os.chdir(args.workdir)
    apply_limits(args.mem_mb, args.cpu_s)
    from ipykernel.kernelapp import launch_new_instance

    sys.argv = [sys.argv[0], *rest]
    launch_new_instance()


if __name__ == "__main__":
    main()
