"""The calibrated lab (plants/lab.py): what each mismatch source does, that a lab adding
nothing leaves RotorPy's numbers alone, run-to-run variation from the seed, the radio link,
and the calibration target on a short flight."""

from __future__ import annotations

import numpy as np
import pytest

from knode_bench.evaluation.cascade import Packet, link_setpoints
from knode_bench.plants import rotorpy_compiled as rc
from knode_bench.plants.lab import Lab
from knode_bench.plants.rotorpy import RotorPyPlant

pytestmark = pytest.mark.unit

CRAZYFLIE_LAB = dict(motor_spread=0.02, vehicle_seed=7, trim_deg=(1.0, -1.0),
                     room_wind=(0.1, 0.0, 0.0), battery_thrust=(0.92, 0.98),
                     battery_sag_per_s=0.001, gust_amplitude=(0.0, 0.2), motor_noise_std=2.0,
                     radio_delay_s=0.01, radio_jitter_s=0.008, onboard_estimate=True,
                     name="crazyflie")


def hold(plant: RotorPyPlant, seconds: float, target=(0.0, 0.0, 1.0)) -> np.ndarray:
    """Hold a fixed set-point (the estimate = truth) for ``seconds``; the final position."""
    k = int(round(seconds / plant.sample_dt))
    sps = np.zeros((k, 16))
    sps[:, 0:3] = target
    for j in range(k):
        sps[j, 10:16] = plant._s[0:6]
        plant.step_periods(sps[j:j + 1])
    return plant.position


def test_a_lab_that_adds_nothing_is_rotorpy_as_it_is():
    plain, idle = RotorPyPlant(), RotorPyPlant(lab=Lab(name="renamed"))
    assert idle.lab is None and not idle.onboard_estimate and idle.radio_delay() == 0.0
    assert Lab().adds_nothing and Lab(vehicle_seed=3, gust_period_s=2.0).adds_nothing
    assert not Lab(trim_deg=(1.0, 0.0)).adds_nothing
    assert not Lab(battery_thrust=(0.9, 1.0)).adds_nothing


def test_lab_step_with_null_effects_equals_the_plain_step(rng):
    """The lab's compiled period with unit factors, no trim, no wind or noise, full thrust
    and the true state as estimate is RotorPy's plain period."""
    plant = RotorPyPlant()
    plain = rc.inner_function(plant.vehicle, plant.controller, plant.sample_dt)
    lab = rc.lab_function(plant.vehicle, plant.controller, plant.sample_dt, np.ones(4),
                          np.eye(3), onboard_estimate=True)
    for _ in range(10):
        s = np.concatenate([rng.normal(size=3), 0.5 * rng.normal(size=3), [0, 0, 0.1, 1],
                            0.5 * rng.normal(size=3), np.zeros(3), rng.uniform(1500, 2300, 4)])
        s[6:10] /= np.linalg.norm(s[6:10])
        sp = np.concatenate([s[0:3] + 0.05, rng.normal(size=6), [0.1]])
        row = np.concatenate([sp, s[0:6], np.zeros(3), np.zeros(4), [1.0]])
        np.testing.assert_allclose(np.array(lab(s, row)).ravel(), np.array(plain(s, sp)).ravel(),
                                   rtol=1e-12, atol=1e-12)


def test_trim_bias_offsets_a_hover_by_g_tan_trim_over_kp():
    """The controller levels its (tilted) estimate, so the vehicle accelerates sideways until
    the position gain cancels it: offset g tan(trim) / kp (m) at steady state."""
    plant = RotorPyPlant(lab=Lab(trim_deg=(1.0, 0.0), name="trim"))
    plant.reset(np.array([0.0, 0.0, 1.0]))
    pos = hold(plant, 6.0)
    expected = plant.gravity * np.tan(np.radians(1.0)) / plant.kp_pos[1]  # m
    assert abs(pos[0]) < 0.1 * expected
    assert pos[1] == pytest.approx(expected, rel=0.1)


