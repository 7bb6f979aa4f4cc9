"""Reference feedforward (velocity, acceleration, Coulomb friction) around any rig controller."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ndclab.rig.controllers import Callback, CompiledController, Controller, compile_controller

__all__ = ["Feedforward"]


def _gain(value: object, name: str) -> float:
    if isinstance(value, bool) or not isinstance(value, int | float | np.floating | np.integer):
        raise TypeError(f"{name}={value!r} must be a real number")
    if not math.isfinite(value):
        raise ValueError(f"{name}={value!r} must be finite")
    return float(value)


@dataclass(frozen=True)
class Feedforward:
    """A controller plus feedforward of the reference: ``u = u_base + kvf r' + kaf r''``.

    The controller reads only the sampled reference ``r[k]`` (counts), so the rates are
    backward differences, as the encoder rates of `StateFeedback` are::

        r'[k]  = (r[k] - r[k-1]) / Ts                      (lags r' by Ts/2)
        r''[k] = (r[k] - 2 r[k-1] + r[k-2]) / Ts**2        (lags r'' by one sample, Ts)

    with ``r = 0`` before the run starts (the trajectories are 0 before ``t = 0``). The
    difference states see only `r`, never an encoder, so the feedforward adds two poles at
    ``z = 0`` outside the loop: the closed-loop poles, hence stability, are those of `base`.
    For the rigid body ``J theta'' + c theta' = khw u`` (counts, effort units) under a
    controller acting on the error ``r - theta``, the ideal gains are ``kaf = J / khw`` and
    ``kvf = c / khw``; a return-path derivative ``-kd theta'`` adds ``kd`` to `kvf`.

    The linear part compiles like any controller (:meth:`compile`). The Coulomb term
    ``+ kf sign(r')`` is not linear: a `Feedforward` with ``kf != 0`` runs as a Python
    :class:`~ndclab.rig.controllers.Callback` made by :meth:`callback`.

    Attributes
    ----------
    base : Controller
        The wrapped controller (PID, GeneralForm, StateFeedback, OpenLoop, ...), anything
        with ``compile(Ts, n_disks)``.
    kvf : float
        Velocity feedforward gain (effort units per count/s).
    kaf : float
        Acceleration feedforward gain (effort units per count/s²).
    kf : float
        Coulomb-friction feedforward (effort units), applied with the sign of ``r'``; 0 while
        the reference rests.

    Examples
    --------
    >>> from ndclab.rig.controllers import PID
    >>> ff = Feedforward(PID(kp=0.1, kd=0.016), kvf=0.0004, kaf=0.00062)
    >>> cc = ff.compile(0.001, n_disks=1)
    >>> cc.Ac.shape  # the PID's two states and r[k-1], r[k-2]
    (4, 4)
    >>> round(float(cc.Dc[0] - PID(kp=0.1, kd=0.016).compile(0.001).Dc[0]), 6)  # kvf/Ts + kaf/Ts^2
    620.4
    """

    base: Controller
    kvf: float = 0.0
    kaf: float = 0.0
    kf: float = 0.0

    def __post_init__(self) -> None:
        if not callable(getattr(self.base, "compile", None)):
            raise TypeError(f"base={self.base!r} must be a Controller (with compile(Ts, "
                            "n_disks)), e.g. a PID or GeneralForm; a Callback cannot be wrapped")
        for name in ("kvf", "kaf", "kf"):
            object.__setattr__(self, name, _gain(getattr(self, name), name))

    def _linear(self, Ts: float, n_disks: int) -> CompiledController:
        """Compile `base` with the two difference states of `r` and the linear terms."""
        cc = compile_controller(self.base, Ts, n_disks)
        if self.kvf == 0.0 and self.kaf == 0.0:
            return cc
        nb = cc.Ac.shape[0]
        Ac = np.zeros((nb + 2, nb + 2))
        Ac[:nb, :nb] = cc.Ac
        Ac[nb + 1, nb] = 1.0  # r[k-2] <- r[k-1]
        Bc = np.zeros((nb + 2, 4))
        Bc[:nb] = cc.Bc
        Bc[nb, 0] = 1.0  # r[k-1] <- r[k]
        a, v = self.kaf / Ts**2, self.kvf / Ts
        Cc = np.concatenate([cc.Cc, [-v - 2.0 * a, a]])
        Dc = cc.Dc.copy()
        Dc[0] += v + a
        ys = np.concatenate([cc.y_states, np.zeros(2, dtype=np.int64)])
        return CompiledController(Ac, Bc, Cc, Dc, ys, cc.open_loop)

    def compile(self, Ts: float, n_disks: int = 3) -> CompiledController:
        """Compile the base controller with the linear feedforward for the rig kernel.

        Parameters
        ----------
        Ts : float
            Controller sampling period (s) of the rig (``Rig.Ts_control``).
        n_disks : int
            Number of disks of the plant (1, 2 or 3).

        Returns
        -------
        CompiledController
            The base's states followed by ``r[k-1]`` and ``r[k-2]`` (both start at 0); the
            base's own arrays unchanged when ``kvf == kaf == 0``.

        Raises
        ------
        ValueError
            If ``kf != 0`` (not linear: use :meth:`callback`).
        """
        if self.kf != 0.0:
            raise ValueError(f"kf={self.kf!r}: the Coulomb feedforward kf sign(r') is not "
                             "linear; run Feedforward.callback(rig.Ts_control, n_disks)")
        return self._linear(Ts, n_disks)

    def callback(self, Ts: float, n_disks: int = 3) -> Callback:
        """Return the whole law, Coulomb term included, as a Python `Callback` for ``Rig.run``.

        The callback restarts from rest whenever it is called at ``t = 0``, so one callback
        can serve several runs (one at a time). It runs in a Python loop: keep runs short.

        Parameters
        ----------
        Ts : float
            Controller sampling period (s): pass ``rig.Ts_control`` of the rig it runs on.
        n_disks : int
            Number of disks of the plant (1, 2 or 3).

        Returns
        -------
        Callback
            ``u = Cc xc + Dc v + kf sign(r[k] - r[k-1])`` with the compiled linear law.

        Examples
        --------
        >>> from ndclab.rig.controllers import OpenLoop
        >>> law = Feedforward(OpenLoop(volts=False, gain=0.0), kf=2.0).callback(0.001, 1)
        >>> [law.fn(k * 0.001, r, np.zeros(3)) for k, r in enumerate([0.0, 1.0, 1.0, 0.5])]
        [0.0, 2.0, 0.0, -2.0]
        """
        cc = self._linear(Ts, n_disks)
        state = {"xc": np.zeros(cc.Ac.shape[0]), "r1": 0.0}
        kf = self.kf

        def law(t_s: float, r: float, y: np.ndarray) -> float:
            if t_s == 0.0:  # a new run: at rest
                state["xc"], state["r1"] = cc.initial_state(np.asarray(y, dtype=float)), 0.0
            v = np.array([r, *np.asarray(y, dtype=float)[:3]])
            xc = state["xc"]
            u = float(cc.Cc @ xc + cc.Dc @ v) + kf * float(np.sign(r - state["r1"]))
            state["xc"], state["r1"] = cc.Ac @ xc + cc.Bc @ v, r
            return u

        return Callback(law)
