"""Shared pytest configuration: a non-interactive matplotlib backend, the NDC test loop.

Also speed-ups that change no check: the tests that execute notebooks in kernels (and, in
``make test``, the labs' nbval cells) are collected first, so that the two xdist workers share
them and the fast tests fill in at the end (``--dist loadgroup``; the grader's module fixture
is one group, each lab's cells another), and the sandboxed kernels share one writable numba
cache (:func:`sandbox_numba_cache`), seeded with the kernels ``python -m ndclab warm``
compiled (:func:`_seed_numba_cache`), so that no kernel compiles again.
"""

import os
import shutil
import tempfile
from pathlib import Path

import control as ct
import matplotlib
import nbval.kernel as nbval_kernel
import numpy as np
import pytest
from kernel_start import start_kernel_with_retry

matplotlib.use("Agg")
# the bad-input tests' shared checks (tests/bad_input_table.py) keep pytest's assert messages
pytest.register_assert_rewrite("bad_input_table")
# the kernels that tests start show no progress bars (automated runs: NDCLAB_PROGRESS=0)
os.environ.setdefault("NDCLAB_PROGRESS", "0")

ROOT = Path(__file__).resolve().parents[1]
LIMS4 = [0.014, 0.012, 0.005, 0.003]  # O'Brien & O'Brien 2019 §6.7

# The tests that execute notebooks in Jupyter kernels (5-40 s each; the rest of the suite
# takes about 30 s in all), longest first: run first, they are shared out between the xdist
# workers, and the short tests fill in at the end instead of one worker finishing alone.
KERNEL_TESTS = (
    "tests/test_grading.py",  # one module fixture grades six submissions (~40 s)
    "tests/test_grading_chain.py",
    "tests/test_exercises.py::test_labs_01_02_carry_the_identified_model_for_two_units",
    "tests/test_lab_writes_nothing.py",
    "tests/test_exercises.py::test_injected_answers_pass_and_wrong_answers_fail",
)
_NUMBA_CACHE_ENV = "NDCLAB_TESTS_SANDBOX_NUMBA_CACHE"


# a kernel that dies before it replies (a port race with the other worker's kernels) is
# started again (tests/kernel_start.py)
nbval_kernel.start_new_kernel = start_kernel_with_retry(nbval_kernel.start_new_kernel)


def _kernel_rank(item) -> int:
    if str(item.fspath).endswith(".ipynb"):
        return 0  # every lab's nbval cells (~5-20 s a lab)
    for rank, prefix in enumerate(KERNEL_TESTS):
        if item.nodeid.startswith(prefix):
            return rank
    return len(KERNEL_TESTS)


def pytest_collection_modifyitems(items):
    """Move the notebook-executing tests to the front (a stable sort: same order otherwise),
    and keep the cells of one lab together on one xdist worker (nbval runs them in one kernel,
    in order; ``make test`` collects labs/ and tests/ in one ``--dist loadgroup`` run)."""
    for item in items:
        path = Path(str(item.fspath))
        if path.suffix == ".ipynb":
            item.add_marker(pytest.mark.xdist_group(f"nbval:{path.name}"))
    items.sort(key=_kernel_rank)


def pytest_configure(config):
    """In the controlling process, make the numba cache folder the sandboxed kernels share."""
    if hasattr(config, "workerinput") or _NUMBA_CACHE_ENV in os.environ:
        return  # an xdist worker: it inherits the controller's folder through the environment
    # The grading sandbox (as root) makes the whole file system read-only but for the kernel's
    # working folder and /dev/shm, so numba cannot use the cache next to the kernel sources
    # and compiles every kernel again in every notebook; a folder under /dev/shm stays
    # writable for them. Elsewhere (no /dev/shm, or no isolation) any temporary folder works.
    shm = "/dev/shm" if os.path.isdir("/dev/shm") and os.access("/dev/shm", os.W_OK) else None
    path = tempfile.mkdtemp(prefix="ndclab-tests-numba-", dir=shm)
    _seed_numba_cache(path)
    os.environ[_NUMBA_CACHE_ENV] = path
    config._ndclab_numba_cache = path


def _seed_numba_cache(path: str) -> int:
    """Copy the kernels numba compiled next to their sources (``python -m ndclab warm``, which
    ``make test`` runs first) into `path`, where a kernel with ``NUMBA_CACHE_DIR=path`` looks.

    numba checks each entry against its source file's content hash, so a copy of a stale
    entry is recompiled as it would be in the tree; nothing else changes. Returns the number
    of files copied.
    """
    from numba.core.caching import _CacheLocator

    n = 0
    for cache in (ROOT / "ndclab").rglob("__pycache__"):
        entries = [*cache.glob("*.nbi"), *cache.glob("*.nbc")]
        if not entries:
            continue
        sub = _CacheLocator.get_suitable_cache_subpath(str(cache.parent / "kernel.py"))
        dest = os.path.join(path, sub)
        os.makedirs(dest, exist_ok=True)
        for entry in entries:
            shutil.copy2(entry, dest)
            n += 1
    return n


def pytest_unconfigure(config):
    """Remove the shared numba cache folder (controlling process only)."""
    path = getattr(config, "_ndclab_numba_cache", None)
    if path:
        shutil.rmtree(path, ignore_errors=True)
        os.environ.pop(_NUMBA_CACHE_ENV, None)


@pytest.fixture(scope="session")
def numba_cache_dir():
    """The run's numba cache folder for sandboxed kernels (made in :func:`pytest_configure`)."""
    return os.environ[_NUMBA_CACHE_ENV]


@pytest.fixture
def sandbox_numba_cache(monkeypatch, numba_cache_dir):
    """Point the kernels this test starts at the run's shared, writable numba cache.

    Only where numba keeps compiled kernels changes: the same code runs and every check is
    the same. Without it each sandboxed kernel compiles the simulation kernels it uses afresh
    (Lab 02: 12.4 s of kernel CPU time, 6.5 s with a warm cache); with it the first
    notebooks of the run compile them.
    """
    monkeypatch.setenv("NUMBA_CACHE_DIR", numba_cache_dir)
    return numba_cache_dir


@pytest.fixture(scope="session")
def ndc_loop():
    """A small NDC stand-in: 3rd-order plant, lag-lead C (stable C P loop), shallow CAS."""
    from ndclab.nonlinear import ndcdesign as nd

    s = ct.tf("s")
    hz = 2 * np.pi
    Ptf = 500 / ((s + 30) * (s / (60 * hz) + 1) ** 2)
    P = ct.ss(Ptf)
    shape = (s / (5 * hz) + 1) / ((s / (200 * hz) + 1) * (s / (2 * hz) + 1))
    C, CAS = ct.ss(2.0 * shape), ct.ss(0.3 * shape)
    models = [ct.ss(0.8 * P), ct.ss(Ptf * 0.6 * (s + 40) / (s + 30)), ct.ss(0.4 * P),
              ct.ss(0.3 * P)]
    gd = nd.design_gdndc(P, C, CAS)
    plr = nd.design_plr(P, C, models, LIMS4, u3=gd.u3)
    q = nd.design_plrqc(P, C, models[:3], LIMS4, quiescent=CAS, u3=gd.u3)
    gi = nd.design_gindc(P, C, models[0], 0.014, u3=gd.u3)
    return dict(P=P, C=C, CAS=CAS, models=models, gd=gd, plr=plr, q=q, gi=gi)