def test_position_integrator_removes_the_trim_offset_of_a_hover():
    """The firmware's position integrator (Lab.integrator_gain) acts on the set-point's
    acceleration: the trim bias's steady offset (previous test) shrinks towards zero, and
    each period's integral is the clipped running sum of set-point minus estimate."""
    trim = dict(trim_deg=(1.0, 0.0), onboard_estimate=True, name="trim")
    plain = RotorPyPlant(lab=Lab(**trim))
    held = RotorPyPlant(lab=Lab(**trim, integrator_gain=(0.05, 0.05, 0.05),
                                integrator_limit=(2.0, 2.0, 0.4)))
    offsets = {}
    for name, plant in (("plain", plain), ("integrator", held)):
        plant.reset(np.array([0.0, 0.0, 1.0]))
        offsets[name] = abs(hold(plant, 12.0)[1])
    assert offsets["integrator"] < 0.25 * offsets["plain"]
    held.reset(np.array([0.0, 0.0, 1.0]))
    errors = np.tile([1.0, -1.0, 1.0], (3, 1))  # m, three periods
    dt, gain = held.sample_dt, 0.05 / held.controller.mass  # N/(m s) over kg: 1/s^3
    acc = held._integrate(errors)
    np.testing.assert_allclose(acc[:, 0], gain * dt * np.arange(1, 4), rtol=1e-12)
    np.testing.assert_allclose(acc[:, 1], -acc[:, 0], rtol=1e-12)
    held._integral = np.array([1.999, 0.0, 0.3995])
    np.testing.assert_allclose(held._integrate(errors[:1])[0, [0, 2]], [gain * 2.0, gain * 0.4])
    with pytest.raises(ValueError, match=r"integrator_gain=\[1.0, 0.0, 0.0\] is invalid; "
                                         r"allowed: \[0, 0, 0\] unless onboard_estimate=true"):
        Lab(integrator_gain=(1.0, 0.0, 0.0), onboard_estimate=False)
    assert not Lab(integrator_gain=(1.0, 0.0, 0.0), onboard_estimate=True).adds_nothing


def test_thrust_deficit_sags_a_hover():
    """Thrust 5 % low: the position loop alone (kp_z, no integrator) holds it ~g 0.05 / kp_z
    low (m), the marker mass aside (the plant's mass is the controller's here)."""
    plant = RotorPyPlant(param_overrides={}, lab=Lab(battery_thrust=(0.95, 0.95), name="weak"))
    plant.reset(np.array([0.0, 0.0, 1.0]), np.random.default_rng(0))
    pos = hold(plant, 4.0)
    expected = plant.gravity * (1 / 0.95 - 1) / plant.kp_pos[2]
    assert 1.0 - pos[2] == pytest.approx(expected, rel=0.15)


def test_run_conditions_vary_with_the_seed_and_repeat_with_it():
    lab = Lab(**CRAZYFLIE_LAB)
    a, b, a2 = (lab.conditions(np.random.default_rng(s)) for s in (0, 1, 0))
    assert a.thrust0 != b.thrust0 and a.gust_phase != b.gust_phase
    assert a.thrust0 == a2.thrust0 and a.gust_amplitude == a2.gust_amplitude
    assert 0.92 <= a.thrust0 <= 0.98 and 0.0 <= a.gust_amplitude <= 0.2
    t = np.linspace(0, 10, 11)
    assert not np.allclose(a.wind(t), b.wind(t))
    np.testing.assert_array_equal(a.motor_noise(5), a2.motor_noise(5))
    mean = lab.conditions(None)
    assert mean.thrust0 == pytest.approx(0.95) and mean.gust_amplitude == 0.0
    assert not mean.motor_noise(3).any() and mean.radio_delay() == pytest.approx(0.014)
    np.testing.assert_array_equal(lab.motor_factors(), Lab(**CRAZYFLIE_LAB).motor_factors())


