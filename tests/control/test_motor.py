"""Motor-aware MPC (control.motor): the lagged OCP, its Riccati step, the delay buffer, flights."""

from __future__ import annotations

import numpy as np
import pytest

from knode_bench.control.motor import (FirstOrderMotor, RotorEstimate, delayed_reference,
                                       lagged_step_function)
from knode_bench.control.mpc import MPC
from knode_bench.control.solvers import RTISolver
from knode_bench.evaluation.closed_loop import fly
from knode_bench.models import NominalModel
from knode_bench.physics.motors import decay, hover_speed, lagged_speeds
from knode_bench.physics.params import DragParams, VehicleParams
from knode_bench.plants import SimulatedPlant
from knode_bench.trajectories import Circle, Lemniscate

pytestmark = pytest.mark.unit
V = VehicleParams(motor_tau=0.03)


def motor_mpc(riccati=True, motor=FirstOrderMotor(), vehicle=V):
    return MPC(NominalModel(vehicle), vehicle, RTISolver(riccati=riccati), motor=motor)


def test_motor_ocp_shapes_and_step():
    mpc = motor_mpc()
    ocp = mpc.ocp
    assert (ocp.nx, ocp.nf, ocp.motor_tau) == (16, 4, 0.03)
    assert np.all(np.isneginf(ocp.lbw[12:16]))  # x_0's rotor speeds: free (fixed by x(k))
    np.testing.assert_allclose(ocp.lbw[16:20], V.rotor_speed_min)
    np.testing.assert_allclose(ocp.ubw[16:20], V.rotor_speed_max)
    assert np.all(np.diag(ocp.hessians[0])[12:] == 0.0)  # rotor speeds are not weighted
    xa = np.zeros(16)
    xa[12:] = hover_speed(V)
    cmd = np.full(4, 1.1 * hover_speed(V))
    step = np.asarray(ocp.stage_step(xa, cmd)).ravel()
    pred = np.asarray(lagged_step_function(NominalModel(V), V, 0.03, 0.05)(xa, cmd, 0.05)).ravel()
    np.testing.assert_allclose(step, pred, rtol=1e-13, atol=1e-13)
    np.testing.assert_allclose(step[12:], lagged_speeds(xa[12:], cmd, decay(0.05, 0.03)))
    assert step[5] > 0  # more thrust: climbing


def test_motor_riccati_equals_general_qp():
    plant = SimulatedPlant(V, DragParams(), motor_tau=0.03)
    a = fly(plant, motor_mpc(True), Circle(4.0, 1.0), 0.3)
    b = fly(SimulatedPlant(V, DragParams(), motor_tau=0.03), motor_mpc(False), Circle(4.0, 1.0), 0.3)
    np.testing.assert_allclose(a.u, b.u, rtol=1e-7, atol=1e-12)
    assert a.success.all()


def test_none_is_the_twelve_state_mpc():
    model = NominalModel(V)
    a = MPC(model, V, RTISolver())
    b = MPC(model, V, RTISolver(), motor=None)
    assert (a.ocp.nx, b.ocp.nx) == (12, 12) and a.ocp is b.ocp and a.ocp.motor_tau is None


def test_rotor_estimate_buffers_commands_in_flight():
    est = RotorEstimate(V, 0.03, 0.01, lagged_step_function(NominalModel(V), V, 0.03, 0.05))
    w_h = hover_speed(V)
    c1 = np.full(4, 1.2 * w_h)
    est.commit(c1, 0.05)  # sent at 0, acts from 0.01
    np.testing.assert_allclose(est.omega, lagged_speeds(np.full(4, w_h), c1, decay(0.04, 0.03)))
    pieces = est.pieces(0.05, 0.06)  # over the next delay: still c1
    assert len(pieces) == 1 and np.allclose(pieces[0][0], c1) and pieces[0][1] == pytest.approx(0.01)
    c2 = np.full(4, 0.9 * w_h)
    w1 = est.omega.copy()
    est.commit(c2, 0.05)  # sent at 0.05: c1 acts 10 ms more, then c2
    np.testing.assert_allclose(est.omega, lagged_speeds(lagged_speeds(w1, c1, decay(0.01, 0.03)),
                                                        c2, decay(0.04, 0.03)), rtol=1e-13)
    # the OCP starts from the state at t + delay: the hover state propagated with c2... c1
    xa = est.initial_state(np.zeros(12), None)
    assert xa.shape == (16,) and xa[5] != 0.0
    ref = np.arange(21.0)[:, None] * np.ones((1, 12))
    np.testing.assert_allclose(delayed_reference(ref, 0.05, 0.01)[:, 0], np.arange(21.0) + 0.2)


def test_motor_aware_mpc_flies_lagged_motors_the_twelve_state_one_cannot():
    """tau = 72 ms (RotorPy's Crazyflie file) against the 50 ms MPC step: the 12-state MPC
    loses the vehicle, the motor-aware one tracks (no drag: the nominal model is exact)."""
    v = VehicleParams(motor_tau=0.072)
    ref = Lemniscate(4.0, 1.0)
    lag = fly(SimulatedPlant(v, None, motor_tau=0.072), motor_mpc(vehicle=v), ref, 6.0)
    held = fly(SimulatedPlant(v, None, motor_tau=0.072), MPC(NominalModel(v), v, RTISolver()), ref, 6.0)
    err = np.linalg.norm(lag.x_dense[:, :3] - lag.pos_ref_dense, axis=1)
    assert not lag.diverged and err.max() < 0.03 and lag.success.all()
    held_err = np.linalg.norm(held.x_dense[:, :3] - held.pos_ref_dense, axis=1)
    assert held.diverged or held_err.max() > 1.0


