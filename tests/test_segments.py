"""Long runs execute in segments: the same result as one kernel call, memory per sample."""

from __future__ import annotations

import tracemalloc

import numpy as np
import pytest

from ndclab.rig import PID, Disturbance, Rig, UnstableDesignWarning, _engine, trajectory

FIELDS = ("t", "reference", "encoders", "control_v", "disturbance_v")


def _same(a, b):
    for name in FIELDS:
        np.testing.assert_array_equal(getattr(a, name), getattr(b, name), err_msg=name)
    assert a.abort == b.abort


@pytest.fixture
def small_segments(monkeypatch):
    """Segments of ~1000 servo steps instead of 65536 (so a 3 s run has several)."""
    monkeypatch.setattr(_engine, "SEGMENT_STEPS", 1000)


def _experiment():
    rig = Rig(config=1, servo_multiple=5)  # every imperfection on
    traj = trajectory.step(400, dwell_s=1.5, repetitions=1)
    push = Disturbance(disk=1, volts=0.2, amplitude_v=0.1, freq_hz=3.0)
    return rig, traj, push


def test_segmented_single_run_is_identical(small_segments):
    rig, traj, push = _experiment()
    kw = dict(disturbance=push, sample_every=7)  # lcm(7, 5) = 35-step alignment
    seg = rig.run(PID(kp=0.1, kd=0.016), traj, **kw)
    _engine.SEGMENT_STEPS = 1 << 30  # one kernel call
    one = rig.run(PID(kp=0.1, kd=0.016), traj, **kw)
    assert one.n == seg.n == -(-round(3.0 / rig.Ts) // 7)
    _same(seg, one)


def test_segmented_batch_keeps_each_abort(small_segments):
    # negative damping (kd = -0.01) drives the rigid body to its speed limit after ~2 s (step
    # 2351, in the third segment); the other runs go on to the end
    rig, traj, _ = _experiment()
    ctls = [PID(kp=0.1, kd=0.016), PID(kp=0.1, kd=-0.01), PID(kp=0.08, kd=0.01)]
    with pytest.warns(UnstableDesignWarning):
        seg = rig.run_batch(ctls, traj, sample_every=2)
    _engine.SEGMENT_STEPS = 1 << 30
    with pytest.warns(UnstableDesignWarning):
        one = rig.run_batch(ctls, traj, sample_every=2)
    assert [r.abort is None for r in one] == [True, False, True]
    assert one[1].abort.limit == "speed" and one[1].abort.time_s > 2000 * rig.Ts
    for a, b in zip(seg, one, strict=True):
        _same(a, b)


def test_memory_follows_recorded_samples():
    rig = Rig(config=1)
    ctl, long = PID(kp=0.05, kd=0.01), trajectory.dwell(200.0)  # 226,000 servo steps
    rig.run(ctl, trajectory.dwell(0.1))  # kernel loaded, ZOH cached
    tracemalloc.start()
    run = rig.run(ctl, long, sample_every=100)
    peak = tracemalloc.get_traced_memory()[1]
    tracemalloc.stop()
    steps = round(200.0 / rig.Ts)
    # recorded: 2262 samples x 6 rows of 8 bytes; one segment of inputs: 65536 x ~40 bytes
    assert run.n == -(-steps // 100)
    assert peak < 4e6, f"peak {peak / 1e6:.1f} MB for {steps} steps ({peak / steps:.1f} B/step)"
