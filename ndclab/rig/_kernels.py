"""numba kernel of the virtual rig: sampled-data loop with DAC, encoders, friction and limits."""

from __future__ import annotations

import math

import numpy as np
from numba import njit, prange

__all__ = ["simulate_batch", "simulate_batch_parallel", "ABORT_NAMES"]

#: Abort codes written by the kernel (index into this tuple; 0 = no abort).
ABORT_NAMES = ("", "saturation", "speed", "deflection", "divergence")

_TWO_PI_PER_REV = 2.0 * math.pi / 16000.0
_DIVERGED = 1e15


@njit(cache=True)
def _run_one(  # noqa: C901 - one flat loop is what numba optimises best
    b, Ad, Bu, Bt, pos_idx, vel_idx, nd, x0, Ac, Bc, Cc, Dc, xc0, m_servo,
    r, u_ext, dist_series, dist_disk, pos_dist, fc, fs, cog, drive_nm, dist_nm,
    flags, limits, sample_every, out_enc, out_u, out_d, out_abort, carry,
):
    if out_abort[b, 0] != 0:  # aborted in an earlier segment of a long run
        return
    nx = Ad.shape[1]
    nc = Ac.shape[1]
    n = r.shape[0]
    A = Ad[b]
    bu = Bu[b]
    T = Bt[b]
    AC = Ac[b]
    BC = Bc[b]
    CC = Cc[b]
    DC = Dc[b]
    UX = u_ext[min(b, u_ext.shape[0] - 1)]  # one shared row is allowed
    DS = dist_series[min(b, dist_series.shape[0] - 1)]
    ddisk = dist_disk[b]
    p_amp, p_cyc, p_ph = pos_dist[b, 0], pos_dist[b, 1], pos_dist[b, 2]
    cog_a, cog_r, cog_n = cog[b, 0], cog[b, 1], cog[b, 2]
    dnm = drive_nm[b]
    knm = dist_nm[b]
    fcb = fc[b]
    fsb = fs[b]
    inv_g = np.zeros(3)
    for i in range(nd):
        if T[vel_idx[i], i] != 0.0:
            inv_g[i] = 1.0 / T[vel_idx[i], i]
    x = x0[b].copy()
    xn = np.zeros(nx)
    xc = xc0[b].copy()
    xcn = np.zeros(nc)
    v = np.zeros(4)
    tq = np.zeros(3)
    stuck = np.zeros(3, dtype=np.bool_)
    sat_on, dacq_on, encq_on, delay_on = flags[0], flags[1], flags[2], flags[3]
    has_fric = fcb[0] > 0 or fcb[1] > 0 or fcb[2] > 0
    sat_ticks_max, max_speed, max_defl = limits[0], limits[1], limits[2]
    u_drive_max = limits[3] / dnm  # drive torque limit in effort units (inf: none)
    w_no_load = limits[4]  # back-EMF: no-load speed of disk 1, counts/s (inf: none)
    vel0 = vel_idx[0]
    for i in range(3):
        stuck[i] = carry[b, i] > 0.5
    u_prev = carry[b, 3]
    sat_run = int(carry[b, 4])
    u_apply = carry[b, 5]
    j_out = 0
    abort_code = 0
    ctl_cnt = 0
    acq_cnt = 0
    for k in range(n):
        do_ctl = ctl_cnt == 0
        ctl_cnt += 1
        if ctl_cnt == m_servo:
            ctl_cnt = 0
        do_acq = acq_cnt == 0
        acq_cnt += 1
        if acq_cnt == sample_every:
            acq_cnt = 0
        # encoders
        for i in range(3):
            if i < nd:
                th = x[pos_idx[i]]
                v[i + 1] = math.floor(th + 0.5) if encq_on else th
            else:
                v[i + 1] = 0.0
        # controller (every m_servo ticks)
        if do_ctl:
            v[0] = r[k]
            u = UX[k]
            for i in range(nc):
                u += CC[i] * xc[i]
            for j in range(4):
                u += DC[j] * v[j]
            for i in range(nc):
                s = 0.0
                for j in range(nc):
                    s += AC[i, j] * xc[j]
                for j in range(4):
                    s += BC[i, j] * v[j]
                xcn[i] = s
            for i in range(nc):
                xc[i] = xcn[i]
            if not (abs(u) < _DIVERGED):
                abort_code = 4
                out_abort[b, 1] = k
                out_abort[b, 2] = u if math.isfinite(u) else _DIVERGED
                out_abort[b, 3] = -1
                break
            if dacq_on:
                u = math.floor(u * 32.0 + 0.5) / 32.0  # 16-bit DAC: 1/KS effort per count
            saturated = False
            if sat_on:
                if u >= 32767.0 / 32.0:
                    u = 32767.0 / 32.0
                    saturated = True
                elif u <= -1024.0:
                    u = -1024.0
                    saturated = True
            if delay_on:
                u_apply = u_prev
                u_prev = u
            else:
                u_apply = u
            if saturated:
                sat_run += m_servo
            else:
                sat_run = 0
        # data acquisition
        if do_acq:
            for i in range(3):
                out_enc[b, i, j_out] = v[i + 1]
            out_u[b, j_out] = u_apply * (32.0 * 10.0 / 32768.0)
        # torques in N·m: cogging/ripple on disk 1, disturbance drive
        u_drive = u_apply  # the amplifier's current limit clips the torque command
        u_cap = u_drive_max
        if w_no_load < np.inf and u_drive * x[vel0] > 0.0:  # motoring: back-EMF
            u_cap = u_drive_max * max(0.0, 1.0 - abs(x[vel0]) / w_no_load)
        if u_drive > u_cap:
            u_drive = u_cap
        elif u_drive < -u_cap:
            u_drive = -u_cap
        tq[0] = 0.0
        tq[1] = 0.0
        tq[2] = 0.0
        if cog_a != 0.0 or cog_r != 0.0:
            ang = cog_n * _TWO_PI_PER_REV * x[pos_idx[0]]
            tq[0] += (cog_a + cog_r * dnm * abs(u_drive)) * math.sin(ang)
        dv = DS[k]
        if p_amp != 0.0:
            dv += p_amp * math.sin(p_cyc * _TWO_PI_PER_REV * x[pos_idx[ddisk]] + p_ph)
        if do_acq:
            out_d[b, j_out] = dv
            j_out += 1
        tq[ddisk] += knm * dv
        # exact ZOH step of the linear part
        for i in range(nx):
            s = bu[i] * u_drive
            for j in range(nx):
                s += A[i, j] * x[j]
            for j in range(nd):
                s += T[i, j] * tq[j]
            xn[i] = s
        # Coulomb friction with stiction: the constant torque over the step that stops the disk
        # if it can (|F| <= limit), else the full Coulomb torque against the motion.
        if has_fric:
            # one Gauss-Seidel sweep over the disks (the coupling through the springs within
            # one servo period is O(Ts^2 k / J) and small)
            for i in range(nd):
                vi = vel_idx[i]
                lim = fsb[i] if stuck[i] else fcb[i]
                if lim <= 0.0:
                    stuck[i] = False
                    continue
                Fi = -xn[vi] * inv_g[i]
                if Fi > lim:
                    Fi = lim
                    stuck[i] = False
                elif Fi < -lim:
                    Fi = -lim
                    stuck[i] = False
                else:
                    stuck[i] = True
                for j in range(nx):
                    xn[j] += T[j, i] * Fi
            for i in range(nd):
                if stuck[i]:  # held by stiction: at rest where it is
                    xn[vel_idx[i]] = 0.0
                    xn[pos_idx[i]] = x[pos_idx[i]]
        # safety limits (like the Executive's "Abort Control")
        bad = False
        for i in range(nx):
            bad |= not (abs(xn[i]) < _DIVERGED)
        if bad:
            abort_code = 4
            out_abort[b, 2] = _DIVERGED
            out_abort[b, 3] = -1
        if abort_code == 0 and sat_ticks_max > 0 and sat_run >= sat_ticks_max:
            abort_code = 1
            out_abort[b, 2] = sat_run
            out_abort[b, 3] = 1
        if abort_code == 0:
            for i in range(nd):
                sp = abs(xn[vel_idx[i]])
                if sp > max_speed:
                    abort_code = 2
                    out_abort[b, 2] = sp
                    out_abort[b, 3] = i + 1
                    break
        if abort_code == 0:
            for i in range(nd - 1):
                de = abs(xn[pos_idx[i]] - xn[pos_idx[i + 1]])
                if de > max_defl:
                    abort_code = 3
                    out_abort[b, 2] = de
                    out_abort[b, 3] = i + 1
                    break
        if abort_code != 0:
            out_abort[b, 1] = k
            break
        x, xn = xn, x
    out_abort[b, 0] = abort_code
    out_abort[b, 4] = j_out
    for i in range(nx):
        x0[b, i] = x[i]
    for i in range(nc):
        xc0[b, i] = xc[i]
    for i in range(3):
        carry[b, i] = 1.0 if stuck[i] else 0.0
    carry[b, 3] = u_prev
    carry[b, 4] = sat_run
    carry[b, 5] = u_apply