def test_delay_is_predicted_over():
    """30 ms between command and rotors: ignored, the motor-aware MPC loses the vehicle;
    predicted over (mpc.motor.delay), it tracks to millimetres."""
    ref = Lemniscate(4.0, 1.5)

    def flight(delay):
        plant = SimulatedPlant(V, None, motor_tau=0.03, motor_delay=0.03)
        return fly(plant, motor_mpc(motor=FirstOrderMotor(delay=delay)), ref, 6.0)
    aware, unaware = flight(0.03), flight(0.0)
    err = np.linalg.norm(aware.x_dense[:, :3] - aware.pos_ref_dense, axis=1)
    assert not aware.diverged and err.max() < 0.02
    bad = np.linalg.norm(unaware.x_dense[:, :3] - unaware.pos_ref_dense, axis=1)
    assert unaware.diverged or bad.max() > 10 * err.max()


def test_motor_plant_delay_and_settled_limit():
    plant = SimulatedPlant(V, None, motor_tau=0.03, motor_delay=0.01)
    x = np.zeros(12)
    seg = plant.advance(0.0, x, V.hover_input, 0.05)
    np.testing.assert_allclose(seg.rotors, hover_speed(V), rtol=1e-9)  # settled at the first
    up = V.hover_input * 1.2
    seg2 = plant.advance(0.05, seg.x[-1], up, 0.05)
    np.testing.assert_allclose(seg2.rotors[:5], hover_speed(V), rtol=1e-7)  # 10 ms: old command
    assert seg2.rotors[5, 0] > hover_speed(V) * 1.001
    # a 0.1 ms lag is no lag: the plant without motors
    fast = SimulatedPlant(V, DragParams(), motor_tau=1e-4).advance(0.0, x, up, 0.05)
    none = SimulatedPlant(V, DragParams()).advance(0.0, x, up, 0.05)
    np.testing.assert_allclose(fast.x, none.x, atol=2e-5)
    with pytest.raises(ValueError, match="motor_delay"):
        SimulatedPlant(V, None, motor_tau=0.03, motor_delay=0.003)


@pytest.mark.parametrize("tau", [0.01, 0.03, 0.072])
def test_lagged_chain_rule_equals_ad(tau):
    """The Riccati step's Jacobians of the lagged step (control.lagged_linearisation, tau an
    input) are automatic differentiation of the OCP's stage step, for every sub-step count."""
    import casadi as ca

    from knode_bench.control.lagged_linearisation import lagged_linearisation
    from knode_bench.control.motor import motor_stage
    from knode_bench.integrators import lag_substeps

    model = NominalModel(V)
    step, _ = motor_stage(model, V, 0.05, tau)
    fn = lagged_linearisation(model.casadi_split()[0], V, 0.05, lag_substeps(0.05, tau))
    xa = np.zeros(16)
    xa[3:12] = [0.3, -0.2, 0.1, 0.1, -0.05, 0.3, 0.5, -0.4, 0.2]
    xa[12:] = hover_speed(V) * np.array([0.9, 1.05, 1.0, 0.97])
    cmd = hover_speed(V) * np.array([1.1, 0.95, 1.02, 1.0])
    xs, fs = ca.SX.sym("xa", 16), ca.SX.sym("F", 4)
    out = step(xs, fs)
    ad = ca.Function("ad", [xs, fs], [out, ca.jacobian(out, xs), ca.jacobian(out, fs)])
    for mine, ref in zip(fn(xa, cmd, tau), ad(xa, cmd)):
        np.testing.assert_allclose(np.asarray(mine), np.asarray(ref), rtol=1e-12, atol=1e-12)


def test_one_riccati_library_for_every_tau_of_a_substep_count():
    """tau is an input of the compiled step: 0.06 s and 0.1 s (one sub-step each) share it."""
    from knode_bench.control.riccati import riccati_key

    keys = [riccati_key(motor_mpc(vehicle=VehicleParams(motor_tau=t)).ocp, True, False)
            for t in (0.06, 0.1, 0.03)]
    assert keys[0] == keys[1] != keys[2]


def test_training_data_records_the_rotor_speeds():
    """A plant with motors: the dataset rows carry omega1..omega4 (flight-log v2 names), and
    data.inputs=rotors makes the input columns the wrench of those speeds; without motors
    neither (the paper's data are unchanged)."""
    from knode_bench.physics.motors import rotor_wrench
    from knode_bench.training.data import flight_frame, record_flight

    plant = SimulatedPlant(V, DragParams(), motor_tau=0.03)
    t, x, u, rotors = record_flight(plant, motor_mpc(), Circle(4.0, 1.0), 0.2)
    frame = flight_frame("f", "train", 4.0, 1.0, t, x, u, plant, rotors)
    assert rotors.shape == (len(t), 4) and list(frame.columns[-16:-12]) == [
        "omega1", "omega2", "omega3", "omega4"]
    _, _, u_rot, _ = record_flight(SimulatedPlant(V, DragParams(), motor_tau=0.03), motor_mpc(),
                                   Circle(4.0, 1.0), 0.2, inputs="rotors")
    wrench = np.asarray(rotor_wrench(rotors, V))
    np.testing.assert_allclose(u_rot[:-1], 0.5 * (wrench[:-1] + wrench[1:]), rtol=1e-9)
    _, _, _, none = record_flight(SimulatedPlant(V, DragParams()),
                                  MPC(NominalModel(V), V, RTISolver()), Circle(4.0, 1.0), 0.2)
    assert none is None
    with pytest.raises(ValueError, match="data.inputs=rotors is invalid"):
        record_flight(SimulatedPlant(V, DragParams()), MPC(NominalModel(V), V, RTISolver()),
                      Circle(4.0, 1.0), 0.2, inputs="rotors")
