"""Designers of the NDC architectures: their linear paths from plant models and compensators.

Each designer returns the architecture of ``nonlinear.architectures`` whose loop equals a
target loop in one amplitude range of u (see that module for the block structure).
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any, Union

import control as ct

from ndclab.nonlinear.architectures import (
    GDNDC,
    GINDC,
    PLR,
    PLRQC,
    U3NDC,
    U1Path,
    check_limits,
)
from ndclab.nonlinear.lti import as_siso, minimal_realization, siso_ratio

__all__ = ["design_u3ndc", "design_gdndc", "design_gindc", "design_plr", "design_plrqc"]

#: a SISO system argument: StateSpace, TransferFunction or a static gain
SisoLike = Union[ct.StateSpace, ct.TransferFunction, float]

_ZERO = ct.ss([], [], [], [[0.0]])
_ONE = ct.ss([], [], [], [[1.0]])


def design_u3ndc(P: SisoLike, C: SisoLike, CAS: SisoLike, B3: float = 0.2) -> U3NDC:
    """U3 NDC with TNDC3 = (C - CAS) P / (1 + CAS P), so that (C P - TNDC3)/(1 + TNDC3) = CAS P.

    1 + TNDC3 = (1 + C P)/(1 + CAS P): its zeros are the closed-loop poles of C P, its poles
    those of CAS P, so both closed loops must be stable.

    Parameters
    ----------
    P : control.StateSpace, control.TransferFunction or float
        Plant (U2 model).
    C : control.StateSpace, control.TransferFunction or float
        Nyquist-stable compensator.
    CAS : control.StateSpace, control.TransferFunction or float
        Absolutely stable compensator that the saturated loop should reproduce.
    B3 : float
        Actuator saturation limit, V.

    Returns
    -------
    U3NDC
        TNDC3 as a minimal realisation, with limit `B3`.

    Examples
    --------
    >>> import control as ct
    >>> s = ct.tf('s')
    >>> u3 = design_u3ndc(1 / (s + 1), 10.0, 1.0)
    >>> round(float(u3.TNDC3.dcgain()), 6)  # 9 * 1 / (1 + 1)
    4.5
    """
    P, C, CAS = as_siso(P, "P"), as_siso(C, "C"), as_siso(CAS, "CAS")
    T3 = (C - CAS) * ct.feedback(P, CAS)
    return U3NDC(minimal_realization(T3), B3)


def _zero_u3(B3: float) -> U3NDC:
    return U3NDC(_ZERO, B3)


def _check_siso(**systems: SisoLike) -> None:
    """Validate SISO arguments by name (as_siso raises naming the one at fault)."""
    for name, sys in systems.items():
        as_siso(sys, name)


def _ratio(num: SisoLike, den: SisoLike, names: str, ratio_kw: dict) -> ct.StateSpace:
    """``siso_ratio(num, den)``, its errors prefixed by the arguments' names `names`."""
    try:
        return siso_ratio(num, den, **ratio_kw)
    except ValueError as exc:
        raise ValueError(f"{names}: {exc}") from None


def _u3_or_zero(u3: U3NDC | None) -> U3NDC:
    """`u3`, checked, or no U3 NDC (TNDC3 = 0, B3 = 0.2) for None."""
    if u3 is None:
        return _zero_u3(0.2)
    if not isinstance(u3, U3NDC):
        raise TypeError(f"u3={u3!r} must be a U3NDC or None")
    return u3


def _check_models(models: object) -> None:
    if isinstance(models, (str, bytes)) or not hasattr(models, "__len__"):
        raise TypeError(f"models={models!r} must be a sequence of SISO systems")


