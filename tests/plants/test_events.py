"""In-flight events (plants/events.py): what each changes, and the plant that switches."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from knode_bench.physics import layout
from knode_bench.physics.dynamics import drag_acceleration
from knode_bench.physics.params import DragParams, RotationalMismatch, VehicleParams
from knode_bench.plants.events import EventPlant, MotorLoss, Payload, Wind
from knode_bench.plants.sim import SimulatedPlant

pytestmark = pytest.mark.unit


def hover(vehicle: VehicleParams) -> tuple[np.ndarray, np.ndarray]:
    x = np.zeros(layout.NX)
    x[layout.VEL] = [0.5, 0.0, 0.0]
    return x, vehicle.hover_input


def test_payload_adds_mass_only(vehicle, drag):
    v, d, mis = Payload(time=1.0, mass=0.006).after(vehicle, drag, None)
    assert v.mass == pytest.approx(vehicle.mass + 0.006) and v.Jxx == vehicle.Jxx
    assert d is drag and mis is None


def test_motor_loss_scales_one_motor(vehicle, drag):
    _, _, mis = MotorLoss(time=1.0, motor=2, efficiency=0.9).after(vehicle, drag, None)
    forces = np.array([0.07, 0.08, 0.075, 0.072])  # N
    u = vehicle.mixing @ forces
    out = np.linalg.solve(vehicle.mixing, mis.input_map(vehicle) @ u)
    np.testing.assert_allclose(out, forces * [1, 1, 0.9, 1], rtol=1e-12)
    _, _, same = MotorLoss(time=1.0, efficiency=1.0).after(vehicle, drag, None)
    assert same.identity
    # on a plant that already has a weak motor, the gains multiply
    worn = RotationalMismatch(motor_gains=(1.0, 1.0, 0.5, 1.0))
    _, _, both = MotorLoss(time=1.0, motor=2, efficiency=0.9).after(vehicle, drag, worn)
    assert both.motor_gains == (1.0, 1.0, 0.45, 1.0)


def test_wind_drag_acts_on_the_air_speed(vehicle, drag):
    _, windy, _ = Wind(time=1.0, velocity=[0.5, 0.0, 0.0]).after(vehicle, drag, None)
    assert windy.wind == (0.5, 0.0, 0.0) and windy.fuselage_cd == drag.fuselage_cd
    x, _ = hover(vehicle)  # flying with the air at 0.5 m/s: no drag
    np.testing.assert_allclose(drag_acceleration(x, vehicle, windy), 0.0, atol=1e-15)
    assert abs(drag_acceleration(x, vehicle, drag)[0]) > 0.05
    still = dataclasses.replace(drag, wind=(0.0, 0.0, 0.0))
    assert not still.has_wind and still == drag


@pytest.mark.parametrize("event", [Payload(time=0.1), MotorLoss(time=0.1, efficiency=0.8),
                                   Wind(time=0.1, velocity=[1.0, 0.0, 0.0])])
def test_event_plant_switches_at_the_event(vehicle, drag, event):
    base = SimulatedPlant(vehicle, drag)
    plant = EventPlant(base, event)
    x, u = hover(vehicle)
    before = plant.advance(0.05, x, u, 0.05)
    np.testing.assert_array_equal(before.x, base.advance(0.05, x, u, 0.05).x)
    after = plant.advance(0.1, x, u, 0.05)
    v, d, mis = event.after(vehicle, drag, None)
    ref = SimulatedPlant(v, d, mismatch=mis).advance(0.1, x, u, 0.05)
    np.testing.assert_array_equal(after.x, ref.x)
    assert not np.allclose(after.x, base.advance(0.1, x, u, 0.05).x)
    with pytest.raises(ValueError, match="event.time=0.1 is invalid"):
        plant.advance(0.08, x, u, 0.05)  # a segment across the event
    assert plant.describe()["event"] == event.name


def test_bad_event_values_are_refused():
    with pytest.raises(ValueError, match="event.mass=-1 is invalid"):
        Payload(mass=-1)
    with pytest.raises(ValueError, match="event.efficiency=1.5 is invalid"):
        MotorLoss(efficiency=1.5)
    with pytest.raises(ValueError, match="event.velocity"):
        Wind(velocity=[1.0, 2.0])


def test_mismatched_plant_compiled_equals_scipy(vehicle, drag):
    """The rotational mismatch (#16) in the simulated plant: the compiled RK45 flies it as
    solve_ivp does, and it differs from the plant without it."""
    from knode_bench.physics.params import RotationalMismatch

    mismatch = RotationalMismatch(inertia_scale=1.5, com_x=0.002, motor_gains=(0.94, 1, 1, 1))
    x, u = hover(vehicle)
    fast = SimulatedPlant(vehicle, drag, mismatch=mismatch).advance(0.0, x, u, 0.2)
    ref = SimulatedPlant(vehicle, drag, integrator="scipy", mismatch=mismatch).advance(0.0, x, u, 0.2)
    np.testing.assert_allclose(fast.x, ref.x, atol=1e-9)
    plain = SimulatedPlant(vehicle, drag).advance(0.0, x, u, 0.2)
    assert np.abs(fast.x[-1, layout.OMEGA] - plain.x[-1, layout.OMEGA]).max() > 0.1
    assert EventPlant(SimulatedPlant(vehicle, drag, mismatch=mismatch),
                      Payload(time=0.1)).after.mismatch == mismatch
