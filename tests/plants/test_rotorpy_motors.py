"""plant=rotorpy (plants/rotorpy_motors.py): RotorPy's Crazyflie advanced with the MPC's input.
Attitude conversions against our rotation, the allocation against RotorPy's, the compiled
steps against RotorPy's own state derivative, hover, and the motors' state across calls."""

from __future__ import annotations

import numpy as np
import pytest

from knode_bench.physics import layout
from knode_bench.physics.ops import MATH
from knode_bench.physics.params import VehicleParams
from knode_bench.physics.rotations import rotation_body_to_world
from knode_bench.plants.rotorpy_motors import (RotorPyMotorPlant, euler_from_quat,
                                               quat_from_euler)

pytestmark = pytest.mark.unit


def test_attitude_conversions_are_our_z_x_y_rotation(rng):
    from scipy.spatial.transform import Rotation

    for _ in range(20):
        phi, theta, psi = rng.uniform(-0.6, 0.6, 3)
        q = quat_from_euler(phi, theta, psi)
        ours = np.array(rotation_body_to_world(MATH, phi, theta, psi), float)
        np.testing.assert_allclose(Rotation.from_quat(q).as_matrix(), ours, atol=1e-12)
        np.testing.assert_allclose(euler_from_quat(q), [phi, theta, psi], atol=1e-12)


def test_motor_speeds_realise_the_input_through_rotorpys_allocation(rng):
    plant = RotorPyMotorPlant()
    v = plant.vehicle
    for _ in range(10):
        u = VehicleParams().hover_input + np.r_[0.02, 1e-4, -1e-4, 2e-5] * rng.normal(size=4)
        w = plant.motor_speeds(u)
        np.testing.assert_allclose(v.f_to_TM @ (v.k_eta * w**2), u, rtol=1e-10, atol=1e-14)


def _rk4_rotorpy(plant, s, cmd, n):
    """n RK4 steps of RotorPy's own _s_dot_fn with cmd held (the reference)."""
    f = lambda y: plant.vehicle._s_dot_fn(0.0, y, cmd)  # noqa: E731
    h = plant.sample_dt
    for _ in range(n):
        k1 = f(s)
        k2 = f(s + 0.5 * h * k1)
        k3 = f(s + 0.5 * h * k2)
        k4 = f(s + h * k3)
        s = s + h / 6.0 * (k1 + 2 * k2 + 2 * k3 + k4)
        s[6:10] = s[6:10] / np.linalg.norm(s[6:10])
    return s


@pytest.mark.parametrize("aero", [True, False])
def test_advance_is_rotorpys_dynamics_and_keeps_the_motors(aero, rng):
    plant = RotorPyMotorPlant(aero=aero)
    x0 = np.zeros(12)
    x0[layout.VEL] = [0.8, -0.3, 0.1]
    x0[layout.EULER] = [0.05, -0.08, 0.2]
    x0[layout.OMEGA] = [0.3, -0.2, 0.1]
    u1 = VehicleParams().hover_input + [0.03, 2e-5, -1e-5, 1e-6]
    u2 = VehicleParams().hover_input + [-0.02, -1e-5, 2e-5, 0.0]
    a = plant.advance(0.0, x0, u1, 0.05)
    b = plant.advance(0.05, a.x[-1], u2, 0.05)  # continues with the motors still lagging
    s = plant.full_state(x0, plant.motor_speeds(u1))
    s = _rk4_rotorpy(plant, s, plant.motor_speeds(u1), 25)
    np.testing.assert_allclose(a.x[-1], plant.to_state(s)[0], rtol=1e-9, atol=1e-11)
    s = _rk4_rotorpy(plant, s, plant.motor_speeds(u2), 25)
    np.testing.assert_allclose(b.x[-1], plant.to_state(s)[0], rtol=1e-9, atol=1e-11)
    assert len(b.t) == 25 and b.t[-1] == pytest.approx(0.1)
    # a start that is not where the last interval ended is a new flight: motors settled
    fresh = RotorPyMotorPlant(aero=aero).advance(0.05, a.x[-1], u2, 0.05)
    assert not np.allclose(fresh.x[-1], b.x[-1], atol=1e-9)
    np.testing.assert_array_equal(plant.advance(0.05, a.x[-1], u2, 0.05).x, fresh.x)


def test_hover_stays_and_xdot_is_rotorpys_with_settled_motors():
    plant = RotorPyMotorPlant(aero=True)
    x0 = np.zeros(12)
    x0[2] = 1.0
    seg = plant.advance(0.0, x0, VehicleParams().hover_input, 0.2)
    np.testing.assert_allclose(seg.x[-1], x0, atol=1e-12)
    x = np.zeros((2, 12))
    x[:, layout.VEL] = [[1.0, 0.0, 0.0], [0.0, -1.0, 0.2]]
    xd = plant.xdot(x, VehicleParams().hover_input)
    np.testing.assert_allclose(xd[:, layout.POS], x[:, layout.VEL])
    assert xd[0, 3] < 0 and xd[1, 4] > 0  # RotorPy's drag opposes the velocity
    assert plant.describe()["tau_m"] == pytest.approx(0.072)


def test_vehicle_rotorpy_crazyflie_has_rotorpys_allocation():
    """vehicle=rotorpy_crazyflie (which plant=rotorpy selects): its mixing is the inverse of
    RotorPy's TM_to_f (x layout, k_m), so the MPC's input bounds are RotorPy's motor limits."""
    from hydra.utils import instantiate

    from tests.conftest import compose_cfg

    cfg = compose_cfg("closed_loop", ["plant=rotorpy"])
    assert cfg.vehicle.rotor_layout == "x"
    vehicle, plant = instantiate(cfg.vehicle), RotorPyMotorPlant()
    np.testing.assert_allclose(np.linalg.inv(vehicle.mixing),
                               np.asarray(plant.vehicle.TM_to_f, float), rtol=2e-4)
    assert compose_cfg("closed_loop", ["plant=rotorpy", "vehicle=crazyflie"]).vehicle.rotor_layout == "plus"
    plus = VehicleParams()
    np.testing.assert_allclose(plus.mixing @ np.full(4, 0.25 * plus.hover_thrust),
                               plus.hover_input, atol=1e-15)
