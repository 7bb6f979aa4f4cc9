"""Shared pytest configuration: a non-interactive matplotlib backend, the NDC test loop."""

import control as ct
import matplotlib
import numpy as np
import pytest

matplotlib.use("Agg")

LIMS4 = [0.014, 0.012, 0.005, 0.003]  # O'Brien & O'Brien 2019 §6.7


@pytest.fixture(scope="session")
def ndc_loop():
    """A small NDC stand-in: 3rd-order plant, lag-lead C (stable C P loop), shallow CAS."""
    from ndclab.nonlinear import ndcdesign as nd

    s = ct.tf("s")
    hz = 2 * np.pi
    Ptf = 500 / ((s + 30) * (s / (60 * hz) + 1) ** 2)
    P = ct.ss(Ptf)
    shape = (s / (5 * hz) + 1) / ((s / (200 * hz) + 1) * (s / (2 * hz) + 1))
    C, CAS = ct.ss(2.0 * shape), ct.ss(0.3 * shape)
    models = [ct.ss(0.8 * P), ct.ss(Ptf * 0.6 * (s + 40) / (s + 30)), ct.ss(0.4 * P),
              ct.ss(0.3 * P)]
    gd = nd.design_gdndc(P, C, CAS)
    plr = nd.design_plr(P, C, models, LIMS4, u3=gd.u3)
    q = nd.design_plrqc(P, C, models[:3], LIMS4, quiescent=CAS, u3=gd.u3)
    gi = nd.design_gindc(P, C, models[0], 0.014, u3=gd.u3)
    return dict(P=P, C=C, CAS=CAS, models=models, gd=gd, plr=plr, q=q, gi=gi)
