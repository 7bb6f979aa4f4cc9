"""The bare per-step reference loop of the NDC benches equals python-control's own stepping."""

from __future__ import annotations

import numpy as np
import pytest

from ndclab.nonlinear import ndcref, ndcsim
from ndclab.obrien2019 import paper, voicecoil


@pytest.fixture(scope="module")
def gdndc():
    return paper.surrogate_gdndc()[2]


def test_bare_loop_equals_input_output_response_and_the_kernel(gdndc):
    mech = voicecoil.Mechanism()
    d = 0.05 * np.random.default_rng(3).standard_normal(400)  # reaches the 5.5 mV limit
    y_io, u_io = ndcref.reference_simulation(gdndc, mech, d)
    y_bare, u_bare = ndcref.reference_simulation(gdndc, mech, d, method="loop")
    np.testing.assert_allclose(y_bare, y_io, rtol=0, atol=1e-12 * np.abs(y_io).max())
    np.testing.assert_allclose(u_bare, u_io, rtol=0, atol=1e-12 * np.abs(u_io).max())
    assert np.abs(u_io).max() > 0.0055
    r = ndcsim.simulate(gdndc, mech, d=d)
    np.testing.assert_allclose(r.u, u_bare, rtol=0, atol=1e-9 * np.abs(u_io).max())


def test_unknown_method_is_named(gdndc):
    with pytest.raises(ValueError, match="method='odeint'"):
        ndcref.reference_simulation(gdndc, voicecoil.Mechanism(), np.zeros(5), method="odeint")
