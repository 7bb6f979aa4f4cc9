"""What a fresh kernel pays: the rig's imports stay light, and every kernel job warms."""

from __future__ import annotations

import subprocess
import sys

from ndclab.course import warm

HEAVY = ("control", "scipy.signal", "matplotlib", "numba", "nbformat")


def _loaded_after(code: str) -> list[str]:
    probe = f"{code}\nimport sys\nprint(sorted(m for m in {HEAVY!r} if m in sys.modules))"
    out = subprocess.run([sys.executable, "-c", probe], capture_output=True, text=True,
                         check=True)
    return eval(out.stdout.strip().splitlines()[-1])  # a printed list of str


def test_rig_import_is_light():
    # the room's names are lazy: importing Rig loads numba (its kernel), not the others
    assert _loaded_after("from ndclab import rig") == []
    assert _loaded_after("from ndclab.rig import Rig, PID, dwell") == ["numba"]


def test_a_rig_run_needs_neither_python_control_nor_matplotlib():
    code = ("from ndclab.rig import Rig, PID, step\n"
            "Rig(config=2).run(PID(kp=0.02, kd=0.005), step(300, dwell_s=0.05, repetitions=1))")
    assert _loaded_after(code) == ["numba"]


def test_models_still_import_python_control_when_asked():
    assert "control" in _loaded_after("from ndclab.rig import ecp205\n"
                                      "ecp205.plant_ss(ecp205.manual_plant(1))")


def test_course_tools_load_on_use():
    # a lab's bookkeeping import needs neither nbformat (editions) nor the widgets' matplotlib
    assert _loaded_after("from ndclab.course import repro\nimport ndclab as ndl\n"
                         "ndl.course.course_table()") == []
    assert "nbformat" in _loaded_after("from ndclab.course import edition")


def test_the_graders_kernel_side_import_needs_no_nbformat():
    # every sandboxed kernel runs this setup cell (grading.run_submission) for export_answers;
    # nbformat would pull jsonschema's format checkers (rfc3987-syntax: ~2.5 s a kernel)
    assert "nbformat" not in _loaded_after("import ndclab.course.check\n"
                                           "import ndclab.course.grading")


def test_warm_runs_every_kernel_job():
    times = warm.warm_kernels(progress=False)
    assert list(times) == [name for name, _ in warm.KERNEL_JOBS]
    assert all(t > 0 for t in times.values())