@njit(cache=True)
def simulate_batch(
    Ad, Bu, Bt, pos_idx, vel_idx, nd, x0, Ac, Bc, Cc, Dc, xc0, m_servo,
    r, u_ext, dist_series, dist_disk, pos_dist, fc, fs, cog, drive_nm, dist_nm,
    flags, limits, sample_every, out_enc, out_u, out_d, out_abort, carry,
):
    """Run `Ad.shape[0]` experiments; all outputs are written into the `out_*` arrays.

    Per run b: plant ``x+ = Ad x + Bu u + Bt tau`` (exact ZOH, tau in N·m per disk),
    controller ``xc+ = Ac xc + Bc v``, ``u = Cc xc + Dc v + u_ext`` with
    ``v = [r, y1, y2, y3]``. ``out_abort[b] = [code, tick, value, disk, n_samples]``.
    On return `x0`, `xc0` and
    `carry` (stuck flags, delayed effort, saturation ticks, applied effort) hold the final
    state, so a run can be continued (long runs in segments, Python callback controllers);
    a run whose ``out_abort[b, 0]`` is already non-zero is skipped.
    """
    for b in range(Ad.shape[0]):
        _run_one(
            b, Ad, Bu, Bt, pos_idx, vel_idx, nd, x0, Ac, Bc, Cc, Dc, xc0, m_servo,
            r, u_ext, dist_series, dist_disk, pos_dist, fc, fs, cog, drive_nm, dist_nm,
            flags, limits, sample_every, out_enc, out_u, out_d, out_abort, carry,
        )


@njit(cache=True, parallel=True)
def simulate_batch_parallel(
    Ad, Bu, Bt, pos_idx, vel_idx, nd, x0, Ac, Bc, Cc, Dc, xc0, m_servo,
    r, u_ext, dist_series, dist_disk, pos_dist, fc, fs, cog, drive_nm, dist_nm,
    flags, limits, sample_every, out_enc, out_u, out_d, out_abort, carry,
):
    """:func:`simulate_batch` with the runs spread over the CPU cores.

    Runs are independent and each writes only its own row of the outputs, so the results are
    bit-identical to the serial kernel whatever the number of threads.
    """
    for b in prange(Ad.shape[0]):
        _run_one(
            np.int64(b), Ad, Bu, Bt, pos_idx, vel_idx, nd, x0, Ac, Bc, Cc, Dc, xc0, m_servo,
            r, u_ext, dist_series, dist_disk, pos_dist, fc, fs, cog, drive_nm, dist_nm,
            flags, limits, sample_every, out_enc, out_u, out_d, out_abort, carry,
        )
