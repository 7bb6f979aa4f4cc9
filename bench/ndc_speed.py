"""Speed of the NDC closed-loop kernel: PLRQC around the nonlinear voice-coil mechanism.

Prints, side by side from one run (one core, after warm-up):

* ``ndc_steps_per_s``: CPU-time rate (``time.process_time``, one thread, so a loaded machine does
  not distort it; best of three runs of 1e6 steps, every run printed) of the numba kernel
  (``nonlinear.ndcsim.simulate``), full PLRQC loop (7th-order C, four U1 paths, U3 NDC, Tustin,
  algebraic-loop solve) with the Dahl-friction mechanism;
* ``ndc_ratio_vs_python_control``: the same loop as a python-control ``nlsys`` through
  ``input_output_response`` (``nonlinear.ndcref.reference_simulation``);
* ``ndc_max_abs_diff_linear``: max |difference| of y and u between the two on a linear case
  (friction-free mechanism, small disturbance, no limit reached).

Targets: >= 1e6 steps/s, >= 100x, <= 1e-9.  Runtime well under 60 s.
"""

from __future__ import annotations

import time

import numpy as np

from ndclab.nonlinear import ndcdesign as ndc
from ndclab.nonlinear import ndcref, ndcsim
from ndclab.obrien2019 import paper, voicecoil

FS = 5000.0
LIMITS = [0.014, 0.012, 0.005, 0.003]  # paper §6.7
REPEATS = 3  # best of 3 runs of 1e6 steps (timeit's rule: the minimum is the least disturbed)


def build_plrqc():
    """PLRQC on the surrogate: C of §6.4, CAS = paper.surrogate_cas, gain-shifted U1 models."""
    P = voicecoil.surrogate_plant()
    C = paper.nyquist_stable_controller(P)
    CAS = paper.surrogate_cas(P)
    u3 = ndc.design_u3ndc(P, C, CAS)
    models = [g * P for g in (0.8, 0.6, 0.45)]  # gain shifts, as in obrien2019.DiminishingModels
    return P, ndc.design_plrqc(P, C, models, LIMITS, quiescent=CAS, u3=u3)


def main() -> None:
    P, q = build_plrqc()
    mech = voicecoil.Mechanism()
    rng = np.random.default_rng(0)
    n = 1_000_000
    d = 0.05 * rng.standard_normal(n)
    ndcsim.simulate(q, mech, d=d[:2000])  # warm-up (compilation)
    times = []
    for _ in range(REPEATS):
        t0 = time.process_time()
        r = ndcsim.simulate(q, mech, d=d)
        times.append(time.process_time() - t0)
    steps_ndc = n / min(times)

    n_ref = 1500
    t0 = time.process_time()
    y_ref, u_ref = ndcref.reference_simulation(q, mech, d[:n_ref], FS)
    t_ref = time.process_time() - t0
    steps_ref = n_ref / t_ref
    nonlin_diff = max(np.abs(r.y[:n_ref] - y_ref).max(), np.abs(r.u[:n_ref] - u_ref).max())

    lin = voicecoil.Mechanism(friction_n=0.0)
    d_lin = 0.002 * np.random.default_rng(1).standard_normal(3000)
    r_lin = ndcsim.simulate(q, lin, d=d_lin)
    y_l, u_l = ndcref.reference_simulation(q, lin, d_lin, FS)
    diff_lin = max(np.abs(r_lin.y - y_l).max(), np.abs(r_lin.u - u_l).max())

    print(f"# PLRQC m={q.m}, bank orders {[b.nstates for b in q.blocks()]}, "
          f"mechanism states {mech.initial_state().size}, fs={FS:g} Hz, "
          f"diverged={r.diverged}, rms u={np.std(r.u):.4g} V")
    print(f"# numba runs (s per 1e6 steps): {', '.join(f'{t:.3f}' for t in times)}")
    print(f"# python-control: {steps_ref:.4g} steps/s; nonlinear-run max diff {nonlin_diff:.3g}; "
          f"linear-case max |u| {np.abs(r_lin.u).max():.3g} V")
    print(f"ndc_steps_per_s={steps_ndc:.6g}")
    print(f"ndc_ratio_vs_python_control={steps_ndc / steps_ref:.6g}")
    print(f"ndc_max_abs_diff_linear={diff_lin:.3e}")


if __name__ == "__main__":
    main()
