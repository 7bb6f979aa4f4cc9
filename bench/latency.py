"""What a student waits for: a fresh kernel's import, its first runs, a live panel's update.

Each quantity is measured in its own fresh Python process (as a restarted Jupyter kernel is),
with numba's disk cache warm (``python -m ndclab warm`` first, as ``make lab`` does), and
timed inside the child with ``time.perf_counter`` from its first ndclab statement; the median
over ``--repeats`` processes (default 5) is printed as ``name=value``:

* ``import_s``: ``import ndclab`` (the lazy top level);
* ``first_rig_run_s``: ``import ndclab`` and a first 1 s step on Plant #1 under PD
  (``ndl.Rig(config=1).run(...)``);
* ``first_ndc_run_s``: the imports of Lab 13, the paper's surrogate designs (C, CAS, U3NDC,
  GDNDC) and a first 1 s GDNDC run on the nonlinear voice-coil mechanism;
* ``lab_import_cell_s``: Lab 02's import cell as it stands (python-control, matplotlib, ...);
* ``widget_pd_update_ms``, ``widget_notch_update_ms``, ``widget_plr_update_ms``: in a fresh
  process, the panel is built, then the median of 10 slider updates (each one re-simulates,
  updates the figure and renders the PNG the panel shows; ``bench/widget_latency.py`` times
  the same update against the old path in one process).

Targets (issue #16): first rig run and first NDC run <= 1.5 s; PD and notch updates
<= 100 ms, PLR <= 150 ms.
"""

from __future__ import annotations

import argparse
import json
import statistics
import subprocess
import sys

CHILD = {
    "import_s": """
import time
t0 = time.perf_counter()
import ndclab
print(time.perf_counter() - t0)
""",
    "first_rig_run_s": """
import time
t0 = time.perf_counter()
import ndclab as ndl
run = ndl.Rig(config=1).run(ndl.PID(kp=0.1, kd=0.016), ndl.step(500, dwell_s=0.5,
                                                                  repetitions=1))
assert run.abort is None and run.n > 1000
print(time.perf_counter() - t0)
""",
    "first_ndc_run_s": """
import time
t0 = time.perf_counter()
from ndclab.nonlinear import ndcdesign, ndcsim
from ndclab.obrien2019 import paper, voicecoil
P = voicecoil.surrogate_plant()
C = paper.nyquist_stable_controller(P)
CAS = paper.surrogate_cas(P)
u3 = ndcdesign.design_u3ndc(P, C, CAS, B3=0.2)
gd = ndcdesign.design_gdndc(P, C, CAS, limit=0.0055, u3=u3)
r = ndcsim.simulate(gd, voicecoil.Mechanism(), duration_s=1.0, d_rms=0.01, rng=1)
assert not r.diverged
print(time.perf_counter() - t0)
""",
    "lab_import_cell_s": """
import time
t0 = time.perf_counter()
import warnings
import control
import matplotlib.pyplot as plt
import numpy as np
import ndclab as ndl
from ndclab import rig
from ndclab.linear import analysis, design, ident, sampling, freedecay
from ndclab.rig import ecp205, plots, trajectory
from ndclab.course import repro, widgets
from ndclab.rig.controllers import PID
print(time.perf_counter() - t0)
""",
}

WIDGET = """
import statistics, time
import matplotlib
matplotlib.use("Agg")
import numpy as np
from ndclab.course import widgets
panel = widgets.{maker}()
live = widgets.live_panel_of(panel)
values = {values}
times = []
for v in values:
    t0 = time.perf_counter()
    png = live.update(**v)
    times.append(time.perf_counter() - t0)
    assert png[:4] == b"\\x89PNG"
print(1e3 * statistics.median(times))
"""

WIDGETS = {
    "widget_pd_update_ms": ("pd_panel", [{"kp": 0.06 + 0.01 * i, "kd": 0.012 + 0.001 * i}
                                         for i in range(10)]),
    "widget_notch_update_ms": ("notch_panel", [{"Kv": 0.006 + 0.001 * i,
                                                "notch_hz": 8.0 + i % 5,
                                                "kp": 0.04 + 0.004 * i} for i in range(10)]),
    "widget_plr_update_ms": ("plr_panel", [{"u11": 0.0125 + 0.0015 * i, "u12": 0.012,
                                            "u13": 0.005, "u14": 0.003} for i in range(10)]),
}


def _child(code: str) -> float:
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         check=True)
    return float(out.stdout.strip().splitlines()[-1])


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=5, help="fresh processes per quantity")
    args = parser.parse_args(argv)
    subprocess.run([sys.executable, "-m", "ndclab", "warm", "--quiet"], check=True,
                   capture_output=True)
    codes = dict(CHILD)
    for name, (maker, values) in WIDGETS.items():
        codes[name] = WIDGET.format(maker=maker, values=json.dumps(values))
    results = {}
    for _ in range(args.repeats):  # interleaved, so machine load hits every quantity alike
        for name, code in codes.items():
            results.setdefault(name, []).append(_child(code))
    print(f"# median over {args.repeats} fresh processes each, numba cache warm")
    for name, values in results.items():
        digits = ".3f" if name.endswith("_s") else ".1f"
        print(f"{name}={statistics.median(values):{digits}}"
              f"  # {', '.join(f'{v:{digits}}' for v in values)}")
    print("targets: first_rig_run_s<=1.5 first_ndc_run_s<=1.5 widget_pd_update_ms<=100 "
          "widget_notch_update_ms<=100 widget_plr_update_ms<=150")
    return 0


if __name__ == "__main__":
    sys.exit(main())
