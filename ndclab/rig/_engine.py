"""How the rig runs an experiment: inputs, kernel arrays, segmented kernel calls, results.

Shared implementation of :class:`ndclab.rig.Rig` (``run`` and ``run_batch``).
"""

from __future__ import annotations

import math
import threading
from dataclasses import dataclass, fields, replace
from typing import TYPE_CHECKING

import numpy as np

from ndclab.rig import _kernels
from ndclab.rig.controllers import Callback, CompiledController
from ndclab.rig.ecp205 import KE
from ndclab.rig.hardware import DISTURBANCE_NM_PER_V, Disturbance
from ndclab.rig.run import Abort, Run
from ndclab.rig.trajectory import Trajectory
from ndclab.rig.units import rad_to_counts
from ndclab.rig.zoh import zoh_plant
from ndclab.validate import real_array

if TYPE_CHECKING:
    from ndclab.rig.apparatus import Rig

__all__ = ["SEGMENT_STEPS", "Setup", "execute", "run_callback"]


@dataclass(frozen=True)
class Setup:
    """Validated inputs of a run; `inputs` samples them over a range of servo steps."""

    trajectory: Trajectory
    n: int  # servo steps
    Ts: float  # servo period (s)
    dist: Disturbance | None
    sample_every: int
    x_init: np.ndarray
    clamp: tuple[int, ...]
    imperfections_repr: str  # for the runs' metadata, formatted once per batch

    @classmethod
    def make(cls, rig, trajectory, duration_s, disturbance, sample_every, initial_counts, clamp):
        if not isinstance(trajectory, Trajectory):
            raise TypeError(f"trajectory={trajectory!r} must be an ndclab.rig.Trajectory")
        T = trajectory.duration_s if duration_s is None else duration_s
        if isinstance(T, bool) or not isinstance(T, int | float):
            raise TypeError(f"duration_s={duration_s!r} must be a real number or None")
        if not (isinstance(T, int | float) and math.isfinite(T) and T > 0):
            raise ValueError(f"duration_s={duration_s!r} must be positive")
        if isinstance(sample_every, bool) or not isinstance(sample_every, int):
            raise TypeError(f"sample_every={sample_every!r} must be an int")
        if sample_every < 1:
            raise ValueError(f"{sample_every=} must be >= 1")
        if disturbance is not None and not isinstance(disturbance, Disturbance):
            raise TypeError(f"disturbance={disturbance!r} must be a Disturbance or None")
        n_disks = rig.params.n_disks
        if disturbance is not None and disturbance.disk > n_disks:
            raise ValueError(f"disturbance disk={disturbance.disk} but config={rig.config}")
        if isinstance(clamp, str) or not hasattr(clamp, "__iter__"):
            raise TypeError(f"clamp={clamp!r} must be a sequence of disk numbers")
        clamp = tuple(clamp)
        if any(isinstance(d, bool) or not isinstance(d, int | np.integer) for d in clamp):
            raise TypeError(f"clamp={clamp!r} must hold ints (disk numbers)")
        clamp = tuple(int(d) for d in clamp)
        for d in clamp:
            if d not in range(1, n_disks + 1):
                raise ValueError(f"clamp={clamp!r}: disks must be in 1..{n_disks}")
        n = max(1, int(round(T / rig.Ts)))
        x = np.zeros(3)
        if initial_counts is not None:
            arr = real_array(initial_counts, "initial_counts").ravel()
            if arr.shape[0] != n_disks or not np.all(np.isfinite(arr)):
                raise ValueError(f"initial_counts={initial_counts!r} needs {n_disks} finite values")
            x[:n_disks] = arr
        return cls(trajectory, n, rig.Ts, disturbance, sample_every, x, clamp,
                   repr(rig.imperfections))

    def inputs(self, k0: int, k1: int) -> tuple[np.ndarray, np.ndarray]:
        """Return the reference (counts) and disturbance drive (V) at steps ``k0 <= k < k1``."""
        t = np.arange(k0, k1) * self.Ts
        r = np.asarray(self.trajectory.sample(t), dtype=float)
        d = np.zeros(k1 - k0)
        dist = self.dist
        if dist is not None:
            d += dist.volts
            if dist.cycles_per_rev == 0.0:
                d += dist.amplitude_v * np.sin(2 * np.pi * dist.freq_hz * t + dist.phase_rad)
            if dist.trajectory is not None:
                d += dist.trajectory.sample(t)
        return r, d