def design_gdndc(P: SisoLike, C: SisoLike, CAS: SisoLike, limit: float = 0.0055,
                 u3: U3NDC | None = None, **ratio_kw: Any) -> GDNDC:
    """Gain-decreasing NDC (eq. 9-10): N11 = C/CAS - 1, so C/(1 + N11) = CAS for |u| <= limit.

    Parameters
    ----------
    P, C, CAS : control.StateSpace, control.TransferFunction or float
        Plant (U2 model), Nyquist-stable compensator and absolutely stable compensator.
    limit : float
        Limit eps1 of B11 (0.0055 V in the paper).
    u3 : U3NDC or None
        Saturation NDC; None: ``design_u3ndc(P, C, CAS)``.
    **ratio_kw
        Passed to :func:`ndclab.nonlinear.lti.siso_ratio` (``roll_off_hz``, ``rtol``).

    Returns
    -------
    GDNDC
        The architecture with the path N11 = C/CAS - 1 of limit `limit`.

    Examples
    --------
    >>> import control as ct
    >>> s = ct.tf('s')
    >>> nd = design_gdndc(1 / (s + 1), 10.0, 1.0)
    >>> round(float(nd.path.N.dcgain()), 6)
    9.0
    """
    _check_siso(P=P, C=C, CAS=CAS)
    u3 = design_u3ndc(P, C, CAS) if u3 is None else _u3_or_zero(u3)
    N = _ratio(C, CAS, "C/CAS", ratio_kw) - _ONE
    return GDNDC(as_siso(C, "C"), u3, U1Path(minimal_realization(N), limit))


def design_gindc(P: SisoLike, C: SisoLike, P1: SisoLike, limit: float,
                 u3: U3NDC | None = None, **ratio_kw: Any) -> GINDC:
    """Gain-increasing NDC (§4.2): N1 = P1/P - 1, so C P1/(1 + N1) = C P for |u| <= limit.

    ``u3=None`` means no U3 NDC (TNDC3 = 0, B3 = 0.2).

    Parameters
    ----------
    P : control.StateSpace, control.TransferFunction or float
        Plant model for which C was designed.
    C : control.StateSpace, control.TransferFunction or float
        Linear compensator.
    P1 : control.StateSpace, control.TransferFunction or float
        Plant model in the low-amplitude range |u| <= `limit`.
    limit : float
        Saturation limit of the path, V.
    u3 : U3NDC or None
        Saturation NDC; None: none (TNDC3 = 0, B3 = 0.2).
    **ratio_kw
        Passed to :func:`ndclab.nonlinear.lti.siso_ratio` (``roll_off_hz``, ``rtol``).

    Returns
    -------
    GINDC
        The architecture with the path N1 = P1/P - 1.

    Examples
    --------
    >>> import control as ct
    >>> s = ct.tf('s')
    >>> gi = design_gindc(1 / (s + 1), 10.0, 0.5 / (s + 1), limit=0.01)
    >>> round(float(gi.path.N.dcgain()), 6)
    -0.5
    """
    _check_siso(P=P, C=C, P1=P1)
    u3 = _u3_or_zero(u3)
    N = _ratio(P1, P, "P1/P", ratio_kw) - _ONE
    return GINDC(as_siso(C, "C"), u3, U1Path(minimal_realization(N), limit))


def _plr_paths(P, models, limits, ratio_kw) -> list[ct.StateSpace]:
    """N1j = Pj/P - P(j-1)/P (P0 = P), the telescoping form of equality condition (12)."""
    prev = _ONE
    out = []
    for j, Pj in enumerate(models, 1):
        Rj = siso_ratio(as_siso(Pj, f"models[{j - 1}]"), P, **ratio_kw)
        out.append(minimal_realization(Rj - prev))
        prev = Rj
    return out


