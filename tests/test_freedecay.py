"""Free-decay analysis: bands without a mode are reported."""

import numpy as np
import pytest

from ndclab.linear.freedecay import modal_free_decay


def test_modal_free_decay_warns_when_a_band_holds_no_mode():
    """Issue #15 item 7: a band with no mode returned the leakage of another mode (3.2 Hz
    for bands_hz=[(40, 60)]) with no warning."""
    t = np.arange(0, 20, 2e-3)
    y = np.exp(-0.03 * 35 * t) * np.cos(35 * t)  # one mode at 5.6 Hz
    with pytest.warns(UserWarning, match=r"band \(40, 60\) Hz holds no mode"):
        modal_free_decay(t, y, [(40.0, 60.0)])
    import warnings

    with warnings.catch_warnings():
        warnings.simplefilter("error")
        modal_free_decay(t, y, [(4.0, 7.0)])  # the right band: silent
