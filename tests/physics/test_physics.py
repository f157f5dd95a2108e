"""Physics written once: backends agree, golden values, rotation conventions."""

from __future__ import annotations

import casadi as ca
import numpy as np
import pytest
import torch

from knode_bench.physics import layout
from knode_bench.physics.dynamics import drag_acceleration, nominal_xdot, plant_xdot
from knode_bench.physics.ops import MATH, NUMPY
from knode_bench.physics.params import DragParams, RotationalMismatch, VehicleParams
from knode_bench.physics.rotations import euler_rate_map, euler_rates, rotation_body_to_world

pytestmark = pytest.mark.unit


def random_states(rng, n):
    x = np.zeros((n, layout.NX))
    x[:, layout.POS] = rng.uniform(-5, 5, (n, 3))
    x[:, layout.VEL] = rng.uniform(-3, 3, (n, 3))
    x[:, layout.EULER] = rng.uniform(-0.8, 0.8, (n, 3)) * np.array([1, 1, 4])
    x[:, layout.OMEGA] = rng.uniform(-5, 5, (n, 3))
    u = np.column_stack([rng.uniform(0, 0.6, n), rng.uniform(-1e-3, 1e-3, (n, 3))])
    return x, u


@pytest.mark.parametrize("drag_cfg", [DragParams(), DragParams(rotor_form="constant", rotor_cd=-0.1),
                                      DragParams(wind=(1.0, -0.5, 0.2)), None])
def test_backends_agree(rng, vehicle, drag_cfg):
    x, u = random_states(rng, 1000)
    ref = plant_xdot(x, u, vehicle, drag_cfg)
    got_torch = plant_xdot(torch.tensor(x), torch.tensor(u), vehicle, drag_cfg).numpy()
    xs, us = ca.SX.sym("x", 12), ca.SX.sym("u", 4)
    f_sx = ca.Function("f", [xs, us], [plant_xdot(xs, us, vehicle, drag_cfg)])
    xm, um = ca.MX.sym("x", 12), ca.MX.sym("u", 4)
    f_mx = ca.Function("f", [xm, um], [plant_xdot(xm, um, vehicle, drag_cfg)])
    got_sx = np.array(f_sx.map(len(x))(x.T, u.T)).T
    got_mx = np.array(f_mx.map(len(x))(x.T, u.T)).T
    got_math = np.array([plant_xdot(xi, ui, vehicle, drag_cfg, MATH) for xi, ui in zip(x[:50], u[:50])])
    scale = np.maximum(1.0, np.abs(ref))
    for got in (got_torch, got_sx, got_mx):
        assert np.max(np.abs(got - ref) / scale) < 1e-9
    assert np.max(np.abs(got_math - ref[:50]) / scale[:50]) < 1e-9


def test_torch_gradients_flow(vehicle, drag):
    x = torch.zeros(3, 12, dtype=torch.float64, requires_grad=True)
    u = torch.full((3, 4), 0.1, dtype=torch.float64)
    plant_xdot(x, u, vehicle, drag).sum().backward()
    assert torch.isfinite(x.grad).all()


def test_hover_is_equilibrium(vehicle):
    x = np.zeros(12)
    x[layout.POS] = [1.0, -2.0, 3.0]
    np.testing.assert_allclose(nominal_xdot(x, vehicle.hover_input, vehicle), 0.0, atol=1e-15)


@pytest.mark.golden
def test_golden_roll_tilts_thrust(vehicle):
    x = np.zeros(12)
    x[6] = 0.1  # roll
    xd = nominal_xdot(x, vehicle.hover_input, vehicle)
    g = vehicle.gravity
    np.testing.assert_allclose(xd[layout.VEL], [0.0, -g * np.sin(0.1), g * np.cos(0.1) - g], atol=1e-14)


@pytest.mark.golden
def test_golden_moments_and_gyroscopic(vehicle):
    x = np.zeros(12)
    u = np.array([vehicle.hover_thrust, 1e-6, -2e-6, 3e-7])
    xd = nominal_xdot(x, u, vehicle)
    np.testing.assert_allclose(xd[layout.OMEGA], [1e-6 / 1.43e-5, -2e-6 / 1.43e-5, 3e-7 / 2.89e-5])
    x[layout.OMEGA] = [1.0, 0.0, 3.0]
    xd = nominal_xdot(x, vehicle.hover_input, vehicle)
    # w x Jw = (0, 3 (Jxx - Jzz), 0) -> qdot = 3 (Jzz - Jxx) / Jyy
    np.testing.assert_allclose(xd[layout.OMEGA], [0.0, 3 * (2.89e-5 - 1.43e-5) / 1.43e-5, 0.0],
                               atol=1e-12)
    np.testing.assert_allclose(xd[layout.EULER], [1.0, 0.0, 3.0], atol=1e-15)  # level: rates = w


@pytest.mark.golden
def test_golden_drag(vehicle):
    d = DragParams(fuselage_cd=0.0105, rotor_k=0.0075)
    x = np.zeros(12)
    x[layout.VEL] = [1.0, 0.0, 0.0]
    np.testing.assert_allclose(drag_acceleration(x, vehicle, d), [-0.6, 0.0, 0.0], atol=1e-14)
    x[8] = np.pi / 2  # yaw does not change isotropic x/y drag
    np.testing.assert_allclose(drag_acceleration(x, vehicle, d), [-0.6, 0.0, 0.0], atol=1e-14)
    x[layout.VEL] = [0.0, 0.0, -2.0]  # vertical: fuselage only, quadratic
    np.testing.assert_allclose(drag_acceleration(x, vehicle, d), [0.0, 0.0, 0.0105 * 4 / 0.03],
                               atol=1e-14)
    const = DragParams(fuselage_cd=0.0, rotor_form="constant", rotor_cd=-0.1)
    x = np.zeros(12)
    np.testing.assert_allclose(drag_acceleration(x, vehicle, const), [-0.1, -0.1, 0.0], atol=1e-15)


