"""Speed of the virtual rig against the best honest alternatives for the same work.

The work: a 10 s step (1000 counts, 5 s up, 5 s down) on Plant #2 under the §6.7i LQR state
feedback, at the 0.884 ms servo period (11,312 steps), recording both encoders and the effort.

Contenders, each timed the same way (median of ``REPEATS`` calls after one warm-up call; each
call starts from the same prepared objects and includes sampling the trajectory and returning
the records; building the discrete closed-loop model is prepared once for every contender,
the rig's own ZOH matrices are cached after its warm-up run too):

* ``rig_full``: ``Rig.run`` with every imperfection on (the product);
* ``rig_ideal``: ``Rig.run`` with ``Imperfections.ideal()`` (the same linear loop as below);
* ``lfilter``: ``scipy.signal.lfilter`` on the closed loop's transfer functions r -> y1, y2, u;
* ``forced_response``: ``control.forced_response`` on the closed discrete loop (what a
  python-control user would write);
* ``numba_minimal``: a minimal numba loop ``x <- A x + B r``, ``y = C x + D r`` on the closed
  loop (the near-limit for this work); for the batches the same loop over the runs with
  ``numba.prange`` (as the rig's batch kernel spreads its runs over the cores);
* ``input_output_response``: python-control's generic path on the same interconnection (timed
  on 2 s, reported per step).

Prints ``name=value`` lines: ``*_steps_per_s`` for each, the ratios ``rig_ideal_vs_*`` and
``rig_full_vs_numba_minimal``, the batch rates against the minimal loop run as many times,
the agreement of each linear contender with the rig in ideal mode (``max_rel_diff_*``) and
the memory of long runs recorded every 100 steps. Targets (issue #16): rig single run >= 0.3x
and batch >= 0.5x of the minimal numba loop; memory proportional to the recorded samples.
"""

from __future__ import annotations

import tracemalloc

import numba
import numpy as np
import scipy.signal
from timing import median_s  # bench/timing.py (the script's own folder)

from ndclab.rig import Imperfections, Rig, closed_loop, simulate_python_control
from ndclab.rig.controllers import StateFeedback
from ndclab.rig.ecp205 import KC
from ndclab.rig.trajectory import dwell, step

K_LQR = np.array([0.717, 0.0294, 0.283, 0.0847])  # ECP manual §6.7i LQR gain, Plant #2
REPEATS = 15
BATCH = 32


def _median_s(fn, repeats: int = REPEATS) -> float:
    return median_s(fn, repeats)


@numba.njit(cache=True)
def _minimal_loop(A, B, C, D, r, out):  # pragma: no cover - the near-limit contender
    n, nx, ny = r.shape[0], A.shape[0], C.shape[0]
    x = np.zeros(nx)
    xn = np.zeros(nx)
    for k in range(n):
        for i in range(ny):
            acc = D[i] * r[k]
            for j in range(nx):
                acc += C[i, j] * x[j]
            out[i, k] = acc
        for i in range(nx):
            acc = B[i] * r[k]
            for j in range(nx):
                acc += A[i, j] * x[j]
            xn[i] = acc
        x[:] = xn


@numba.njit(cache=True, parallel=True)
def _minimal_batch(A, B, C, D, r, out):  # pragma: no cover - the near-limit batch
    for b in numba.prange(out.shape[0]):
        _minimal_loop(A, B, C, D, r, out[b])


def _peak_bytes(fn) -> int:
    tracemalloc.start()
    fn()
    peak = tracemalloc.get_traced_memory()[1]
    tracemalloc.stop()
    return peak


