"""The paper's surrogate compensators and sectors: C(s) of §6.4, CAS, Sectors 1-3.

O'Brien & O'Brien (2019) print their compensators as pole-zero tables that are not available;
everything here is a **surrogate** rebuilt from the properties the text states (see the
docstrings), kept apart from the generic machinery of ``ndclab.nonlinear``.
"""

from __future__ import annotations

from dataclasses import dataclass, fields

import control
import numpy as np

from ndclab import validate
from ndclab.nonlinear.architectures import Sector
from ndclab.nonlinear.loopfactors import (
    cascade,
    complex_poles,
    complex_zeros,
    lead,
    real_zero,
)
from ndclab.nonlinear.lti import minimal_realization, zpk_to_ss
from ndclab.nonlinear.ndcdesign import GDNDC, design_gdndc, design_u3ndc
from ndclab.obrien2019.voicecoil import surrogate_plant

__all__ = ["NscDesign", "nyquist_stable_controller", "paper_sector", "surrogate_cas",
           "surrogate_gdndc"]


@dataclass(frozen=True)
class NscDesign:
    """Poles, zeros and damping ratios of the 7th-order Nyquist-stable C(s) of §6.4.

    Surrogate: the frequencies are those the text of O'Brien & O'Brien (2019) §6.4 lists; the
    damping ratios are not printed (Table 2 is not available) and were tuned on
    :func:`ndclab.obrien2019.voicecoil.surrogate_plant` (Nelder-Mead on the worst positive feedback,
    subject to >= 38.5 dB of feedback below 10 Hz and a single 0 dB crossover at 40 Hz).
    Lightly damped 10 Hz poles and 15 Hz zeros give the "sharp transitions" of the text.

    Attributes
    ----------
    zero_hz : float
        Real zero (4 Hz, flattens T below the functional bandwidth).
    poles_a_hz, zeta_a, poles_b_hz, zeta_b : float
        Pole pairs at 7 Hz (zeta 0.7) and 10 Hz (zeta 0.11): the break at 10 Hz.
    zeros_a_hz, zeta_za : float
        Zero pair at 15 Hz (zeta 0.11).
    zeros_b_hz, zeta_zb, poles_c_hz, zeta_c : float
        Zero pair at 60 Hz (zeta 0.85) and pole pair at 200 Hz (zeta 0.6) flatten T.
    lead_center_hz, lead_octaves : float
        Two-octave lead centred at 100 Hz (zero 50 Hz, pole 200 Hz, unity DC gain).
    crossover_hz : float
        Target 0 dB crossover (40 Hz); sets the gain.
    """

    zero_hz: float = 4.0
    poles_a_hz: float = 7.0
    zeta_a: float = 0.7
    poles_b_hz: float = 10.0
    zeta_b: float = 0.11
    zeros_a_hz: float = 15.0
    zeta_za: float = 0.11
    zeros_b_hz: float = 60.0
    zeta_zb: float = 0.85
    poles_c_hz: float = 200.0
    zeta_c: float = 0.6
    lead_center_hz: float = 100.0
    lead_octaves: float = 2.0
    crossover_hz: float = 40.0

    def __post_init__(self):
        for f in fields(self):
            validate.real(getattr(self, f.name), f.name, ">0")


