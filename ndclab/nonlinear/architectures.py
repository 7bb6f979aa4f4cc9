"""Nonlinear dynamic compensation (GDNDC, GINDC, PLR, PLRQC) and the equivalent linear Teq(s).

Block structure, reconstructed from the text of O'Brien & O'Brien (2019), §2-§6.  The paper's
equations (7)-(14), Fig. 2-3 and Tables 1-9 are lost in the OCR of the seed; what follows is a
reconstruction that agrees with every sentence of §4-§5 and §6.6-§6.7, not a copy::

                                            d (driver input)
                                            |
      e  +------+   +     u        +------+ v  +------+  y
  +--->--| C(s) |--->(+)---+------>| A(u) |->(+)->| P(s) |---+---> sensor
  |      +------+     ^ -  |       +------+       +------+   |
  |                   |    +--> B11(u) --> N11(s) ---+       |
  |                   |    +--> ...                  |       |
  |                   |    +--> B1m(u) --> N1m(s) ---+       |
  |                   |    +--> u - B3(u) --> TNDC3(s) -+    |
  |                   +-------------- sum --------------+    |
  +------------------------------ (-1) <---------------------+

    u = C(s) e - sum_i N1i(s) B1i(u) - TNDC3(s) (u - B3(u)),    e = -y,  y = P(s) (A(u) + d).

* Every nonlinearity takes the same input u (the controller output): the uncertain actuator
  A(u) (sector [0, 1] in U1), the U1 NDC saturations B1i(u) with limits u11 > u12 > ... > u1m > 0
  (eq. 13) and B3(u), the saturation at the actuator limit (0.2 V).  This is why Teq(s) "has
  identical rows" (§5).
* In U2 (u1i << |u| < 0.2) the B1i are saturated (their describing-function gain tends to 0)
  and u - B3(u) = 0, so the loop is the linear Nyquist-stable C(s) P(s).
* For |u| <= u1j all paths i <= j are linear and the loop transmission is
  C P / (1 + sum_{i<=j} N1i).  GDNDC (eq. 9-10): C / (1 + N11) = CAS, i.e. N11 = C/CAS - 1,
  so that TAS = CAS P is absolutely stable.  GINDC: C P1 / (1 + N1) = C P, N1 = P1/P - 1.
  PLR (equality condition 12): 1 + sum_{i<=j} N1i = Pj/P, i.e. N1j = (Pj - P(j-1))/P, P0 = P.
  PLRQC: paths 1..m-1 as PLR, the last (quiescent) path sets 1 + sum_{i<=m} N1i = C/CQ so that
  the loop in very low U1 is the shallow CQ P ("N14q reduces the loop transmission").
* U3 NDC (eq. 10, §4.1.2): with A = B3 = sat, the equivalent SISO system is
  (C P - TNDC3)/(1 + TNDC3); choosing TNDC3 = (C - CAS) P / (1 + CAS P) makes it equal to TAS.
  This is the "feedback of the saturation excess" idea of ref. [38].
* Teq(s), (m+2) x (m+2): every channel input is y_k = u; the channel outputs are
  psi = [A(u), B11(u), ..., B1m(u), B3(u)], and with d = 0, ``y = -Teq psi``: the convention
  y = G v, v = -psi(y) of ``absstab.circle_criterion_mimo`` (G = Teq).  Every row is
  ``[C P, N11, ..., N1m, -TNDC3] / (1 + TNDC3)``.  Teq has rank one; it is realised as a column
  of ones times a minimal realisation of that row, so its state dimension is its number of
  Smith-McMillan poles (the McMillan degree of the row).

On the surrogate (``ndclab.obrien2019``: ``surrogate_plant``, ``nyquist_stable_controller``,
``surrogate_cas``) the GDNDC passes the circle criterion for Sectors 1 and 2 and the PLRQC
for Sector 3, where the linear loop fails all three (``tests/test_ndc.py``).  Sector 2 holds
only because the pole pair of CAS/C is placed at 18 Hz, above the 15 Hz zero pair of C, so that
N11 is nearly in phase with C P where C P crosses -180 deg with a lower gain margin of
-7.5 dB (x0.42) (see ``ndclab.obrien2019.surrogate_cas``).

The plant P is not stored in the architectures: the same NDC is analysed on several plant models
(the surrogate, identified models), so ``teq(P)`` and ``loop_transmission(P, gains)`` take it.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import ClassVar, Sequence

import control as ct
import numpy as np
import scipy.linalg as sla

from ndclab import validate
from ndclab.nonlinear.lti import as_siso, hstack, minimal_realization

__all__ = [
    "U3NDC",
    "U1Path",
    "GDNDC",
    "GINDC",
    "PLR",
    "PLRQC",
    "LinearLoop",
    "Sector",
    "Architecture",
]

_ZERO = ct.ss([], [], [], [[0.0]])
_ONE = ct.ss([], [], [], [[1.0]])


def check_limits(limits: Sequence[float], B3: float) -> np.ndarray:
    """Validate the U1 saturation limits u11 > u12 > ... > u1m > 0 against the actuator limit.

    Parameters
    ----------
    limits : sequence of float
        U1 limits, non-empty, positive and strictly decreasing (eq. 13).
    B3 : float
        Actuator limit; every U1 limit must lie below it.

    Returns
    -------
    numpy.ndarray
        The limits as a float array, shape (m,).
    """
    lim = validate.array(limits, "limits", finite=False)
    if lim.ndim != 1 or lim.size == 0:
        raise ValueError(f"limits={list(lim.ravel())} must be a non-empty 1-d sequence")
    if not np.all(np.isfinite(lim)) or np.any(lim <= 0):
        raise ValueError(f"limits={list(lim)} must be positive")
    if np.any(np.diff(lim) >= 0):
        raise ValueError(f"limits={list(lim)} must be strictly decreasing (eq. 13)")
    if lim[0] >= B3:
        raise ValueError(f"limits={list(lim)} must be below the actuator limit {B3=}")
    return lim


# --------------------------------------------------------------------------- building blocks
@dataclass(frozen=True, eq=False)
class U3NDC:
    """U3 (saturation) NDC: the excess u - B3(u) fed back through TNDC3(s).

    Attributes
    ----------
    TNDC3 : control.StateSpace
        SISO linear part; 1 + TNDC3 must be minimum phase for Teq to be stable.
    B3 : float
        Saturation limit of B3(u) (the actuator limit), V.
    """

    TNDC3: ct.StateSpace
    B3: float = 0.2

    def __post_init__(self) -> None:
        object.__setattr__(self, "TNDC3", as_siso(self.TNDC3, "TNDC3"))
        validate.real(self.B3, "B3", ">0")


@dataclass(frozen=True, eq=False)
class U1Path:
    """One U1 NDC path: the saturation B1i(u) with limit ``limit`` followed by N1i(s).

    Attributes
    ----------
    N : control.StateSpace
        SISO linear part N1i(s).
    limit : float
        Saturation limit u1i of B1i(u), V.
    """

    N: ct.StateSpace
    limit: float

    def __post_init__(self) -> None:
        object.__setattr__(self, "N", as_siso(self.N, "N"))
        validate.real(self.limit, "limit", ">0")


@dataclass(frozen=True, eq=False)
class Sector:
    """Diagonal sector [Kmin, Kmax] for the channels [A, B11, ..., B1m, B3].

    Attributes
    ----------
    Kmin, Kmax : numpy.ndarray
        (m+2) x (m+2) diagonal matrices, Kmax - Kmin positive definite.
    name : str
        Label.
    """

    Kmin: np.ndarray
    Kmax: np.ndarray
    name: str = ""

    def __post_init__(self) -> None:
        kmin, kmax = validate.array(self.Kmin, "Kmin"), validate.array(self.Kmax, "Kmax")
        if not isinstance(self.name, str):
            raise TypeError(f"name={self.name!r} must be a str")
        if kmin.shape != kmax.shape or kmin.ndim != 2 or kmin.shape[0] != kmin.shape[1]:
            raise ValueError(f"Kmin {kmin.shape} and Kmax {kmax.shape} must be equal square")
        if np.any(np.linalg.eigvalsh((kmax - kmin + (kmax - kmin).T) / 2) <= 0):
            raise ValueError("Kmax - Kmin must be positive definite")
        object.__setattr__(self, "Kmin", kmin)
        object.__setattr__(self, "Kmax", kmax)

    def finite_domain(self, limits: Sequence[float]) -> float:
        """Largest |u| for which the saturations with ``limits`` stay above their Kmin.

        ``limits`` are the saturation limits of channels 2.. (B11..B1m, B3); sat_L(u)/u >= k
        holds for |u| <= L/k.

        Parameters
        ----------
        limits : sequence of float
            Saturation limits of the channels B11..B1m, B3, shape (m+1,).

        Returns
        -------
        float
            The smallest L/k over the channels with k = Kmin > 0 (inf when none has).
        """
        lim = validate.array(limits, "limits")
        kmin = np.diag(self.Kmin)[1:]
        if lim.shape != kmin.shape:
            raise ValueError(f"limits has {lim.size} entries, expected {kmin.size}")
        if np.any(lim <= 0):
            raise ValueError(f"limits={limits!r} must be positive")
        pos = kmin > 0
        return float(np.min(lim[pos] / kmin[pos])) if np.any(pos) else float("inf")


# --------------------------------------------------------------------------- architectures
class Architecture:
    """Shared behaviour; subclasses are frozen dataclasses with C, u3 and paths."""

    kind: ClassVar[str] = ""
    C: ct.StateSpace
    u3: U3NDC

    paths: tuple[U1Path, ...]

    @property
    def m(self) -> int:
        """Number of U1 NDC paths."""
        return len(self.paths)

    @property
    def limits(self) -> np.ndarray:
        """Saturation limits [u11, ..., u1m, B3]."""
        return np.array([p.limit for p in self.paths] + [self.u3.B3])

    def _validate(self, what: str = "paths") -> None:
        object.__setattr__(self, "C", as_siso(self.C, "C"))
        if not isinstance(self.u3, U3NDC):
            raise TypeError(f"u3 must be a U3NDC, got {type(self.u3)}")
        if any(not isinstance(p, U1Path) for p in self.paths):
            raise TypeError(f"{what} must be U1Path instances, got {self.paths!r}")
        try:
            check_limits([p.limit for p in self.paths], self.u3.B3)
        except ValueError as exc:
            raise ValueError(f"{what}: {exc}") from None

    def row(self, P: ct.StateSpace | ct.TransferFunction) -> ct.StateSpace:
        """Minimal 1 x (m+2) row [C P, N11, ..., N1m, -TNDC3] / (1 + TNDC3).

        Parameters
        ----------
        P : control.StateSpace or control.TransferFunction
            SISO plant model (not stored in the architecture).

        Returns
        -------
        control.StateSpace
            One output, m+2 inputs, minimal realisation.
        """
        G = hstack([self.C * as_siso(P, "P")] + [p.N for p in self.paths])
        T3 = self.u3.TNDC3
        d3 = float(T3.D[0, 0])
        if abs(1.0 + d3) < 1e-12:
            raise ValueError(f"1 + TNDC3(inf) = {1 + d3} must be nonzero (ill-posed loop)")
        # w = -u = y_G + t3, t3 = TNDC3 (-w - psi3): T3 appears once, driven by -(w + psi3).
        ng, n3 = G.nstates, T3.nstates
        cw = np.hstack([G.C, T3.C]) / (1 + d3)  # w = cw x + dw psi
        dw = np.hstack([G.D, [[-d3]]]) / (1 + d3)
        A = sla.block_diag(G.A, T3.A) if ng + n3 else np.zeros((0, 0))
        B = np.hstack([sla.block_diag(G.B, np.zeros((n3, 0))), np.zeros((ng + n3, 1))])
        e3 = np.zeros((1, self.m + 2))
        e3[0, -1] = 1.0
        A = A - np.vstack([np.zeros((ng, ng + n3)), T3.B @ cw])
        B[ng:, :] -= T3.B @ (dw + e3)
        return minimal_realization(ct.ss(A, B, cw, dw))

    def teq(self, P: ct.StateSpace | ct.TransferFunction) -> ct.StateSpace:
        """Equivalent linear system Teq(s), (m+2) x (m+2), identical rows, y = -Teq psi.

        The realisation is a column of ones times the minimal row, so ``nstates`` equals the
        number of Smith-McMillan poles of Teq.

        Parameters
        ----------
        P : control.StateSpace or control.TransferFunction
            SISO plant model (not stored in the architecture).

        Returns
        -------
        control.StateSpace
            Teq(s), m+2 outputs and m+2 inputs; G = Teq in ``absstab.circle_criterion_mimo``.
        """
        r = self.row(P)
        k = self.m + 2
        ones = np.ones((k, 1))
        return ct.ss(r.A, r.B, ones @ r.C, ones @ r.D)

    def loop_transmission(self, P: ct.StateSpace | ct.TransferFunction,
                          gains: Sequence[float]) -> ct.StateSpace:
        """SISO loop k0 C P / (1 + (1 - k3) TNDC3 + sum_i k_i N1i) with psi_i = k_i u.

        ``gains`` = [k0 (actuator), k1..km (B1i), k3 (B3)]; e.g. all ones gives the U1 loop
        with every path linear, [1, 0, ..., 0, 1] the U2 loop C P.

        Parameters
        ----------
        P : control.StateSpace or control.TransferFunction
            SISO plant model (not stored in the architecture).
        gains : sequence of float
            Channel gains [k0, k1, ..., km, k3], shape (m+2,).

        Returns
        -------
        control.StateSpace
            SISO loop transmission, minimal realisation.
        """
        g = validate.array(gains, "gains")
        if g.shape != (self.m + 2,):
            raise ValueError(f"gains has shape {g.shape}, expected ({self.m + 2},)")
        den = _ONE + (1.0 - g[-1]) * self.u3.TNDC3
        for k, p in zip(g[1:-1], self.paths, strict=True):
            den = den + k * p.N
        return minimal_realization(g[0] * (self.C * as_siso(P, "P")) * ct.feedback(_ONE, den - 1))

    def sector_for_domain(self, u_max: float, actuator: tuple[float, float] = (0.0, 1.0),
                          margin: float = 1e-4) -> Sector:
        """Sector that traps every B channel on |u| <= u_max; A in ``actuator``.

        A saturation with limit L satisfies sat(u)/u >= min(1, L/u_max) there; ``margin`` keeps
        Kmax - Kmin positive definite (the paper uses 0.9999).

        Parameters
        ----------
        u_max : float
            Half-width of the input domain |u| <= u_max, positive (V).
        actuator : tuple of float
            Sector (kmin, kmax) of the actuator channel A, 0 <= kmin < kmax.
        margin : float
            The B-channel lower bounds are capped at 1 - margin.

        Returns
        -------
        Sector
            Diagonal (m+2) x (m+2) sector [A, B11, ..., B1m, B3] named ``"|u| <= u_max"``.
        """
        validate.real(u_max, "u_max", ">0")
        if validate.array(actuator, "actuator", ndim=1).size != 2:
            raise ValueError(f"{actuator=} must be a pair (kmin, kmax)")
        lo, hi = actuator
        if not 0 <= lo < hi:
            raise ValueError(f"{actuator=} must satisfy 0 <= kmin < kmax")
        if not 0 <= validate.real(margin, "margin") < 1:
            raise ValueError(f"{margin=} must be in [0, 1)")
        kmin = np.minimum(1.0 - margin, self.limits / u_max)
        return Sector(np.diag([lo, *kmin]), np.diag([hi] + [1.0] * (self.m + 1)),
                      name=f"|u| <= {u_max:g}")

    def blocks(self) -> list[ct.StateSpace]:
        """Return the SISO linear parts [C, N11, ..., N1m, TNDC3] (for the simulator).

        Returns
        -------
        list of control.StateSpace
            The m+2 continuous-time blocks, in the order of the simulator's bank.
        """
        return [self.C] + [p.N for p in self.paths] + [self.u3.TNDC3]

    def describe(self) -> str:
        """Short text summary of the architecture.

        Returns
        -------
        str
            One line for C, TNDC3 and B3, then one line per U1 path (order, limit, DC gain).
        """
        lines = [f"{self.kind}: m = {self.m} U1 path(s), C order {self.C.nstates}, "
                 f"TNDC3 order {self.u3.TNDC3.nstates}, B3 = {self.u3.B3:g} V"]
        for i, p in enumerate(self.paths, 1):
            lines.append(f"  N1{i}: order {p.N.nstates}, B1{i} limit {p.limit:g} V, "
                         f"DC gain {float(np.real(np.squeeze(p.N(1e-9)))):.4g}")
        return "\n".join(lines)


@dataclass(frozen=True, eq=False)
class _SinglePath(Architecture):
    """One U1 path plus the U3 NDC (base of GDNDC and GINDC)."""

    C: ct.StateSpace
    u3: U3NDC
    path: U1Path

    @property
    def paths(self) -> tuple[U1Path, ...]:
        """The single U1 path, as a 1-tuple."""
        return (self.path,)

    def __post_init__(self) -> None:
        if not isinstance(self.path, U1Path):
            raise TypeError(f"path={self.path!r} must be a U1Path")
        self._validate("path")


@dataclass(frozen=True, eq=False)
class GDNDC(_SinglePath):
    """Single-path gain-decreasing NDC (§4.1) with U3 NDC.

    Attributes
    ----------
    C : control.StateSpace
        Linear (Nyquist-stable) compensator.
    u3 : U3NDC
        Saturation NDC.
    path : U1Path
        The gain-decreasing path (N11 = C/CAS - 1, limit eps1).
    """

    kind: ClassVar[str] = "GDNDC"


@dataclass(frozen=True, eq=False)
class GINDC(_SinglePath):
    """Single-path gain-increasing NDC (§4.2): N1 = P1/P - 1 re-establishes C P for P1.

    Attributes
    ----------
    C : control.StateSpace
        Linear compensator.
    u3 : U3NDC
        Saturation NDC.
    path : U1Path
        The gain-increasing path.
    """

    kind: ClassVar[str] = "GINDC"


@dataclass(frozen=True, eq=False)
class PLR(Architecture):
    """Parallel loop recovery (§4.3): m paths satisfying the equality condition (12).

    Attributes
    ----------
    C : control.StateSpace
        Linear compensator.
    u3 : U3NDC
        Saturation NDC.
    paths : tuple of U1Path
        Paths with strictly decreasing limits (eq. 13).
    """

    C: ct.StateSpace
    u3: U3NDC
    paths: tuple[U1Path, ...]
    kind: ClassVar[str] = "PLR"

    def __post_init__(self) -> None:
        if isinstance(self.paths, (str, bytes, U1Path)) or not hasattr(self.paths, "__iter__"):
            raise TypeError(f"paths={self.paths!r} must be a sequence of U1Path")
        object.__setattr__(self, "paths", tuple(self.paths))
        if not self.paths:
            raise ValueError(f"paths={self.paths!r} must not be empty")
        self._validate()


@dataclass(frozen=True, eq=False)
class PLRQC(PLR):
    """PLR with quiescent compensation (§4.4): the last path reduces the loop gain.

    Attributes
    ----------
    C : control.StateSpace
        Linear compensator.
    u3 : U3NDC
        Saturation NDC.
    paths : tuple of U1Path
        Loop-recovery paths followed by the quiescent path (smallest limit).
    """

    kind: ClassVar[str] = "PLRQC"


@dataclass(frozen=True, eq=False)
class LinearLoop(Architecture):
    """The linear loop u = C e without NDC, embedded with zero NDC paths for comparison.

    Its Teq has the same (m+2) x (m+2) shape as the NDC it is compared with, so the same
    sectors apply: the row is [C P, 0, ..., 0, 0].

    Attributes
    ----------
    C : control.StateSpace
        Linear compensator.
    limits_u1 : tuple of float
        Limits of the (inactive) U1 channels, those of the NDC it is compared with.
    B3 : float
        Actuator limit, V.
    """

    C: ct.StateSpace
    limits_u1: tuple[float, ...] = (0.0055,)
    B3: float = 0.2
    kind: ClassVar[str] = "linear (no NDC)"

    @property
    def u3(self) -> U3NDC:  # type: ignore[override]
        """Inactive U3 NDC: TNDC3 = 0 with the actuator limit B3."""
        return U3NDC(_ZERO, self.B3)

    @property
    def paths(self) -> tuple[U1Path, ...]:
        """Inactive U1 paths: N1i = 0 with the limits ``limits_u1``."""
        return tuple(U1Path(_ZERO, lim) for lim in self.limits_u1)

    def __post_init__(self) -> None:
        if np.any(validate.array(self.limits_u1, "limits_u1", ndim=1) <= 0):
            raise ValueError(f"limits_u1={self.limits_u1!r} must be positive")
        object.__setattr__(self, "limits_u1", tuple(float(x) for x in self.limits_u1))
        self._validate("limits_u1")