def main() -> None:
    traj = step(1000, dwell_s=5.0)  # 10 s: 5 s at 1000 counts, 5 s back at 0
    sf = StateFeedback(K_LQR, kpf=K_LQR[0] + K_LQR[2])
    rig = Rig(config=2)  # every imperfection on (defaults)
    ideal = Rig(config=2, imperfections=Imperfections.ideal())
    Ts = ideal.Ts
    n = int(round(traj.duration_s / Ts))
    t = np.arange(n) * Ts

    loop = closed_loop(ideal, sf)  # prepared once, for every contender below
    A, B = np.asarray(loop.A), np.asarray(loop.B).ravel()
    C, D = np.asarray(loop.C), np.asarray(loop.D).ravel()
    tfs = [scipy.signal.ss2tf(A, B.reshape(-1, 1), C[i:i + 1], D[i:i + 1]) for i in range(3)]

    def lfilter():
        r = traj.sample(t)
        return np.array([scipy.signal.lfilter(num.ravel(), den, r) for num, den in tfs])

    def minimal():
        out = np.empty((3, n))
        _minimal_loop(A, B, C, D, traj.sample(t), out)
        return out

    import control

    rates = {
        "rig_full": n / _median_s(lambda: rig.run(sf, traj)),
        "rig_ideal": n / _median_s(lambda: ideal.run(sf, traj)),
        "lfilter": n / _median_s(lfilter),
        "forced_response": n / _median_s(lambda: control.forced_response(loop, t,
                                                                         traj.sample(t))),
        "numba_minimal": n / _median_s(minimal),
    }
    short = step(1000, dwell_s=1.0)  # the generic path is slow: 2 s of the same loop
    n_short = int(round(short.duration_s / Ts))
    rates["input_output_response"] = n_short / _median_s(
        lambda: simulate_python_control(ideal, sf, short), 5)

    got = ideal.run(sf, traj)
    checks = {"forced_response": np.asarray(control.forced_response(loop, t, traj.sample(t))
                                            .outputs),
              "lfilter": lfilter(), "numba_minimal": minimal()}
    mine = np.vstack([got.encoders[:2], got.control_v / (32 * KC)])
    diffs = {k: float(np.max(np.abs(v - mine) / np.max(np.abs(mine), axis=1, keepdims=True)))
             for k, v in checks.items()}

    gains = [StateFeedback(K_LQR * f, kpf=(K_LQR[0] + K_LQR[2]) * f)
             for f in np.linspace(0.8, 1.2, BATCH)]
    batch_full = BATCH * n / _median_s(lambda: rig.run_batch(gains, traj), 5)
    batch_ideal = BATCH * n / _median_s(lambda: ideal.run_batch(gains, traj), 5)

    def minimal_batch():
        out = np.empty((BATCH, 3, n))
        _minimal_batch(A, B, C, D, traj.sample(t), out)
        return out

    minimal_batch_rate = BATCH * n / _median_s(minimal_batch, 5)

    # memory of long runs recorded every 100th step: 1.13e6 and 4.5e6 servo steps
    ideal.run(sf, dwell(10.0), sample_every=100)
    peaks = {T: _peak_bytes(lambda T=T: ideal.run(sf, dwell(T), sample_every=100))
             for T in (1000.0, 4000.0)}
    extra_steps = (4000.0 - 1000.0) / Ts

    print(f"# {n} servo steps per run; median of {REPEATS} calls (5 for the batches and the "
          f"generic path); batch of {BATCH} runs on {numba.get_num_threads()} threads")
    for name, rate in rates.items():
        print(f"{name}_steps_per_s={rate:.4g}")
    for name in ("lfilter", "forced_response", "numba_minimal", "input_output_response"):
        print(f"rig_ideal_vs_{name}={rates['rig_ideal'] / rates[name]:.3g}")
    print(f"rig_full_vs_numba_minimal={rates['rig_full'] / rates['numba_minimal']:.3g}")
    print(f"batch_full_steps_per_s={batch_full:.4g}")
    print(f"batch_ideal_steps_per_s={batch_ideal:.4g}")
    print(f"batch_numba_minimal_steps_per_s={minimal_batch_rate:.4g}")
    print(f"batch_ideal_vs_numba_minimal={batch_ideal / minimal_batch_rate:.3g}")
    print(f"batch_full_vs_numba_minimal={batch_full / minimal_batch_rate:.3g}")
    for name, diff in diffs.items():  # relative to each signal's peak; the rig in ideal mode
        print(f"max_rel_diff_{name}={diff:.3g}")
    for T, peak in peaks.items():
        print(f"memory_peak_mb_{T / Ts:.3g}_steps={peak / 1e6:.3g}")
    print(f"memory_bytes_per_extra_servo_step={(peaks[4000.0] - peaks[1000.0]) / extra_steps:.3g}"
          f"  # recorded every 100th: 6 rows x 8 B / 100 = 0.48")
    print("targets: rig_ideal_vs_numba_minimal>=0.3 batch_ideal_vs_numba_minimal>=0.5")


if __name__ == "__main__":
    main()
