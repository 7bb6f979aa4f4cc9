"""Observer-based control (LQG): discrete LQR, steady-state Kalman filter, rig compensator."""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING

import control
import numpy as np
from numpy.typing import ArrayLike

from ndclab.linear._common import check_params
from ndclab.linear.analysis import Margins, loop_margins
from ndclab.linear.sampling import sampled_open_loop
from ndclab.rig.apparatus import Rig
from ndclab.rig.controllers import CompiledController, Controller
from ndclab.rig.ecp205 import KE, PlantParams, plant_matrices
from ndclab.rig.run import Run
from ndclab.rig.style import styled
from ndclab.rig.zoh import zoh_plant
from ndclab.validate import positive

if TYPE_CHECKING:
    from matplotlib.axes import Axes

__all__ = [
    "QUANTIZATION_VARIANCE",
    "discretize",
    "LqgController",
    "LqgDesign",
    "lqg_design",
    "sampled_margins",
    "true_states",
]

#: Variance (counts^2) of the rounding error of an encoder with a 1-count step q: the error is
#: uniform on [-q/2, q/2] while the disk moves many counts per sample, so q^2 / 12.
QUANTIZATION_VARIANCE = 1.0 / 12.0

_EFFORT_PER_V = 1024.0 / 10.0  # control-effort units per DAC volt (10 V = 1024 units)


def discretize(params: PlantParams, Ts: float) -> control.StateSpace:
    """Return the ZOH model of the A.1i plant at the servo period `Ts`.

    States ``[theta1, omega1, theta2, omega2, ...]`` (counts, counts/s); inputs the control
    effort then a torque (N·m) on each disk, all held over a sample; outputs the disk
    positions (counts), one per encoder.

    Parameters
    ----------
    params : PlantParams
        The plant (identified or true).
    Ts : float
        Sampling period (s), positive.

    Returns
    -------
    control.StateSpace
        Discrete system (``dt = Ts``) with ``1 + n_disks`` inputs and ``n_disks`` outputs.

    Examples
    --------
    >>> from ndclab.rig.ecp205 import manual_plant
    >>> sysd = discretize(manual_plant(2), 0.000884)
    >>> sysd.ninputs, sysd.noutputs, bool(np.isclose(sysd.dt, 0.000884))
    (3, 2, True)
    """
    params = check_params(params)
    Ts = positive(Ts, "Ts")
    A, Bu, Bt = plant_matrices(params)
    C = np.zeros((params.n_disks, A.shape[0]))
    C[np.arange(params.n_disks), 2 * np.arange(params.n_disks)] = 1.0
    sysc = control.ss(A, np.column_stack([Bu, Bt]), C, np.zeros((C.shape[0], 1 + Bt.shape[1])))
    return control.c2d(sysc, Ts, method="zoh")


@dataclass(frozen=True)
class LqgController:
    """A linear discrete compensator on the rig: ``xc+ = Ac xc + Bc w``, ``u = Cc xc + Dc w``.

    ``w = [r, y_e1, y_e2, ...]`` (counts) holds the reference and the readings of
    `encoders`; the states are the plant's state estimate, so their positions start at the
    encoder readings (`CompiledController.initial_state`).

    Attributes
    ----------
    Ac, Bc, Cc, Dc : numpy.ndarray
        Shapes ``(n, n)``, ``(n, 1 + n_y)``, ``(n,)``, ``(1 + n_y,)``.
    encoders : tuple of int
        The encoders read (1-based), ``n_y`` of them.
    Ts : float
        Sampling period (s) the compensator was designed for.

    Examples
    --------
    >>> from ndclab.rig.ecp205 import manual_plant
    >>> c = lqg_design(manual_plant(2), 0.000884).controller()
    >>> c.compile(0.000884, 2).Bc.shape  # inputs r, y1, y2, y3
    (4, 4)
    """

    Ac: np.ndarray
    Bc: np.ndarray
    Cc: np.ndarray
    Dc: np.ndarray
    encoders: tuple[int, ...]
    Ts: float

    def compile(self, Ts: float, n_disks: int) -> CompiledController:
        """Compile for the rig kernel (``v = [r, y1, y2, y3]``).

        Parameters
        ----------
        Ts : float
            The rig's controller period (s); must equal the design's `Ts`.
        n_disks : int
            Number of disks of the plant; must be ``n // 2``.

        Returns
        -------
        CompiledController
            The compensator as kernel arrays.
        """
        if not math.isclose(Ts, self.Ts, rel_tol=1e-9):
            raise ValueError(f"{Ts=} differs from the design's sampling period {self.Ts}")
        n = self.Ac.shape[0]
        if n != 2 * n_disks:
            raise ValueError(f"{n_disks=} but the compensator estimates {n} states")
        Bc, Dc = np.zeros((n, 4)), np.zeros(4)
        cols = [0, *self.encoders]
        Bc[:, cols], Dc[cols] = self.Bc, self.Dc
        y_states = np.zeros(n, dtype=np.int64)
        y_states[0::2] = np.arange(1, n_disks + 1)
        return CompiledController(self.Ac.copy(), Bc, self.Cc.copy(), Dc, y_states)


