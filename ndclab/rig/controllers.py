"""Controllers as the ECP Executive takes them (PID, general form, state feedback, callback)."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Protocol, runtime_checkable

import numpy as np
from numpy.typing import ArrayLike

from ndclab.rig._checks import check_ts as _check_ts
from ndclab.rig._checks import one_to_three as _one_to_three
from ndclab.rig._checks import resolve_ts as _resolve_ts
from ndclab.validate import real as _real
from ndclab.validate import real_array as _real_array

if TYPE_CHECKING:
    import control

__all__ = [
    "compile_controller",
    "CompiledController",
    "Controller",
    "PID",
    "GeneralForm",
    "StateFeedback",
    "OpenLoop",
    "Callback",
    "general_form_from_continuous",
]

MAX_ORDER = 7  #: highest polynomial order the ECP general-form dialog accepts.


def _check_encoder(encoder: int) -> int:
    return _one_to_three(encoder, "encoder")


@dataclass(frozen=True)
class CompiledController:
    """A linear discrete controller as plain arrays for the rig kernel.

    ``xc[k+1] = Ac xc[k] + Bc v[k]``, ``u[k] = Cc xc[k] + Dc v[k]`` with
    ``v = [r, y1, y2, y3]`` (counts) and `u` the control effort.

    Attributes
    ----------
    Ac, Bc, Cc, Dc : numpy.ndarray
        Shapes ``(nc, nc)``, ``(nc, 4)``, ``(nc,)``, ``(4,)``.
    y_states : numpy.ndarray
        For each controller state, the encoder (1..3) whose previous value it stores, or 0;
        used to start the backward differences at the initial position.
    open_loop : bool
        True when `u` does not depend on the encoders (no stability check).
    """

    Ac: np.ndarray
    Bc: np.ndarray
    Cc: np.ndarray
    Dc: np.ndarray
    y_states: np.ndarray
    open_loop: bool = False

    def initial_state(self, y0: np.ndarray) -> np.ndarray:
        """Return the controller state at rest with encoder readings `y0` (shape ``(3,)``).

        States listed in `y_states` start at the reading of their encoder (so the first
        backward difference is zero); all other states start at zero.

        Parameters
        ----------
        y0 : numpy.ndarray
            Initial readings of encoders 1, 2, 3 (counts), shape ``(3,)``.

        Returns
        -------
        numpy.ndarray
            The initial controller state ``xc[0]``, shape ``(nc,)``.
        """
        y0 = _real_array(y0, "y0")
        if y0.shape != (3,) or not np.all(np.isfinite(y0)):
            raise ValueError(f"y0={y0!r} must be 3 finite encoder readings")
        xc = np.zeros(self.Ac.shape[0])
        for i, e in enumerate(self.y_states):
            if e > 0:
                xc[i] = y0[e - 1]
        return xc

    def to_ss(self, Ts: float) -> control.StateSpace:
        """Return the controller as a discrete python-control `StateSpace` (inputs r, y1, y2, y3).

        Parameters
        ----------
        Ts : float
            Sampling period (s) given to the `StateSpace`.

        Returns
        -------
        control.StateSpace
            Discrete system with four inputs ``(r, y1, y2, y3)`` (counts) and one output, the
            control effort; a static gain (no states) when ``nc == 0``.
        """
        import control

        Ts = _resolve_ts(None, Ts)
        nc = self.Ac.shape[0]
        if nc == 0:
            return control.ss([], [], [], self.Dc.reshape(1, 4), Ts)
        return control.ss(self.Ac, self.Bc, self.Cc.reshape(1, nc), self.Dc.reshape(1, 4), Ts)


@runtime_checkable
class Controller(Protocol):
    """What the rig needs of a linear controller: a `compile` method giving kernel arrays.

    `PID`, `GeneralForm`, `StateFeedback` and `OpenLoop` satisfy it, and so does any object
    with a ``compile(Ts, n_disks)`` method returning a `CompiledController`. `Callback` does
    not: the rig runs it in a Python loop instead. ``isinstance(obj, Controller)`` only checks
    that a `compile` attribute exists and is not None, not its signature.

    Examples
    --------
    >>> isinstance(PID(kp=0.1), Controller)
    True
    >>> isinstance(Callback(lambda t, r, y: 0.0), Controller)
    False
    """

    def compile(self, Ts: float, n_disks: int) -> CompiledController:
        """Compile to plain arrays for the rig kernel.

        Parameters
        ----------
        Ts : float
            Controller sampling period (s) of the rig (``Rig.Ts_control``).
        n_disks : int
            Number of disks of the plant (1, 2 or 3).

        Returns
        -------
        CompiledController
            The discrete controller as arrays.
        """
        ...


@dataclass(frozen=True)
class PID:
    """ECP PID controller with continuous-style gains (§6.2i).

    The discrete law divides `kd` by `Ts` and multiplies `ki` by `Ts`, as the ECP discrete
    PID dialog expects: ``u = kp e + ki Ts sum(e) + (kd/Ts) (e[k] - e[k-1])`` for a
    ``"forward"`` derivative, or ``- (kd/Ts) (y[k] - y[k-1])`` for ``"return"`` (return path).

    Attributes
    ----------
    kp, ki, kd : float
        Proportional (1/count), integral (1/(count·s)) and derivative (s/count) gains.
    derivative : str
        ``"forward"`` (derivative of the error) or ``"return"`` (derivative of the output).
    Ts : float or None
        Sampling period (s); None uses the rig's.
    encoder : int
        Feedback encoder (1, 2 or 3).

    Examples
    --------
    >>> c = PID(kp=0.1, kd=0.003).compile(0.000884)
    >>> round(float(c.Dc[0]), 4)  # kp + kd/Ts on r
    3.4937
    """

    kp: float
    ki: float = 0.0
    kd: float = 0.0
    derivative: str = "forward"
    Ts: float | None = None
    encoder: int = 1

    def __post_init__(self) -> None:
        for name in ("kp", "ki", "kd"):
            object.__setattr__(self, name, _real(getattr(self, name), name))
        if self.derivative not in ("forward", "return"):
            raise ValueError(f"derivative={self.derivative!r} must be 'forward' or 'return'")
        object.__setattr__(self, "Ts", _check_ts(self.Ts))
        object.__setattr__(self, "encoder", _check_encoder(self.encoder))

    def compile(self, Ts: float, n_disks: int = 3) -> CompiledController:
        """Compile to plain arrays for the kernel at sampling period `Ts` (s).

        Parameters
        ----------
        Ts : float
            Controller sampling period (s); must match the controller's own `Ts` if set.
        n_disks : int
            Number of disks of the plant (1, 2 or 3); unused (the law reads only `encoder`).

        Returns
        -------
        CompiledController
            Two states: the error sum and the previous error (``"forward"``) or the previous
            output (``"return"``).
        """
        Ts = _resolve_ts(self.Ts, Ts)
        _one_to_three(n_disks, "n_disks")
        w = np.zeros(4)
        w[0], w[self.encoder] = 1.0, -1.0  # e = r - y
        kiT, kdT = self.ki * Ts, self.kd / Ts
        Ac = np.array([[1.0, 0.0], [0.0, 0.0]])
        Bc = np.zeros((2, 4))
        Bc[0] = w
        ys = np.zeros(2, dtype=np.int64)
        if self.derivative == "forward":
            Bc[1] = w
            Cc = np.array([kiT, -kdT])
            Dc = (self.kp + kiT + kdT) * w
        else:
            Bc[1, self.encoder] = 1.0  # previous y
            ys[1] = self.encoder
            Cc = np.array([kiT, kdT])
            Dc = (self.kp + kiT) * w
            Dc[self.encoder] -= kdT
        return CompiledController(Ac, Bc, Cc, Dc, ys)


def _poly(value: object, name: str) -> np.ndarray:
    if value is None or isinstance(value, str | bytes):
        raise TypeError(f"{name}={value!r} must be a sequence of real numbers")
    try:
        arr = np.atleast_1d(np.asarray(value, dtype=float))
    except (TypeError, ValueError) as exc:
        raise TypeError(f"{name}={value!r} must be a sequence of real numbers") from exc
    if arr.ndim != 1 or arr.size == 0:
        raise ValueError(f"{name}={value!r} must be a non-empty 1-D sequence")
    if not np.all(np.isfinite(arr)):
        raise ValueError(f"{name}={value!r} must be finite")
    if arr.size > MAX_ORDER + 1:
        raise ValueError(f"{name} has order {arr.size - 1} > {MAX_ORDER} (ECP general form)")
    return arr


@dataclass(frozen=True)
class GeneralForm:
    """ECP general-form controller ``R(z) u = T(z) r - S(z) y`` on one encoder.

    Coefficients are in ascending powers of ``z^-1`` as the ECP dialog takes them
    (``r0 + r1 z^-1 + ...``), order <= 7; ``r0`` must be non-zero.

    Attributes
    ----------
    R, S, T : tuple of float
        Polynomial coefficients.
    Ts : float or None
        Sampling period (s); None uses the rig's.
    encoder : int
        Feedback encoder (1, 2 or 3).

    Examples
    --------
    >>> GeneralForm(R=[1.0], S=[0.1], T=[0.1]).compile(0.001).Dc.tolist()
    [0.1, -0.1, 0.0, 0.0]
    """

    R: tuple[float, ...]
    S: tuple[float, ...]
    T: tuple[float, ...]
    Ts: float | None = None
    encoder: int = 1

    def __post_init__(self) -> None:
        for name in ("R", "S", "T"):
            object.__setattr__(self, name, tuple(_poly(getattr(self, name), name).tolist()))
        if self.R[0] == 0.0:
            raise ValueError(f"R[0]={self.R[0]!r} must be non-zero")
        object.__setattr__(self, "Ts", _check_ts(self.Ts))
        object.__setattr__(self, "encoder", _check_encoder(self.encoder))

    def compile(self, Ts: float, n_disks: int = 3) -> CompiledController:
        """Compile to the transposed direct form II of ``u = (T r - S y) / R`` for the kernel.

        Parameters
        ----------
        Ts : float
            Controller sampling period (s); must match the controller's own `Ts` if set.
        n_disks : int
            Number of disks of the plant (1, 2 or 3); unused (the law reads only `encoder`).

        Returns
        -------
        CompiledController
            ``max(len(R), len(S), len(T)) - 1`` states; coefficients normalized by ``r0``.
        """
        _resolve_ts(self.Ts, Ts)
        _one_to_three(n_disks, "n_disks")
        L = max(len(self.R), len(self.S), len(self.T))
        a, s, t = (np.pad(np.array(p), (0, L - len(p))) for p in (self.R, self.S, self.T))
        r0 = a[0]
        a, s, t = a / r0, s / r0, t / r0
        b = np.zeros((L, 4))
        b[:, 0], b[:, self.encoder] = t, -s
        n = L - 1
        Ac = np.zeros((n, n))
        if n:
            Ac[:, 0] = -a[1:]
            Ac[np.arange(n - 1), np.arange(1, n)] = 1.0
        Bc = b[1:] - np.outer(a[1:], b[0])
        Cc = np.zeros(n)
        if n:
            Cc[0] = 1.0
        return CompiledController(Ac, Bc, Cc, b[0].copy(), np.zeros(n, dtype=np.int64))


@dataclass(frozen=True)
class StateFeedback:
    """ECP state feedback ``u = kpf r - K x`` with rates from backward differences.

    ``x = [theta1, omega1, theta2, omega2, ...]`` (counts, counts/s), ``omega_i[k] =
    (y_i[k] - y_i[k-1]) / Ts`` as the ECP Executive computes it (§6.7i).

    Attributes
    ----------
    K : tuple of float
        Gains, two per disk (length 2, 4 or 6 matching the plant).
    kpf : float
        Prefilter (reference) gain; for unity DC gain at theta_last use the sum of the
        position gains (A.4i).
    Ts : float or None
        Sampling period (s); None uses the rig's.

    Examples
    --------
    >>> sf = StateFeedback(K=[0.717, 0.0294, 0.283, 0.0847], kpf=1.0)
    >>> sf.compile(0.000884, n_disks=2).Ac.shape
    (2, 2)
    """

    K: tuple[float, ...]
    kpf: float = 1.0
    Ts: float | None = None

    def __post_init__(self) -> None:
        K = _poly(self.K, "K")
        if K.size not in (2, 4, 6):
            raise ValueError(f"K has length {K.size}; it must be 2, 4 or 6 (two per disk)")
        object.__setattr__(self, "K", tuple(K.tolist()))
        object.__setattr__(self, "kpf", _real(self.kpf, "kpf"))
        object.__setattr__(self, "Ts", _check_ts(self.Ts))

    def compile(self, Ts: float, n_disks: int = 3) -> CompiledController:
        """Compile to kernel arrays; the controller states hold the previous encoder readings.

        One state per disk present, so the rates are backward differences of the encoders.

        Parameters
        ----------
        Ts : float
            Controller sampling period (s); must match the controller's own `Ts` if set.
        n_disks : int
            Number of disks of the plant (1, 2 or 3); must equal ``len(K) // 2``.

        Returns
        -------
        CompiledController
            `n_disks` states, the previous readings of encoders 1..`n_disks`.
        """
        Ts = _resolve_ts(self.Ts, Ts)
        _one_to_three(n_disks, "n_disks")
        n = len(self.K) // 2
        if n != n_disks:
            raise ValueError(f"K has {len(self.K)} gains but the plant has {n_disks=} disks")
        K = np.array(self.K)
        Ac = np.zeros((n, n))
        Bc = np.zeros((n, 4))
        Cc = np.zeros(n)
        Dc = np.zeros(4)
        Dc[0] = self.kpf
        for i in range(n):
            Bc[i, i + 1] = 1.0
            Cc[i] = K[2 * i + 1] / Ts
            Dc[i + 1] = -(K[2 * i] + K[2 * i + 1] / Ts)
        return CompiledController(Ac, Bc, Cc, Dc, np.arange(1, n + 1, dtype=np.int64))


@dataclass(frozen=True)
class OpenLoop:
    """Open-loop drive: the trajectory value is applied directly as the drive command.

    Attributes
    ----------
    volts : bool
        True: trajectory values are DAC volts; False: control-effort units.
    gain : float
        Scale applied to the trajectory value.

    Examples
    --------
    >>> OpenLoop(volts=False).compile(0.001).Dc.tolist()
    [1.0, 0.0, 0.0, 0.0]
    """

    volts: bool = True
    gain: float = 1.0

    def __post_init__(self) -> None:
        if not isinstance(self.volts, bool | np.bool_):
            raise TypeError(f"volts={self.volts!r} must be True or False")
        object.__setattr__(self, "volts", bool(self.volts))
        object.__setattr__(self, "gain", _real(self.gain, "gain"))

    def compile(self, Ts: float, n_disks: int = 3) -> CompiledController:
        """Compile ``u = gain * r`` (converted from volts when `volts`) for the kernel.

        Parameters
        ----------
        Ts : float
            Controller sampling period (s); only checked to be positive.
        n_disks : int
            Number of disks of the plant (1, 2 or 3); unused.

        Returns
        -------
        CompiledController
            A static gain on `r` (no states), flagged `open_loop`.
        """
        from ndclab.rig.ecp205 import KC, KS

        _resolve_ts(None, Ts)
        _one_to_three(n_disks, "n_disks")
        scale = self.gain / (KS * KC) if self.volts else self.gain
        Dc = np.array([scale, 0.0, 0.0, 0.0])
        return CompiledController(
            np.zeros((0, 0)), np.zeros((0, 4)), np.zeros(0), Dc, np.zeros(0, dtype=np.int64), True
        )


@dataclass(frozen=True)
class Callback:
    """A user control law ``u = fn(t_s, r_counts, y_counts) -> float`` (effort units).

    Runs in a Python loop (slow, for experiments of a few seconds). `y_counts` is the array
    of the three encoder readings.

    Attributes
    ----------
    fn : callable
        The control law.

    Examples
    --------
    >>> Callback(lambda t, r, y: 0.1 * (r - y[0])).fn(0.0, 10.0, [0.0, 0.0, 0.0])
    1.0
    """

    fn: Callable[[float, float, np.ndarray], float] = field(repr=True)

    def __post_init__(self) -> None:
        if not callable(self.fn):
            raise TypeError(f"fn={self.fn!r} must be callable")


def general_form_from_continuous(
    S_s: ArrayLike, R_s: ArrayLike, T_s: ArrayLike, Ts: float, method: str = "tustin",
    encoder: int = 1,
) -> GeneralForm:
    """Discretize ``R(s) u = T(s) r - S(s) y`` like A.3i's ``c2dm(S, R, ts, 'tustin')``.

    Polynomials are in descending powers of `s`. Returns the `GeneralForm` with coefficients
    in ascending powers of ``z^-1`` sharing the discretized ``R``.

    Parameters
    ----------
    S_s, R_s, T_s : ArrayLike
        Coefficients of ``S(s)``, ``R(s)`` and ``T(s)`` in descending powers of `s` (leading
        zeros are dropped); ``S/R`` and ``T/R`` must be proper, ``R`` of order <= 7.
    Ts : float
        Sampling period (s), positive.
    method : str
        Discretization; only ``"tustin"`` (bilinear, no prewarping) is supported.
    encoder : int
        Feedback encoder (1, 2 or 3) of the returned controller.

    Returns
    -------
    GeneralForm
        The discrete controller, normalized so that ``R[0] == 1``, with ``Ts`` set to `Ts`.

    Examples
    --------
    >>> g = general_form_from_continuous([0.1], [1.0], [0.1], 0.001)
    >>> np.round(g.S, 6).tolist(), np.round(g.R, 6).tolist()
    ([0.1], [1.0])
    """
    Ts = _check_ts(Ts)
    if Ts is None:
        raise ValueError("Ts=None must be a positive sampling period")
    polys = ((S_s, "S_s"), (R_s, "R_s"), (T_s, "T_s"))
    S, R, T = (np.trim_zeros(_poly(p, name), "f") for p, name in polys)
    if R.size == 0:
        raise ValueError(f"R_s={R_s!r} must not be zero")
    if max(S.size, T.size) > R.size:
        raise ValueError("S_s/R_s and T_s/R_s must be proper (deg S, deg T <= deg R)")
    if method != "tustin":
        raise ValueError(f"method={method!r}: only 'tustin' (as in A.3i) is supported")
    n = R.size - 1
    Rd, Sd, Td = (_tustin(P, n, Ts) for P in (R, S, T))
    return GeneralForm(R=Rd / Rd[0], S=Sd / Rd[0], T=Td / Rd[0], Ts=Ts, encoder=encoder)


def _tustin(P: np.ndarray, n: int, Ts: float) -> np.ndarray:
    """``P(s) (1 + q)^n`` with ``s = (2/Ts)(1 - q)/(1 + q)``, ascending powers of ``q = z^-1``."""
    poly = np.polynomial.polynomial
    out = np.zeros(n + 1)
    deg = P.size - 1
    for i, p in enumerate(P):
        d = deg - i  # power of s
        term = poly.polymul(poly.polypow([1.0, -1.0], d), poly.polypow([1.0, 1.0], n - d))
        out[: term.size] += p * (2.0 / Ts) ** d * term
    return out


def compile_controller(controller: object, Ts: float, n_disks: int) -> CompiledController:
    """Compile `controller` for the rig, checking the contract and its encoders.

    Parameters
    ----------
    controller : Controller
        A PID, GeneralForm, StateFeedback or OpenLoop (anything with ``compile``).
    Ts : float
        Controller sampling period (s).
    n_disks : int
        Number of disks of the plant; the controller may read only their encoders.

    Returns
    -------
    CompiledController
        The compiled controller.

    Raises
    ------
    TypeError
        If `controller` does not provide ``compile(Ts, n_disks)``.
    ValueError
        If it reads an encoder the plant does not have.
    """
    _one_to_three(n_disks, "n_disks")
    if not callable(getattr(controller, "compile", None)):  # the Controller protocol, fast
        raise TypeError(
            f"controller={controller!r} must be a PID, GeneralForm, StateFeedback, OpenLoop "
            "or Callback"
        )
    cc = controller.compile(Ts, n_disks)
    reads = np.flatnonzero(np.any(cc.Bc[:, 1:] != 0, axis=0) | (cc.Dc[1:] != 0)) + 1
    if reads.size and reads.max() > n_disks:
        raise ValueError(f"controller={controller!r} reads encoder {int(reads.max())}, but the "
                         f"plant has {n_disks} disk(s): use an encoder of 1..{n_disks}")
    return cc

