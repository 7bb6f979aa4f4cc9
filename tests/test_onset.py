"""The §6.8i limit-cycle search and the one-line step summary."""

from __future__ import annotations

import warnings

import numpy as np
import pytest

from ndclab.linear import measure, statefb
from ndclab.rig import PID, Rig, SafetyLimits, UnstableDesignWarning, manual_plant


def test_pole_placement_cycle_starts_where_the_lab_says():
    # Lab 08 / Calibration page: 500-count increments, deflection limit off -> 4500 counts
    rig = Rig(config=2, limits=SafetyLimits(max_deflection_counts=None))
    law = statefb.pole_placement(manual_plant(2)).law()
    search = measure.oscillation_onset(rig, law, range(3500, 5001, 500))
    assert search.amplitude == 4500
    assert [a for a, _ in search.runs] == [3500, 4000, 4500]
    late = search.run.t > search.run.t[-1] - 0.5
    assert search.run.aborted or np.ptp(search.run.enc(2)[late]) > 100
    settled = search.runs[0][1]
    assert np.ptp(settled.enc(2)[settled.t > settled.t[-1] - 0.5]) <= 100


def test_no_onset_and_an_abort():
    rig = Rig(config=1)
    calm = measure.oscillation_onset(rig, PID(kp=0.1, kd=0.016), [100, 200], encoder=1)
    assert calm.amplitude is None and len(calm.runs) == 2
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", UnstableDesignWarning)
        wild = measure.oscillation_onset(rig, PID(kp=0.1, kd=-0.03), [100, 200], encoder=1)
    assert wild.amplitude == 100 and wild.run.aborted


def test_describe_step_reports_the_run():
    rig = Rig(config=2)
    law = statefb.pole_placement(manual_plant(2)).law()
    run = measure.oscillation_onset(rig, law, [500]).run
    line = measure.describe_step(run, 500)
    assert line.startswith("   500 counts: ran, saturated")
    twist = np.max(np.abs(run.enc(1) - run.enc(2)))
    assert f"largest twist {twist:5.0f} counts" in line


@pytest.mark.parametrize(("kwargs", "match"), [({"amplitudes": []}, "amplitudes"),
                                               ({"last_s": 3.0}, "last_s=3.0")])
def test_bad_search_is_named(kwargs, match):
    args = {"amplitudes": [100], **kwargs}
    amps = args.pop("amplitudes")
    with pytest.raises(ValueError, match=match):
        measure.oscillation_onset(Rig(config=1), PID(kp=0.1, kd=0.016), amps, **args)