def test_radio_link_follows_the_last_arrived_packet_along_its_plan():
    plan_a = np.tile([0.0, 0, 1, 0, 0, 0], (5, 1))
    plan_b = plan_a + np.array([[0.1 * i, 0, 0, 1.0, 0, 0] for i in range(5)])
    a = Packet(0.0, 0.0, plan_a, np.zeros(3), np.zeros(3), np.zeros(3), 0.0)
    b = Packet(0.01, 0.025, plan_b, np.ones(3), np.array([1.0, 0, 0]),
               np.array([2.0, 0, 0]), 0.0)
    sp = link_setpoints([a, b], np.array([0.02, 0.03]), 0.01, onboard_estimate=True)
    np.testing.assert_array_equal(sp[0, 0:3], [0, 0, 1])  # b not there yet: a's plan
    np.testing.assert_allclose(sp[1, 0:3], [0.2, 0, 1])  # b, 2 periods into its plan
    np.testing.assert_allclose(sp[1, 6:9], 1.0)
    np.testing.assert_allclose(sp[1, 10:13], [1.06, 0, 0])  # pose + vel * (t - t_capture)


@pytest.mark.integration
def test_calibration_nominal_tracks_the_training_circle_within_1_to_3_cm():
    """The calibration target (#15) on a short flight: nominal MPC on the calibrated lab,
    time-aligned planar RMS error after the take-off ramp in [1, 3] cm; the ideal lab (RotorPy
    as it is) tracks within millimetres."""
    from hydra.utils import instantiate

    from knode_bench.evaluation.cascade import fly_cascade
    from knode_bench.experiments.common import build
    from tests.conftest import compose_cfg

    errors = {}
    for lab in ("crazyflie", "ideal"):
        cfg = compose_cfg("cascade", [f"plant/lab={lab}", "mpc.solver.jit=false"])
        plant, vehicle = build(cfg, "plant"), build(cfg, "vehicle")
        mpc = build(cfg, "mpc")(model=build(cfg, "model"), vehicle=vehicle)
        flight = fly_cascade(plant, build(cfg, "mocap"), mpc, instantiate(cfg.traj), 8.0,
                             np.random.default_rng(0))
        after = flight.t_dense > 4.0
        err = flight.pos_dense[after, :2] - flight.pos_ref_dense[after, :2]
        errors[lab] = float(np.sqrt(np.mean(np.sum(err**2, axis=1))))
    assert 0.01 <= errors["crazyflie"] <= 0.03
    assert errors["ideal"] < 0.005


def test_command_gain_is_one_for_the_double_integrator_and_sees_a_residual_on_the_command(rng):
    from knode_bench.experiments.train import command_gain
    from knode_bench.models.physical import TranslationalModel

    class HalfCommand(TranslationalModel):
        """A residual of -0.6 a_x: the model believes x commands act at 0.4."""

        def xdot(self, x, u, ops=None):
            out = super().xdot(x, u, ops)
            out[:, 3] -= 0.6 * u[:, 0]
            return out

    x, u = rng.normal(size=(50, 6)), rng.normal(size=(50, 3))
    assert command_gain(TranslationalModel(), x, u) == pytest.approx(
        {"command_gain_x": 1.0, "command_gain_y": 1.0, "command_gain_z": 1.0})
    assert command_gain(HalfCommand(), x, u)["command_gain_x"] == pytest.approx(0.4)


def test_coverage_scales_floor_a_column_the_data_barely_vary():
    import pandas as pd

    from knode_bench.experiments.cascade import SCALE_FLOOR, _scales

    train = pd.DataFrame({"x": [0.0, 1.0, 0.0, 1.0], "z": [1.0, 1.001, 1.0, 1.001],
                          "vx": [0.0, 0.5, -0.5, 0.0]})
    scale = _scales(train)
    assert scale[0] == pytest.approx(train.x.std())
    assert scale[1] == pytest.approx(SCALE_FLOOR * train.x.std())  # z: a position, floored
    assert scale[2] == pytest.approx(train.vx.std())  # velocities: their own kind
