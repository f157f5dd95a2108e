"""The quaternion rigid body and the rotor mixer: backends agree, golden values, and the
attitude integrates exactly where Z-X-Y Euler rates blow up (roll 1.4 rad)."""

from __future__ import annotations

import casadi as ca
import numpy as np
import pytest
import torch

from knode_bench.integrators import rk4_step
from knode_bench.physics.dynamics import nominal_xdot
from knode_bench.physics.params import VehicleParams
from knode_bench.physics.quaternion import normalised, quat_to_rotation, quat_xdot, rotor_wrench
from knode_bench.physics.rotations import rotation_body_to_world
from knode_bench.physics.ops import NUMPY

pytestmark = pytest.mark.unit

LEVER = 0.0353  # m, the benchmark's lever per axis
KT, KC = 3.72e-8, 7.74e-12  # N/(rad/s)^2, N*m/(rad/s)^2


def brushless() -> VehicleParams:
    return VehicleParams(mass=0.045, Jxx=2.3951e-5, Jyy=2.3951e-5, Jzz=3.2347e-6,
                         arm_length=LEVER * np.sqrt(2), k_thrust=KT, k_drag=KC,
                         rotor_speed_max=2436.0, rotor_layout="x_crazyflie")


def random_state(rng, n=5) -> np.ndarray:
    x = rng.normal(size=(n, 13))
    x[:, 6:10] /= np.linalg.norm(x[:, 6:10], axis=1, keepdims=True)
    return x


@pytest.mark.golden
def test_mixer_is_the_benchmarks_formulas():
    w = np.array([[1500.0, 1600.0, 1700.0, 1800.0], [2000.0, 1000.0, 1200.0, 2400.0]])
    s = w ** 2
    ref = np.stack([KT * s.sum(1),
                    KT * LEVER * ((s[:, 2] + s[:, 3]) - (s[:, 0] + s[:, 1])),
                    KT * LEVER * ((s[:, 1] + s[:, 2]) - (s[:, 0] + s[:, 3])),
                    KC * ((s[:, 0] + s[:, 2]) - (s[:, 1] + s[:, 3]))], axis=1)
    assert np.allclose(rotor_wrench(w, brushless()), ref, rtol=1e-12, atol=0)


def test_backends_agree(rng):
    v = brushless()
    x, w = random_state(rng), rng.uniform(1000, 2400, size=(5, 4))
    u = rotor_wrench(w, v)
    want = quat_xdot(x, u, v)
    got_torch = quat_xdot(torch.tensor(x), rotor_wrench(torch.tensor(w), v), v).numpy()
    xs, ws = ca.SX.sym("x", 13), ca.SX.sym("w", 4)
    f = ca.Function("f", [xs, ws], [quat_xdot(xs, rotor_wrench(ws, v), v)])
    got_ca = np.array([np.asarray(f(x[i], w[i])).ravel() for i in range(5)])
    assert np.allclose(got_torch, want, rtol=1e-12, atol=1e-12)
    assert np.allclose(got_ca, want, rtol=1e-12, atol=1e-12)
    held = quat_xdot(x, u, v, hold_rates=True)
    assert np.all(held[:, 10:] == 0) and np.allclose(held[:, :10], want[:, :10])


def test_agrees_with_the_euler_physics_away_from_the_singularity(rng):
    """The same rigid body as physics.dynamics (Z-X-Y Euler): the rotation of the Euler
    angles as a quaternion gives the same velocity and body-rate derivatives."""
    from scipy.spatial.transform import Rotation

    v = VehicleParams()
    for _ in range(5):
        phi, theta, psi = rng.uniform(-0.6, 0.6, 3)
        R = np.array(rotation_body_to_world(NUMPY, phi, theta, psi), float)
        q = Rotation.from_matrix(R).as_quat()  # scalar last
        assert np.allclose(np.array(quat_to_rotation(*q), float), R, atol=1e-12)
        vel, omega, u = rng.normal(size=3), rng.normal(size=3), rng.uniform(0.1, 0.4, 4) * [1, 1e-3, 1e-3, 1e-3]
        xe = np.concatenate([[0, 0, 0], vel, [phi, theta, psi], omega])
        xq = np.concatenate([[0, 0, 0], vel, q, omega])
        de, dq = nominal_xdot(xe, u, v), quat_xdot(xq, u, v)
        assert np.allclose(dq[3:6], de[3:6], atol=1e-12)
        assert np.allclose(dq[10:], de[9:], atol=1e-9)


@pytest.mark.golden
def test_attitude_integrates_exactly_at_roll_one_point_four():
    """A constant roll rate from level to 1.4 rad (where Z-X-Y Euler rates grow ~6x):
    RK4 on the quaternion lands on the exact rotation."""
    v = brushless()
    rate, t_end, dt = 1.4, 1.0, 0.01  # rad/s, s, s
    x = np.zeros(13)
    x[9], x[10] = 1.0, rate
    u = np.array([0.0, 0.0, 0.0, 0.0])
    f = lambda s, a: quat_xdot(s, a, v, hold_rates=True)  # noqa: E731
    for _ in range(int(round(t_end / dt))):
        x = normalised(rk4_step(f, x, u, dt))
    half = rate * t_end / 2
    assert np.allclose(x[6:10], [np.sin(half), 0, 0, np.cos(half)], atol=1e-12)
