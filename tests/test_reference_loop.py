"""The ideal loop through python-control's two simulation paths agrees with the rig kernel."""

from __future__ import annotations

import numpy as np
import pytest

from ndclab.rig import Imperfections, Rig, closed_loop, simulate_python_control
from ndclab.rig.controllers import PID, StateFeedback
from ndclab.rig.ecp205 import KC
from ndclab.rig.trajectory import step

K_LQR = np.array([0.717, 0.0294, 0.283, 0.0847])  # §6.7i LQR gain, Plant #2


def test_forced_response_path_matches_the_kernel():
    rig = Rig(config=2, imperfections=Imperfections.ideal())
    sf = StateFeedback(K_LQR, kpf=K_LQR[0] + K_LQR[2])
    traj = step(1000, dwell_s=0.25)
    run = rig.run(sf, traj)
    ref = simulate_python_control(rig, sf, traj, method="forced_response")
    scale = np.max(np.abs(ref[:2]))
    np.testing.assert_allclose(run.encoders[:2], ref[:2], rtol=0, atol=1e-9 * scale)
    np.testing.assert_allclose(run.control_v, ref[2] * 32 * KC, rtol=0,
                               atol=1e-9 * np.max(np.abs(ref[2])))


def test_closed_loop_is_discrete_from_r_to_positions_and_effort():
    rig = Rig(config=1, imperfections=Imperfections.ideal())
    loop = closed_loop(rig, PID(0.1, 2.0, 0.016))
    assert loop.dt == rig.Ts
    assert (loop.ninputs, loop.noutputs) == (1, 2)
    # integral action on a free rigid body: y1 follows a constant reference exactly, and the
    # steady effort is zero (viscous friction only, at rest)
    dc = np.ravel(loop.dcgain())
    assert abs(dc[0] - 1.0) < 1e-9 and abs(dc[1]) < 1e-9


def test_bad_method_and_non_ideal_rig_are_named():
    rig = Rig(config=1, imperfections=Imperfections.ideal())
    with pytest.raises(ValueError, match="method='lsim'"):
        simulate_python_control(rig, PID(0.1, 0.0, 0.01), step(100, dwell_s=0.1), method="lsim")
    with pytest.raises(ValueError, match="servo_multiple=5"):
        closed_loop(Rig(config=1, servo_multiple=5, imperfections=Imperfections.ideal()),
                    PID(0.1, 0.0, 0.01))
