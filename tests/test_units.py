"""Tests for ndclab.rig.units."""

import numpy as np

from ndclab.rig import units


def test_counts_per_rev_conversions():
    # ECP manual ch. 6i: 1 revolution = 2 pi rad = 360 deg = 16,000 counts.
    np.testing.assert_allclose(units.counts_to_rad(16000), 2 * np.pi, rtol=1e-15)
    np.testing.assert_allclose(units.counts_to_deg(16000), 360.0, rtol=1e-15)
    np.testing.assert_allclose(units.rad_to_counts(2 * np.pi), 16000.0, rtol=1e-15)
    np.testing.assert_allclose(units.deg_to_counts(360.0), 16000.0, rtol=1e-15)


def test_round_trips_on_arrays():
    x = np.linspace(-40000.0, 40000.0, 11).reshape(1, 11)
    np.testing.assert_allclose(units.rad_to_counts(units.counts_to_rad(x)), x, rtol=1e-14)
    np.testing.assert_allclose(units.deg_to_counts(units.counts_to_deg(x)), x, rtol=1e-14)
    assert units.counts_to_rad(x).shape == (1, 11)