def _rot(e):
    return np.array(rotation_body_to_world(NUMPY, *e), dtype=float)


def test_rotation_is_zxy_and_orthonormal(rng):
    for e in rng.uniform(-1.2, 1.2, (20, 3)):
        R = _rot(e)
        np.testing.assert_allclose(R @ R.T, np.eye(3), atol=1e-14)
        phi, theta, psi = e
        Rz = np.array([[np.cos(psi), -np.sin(psi), 0], [np.sin(psi), np.cos(psi), 0], [0, 0, 1]])
        Rx = np.array([[1, 0, 0], [0, np.cos(phi), -np.sin(phi)], [0, np.sin(phi), np.cos(phi)]])
        Ry = np.array([[np.cos(theta), 0, np.sin(theta)], [0, 1, 0], [-np.sin(theta), 0, np.cos(theta)]])
        np.testing.assert_allclose(R, Rz @ Rx @ Ry, atol=1e-14)


def test_rdot_equals_r_skew_omega(rng):
    """With Euler rates from Eq. 4, dR/dt = R [w]x (central differences)."""
    h = 1e-6
    for _ in range(20):
        e = rng.uniform(-1.0, 1.0, 3)
        w = rng.uniform(-3.0, 3.0, 3)
        ed = np.array(euler_rates(NUMPY, e[0], e[1], list(w)))
        rdot = (_rot(e + h * ed) - _rot(e - h * ed)) / (2 * h)
        skew = np.array([[0, -w[2], w[1]], [w[2], 0, -w[0]], [-w[1], w[0], 0]])
        np.testing.assert_allclose(rdot, _rot(e) @ skew, atol=1e-7)
        W = np.array(euler_rate_map(NUMPY, e[0], e[1]), dtype=float)
        np.testing.assert_allclose(W @ ed, w, atol=1e-12)  # Eq. 4 as printed


def test_mixing_and_limits(vehicle):
    A = vehicle.mixing
    F = np.array([0.1, 0.0, 0.0, 0.0])
    np.testing.assert_allclose(A @ F, [0.1, 0.0, -0.046 * 0.1, vehicle.gamma * 0.1])
    assert vehicle.motor_force_max == pytest.approx(2.3e-8 * 2500**2)
    assert vehicle.gamma == pytest.approx(7.8e-11 / 2.3e-8)


def test_bad_parameters_name_the_key():
    with pytest.raises(ValueError, match="vehicle.mass"):
        VehicleParams(mass=-1.0)
    with pytest.raises(ValueError, match="drag.rotor_form"):
        DragParams(rotor_form="cubic")


MISMATCH = RotationalMismatch(inertia_scale=1.5, com_x=0.004, com_y=-0.002,
                              motor_gains=(1.05, 0.97, 1.0, 0.95))


def test_rotational_mismatch_backends_agree(rng, vehicle, drag):
    """The rotational mismatch (#16) is the same physics in numpy, torch, CasADi and math."""
    x, u = random_states(rng, 500)
    ref = plant_xdot(x, u, vehicle, drag, mismatch=MISMATCH)
    got_torch = plant_xdot(torch.tensor(x), torch.tensor(u), vehicle, drag,
                           mismatch=MISMATCH).numpy()
    xs, us = ca.SX.sym("x", 12), ca.SX.sym("u", 4)
    f_sx = ca.Function("f", [xs, us], [plant_xdot(xs, us, vehicle, drag, mismatch=MISMATCH)])
    got_sx = np.array(f_sx.map(len(x))(x.T, u.T)).T
    got_math = np.array([plant_xdot(xi, ui, vehicle, drag, MATH, mismatch=MISMATCH)
                         for xi, ui in zip(x[:50], u[:50])])
    scale = np.maximum(1.0, np.abs(ref))
    for got in (got_torch, got_sx):
        assert np.max(np.abs(got - ref) / scale) < 1e-9
    assert np.max(np.abs(got_math - ref[:50]) / scale[:50]) < 1e-9
    assert not np.allclose(ref, plant_xdot(x, u, vehicle, drag))
    np.testing.assert_array_equal(plant_xdot(x, u, vehicle, drag, mismatch=RotationalMismatch()),
                                  plant_xdot(x, u, vehicle, drag))


def test_rotational_mismatch_moments(vehicle):
    """A centre of mass off the rotors' centre: hover thrust has a moment about it (roll
    -y_c T, pitch +x_c T); motor gains scale each motor's force."""
    u = vehicle.hover_input
    com = RotationalMismatch(com_x=0.004, com_y=0.002).input_map(vehicle) @ u
    np.testing.assert_allclose(com, [u[0], -0.002 * u[0], 0.004 * u[0], 0.0], atol=1e-15)
    gains = RotationalMismatch(motor_gains=(1.1, 1.0, 1.0, 1.0))
    forces = np.linalg.solve(vehicle.mixing, gains.input_map(vehicle) @ u)
    np.testing.assert_allclose(forces, u[0] / 4 * np.array([1.1, 1, 1, 1]), rtol=1e-12)
    assert RotationalMismatch(inertia_scale=2.0).true_vehicle(vehicle).Jzz == 2 * vehicle.Jzz
