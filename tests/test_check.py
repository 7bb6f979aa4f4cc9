"""Answer checks: pass on right numbers, fail with a direction on wrong ones, never leak."""

import numpy as np
import pytest

from ndclab.course import check
from ndclab.rig import Rig


def _unit_with_khw_off(min_rel: float) -> int:
    nominal = Rig(config=2).params.khw
    for seed in range(1, 200):
        if abs(Rig(config=2, unit=seed).params.khw / nominal - 1) > min_rel:
            return seed
    raise AssertionError("no unit with a large khw deviation")


def test_manual_values_pass_on_the_manual_unit():
    # ECP manual §6.1i: J1 = 0.0108, J2 = 0.0103, k1 = 1.37, c1 = 0.007, c2 = 0.001, khw = 17.4
    rep = check.identified_parameters(J1=0.0108, J2=0.0103, k1=1.37, c1=0.007, c2=0.001,
                                      khw=17.4)
    assert rep.passed, str(rep)


def test_wrong_numbers_fail_with_the_right_direction():
    rep = check.identified_parameters(J1=0.0108 * 1.15, khw=17.4 * 0.85)
    assert not rep.passed
    assert [r.direction for r in rep.results] == ["too high", "too low"]
    assert check.pd_gains(0.10, 0.03, wn_hz=2.0, zeta=1.0).results[1].direction == "too high"


def test_checks_follow_the_students_own_unit():
    seed = _unit_with_khw_off(0.08)
    true_khw = Rig(config=2, unit=seed).params.khw
    assert check.identified_parameters(khw=true_khw, unit=seed).passed
    assert not check.identified_parameters(khw=17.4, unit=seed).passed


def test_messages_never_print_the_reference_value():
    ref = Rig(config=2).params.J1
    text = str(check.identified_parameters(J1=0.02))
    assert f"{ref:.4g}" not in text and f"{ref:g}" not in text
    assert "FAIL" in text and "Hint" in text


def test_ndc_rules():
    # O'Brien & O'Brien 2019 §6.7: B1i limits 0.014, 0.012, 0.005, 0.003; §6.6.1: 0.0055/0.9
    assert check.ndc_thresholds([0.014, 0.012, 0.005, 0.003]).passed
    assert not check.ndc_thresholds([0.012, 0.014, 0.005]).passed
    assert check.ndc_domain(0.0061, limit=0.0055, kmin=0.9).passed
    assert not check.ndc_domain(0.0055, limit=0.0055, kmin=0.84).passed


def test_lqr_and_notch_checks():
    assert check.lqr_gain([0.717, 0.0294, 0.283, 0.0847]).passed  # ECP manual §6.7i, r = 1
    assert not check.lqr_gain([0.8, 0.0294, 0.283, 0.0847]).passed
    z = np.array([-2.79 + 13.80j, -2.79 - 13.80j])
    assert check.notch_zeros(z).passed
    assert not check.notch_zeros(z * 1.1).passed


def test_bad_input_is_a_fail_with_a_message_never_a_pass_or_a_crash():
    with pytest.raises(ValueError, match="at least one"):
        check.identified_parameters()  # the instructor's misuse: nothing to check
    cases = [  # (report, words the feedback must contain)
        (check.identified_parameters(J1=float("nan")), "finite"),
        (check.identified_parameters(J1=None), "not assigned"),
        (check.identified_parameters(k1="1.37"), "must be a number"),
        (check.pd_gains(None, 0.016, wn_hz=2.0, zeta=1.0), "not assigned"),
        (check.pd_gains(float("inf"), 0.016, wn_hz=2.0, zeta=1.0), "finite"),
        (check.pd_gains([0.1, 0.2], 0.016, wn_hz=2.0, zeta=1.0), "single number"),
        (check.lqr_gain([1.0, 2.0]), "4 entries"),
        (check.lqr_gain([float("nan")] * 4), "finite"),  # the issue: it said "too low"
        (check.lqr_gain(None), "not assigned"),
        (check.notch_zeros([1j]), "complex-conjugate pair"),
        (check.notch_zeros(None), "complex-conjugate pair"),
        (check.ndc_thresholds(None), "finite numbers"),  # the issue: it printed PASS
        (check.ndc_thresholds([]), "finite numbers"),
        (check.ndc_domain(None, limit=0.0055, kmin=0.9), "not assigned"),
    ]
    for report, words in cases:
        assert not report.passed, str(report)
        assert words in str(report), str(report)
    with pytest.raises(ValueError, match="limit=nan"):
        check.ndc_domain(0.006, limit=float("nan"), kmin=0.9)  # instructor's parameter


def test_feedback_gives_direction_only_beyond_twice_the_tolerance():
    # pd_gains tolerance 5 %: 7 % off is "close" (no direction), 12 % gives the direction
    ref = check.pd_gains(0.10, 0.016, wn_hz=2.0, zeta=1.0)
    assert ref.passed
    # the manual-unit reference is kp = 0.0989: 0.107 is 8 % high, 0.12 is 21 % high
    close = str(check.pd_gains(0.107, 0.016, wn_hz=2.0, zeta=1.0))
    assert "close" in close and "too" not in close.split("kd")[0]
    far = str(check.pd_gains(0.12, 0.016, wn_hz=2.0, zeta=1.0))
    assert "too high" in far
    assert "0.0989" not in far and "0.099" not in far  # never the value