@dataclass(frozen=True, eq=False)
class KernelArgs:
    """The arrays of ``_kernels.simulate_batch``, named, in the kernel's argument order.

    Leading dimension B (one row per run) unless noted; see the kernel for the layout.
    """

    Ad: np.ndarray  # (B, n, n) ZOH plant (with the amplifier lag state)
    Bu: np.ndarray  # (B, n) effort input
    Bt: np.ndarray  # (B, n, 3) torque inputs per disk
    pos: np.ndarray  # (3,) state index of each disk position
    vel: np.ndarray  # (3,) state index of each disk velocity
    n_disks: int
    x0: np.ndarray  # (B, n) initial plant state
    Ac: np.ndarray  # (B, nc, nc) controller
    Bc: np.ndarray  # (B, nc, 4)
    Cc: np.ndarray  # (B, nc)
    Dc: np.ndarray  # (B, 4)
    xc0: np.ndarray  # (B, nc)
    servo_multiple: int
    r: np.ndarray  # (n_steps,) reference (counts)
    u_ext: np.ndarray  # (1, n_steps) effort added to the controller output
    dist_series: np.ndarray  # (1, n_steps) disturbance drive (V)
    dist_disk: np.ndarray  # (B,) disk index of the disturbance drive
    pos_dist: np.ndarray  # (B, 3) position-dependent disturbance: amplitude, cycles/rev, phase
    coulomb: np.ndarray  # (B, 3) Coulomb friction (N·m)
    breakaway: np.ndarray  # (B, 3) static friction (N·m)
    cogging: np.ndarray  # (B, 3) cogging torque, ripple fraction, cycles/rev
    drive_nm: np.ndarray  # (B,) drive torque per effort unit through the gain chain
    dist_nm: np.ndarray  # (B,) disturbance-drive torque per volt
    flags: np.ndarray  # (4,) bool: DAC saturation, DAC quantization, encoders, delay
    limits: np.ndarray  # (4,) saturation ticks, speed, deflection, drive torque limit

    def astuple(self) -> tuple:
        """Return the fields in the kernel's positional order (no copies)."""
        return tuple(getattr(self, f.name) for f in fields(self))


def pack(rig: Rig, setup: Setup, plants, ccs) -> KernelArgs:
    """Return the arrays of `_kernels.simulate_batch`, one row per run.

    The per-step inputs (``r``, ``u_ext``, ``dist_series``) are empty, set for each segment.
    """
    imp, lim = rig.imperfections, rig.limits
    B, nd = len(plants), plants[0].n_disks
    disc = [zoh_plant(p, imp.amp_lag_s, rig.Ts, setup.clamp) for p in plants]
    pos, vel = disc[0][3], disc[0][4]
    x0 = np.zeros((B, disc[0][0].shape[0]))
    x0[:, pos[:nd]] = setup.x_init[:nd]
    y0 = np.floor(setup.x_init + 0.5) if imp.encoder_quantization else setup.x_init
    nc = max(c.Ac.shape[0] for c in ccs)
    Ac, Bc, Cc = np.zeros((B, nc, nc)), np.zeros((B, nc, 4)), np.zeros((B, nc))
    Dc, xc0 = np.zeros((B, 4)), np.zeros((B, nc))
    for b, c in enumerate(ccs):
        k = c.Ac.shape[0]
        Ac[b, :k, :k], Bc[b, :k], Cc[b, :k], Dc[b] = c.Ac, c.Bc, c.Cc, c.Dc
        xc0[b, :k] = c.initial_state(y0)
    fc = np.tile(np.array(rig.coulomb_nm), (B, 1))
    for d in setup.clamp:
        fc[:, d - 1] = 0.0
    dd = setup.dist
    pos_dist = np.zeros((B, 3))
    if dd is not None and dd.cycles_per_rev != 0.0:
        pos_dist[:] = (dd.amplitude_v, dd.cycles_per_rev, dd.phase_rad)
    sat_s = lim.max_saturation_s
    sat_ticks = 0 if sat_s is None else max(1, math.ceil(sat_s / rig.Ts))
    limits = np.array([sat_ticks,
                       np.inf if lim.max_speed_counts_s is None else lim.max_speed_counts_s,
                       np.inf if lim.max_deflection_counts is None else lim.max_deflection_counts,
                       np.inf if imp.drive_torque_limit_nm is None else imp.drive_torque_limit_nm,
                       np.inf if imp.drive_no_load_speed_rad_s is None
                       else rad_to_counts(imp.drive_no_load_speed_rad_s)])
    return KernelArgs(
        Ad=np.stack([d[0] for d in disc]), Bu=np.stack([d[1] for d in disc]),
        Bt=np.stack([d[2] for d in disc]), pos=pos, vel=vel, n_disks=nd, x0=x0,
        Ac=Ac, Bc=Bc, Cc=Cc, Dc=Dc, xc0=xc0, servo_multiple=rig.servo_multiple,
        r=_NO_STEPS, u_ext=_NO_STEPS.reshape(1, 0), dist_series=_NO_STEPS.reshape(1, 0),
        dist_disk=np.full(B, 0 if dd is None else dd.disk - 1, dtype=np.int64),
        pos_dist=pos_dist, coulomb=fc, breakaway=fc * imp.breakaway_ratio,
        cogging=np.tile([imp.cogging_nm, imp.ripple_fraction, imp.cogging_cycles_per_rev],
                        (B, 1)),
        drive_nm=np.array([p.khw / KE for p in plants]),
        dist_nm=np.full(B, DISTURBANCE_NM_PER_V),
        flags=np.array([imp.dac_saturation, imp.dac_quantization, imp.encoder_quantization,
                        imp.computation_delay], dtype=np.bool_),
        limits=limits)


