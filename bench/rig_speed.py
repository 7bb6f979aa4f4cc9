"""Speed of the virtual rig: 10 s step on Plant #2 under state feedback, all imperfections on.

Prints ``steps_per_s``, ``ratio_vs_python_control``, ``max_abs_diff_ideal`` and
``batch_run_steps_per_s``. Targets: 5e6, 300, 1e-9, 1e7. Run with
``.venv/bin/python bench/rig_speed.py``.
"""

from __future__ import annotations

import time

import numpy as np

from ndclab.rig import Imperfections, Rig, simulate_python_control
from ndclab.rig.controllers import StateFeedback
from ndclab.rig.trajectory import step

K_LQR = np.array([0.717, 0.0294, 0.283, 0.0847])  # ECP manual §6.7i LQR gain, Plant #2


def _best(fn, repeats: int) -> float:
    best = np.inf
    for _ in range(repeats):
        t0 = time.perf_counter()
        fn()
        best = min(best, time.perf_counter() - t0)
    return best


def main() -> None:
    traj = step(1000, dwell_s=5.0)  # 10 s: 5 s at 1000 counts, 5 s back at 0
    sf = StateFeedback(K_LQR, kpf=K_LQR[0] + K_LQR[2])
    rig = Rig(config=2)  # every imperfection on (defaults)
    run = rig.run(sf, traj)  # warm-up (numba compile / cache load, discretization)
    t_rig = _best(lambda: rig.run(sf, traj), 15)
    steps_per_s = run.n / t_rig

    ideal = Rig(config=2, imperfections=Imperfections.ideal())
    short = step(1000, dwell_s=1.0)  # python-control is slow: time it on 2 s, same loop
    n_short = int(round(short.duration_s / ideal.Ts))
    t_pc = _best(lambda: simulate_python_control(ideal, sf, short), 1)
    pc_steps_per_s = n_short / t_pc

    ref = simulate_python_control(ideal, sf, traj)
    got = ideal.run(sf, traj)
    diff = max(
        float(np.max(np.abs(got.encoders[:2] - ref[:2]))),
        float(np.max(np.abs(got.control_v - ref[2] * 32 * 10 / 32768))),
    )

    gains = [StateFeedback(K_LQR * f, kpf=(K_LQR[0] + K_LQR[2]) * f)
             for f in np.linspace(0.8, 1.2, 32)]
    rig.run_batch(gains, traj)
    t_batch = _best(lambda: rig.run_batch(gains, traj), 5)
    batch = len(gains) * run.n / t_batch

    print(f"steps_per_s={steps_per_s:.6g}")
    print(f"ratio_vs_python_control={steps_per_s / pc_steps_per_s:.6g}")
    print(f"max_abs_diff_ideal={diff:.3g}")
    print(f"batch_run_steps_per_s={batch:.6g}")


if __name__ == "__main__":
    main()