def nyquist_stable_controller(P: control.LTI,
                              design: NscDesign | None = None) -> control.StateSpace:
    """Return the 7th-order Nyquist-stable compensator C(s) of §6.4, gain set for the crossover.

    Surrogate: reconstructed from the text of O'Brien & O'Brien (2019) §6.4 (Table 2 is not
    available). C = K (s/w4 + 1)(15 Hz zeros)(60 Hz zeros) lead(100 Hz, 2 oct) /
    ((7 Hz poles)(10 Hz poles)(200 Hz poles)), every factor with unity DC gain, and K such that
    ``|C P| = 1`` at ``design.crossover_hz``.

    Parameters
    ----------
    P : control.StateSpace or control.TransferFunction
        SISO continuous plant (normally :func:`ndclab.obrien2019.voicecoil.surrogate_plant`).
    design : NscDesign, optional
        Frequencies and damping ratios; default :class:`NscDesign()`.

    Returns
    -------
    control.StateSpace
        7 states, one input (error), one output (drive).

    Examples
    --------
    >>> from ndclab.nonlinear import loopshape
    >>> from ndclab.obrien2019.voicecoil import surrogate_plant
    >>> P = surrogate_plant()
    >>> C = nyquist_stable_controller(P)
    >>> C.nstates, round(loopshape.crossover_hz(control.series(C, P)), 1)
    (7, 40.0)
    """
    if not isinstance(P, control.LTI):
        raise TypeError(f"P must be a python-control LTI system, got {type(P).__name__}")
    if P.ninputs != 1 or P.noutputs != 1 or not P.isctime():
        raise ValueError(f"P must be SISO and continuous-time, got {P.noutputs}x{P.ninputs}, "
                         f"dt={P.dt}")
    d = NscDesign() if design is None else design
    if not isinstance(d, NscDesign):
        raise TypeError(f"design must be an NscDesign, got {type(d).__name__}")
    factors = [
        real_zero(d.zero_hz),
        complex_zeros(d.zeros_a_hz, d.zeta_za),
        complex_zeros(d.zeros_b_hz, d.zeta_zb),
        complex_poles(d.poles_a_hz, d.zeta_a),
        complex_poles(d.poles_b_hz, d.zeta_b),
        complex_poles(d.poles_c_hz, d.zeta_c),
        lead(d.lead_center_hz, d.lead_octaves),
    ]
    C0 = cascade(*factors)
    fc = float(d.crossover_hz)
    if not (np.isfinite(fc) and fc > 0):
        raise ValueError(f"crossover_hz={d.crossover_hz!r} must be positive")
    s = 2j * np.pi * fc
    t0 = abs(complex(np.squeeze(C0(s))) * complex(np.squeeze(P(s))))
    if not (np.isfinite(t0) and t0 > 0):
        raise ValueError(f"|C0 P| at {fc} Hz is {t0}; cannot set the crossover gain")
    return cascade(*factors, gain=1.0 / t0)


def paper_sector(number: int) -> Sector:
    """Return Sector 1, 2 or 3 of O'Brien & O'Brien (2019), §6.6.1, §6.6.2 and §6.7.1.

    Parameters
    ----------
    number : int
        1 (§6.6.1) or 2 (§6.6.2), for the gain-decreasing NDC, or 3 (§6.7.1), for the PLR.

    Returns
    -------
    ndclab.nonlinear.architectures.Sector
        Diagonal sector ``[Kmin, Kmax]`` for the channels [A, B11, ..., B1m, B3] (3 x 3 for
        Sectors 1 and 2, 6 x 6 for Sector 3), named ``"Sector <number>"``.

    Examples
    --------
    >>> s1 = paper_sector(1)
    >>> round(s1.finite_domain([0.0055, 0.2]), 4)
    0.0061
    >>> round(paper_sector(3).finite_domain([0.014, 0.012, 0.005, 0.003, 0.2]), 5)
    0.00357
    """
    table = {
        1: ([0, 0.9, 0.9999], [0.33, 1, 1]),
        2: ([0.5, 0.0275, 0.9999], [1, 1, 1]),
        3: ([0, 0.999, 0.95, 0.9, 0.84, 0.999], [0.33, 1, 1, 1, 1, 1]),
    }
    if validate.integer(number, "number") not in table:
        raise ValueError(f"{number=} must be 1, 2 or 3")
    kmin, kmax = table[number]
    return Sector(np.diag(kmin), np.diag(kmax), name=f"Sector {number}")