def outputs(B: int, n: int, every: int):
    """Kernel outputs: encoders, effort, disturbance, status, carry (zeroed).

    The records are written by the kernel up to each run's sample count, so only their first
    sample (what a run aborted before its first acquisition shows) is zeroed here: zeroing
    megabytes of records that are overwritten cost ~15 % of a batch.
    """
    m = -(-n // every)
    enc, u, d = np.empty((B, 3, m)), np.empty((B, m)), np.empty((B, m))
    enc[..., 0] = u[:, 0] = d[:, 0] = 0.0
    return enc, u, d, np.zeros((B, 5)), np.zeros((B, 6))


_PARALLEL_LOCK = threading.Lock()

#: servo steps per kernel call of a long run: the inputs are sampled one segment at a time, so
#: a run's memory follows its recorded samples (``sample_every``), not its servo steps
SEGMENT_STEPS = 1 << 16
_NO_STEPS = np.zeros(0)


def execute(rig: Rig, setup: Setup, plants, ccs, controllers) -> list[Run]:
    """Run compiled controllers on plants (one run per pair), in segments of `SEGMENT_STEPS`."""
    B, n, e = len(plants), setup.n, setup.sample_every
    args = pack(rig, setup, plants, ccs)
    outs = outputs(B, n, e)
    status = outs[3]
    # segments keep the controller and acquisition clocks aligned: a multiple of both periods
    period = math.lcm(e, rig.servo_multiple)
    length = n if n <= SEGMENT_STEPS else max(period, SEGMENT_STEPS // period * period)
    reference = np.empty(-(-n // e))
    for k0 in range(0, n, length):
        k1 = min(n, k0 + length)
        r, d = setup.inputs(k0, k1)
        reference[k0 // e:k0 // e + len(r[::e])] = r[::e]
        seg = replace(args, r=r, u_ext=np.zeros((1, k1 - k0)), dist_series=d.reshape(1, -1))
        seg_outs = outs if length == n else (*outputs(B, k1 - k0, e)[:3], status, outs[4])
        alive = np.flatnonzero(status[:, 0] == 0)  # the kernel skips runs already aborted
        _run_kernel(seg, e, seg_outs)
        if seg_outs is not outs:
            j0 = k0 // e
            for b in alive:
                cnt = int(status[b, 4])
                for full, part in zip(outs[:3], seg_outs[:3], strict=True):
                    full[b, ..., j0:j0 + cnt] = part[b, ..., :cnt]
                status[b, 4] = j0 + cnt
                if status[b, 0] != 0:
                    status[b, 1] += k0
            if not np.any(status[:, 0] == 0):
                break
    reprs = {id(p): repr(p) for p in plants}  # a batch often shares one PlantParams
    reference.setflags(write=False)
    times = np.arange(reference.size) * (rig.Ts * e)
    times.setflags(write=False)
    return [make_run(rig, setup, outs, b, reprs[id(plants[b])], controllers[b], reference,
                     times) for b in range(B)]


def _run_kernel(args: KernelArgs, sample_every: int, outs) -> None:
    """One kernel call: a batch spreads its runs over the cores, a single run stays on one."""
    with np.errstate(all="ignore"):
        if args.Ad.shape[0] > 1:
            # numba's parallel region is not re-entrant under every threading layer (the
            # 'workqueue' layer aborts the process on concurrent launches): one at a time
            with _PARALLEL_LOCK:
                _kernels.simulate_batch_parallel(*args.astuple(), sample_every, *outs)
        else:
            _kernels.simulate_batch(*args.astuple(), sample_every, *outs)


def run_callback(rig: Rig, setup: Setup, controller: Callback) -> Run:
    """Run a Python `Callback` controller: one kernel call per control period."""
    n, m = setup.n, rig.servo_multiple
    r_all, d_all = setup.inputs(0, n)
    cc = CompiledController(np.zeros((0, 0)), np.zeros((0, 4)), np.zeros(0), np.zeros(4),
                            np.zeros(0, dtype=np.int64), True)
    args = pack(rig, setup, [rig.params], [cc])
    full = outputs(1, n, 1)
    x0, pos, quant = args.x0, args.pos, rig.imperfections.encoder_quantization
    nd = rig.params.n_disks
    k = 0
    bad = None  # the callback's non-finite return value, if any
    while k < n:
        seg = slice(k, min(k + m, n))
        th = np.zeros(3)
        th[:nd] = x0[0, pos[:nd]]
        y = np.floor(th + 0.5) if quant else th
        u = _effort(controller.fn(k * rig.Ts, float(r_all[k]), y), k * rig.Ts)
        if not math.isfinite(u):
            bad, u = u, 1e300  # the kernel turns it into a divergence abort
        # x0, xc0 and the carry row are updated in place by the kernel: the next segment
        # continues from where this one stopped
        seg_args = replace(args, r=r_all[seg], u_ext=np.full((1, seg.stop - k), u),
                           dist_series=d_all[seg].reshape(1, -1))
        outs = outputs(1, seg.stop - k, 1)
        outs = (*outs[:4], full[4])
        _run_kernel(seg_args, 1, outs)
        cnt = int(outs[3][0, 4])
        full[0][:, :, k:k + cnt], full[1][:, k:k + cnt], full[2][:, k:k + cnt] = (
            outs[0][:, :, :cnt], outs[1][:, :cnt], outs[2][:, :cnt])
        if outs[3][0, 0] != 0:
            full[3][0] = outs[3][0]
            full[3][0, 1] += k
            full[3][0, 4] = k + cnt
            break
        k = seg.stop
    else:
        full[3][0, 4] = n
    e = setup.sample_every
    dec = (full[0][:, :, ::e], full[1][:, ::e], full[2][:, ::e], full[3], full[4])
    dec[3][0, 4] = -(-int(full[3][0, 4]) // e)
    run = make_run(rig, setup, dec, 0, repr(rig.params), controller, r_all[::e].copy())
    if bad is not None and run.abort is not None:
        msg = (f"Abort Control: the Callback controller returned {bad} (not a finite effort) at "
               f"t = {run.abort.time_s:.6g} s")
        run = replace(run, abort=replace(run.abort, value=bad, disk=None, message=msg))
    return run


def _effort(out, t: float) -> float:
    try:
        return float(out)
    except (TypeError, ValueError):
        raise TypeError(f"the Callback controller returned {out!r} at t = {t:.6g} s; it must "
                        "return the control effort as a real number") from None


ABORT_MESSAGES = {
    1: "Control effort saturated too long",
    2: "Disk speed limit",
    3: "Shaft deflection limit",
    4: "Numerical divergence (unstable loop)",
}


def make_run(rig: Rig, setup: Setup, outs, b: int, params: str, controller,
             reference: np.ndarray, times: np.ndarray | None = None) -> Run:
    """Return the `Run` of row `b` of the kernel outputs (`reference`: decimated)."""
    enc, u_v, d_v, ab, _ = outs
    e = setup.sample_every
    cnt = max(1, int(ab[b, 4]))
    times = np.arange(reference.size) * (rig.Ts * e) if times is None else times
    abort = None
    code = int(ab[b, 0])
    if code:
        name = _kernels.ABORT_NAMES[code]
        lim = rig.limits
        threshold = {1: lim.max_saturation_s, 2: lim.max_speed_counts_s,
                     3: lim.max_deflection_counts, 4: 1e15}[code]
        value = float(ab[b, 2]) * (rig.Ts if code == 1 else 1.0)
        disk = None if ab[b, 3] < 1 else int(ab[b, 3])
        time_s = float(ab[b, 1]) * rig.Ts
        abort = Abort(limit=name, time_s=time_s, value=value, threshold=float(threshold),
                      disk=disk, message=ABORT_MESSAGES[code])
    meta = {"Ts": rig.Ts * e, "servo_Ts": rig.Ts, "sample_every": e, "config": rig.config,
            "unit": rig.unit, "weights": rig.weights, "controller": repr(controller),
            "trajectory": setup.trajectory, "imperfections": setup.imperfections_repr,
            "params": params, "servo_multiple": rig.servo_multiple}
    # The kernel never leaves NaN/inf (it aborts first) and the output rows belong to this
    # run alone, so they are handed over without a copy. The time base and the reference are
    # the batch's own arrays, shared by its runs as read-only views (Run makes them so).
    return Run._trusted(t=times[:cnt], reference=reference[:cnt],
                        encoders=enc[b, :, :cnt], control_v=u_v[b, :cnt],
                        disturbance_v=d_v[b, :cnt], abort=abort, meta=meta)