def design_plr(P: SisoLike, C: SisoLike, models: Sequence[SisoLike], limits: Sequence[float],
               u3: U3NDC | None = None, **ratio_kw: Any) -> PLR:
    """Parallel loop recovery: 1 + sum_{i<=j} N1i = Pj/P for u1(j+1) < |u| <= u1j (eq. 12).

    Parameters
    ----------
    P, C : control.StateSpace, control.TransferFunction or float
        U2 plant model and Nyquist-stable compensator.
    models : sequence of SISO systems
        U1 plant models P1..Pm of diminishing low-frequency modulus.
    limits : sequence of float
        u11 > u12 > ... > u1m > 0 (eq. 13).
    u3 : U3NDC or None
        Saturation NDC (None: none, TNDC3 = 0, B3 = 0.2).
    **ratio_kw
        Passed to :func:`ndclab.nonlinear.lti.siso_ratio` (``roll_off_hz``, ``rtol``).

    Returns
    -------
    PLR
        The architecture with paths N1j = (Pj - P(j-1))/P, P0 = P.

    Examples
    --------
    >>> import control as ct
    >>> s = ct.tf('s')
    >>> P = 1 / (s + 1)
    >>> plr = design_plr(P, 10.0, [0.8 * P, 0.5 * P], [0.01, 0.005])
    >>> [round(float(p.N.dcgain()), 6) for p in plr.paths]
    [-0.2, -0.3]
    """
    _check_siso(P=P, C=C)
    _check_models(models)
    u3 = _u3_or_zero(u3)
    check_limits(limits, u3.B3)
    if len(models) != len(limits):
        raise ValueError(f"models has {len(models)} entries but limits has {len(limits)} (m)")
    Ns = _plr_paths(as_siso(P, "P"), models, limits, ratio_kw)
    paths = tuple(U1Path(N, lim) for N, lim in zip(Ns, limits, strict=True))
    return PLR(as_siso(C, "C"), u3, paths)


def design_plrqc(P: SisoLike, C: SisoLike, models: Sequence[SisoLike],
                 limits: Sequence[float], quiescent: SisoLike, u3: U3NDC | None = None,
                 **ratio_kw: Any) -> PLRQC:
    """PLR with quiescent compensation: m-1 recovery paths and a last, loop-reducing path.

    Paths 1..m-1 follow (12) with ``models`` = [P1..P(m-1)]; the last path N1m makes
    1 + sum_{i<=m} N1i = C/CQ, so the loop for |u| <= u1m is the shallow CQ P
    (``quiescent`` = CQ, e.g. the absolutely stable CAS).

    Parameters
    ----------
    P, C : control.StateSpace, control.TransferFunction or float
        U2 plant model and Nyquist-stable compensator.
    models : sequence of SISO systems
        U1 plant models P1..P(m-1) of the recovery paths (may be empty).
    limits : sequence of float
        u11 > ... > u1m > 0 (eq. 13), one more than `models`.
    quiescent : control.StateSpace, control.TransferFunction or float
        Quiescent compensator CQ of the loop for |u| <= u1m.
    u3 : U3NDC or None
        Saturation NDC (None: none, TNDC3 = 0, B3 = 0.2).
    **ratio_kw
        Passed to :func:`ndclab.nonlinear.lti.siso_ratio` (``roll_off_hz``, ``rtol``).

    Returns
    -------
    PLRQC
        The architecture with m-1 recovery paths and the quiescent path last.

    Examples
    --------
    >>> import control as ct
    >>> s = ct.tf('s')
    >>> P = 1 / (s + 1)
    >>> q = design_plrqc(P, 10.0, [0.8 * P], [0.01, 0.005], quiescent=2.0)
    >>> round(float(q.paths[-1].N.dcgain()), 6)  # 10/2 - 0.8
    4.2
    """
    _check_siso(P=P, C=C, quiescent=quiescent)
    _check_models(models)
    u3 = _u3_or_zero(u3)
    check_limits(limits, u3.B3)
    if len(models) + 1 != len(limits):
        raise ValueError(f"models has {len(models)} entries, limits {len(limits)}: "
                         "PLRQC needs m-1 models for m limits")
    P = as_siso(P, "P")
    Ns = _plr_paths(P, models, limits, ratio_kw)
    prev = siso_ratio(models[-1], P, **ratio_kw) if models else _ONE
    Nq = _ratio(C, quiescent, "C/quiescent", ratio_kw) - prev
    Ns.append(minimal_realization(Nq))
    paths = tuple(U1Path(N, lim) for N, lim in zip(Ns, limits, strict=True))
    return PLRQC(as_siso(C, "C"), u3, paths)