@dataclass(frozen=True)
class LqgDesign:
    """Discrete LQR gain, steady-state Kalman filter and the observer-based compensator.

    The control law is ``u = kpf r - K xhat``. ``form="current"`` uses the estimate
    ``xhat[k|k]`` that already holds the reading ``y[k]`` (gain `M`); ``"predictor"`` uses
    ``xhat[k|k-1]`` (gain ``L = A M``, python-control's ``dlqe`` form).

    Attributes
    ----------
    plant : control.StateSpace
        The ZOH design model (`discretize`), outputs restricted to `encoders`.
    K : numpy.ndarray
        State-feedback gain from ``control.dlqr``, shape ``(n,)``.
    L : numpy.ndarray
        Predictor Kalman gain from ``control.dlqe``, shape ``(n, n_y)``.
    M : numpy.ndarray
        Current-estimate (measurement update) gain ``P C^T (C P C^T + V)^-1``, ``(n, n_y)``.
    P : numpy.ndarray
        A-priori error covariance (counts^2 ...), shape ``(n, n)``.
    kpf : float
        Reference gain: unit DC gain from r to the last disk's position.
    controller_poles, observer_poles : numpy.ndarray
        ``eig(A - B K)`` and ``eig(A - L C)`` (z-plane), sorted.
    encoders : tuple of int
        The encoders the filter reads.
    form : str
        ``"current"`` or ``"predictor"``.
    W, V : numpy.ndarray
        Process-noise (torque, N·m^2) and measurement-noise (counts^2) covariances.
    """

    plant: control.StateSpace
    K: np.ndarray
    L: np.ndarray
    M: np.ndarray
    P: np.ndarray
    kpf: float
    controller_poles: np.ndarray
    observer_poles: np.ndarray
    encoders: tuple[int, ...]
    form: str
    W: np.ndarray
    V: np.ndarray

    @property
    def Ts(self) -> float:
        """Sampling period (s)."""
        return float(self.plant.dt)

    def _abcd(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        return np.asarray(self.plant.A), np.asarray(self.plant.B)[:, 0], np.asarray(self.plant.C)

    def _matrices(self) -> tuple[np.ndarray, ...]:
        """Compensator ``(Ac, Bc, Cc, Dc)`` and estimator output ``(Ce, De)`` on ``[r, y]``."""
        A, B, C = self._abcd()
        n, ny = A.shape[0], C.shape[0]
        K, BK = self.K, np.outer(B, self.K)
        if self.form == "current":
            IMC = np.eye(n) - self.M @ C
            Ac, By = (A - BK) @ IMC, (A - BK) @ self.M
            Cc, Dy = -K @ IMC, -K @ self.M
            Ce, De = IMC, np.column_stack([np.zeros(n), self.M])
        else:
            Ac, By = A - BK - self.L @ C, self.L
            Cc, Dy = -K, np.zeros(ny)
            Ce, De = np.eye(n), np.zeros((n, 1 + ny))
        Bc = np.column_stack([self.kpf * B, By])
        return Ac, Bc, Cc, np.concatenate([[self.kpf], Dy]), Ce, De

    def controller(self) -> LqgController:
        """Return the compensator as a rig controller (inputs r and the `encoders`).

        Returns
        -------
        LqgController
            ``compile(Ts, n_disks)`` gives its `CompiledController`.
        """
        Ac, Bc, Cc, Dc, _, _ = self._matrices()
        return LqgController(Ac, Bc, Cc, Dc, self.encoders, self.Ts)

    def compensator(self) -> control.StateSpace:
        """Return the compensator from ``[r, y_e...]`` (counts) to the effort.

        Returns
        -------
        control.StateSpace
            Discrete, ``n`` states, ``1 + n_y`` inputs, one output.
        """
        Ac, Bc, Cc, Dc, _, _ = self._matrices()
        return control.ss(Ac, Bc, Cc.reshape(1, -1), Dc.reshape(1, -1), self.Ts)

    def closed_loop_poles(self) -> np.ndarray:
        """Eigenvalues of the design model in feedback with the compensator (z-plane).

        Returns
        -------
        numpy.ndarray
            The ``2 n`` closed-loop poles, sorted; by the separation principle they are
            `controller_poles` together with `observer_poles`.
        """
        A, B, C = self._abcd()
        Ac, Bc, Cc, Dc, _, _ = self._matrices()
        By, Dy = Bc[:, 1:], Dc[1:]
        top = np.hstack([A + np.outer(B, Dy @ C), np.outer(B, Cc)])
        return np.sort_complex(np.linalg.eigvals(np.vstack([top, np.hstack([By @ C, Ac])])))

    def estimates(self, run: Run) -> np.ndarray:
        """Replay the filter on a run's reference and encoder readings.

        Parameters
        ----------
        run : Run
            A run of this compensator at its sampling period (``sample_every = 1``).

        Returns
        -------
        numpy.ndarray
            The estimates the compensator used, ``xhat[k|k]`` (current) or ``xhat[k|k-1]``
            (predictor), shape ``(n, run.n)`` (counts, counts/s).
        """
        _check_servo_run(run, self.Ts)
        Ac, Bc, _, _, Ce, De = self._matrices()
        w = np.vstack([run.reference, run.encoders[[e - 1 for e in self.encoders]]])
        x0 = np.zeros(Ac.shape[0])
        x0[0::2] = run.encoders[: Ac.shape[0] // 2, 0]
        sys = control.ss(Ac, Bc, Ce, De, self.Ts)
        return np.asarray(control.forced_response(sys, U=w, X0=x0).outputs)

    @styled
    def plot(self, ax: Axes | None = None) -> Axes:
        """Plot the controller and observer poles (as s-plane poles, in Hz).

        Parameters
        ----------
        ax : matplotlib.axes.Axes, optional
            Axes to draw on; None creates a new figure.

        Returns
        -------
        matplotlib.axes.Axes
            The Axes drawn on.
        """
        from ndclab.rig.plots import plot_poles_hz

        s = [np.log(p.astype(complex)) / self.Ts for p in (self.controller_poles,
                                                            self.observer_poles)]
        ax = plot_poles_hz(s, ax=ax, labels=["controller eig(A - BK)", "observer eig(A - LC)"])
        ax.lines[1].set_marker("o")
        ax.lines[1].set_markerfacecolor("none")
        ax.legend()
        return ax


def _encoders(encoders: Sequence[int], n_disks: int, name: str) -> tuple[int, ...]:
    enc = tuple(encoders)
    if not enc or any(isinstance(e, bool) or not isinstance(e, int | np.integer) for e in enc):
        raise TypeError(f"{name}={encoders!r} must be a non-empty sequence of ints")
    if len(set(enc)) != len(enc) or not all(1 <= e <= n_disks for e in enc):
        raise ValueError(f"{name}={encoders!r} must be distinct disks in 1..{n_disks}")
    return tuple(int(e) for e in sorted(enc))


def lqg_design(params: PlantParams, Ts: float, *, Q: ArrayLike | None = None, r: float = 1.0,
               torque_std_nm: float = 0.01, noise_disks: Sequence[int] = (1,),
               encoders: Sequence[int] = (1, 2), meas_var: float = QUANTIZATION_VARIANCE,
               form: str = "current") -> LqgDesign:
    """Design the LQG compensator of `params` at `Ts` with ``control.dlqr`` and ``dlqe``.

    Cost ``sum(x^T Q x + r u^2)`` on the ZOH model; process noise a torque of standard
    deviation `torque_std_nm` per sample (held over the sample, independent from sample to
    sample) on each disk of `noise_disks`; measurement noise of variance `meas_var` on each
    encoder read.

    Parameters
    ----------
    params : PlantParams
        Design model.
    Ts : float
        Sampling period (s).
    Q : array_like, optional
        State weight (``2 n_disks`` square); default weights the last disk's position only
        (§6.7i: ``diag(0, 0, 1, 0)`` for Plant #2).
    r : float
        Control weight, positive.
    torque_std_nm : float
        Process-noise standard deviation per sample (N·m), positive.
    noise_disks : sequence of int
        Disks (1-based) the process noise acts on.
    encoders : sequence of int
        Encoders the filter reads.
    meas_var : float
        Encoder noise variance (counts^2), positive; default `QUANTIZATION_VARIANCE`.
    form : str
        ``"current"`` (use ``y[k]`` at once) or ``"predictor"``.

    Returns
    -------
    LqgDesign
        Gains, covariances, poles and the compensator.

    Examples
    --------
    >>> from ndclab.rig.ecp205 import manual_plant
    >>> d = lqg_design(manual_plant(2), 0.000884)
    >>> np.round(d.K, 4).tolist()  # the continuous §6.7i gain: [0.717, 0.0294, 0.283, 0.0847]
    [0.7052, 0.0291, 0.2741, 0.083]
    >>> bool(np.all(np.abs(d.closed_loop_poles()) < 1))
    True
    """
    params = check_params(params)
    sysd = discretize(params, Ts)
    n, nd = sysd.nstates, params.n_disks
    enc = _encoders(encoders, nd, "encoders")
    dist = _encoders(noise_disks, nd, "noise_disks")
    Q = np.diag(np.eye(n)[-2]) if Q is None else np.asarray(Q, float)
    if Q.shape != (n, n) or not np.allclose(Q, Q.T) or np.min(np.linalg.eigvalsh(Q)) < -1e-12:
        raise ValueError(f"Q must be a symmetric positive semidefinite {n} x {n} matrix")
    r = positive(r, "r")
    sw = positive(torque_std_nm, "torque_std_nm")
    meas_var = positive(meas_var, "meas_var")
    if form not in ("current", "predictor"):
        raise ValueError(f"form={form!r} must be 'current' or 'predictor'")
    A, B = np.asarray(sysd.A), np.asarray(sysd.B)
    C = np.asarray(sysd.C)[[e - 1 for e in enc]]
    plant = control.ss(A, B, C, np.zeros((len(enc), B.shape[1])), sysd.dt)
    K, _, Ec = control.dlqr(A, B[:, :1], Q, r)
    K = np.asarray(K).ravel()
    G = B[:, [d for d in dist]]  # torque columns: input 1 + (disk - 1)
    W, V = sw**2 * np.eye(len(dist)), meas_var * np.eye(len(enc))
    GWG = G @ W @ G.T  # passed as the noise covariance of x: exactly symmetric, which
    L, P, Eo = control.dlqe(A, np.eye(n), C, (GWG + GWG.T) / 2, V)  # dlqe checks
    P = np.asarray(P)
    M = P @ C.T @ np.linalg.inv(C @ P @ C.T + V)
    e_last = np.eye(n)[-2]
    kpf = 1.0 / float(e_last @ np.linalg.solve(np.eye(n) - A + np.outer(B[:, 0], K), B[:, 0]))
    return LqgDesign(plant=plant, K=K, L=np.asarray(L), M=M, P=P, kpf=kpf,
                     controller_poles=np.sort_complex(np.asarray(Ec, complex)),
                     observer_poles=np.sort_complex(np.asarray(Eo, complex)),
                     encoders=enc, form=form, W=W, V=V)


def _check_servo_run(run: Run, Ts: float) -> None:
    if not isinstance(run, Run):
        raise TypeError(f"run={run!r} must be a Run")
    if run.meta.get("sample_every", 1) != 1 or run.n < 2 or \
            not math.isclose(float(np.median(np.diff(run.t))), Ts, rel_tol=1e-6):
        raise ValueError(f"run must be sampled every servo period Ts={Ts} (sample_every=1)")


def true_states(rig: Rig, run: Run) -> np.ndarray:
    """Recompute the plant's true states of a run on a friction-free rig from its logged effort.

    On a rig whose only non-linear effects are the quantizers, the DAC and drive limits and
    whose other effects are linear (amplifier lag), the state follows exactly from the
    applied effort: ``x[k+1] = Ad x[k] + Bu u[k]``, the rig's own ZOH step. The replayed
    positions are checked against the logged encoder readings.

    Parameters
    ----------
    rig : Rig
        The rig the run was made on: no Coulomb friction, cogging, ripple or back-EMF.
    run : Run
        Its run, starting at rest, without disturbance, ``sample_every = 1``.

    Returns
    -------
    numpy.ndarray
        States ``[theta1, omega1, theta2, omega2, ...]`` (counts, counts/s), shape
        ``(2 n_disks, run.n)``.

    Examples
    --------
    >>> from ndclab.rig import Imperfections, PID, trajectory
    >>> rig = Rig(config=1, imperfections=Imperfections(coulomb_nm=(0.0, 0.0, 0.0),
    ...           cogging_nm=0.0, ripple_fraction=0.0))
    >>> run = rig.run(PID(kp=0.1, kd=0.016), trajectory.step(500, dwell_s=0.5))
    >>> x = true_states(rig, run)
    >>> bool(np.all(np.abs(x[0] - run.enc(1)) <= 0.5))
    True
    """
    if not isinstance(rig, Rig):
        raise TypeError(f"rig={rig!r} must be a Rig")
    _check_servo_run(run, rig.Ts)
    imp = rig.imperfections
    if any(rig.coulomb_nm) or imp.cogging_nm or imp.ripple_fraction \
            or imp.drive_no_load_speed_rad_s is not None:
        raise ValueError("rig must have no Coulomb friction, cogging, ripple or back-EMF "
                         f"(imperfections={imp!r}): they cannot be replayed")
    if np.any(run.disturbance_v != 0):
        raise ValueError("run must have no disturbance drive input")
    nd = rig.params.n_disks
    Ad, Bu, _, pos, vel = zoh_plant(rig.params, imp.amp_lag_s, rig.Ts)
    u = np.asarray(run.control_v) * _EFFORT_PER_V
    if imp.drive_torque_limit_nm is not None:
        cap = imp.drive_torque_limit_nm / (rig.params.khw / KE)
        u = np.clip(u, -cap, cap)
    x0 = np.zeros(Ad.shape[0])
    x0[pos[:nd]] = run.encoders[:nd, 0]
    sys = control.ss(Ad, Bu.reshape(-1, 1), np.eye(Ad.shape[0]), 0, rig.Ts)
    x = np.asarray(control.forced_response(sys, U=u, X0=x0).outputs)
    idx = np.ravel(np.column_stack([pos[:nd], vel[:nd]]))
    x = x[idx]
    err = np.max(np.abs(x[0::2] - run.encoders[:nd]))
    if err > (0.5 + 1e-6 if imp.encoder_quantization else 1e-6):
        raise ValueError(f"the replayed positions miss the logged encoders by {err:.3g} counts: "
                         "the run has effects the replay does not model")
    return x


def sampled_margins(params: PlantParams, controller: Controller, Ts: float,
                    amp_lag_s: float = 0.0, f_hz: tuple[float, float] = (0.1, 300.0),
                    n_freq: int = 600) -> Margins:
    """Return the margins of a rig controller's sampled loop, broken at the DAC.

    The loop gain is `ndclab.linear.sampling.sampled_open_loop` (ZOH plant, optional
    amplifier lag); its margins are read on a log frequency grid (an FRD), which stays
    accurate where the polynomial method of ``control.stability_margins`` is not (an
    observer-based loop has many poles near ``z = 1``).

    Parameters
    ----------
    params : PlantParams
        Plant.
    controller : Controller
        Any rig controller (`LqgController`, ``StateFeedback``, ...).
    Ts : float
        Sampling period (s).
    amp_lag_s : float
        Amplifier time constant (s), >= 0.
    f_hz : tuple of float
        Lowest and highest frequency of the grid (Hz), below the Nyquist frequency.
    n_freq : int
        Number of grid points, >= 10.

    Returns
    -------
    Margins
        ``all_gm_db`` holds every -180 deg crossing: negative entries are gain-reduction
        margins, positive ones gain-increase margins.

    Examples
    --------
    >>> from ndclab.rig.ecp205 import manual_plant
    >>> d = lqg_design(manual_plant(2), 0.000884)
    >>> m = sampled_margins(manual_plant(2), d.controller(), 0.000884, 1e-3)
    >>> round(m.pm_deg), m.closed_loop_stable
    (29, None)
    """
    Ts = positive(Ts, "Ts")
    lo, hi = (positive(f, "f_hz") for f in f_hz)
    if not lo < hi < 0.5 / Ts:
        raise ValueError(f"{f_hz=} must be increasing and below the Nyquist frequency")
    if isinstance(n_freq, bool) or not isinstance(n_freq, int) or n_freq < 10:
        raise ValueError(f"{n_freq=} must be an int >= 10")
    L = sampled_open_loop(params, controller, Ts, amp_lag_s)
    grid = 2 * np.pi * np.logspace(np.log10(lo), np.log10(hi), n_freq)
    return loop_margins(control.frd(L, grid))
