"""Speed of the NDC closed-loop kernel: PLRQC around the nonlinear voice-coil mechanism.

The work: the full PLRQC loop (7th-order C, four U1 paths, U3 NDC, Tustin blocks, the
algebraic-loop solve) around the Dahl-friction mechanism at 5 kHz, driven by a Gaussian
disturbance. Contenders, each timed the same way (``time.perf_counter``, median of
``REPEATS`` calls after one warm-up call, the designs prepared once outside the timing; each
call builds its own discretisation):

* ``ndc_kernel``: ``nonlinear.ndcsim.simulate`` (numba), on 2e5 steps;
* ``bare_loop``: the same loop stepped by a plain Python loop over the system's own update and
  output functions (``ndcref.reference_simulation(method="loop")``), on 1500 steps;
* ``input_output_response``: the same system through python-control's
  ``input_output_response`` (``ndcref.reference_simulation``), on 1500 steps.

Prints ``*_steps_per_s`` for each, ``ndc_vs_*`` ratios, the agreement of the kernel with the
bare loop on the nonlinear run (``ndc_max_abs_diff_nonlinear``) and on a linear case
(friction-free mechanism, small disturbance, no limit reached: ``ndc_max_abs_diff_linear``).
Targets: >= 1e6 steps/s, >= 100x the bare loop, agreement <= 1e-9. Runtime well under 60 s.
"""

from __future__ import annotations

import numpy as np
from timing import median_s  # bench/timing.py (the script's own folder)

from ndclab.nonlinear import ndcdesign as ndc
from ndclab.nonlinear import ndcref, ndcsim
from ndclab.obrien2019 import paper, voicecoil

FS = 5000.0
LIMITS = [0.014, 0.012, 0.005, 0.003]  # paper §6.7
REPEATS = 5
N_KERNEL = 200_000  # 40 s of loop time
N_REF = 1500  # the Python loops: 0.3 s of loop time


def build_plrqc():
    """PLRQC on the surrogate: C of §6.4, CAS = paper.surrogate_cas, gain-shifted U1 models."""
    P = voicecoil.surrogate_plant()
    C = paper.nyquist_stable_controller(P)
    CAS = paper.surrogate_cas(P)
    u3 = ndc.design_u3ndc(P, C, CAS)
    models = [g * P for g in (0.8, 0.6, 0.45)]  # gain shifts, as in obrien2019.DiminishingModels
    return P, ndc.design_plrqc(P, C, models, LIMITS, quiescent=CAS, u3=u3)


def _median_s(fn, repeats: int = REPEATS) -> float:
    return median_s(fn, repeats)


def main() -> None:
    P, q = build_plrqc()
    mech = voicecoil.Mechanism()
    d = 0.05 * np.random.default_rng(0).standard_normal(N_KERNEL)
    d_ref = d[:N_REF]
    rates = {
        "ndc_kernel": N_KERNEL / _median_s(lambda: ndcsim.simulate(q, mech, d=d)),
        "bare_loop": N_REF / _median_s(
            lambda: ndcref.reference_simulation(q, mech, d_ref, FS, method="loop")),
        "input_output_response": N_REF / _median_s(
            lambda: ndcref.reference_simulation(q, mech, d_ref, FS)),
    }
    r = ndcsim.simulate(q, mech, d=d)
    y_ref, u_ref = ndcref.reference_simulation(q, mech, d_ref, FS, method="loop")
    nonlin_diff = max(np.abs(r.y[:N_REF] - y_ref).max(), np.abs(r.u[:N_REF] - u_ref).max())

    lin = voicecoil.Mechanism(friction_n=0.0)
    d_lin = 0.002 * np.random.default_rng(1).standard_normal(3000)
    r_lin = ndcsim.simulate(q, lin, d=d_lin)
    y_l, u_l = ndcref.reference_simulation(q, lin, d_lin, FS)
    diff_lin = max(np.abs(r_lin.y - y_l).max(), np.abs(r_lin.u - u_l).max())

    print(f"# PLRQC m={q.m}, bank orders {[b.nstates for b in q.blocks()]}, "
          f"mechanism states {mech.initial_state().size}, fs={FS:g} Hz, "
          f"diverged={r.diverged}, rms u={np.std(r.u):.4g} V, "
          f"linear-case max |u| {np.abs(r_lin.u).max():.3g} V; median of {REPEATS} calls")
    for name, rate in rates.items():
        print(f"{name}_steps_per_s={rate:.4g}")
    print(f"ndc_vs_bare_loop={rates['ndc_kernel'] / rates['bare_loop']:.4g}")
    print(f"ndc_vs_input_output_response="
          f"{rates['ndc_kernel'] / rates['input_output_response']:.4g}")
    print(f"ndc_max_abs_diff_nonlinear={nonlin_diff:.3e}")
    print(f"ndc_max_abs_diff_linear={diff_lin:.3e}")


if __name__ == "__main__":
    main()