def surrogate_cas(P: control.LTI, design: NscDesign | None = None, pole_hz: float = 100.0,
                  pair_hz: float = 18.0, pair_zeta: float = 0.125) -> control.StateSpace:
    """Absolutely stable CAS = C W for the surrogate plant (documented choice, not Table 5).

    W has unity high-frequency gain, so N11 = C/CAS - 1 = 1/W - 1 vanishes at high frequency
    and TAS = CAS P is a conventional, shallow loop (about 26 dB at 0.1 Hz, crossover 9 Hz).
    W removes the Nyquist-stable shaping of the §6.4 C(s): its zeros cancel the 7 Hz and 10 Hz
    pole pairs of C, one real pole cancels the 4 Hz zero, and a real pole sits at ``pole_hz``.
    Its pole pair (``pair_hz``, ``pair_zeta``) faces the 15 Hz zero pair of C but is placed
    at 18 Hz, zeta 0.125, not on it (exact cancellation, 15 Hz / 0.11, fails Sector 2):

    * Teq has rank one, so with y = Teq u the Sector 2 test (§6.6.2) reduces to
      ``2 + Re(c) - sqrt(|k|^2 |q|^2 - Im(c)^2) > 0`` with k = Kmax - Kmin,
      q = [C P, N11, -TNDC3] / (1 + 0.0001 TNDC3 + 0.5 C P + 0.0275 N11) and c = q k.  Near the
      lower -180 deg crossing of C P (15-17 Hz, lower gain margin x0.42) the denominator is
      small, and the test holds only if N11 is nearly in phase with C P (within about +-50 deg,
      |N11| between about 0.6 and 9 |C P|).  With the pole pair on the 15 Hz zeros, N11 leads
      C P by 68 deg there and lambda_min(Z + Z^H) = -7.7 at 16 Hz.
    * Moving the pair to 18 Hz delays the phase rise of 1/W past the crossing: N11 leads C P by
      only 9-15 deg at 16-18 Hz.  Sector 2 then passes with lambda_min = 0.30 (at 26 Hz), and
      stays positive for 17.5 <= pair_hz <= 20 Hz, 0.08 <= pair_zeta <= 0.15.  Sectors 1 and 3
      keep passing (1.64 and 0.85) and C is unchanged.  Costs: CAS has 6 states instead of 4
      (Teq 44 instead of 33) and TAS 3 dB less low-frequency gain (26 dB instead of 29 dB).

    Parameters
    ----------
    P : control.StateSpace
        Plant (normally ``voicecoil.surrogate_plant()``), used to set the gain of C.
    design : NscDesign, optional
        The design of C (default ``NscDesign()``).
    pole_hz : float
        Real pole of W, Hz.
    pair_hz, pair_zeta : float
        Pole pair of W (Hz, damping ratio, 0 < zeta < 1); ``design.zeros_a_hz``,
        ``design.zeta_za`` give the exact cancellation of the 15 Hz zeros.

    Returns
    -------
    control.StateSpace
        CAS = C W, minimal (6 states with the defaults), one input (error), one output
        (drive).

    Examples
    --------
    >>> from ndclab.obrien2019.voicecoil import surrogate_plant
    >>> surrogate_cas(surrogate_plant()).nstates  # 200 Hz pair, lead pole, W poles 18, 100 Hz
    6
    """
    for name, v in (("pole_hz", pole_hz), ("pair_hz", pair_hz)):
        validate.real(v, name, ">0")
    if not 0 < validate.real(pair_zeta, "pair_zeta") < 1:
        raise ValueError(f"{pair_zeta=} must be in (0, 1)")
    d = NscDesign() if design is None else design
    C = nyquist_stable_controller(P, d)

    def pair(f_hz: float, zeta: float) -> list[complex]:
        r = 2 * np.pi * f_hz * (-zeta + 1j * np.sqrt(1 - zeta**2))
        return [r, np.conj(r)]

    W = zpk_to_ss(pair(d.poles_a_hz, d.zeta_a) + pair(d.poles_b_hz, d.zeta_b),
                  [-2 * np.pi * d.zero_hz] + pair(pair_hz, pair_zeta)
                  + [-2 * np.pi * pole_hz], 1.0)
    return minimal_realization(C * W)


def surrogate_gdndc(limit: float = 0.0055, B3: float = 0.2) -> tuple[control.StateSpace,
                                                                      control.StateSpace, GDNDC]:
    """Return Lab 13's surrogate loop: the plant P, the §6.4 C(s) and the GDNDC around them.

    P is ``voicecoil.surrogate_plant()``, C ``nyquist_stable_controller(P)``, the GDNDC
    ``design_gdndc(P, C, surrogate_cas(P), limit=limit, u3=design_u3ndc(..., B3=B3))``:
    the one design that Lab 13 builds step by step, its answer key checks against, and the
    kernel warm-up and the tests run.

    Parameters
    ----------
    limit : float
        Saturation limit of the B11 path (V), §6.6's 5.5 mV by default.
    B3 : float
        Actuator (software) limit of the U3 NDC (V).

    Returns
    -------
    P : control.StateSpace
        The surrogate voice-coil plant.
    C : control.StateSpace
        The Nyquist-stable controller.
    gd : GDNDC
        The gain-decreasing NDC.

    Examples
    --------
    >>> P, C, gd = surrogate_gdndc()
    >>> gd.m
    1
    """
    validate.real(limit, "limit", ">0")
    validate.real(B3, "B3", ">0")
    P = surrogate_plant()
    C = nyquist_stable_controller(P)
    CAS = surrogate_cas(P)
    u3 = design_u3ndc(P, C, CAS, B3=B3)
    return P, C, design_gdndc(P, C, CAS, limit=limit, u3=u3)
