"""What a real Crazyflie lab adds to RotorPy's vehicle: the calibrated analog's mismatch sources.

The cascade's plant (:class:`~knode_bench.plants.rotorpy.RotorPyPlant`) flies RotorPy's
Crazyflie; a :class:`Lab` adds what a simulator leaves out (values and sources in
``conf/plant/lab/crazyflie.yaml``). Two kinds:

* **vehicle properties**, fixed for the vehicle (the same in training and test flights, so a
  model can learn them): per-motor thrust spread (drawn once from ``vehicle_seed``) and the
  trim bias of the on-board attitude estimate (IMU mounting, CoM offset from markers and
  battery), the room's mean airflow;
* **run conditions**, drawn per run from the run's generator (:meth:`Lab.conditions`):
  battery level (thrust below the controller's model) and its sag over the flight, a gust's
  amplitude, direction and phase, motor-speed noise and the radio link's jitter.

``Lab()`` with its defaults adds nothing (RotorPy as it is). ``conditions(None)`` gives the
run conditions at their means, without noise (the clean data a reference model is fitted on).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Optional, Sequence

import numpy as np

from knode_bench.config.checks import (boolean, declare, enforce, field_value, integer, list_of,
                                       non_negative, number, positive)

ROTORS = 4  # the Crazyflie's rotor count (RotorPy's crazyflie_params: num_rotors)


@dataclass(frozen=True)
class RunConditions:
    """One run's conditions.

    thrust0: thrust factor at take-off (1 = the controller's k_eta), sag: loss per s, 1/s;
    gust_amplitude m/s along the unit ``gust_direction`` (3,), ``gust_phase`` rad,
    ``gust_period`` s; ``room_wind`` (3,) m/s; motor_noise_std rad/s; radio delay
    ``delay`` s + U(0, ``jitter``) s per packet; ``rng`` draws the noise (None: no noise).
    """

    thrust0: float
    sag: float
    room_wind: np.ndarray
    gust_amplitude: float
    gust_direction: np.ndarray
    gust_phase: float
    gust_period: float
    motor_noise_std: float
    delay: float
    jitter: float
    rng: Optional[np.random.Generator]

    def thrust_factor(self, t: np.ndarray) -> np.ndarray:
        """Thrust factor (k,) at times t (k,) s: the battery's level sagging linearly."""
        return self.thrust0 - self.sag * np.asarray(t, dtype=float)

    def wind(self, t: np.ndarray) -> np.ndarray:
        """World-frame wind (k, 3) m/s at times t (k,) s: room airflow plus a sinusoidal gust."""
        t = np.asarray(t, dtype=float)
        gust = self.gust_amplitude * np.sin(2 * math.pi * t / self.gust_period + self.gust_phase)
        return self.room_wind[None, :] + gust[:, None] * self.gust_direction[None, :]

    def motor_noise(self, k: int) -> np.ndarray:
        """Motor-speed noise (k, 4) rad/s added to the commands (RotorPy's motor_noise_std)."""
        if self.rng is None or self.motor_noise_std == 0:
            return np.zeros((k, ROTORS))
        return self.rng.normal(0.0, self.motor_noise_std, (k, ROTORS))

    def radio_delay(self) -> float:
        """The next packet's base-station-to-vehicle delay, s."""
        if self.rng is None or self.jitter == 0:
            return self.delay + (0.5 * self.jitter if self.rng is None else 0.0)
        return self.delay + float(self.rng.uniform(0.0, self.jitter))


def _any_gain(gains: Sequence[float]) -> bool:
    return any(float(g) != 0.0 for g in gains)


def _range(unit: str):
    return list_of(non_negative(unit), length=2)


@declare(motor_spread=non_negative("1"), vehicle_seed=integer(0),
         trim_deg=list_of(number("deg"), length=2), room_wind=list_of(number("m/s"), length=3),
         battery_thrust=list_of(positive("1"), length=2), battery_sag_per_s=non_negative("1/s"),
         gust_amplitude=_range("m/s"), gust_period_s=positive("s"),
         motor_noise_std=non_negative("rad/s"), radio_delay_s=non_negative("s"),
         radio_jitter_s=non_negative("s"), onboard_estimate=boolean(),
         integrator_gain=list_of(non_negative("N/(m s)"), length=3),
         integrator_limit=list_of(non_negative("m s"), length=3))
class Lab:
    """Mismatch sources of a Crazyflie lab (units in the names; all zero: none).

    Args:
        motor_spread: standard deviation of the per-motor thrust (and yaw-moment) factors, 1.
        vehicle_seed: draws those factors once for the vehicle.
        trim_deg: roll and pitch of the on-board attitude estimate against the body, deg.
        room_wind: mean airflow of the room, world frame, m/s.
        battery_thrust: range of the take-off thrust factor (uniform per run), 1.
        battery_sag_per_s: thrust factor lost per second of flight, 1/s.
        gust_amplitude: range of the gust's amplitude (uniform per run), m/s; horizontal,
            random direction and phase, period ``gust_period_s`` s.
        motor_noise_std: Gaussian motor-speed noise per inner period, rad/s.
        radio_delay_s, radio_jitter_s: each command packet (plan and the pose it answers)
            reaches the vehicle ``radio_delay_s + U(0, radio_jitter_s)`` s after it is sent.
        onboard_estimate: the on-board controller acts on the estimated state (the last
            delivered mocap position extrapolated with the base station's velocity estimate)
            instead of the true one.
        integrator_gain, integrator_limit: the firmware's position integrator, per world
            axis, as the Crazyflie's Mellinger controller has it: ``i`` (m s) integrates
            set-point minus estimated position every inner period, clipped to
            +-``integrator_limit``, and ``integrator_gain * i`` (N, the gain in N/(m s))
            adds to the desired force (here: to the set-point's acceleration, divided by
            the on-board controller's mass). Zero gains: none. Needs ``onboard_estimate``
            (it integrates the estimate).
        name: recorded with the plant.
    """

    def __init__(self, motor_spread: float = 0.0, vehicle_seed: int = 0,
                 trim_deg: Sequence[float] = (0.0, 0.0),
                 room_wind: Sequence[float] = (0.0, 0.0, 0.0),
                 battery_thrust: Sequence[float] = (1.0, 1.0), battery_sag_per_s: float = 0.0,
                 gust_amplitude: Sequence[float] = (0.0, 0.0), gust_period_s: float = 5.0,
                 motor_noise_std: float = 0.0, radio_delay_s: float = 0.0,
                 radio_jitter_s: float = 0.0, onboard_estimate: bool = False,
                 integrator_gain: Sequence[float] = (0.0, 0.0, 0.0),
                 integrator_limit: Sequence[float] = (0.0, 0.0, 0.0),
                 name: str = "ideal") -> None:
        self.motor_spread, self.vehicle_seed, self.trim_deg = motor_spread, vehicle_seed, trim_deg
        self.room_wind, self.battery_thrust = room_wind, battery_thrust
        self.battery_sag_per_s, self.gust_amplitude = battery_sag_per_s, gust_amplitude
        self.gust_period_s, self.motor_noise_std = gust_period_s, motor_noise_std
        self.radio_delay_s, self.radio_jitter_s = radio_delay_s, radio_jitter_s
        self.onboard_estimate, self.name = onboard_estimate, name
        self.integrator_gain, self.integrator_limit = integrator_gain, integrator_limit
        enforce(self, "plant.lab")

    @staticmethod
    def __config_cross__(node) -> Optional[str]:
        """Each range is [low, high]; an integrator needs the on-board estimate."""
        for key in ("battery_thrust", "gust_amplitude"):
            v = field_value(node, key)
            if v is not None and len(v) == 2 and not v[0] <= v[1]:
                return f"{key}={list(v)} is invalid; allowed: [low, high] with low <= high"
        gains = field_value(node, "integrator_gain")
        if gains is not None and _any_gain(gains) and not field_value(node, "onboard_estimate"):
            return (f"integrator_gain={list(gains)} is invalid; allowed: [0, 0, 0] unless "
                    "onboard_estimate=true (the integrator acts on the estimate)")
        return None

    @property
    def integrates(self) -> bool:
        """Whether the firmware's position integrator is on (any gain above zero)."""
        return _any_gain(self.integrator_gain)

    @property
    def adds_nothing(self) -> bool:
        """True when the lab leaves RotorPy as it is (the plant then steps its plain code)."""
        zero = (self.motor_spread, *self.trim_deg, *self.room_wind, self.battery_sag_per_s,
                *self.gust_amplitude, self.motor_noise_std, self.radio_delay_s,
                self.radio_jitter_s)
        return (all(float(v) == 0.0 for v in zero) and not self.onboard_estimate
                and not self.integrates and all(float(v) == 1.0 for v in self.battery_thrust))

    def motor_factors(self) -> np.ndarray:
        """Per-motor thrust factors (4,), 1: fixed for the vehicle (its seed)."""
        if self.motor_spread == 0:
            return np.ones(ROTORS)
        rng = np.random.default_rng(int(self.vehicle_seed))
        return 1.0 + float(self.motor_spread) * rng.standard_normal(ROTORS)

    def trim_rotation(self) -> np.ndarray:
        """R_trim (3, 3): the on-board estimate's attitude is R_true @ R_trim (roll about x,
        then pitch about y, body frame)."""
        roll, pitch = (math.radians(float(a)) for a in self.trim_deg)
        cr, sr, cp, sp = math.cos(roll), math.sin(roll), math.cos(pitch), math.sin(pitch)
        rx = np.array([[1.0, 0, 0], [0, cr, -sr], [0, sr, cr]])
        ry = np.array([[cp, 0, sp], [0, 1.0, 0], [-sp, 0, cp]])
        return rx @ ry

    def conditions(self, rng: Optional[np.random.Generator]) -> RunConditions:
        """The run's conditions drawn from ``rng``; None: each at its mean, no noise."""
        lo, hi = (float(v) for v in self.battery_thrust)
        g_lo, g_hi = (float(v) for v in self.gust_amplitude)
        wind = np.asarray(self.room_wind, dtype=float)
        common = dict(sag=float(self.battery_sag_per_s), room_wind=wind,
                      gust_period=float(self.gust_period_s),
                      motor_noise_std=float(self.motor_noise_std),
                      delay=float(self.radio_delay_s), jitter=float(self.radio_jitter_s))
        if rng is None:
            return RunConditions(thrust0=0.5 * (lo + hi), gust_amplitude=0.0,
                                 gust_direction=np.array([1.0, 0, 0]), gust_phase=0.0,
                                 rng=None, **common)
        heading = float(rng.uniform(0.0, 2 * math.pi))
        return RunConditions(thrust0=float(rng.uniform(lo, hi)),
                             gust_amplitude=float(rng.uniform(g_lo, g_hi)),
                             gust_direction=np.array([math.cos(heading), math.sin(heading), 0.0]),
                             gust_phase=float(rng.uniform(0.0, 2 * math.pi)), rng=rng, **common)

    def describe(self) -> dict:
        """Every setting, for the records."""
        return {"name": self.name, "motor_spread": float(self.motor_spread),
                "vehicle_seed": int(self.vehicle_seed),
                "trim_deg": [float(v) for v in self.trim_deg],
                "room_wind": [float(v) for v in self.room_wind],
                "battery_thrust": [float(v) for v in self.battery_thrust],
                "battery_sag_per_s": float(self.battery_sag_per_s),
                "gust_amplitude": [float(v) for v in self.gust_amplitude],
                "gust_period_s": float(self.gust_period_s),
                "motor_noise_std": float(self.motor_noise_std),
                "radio_delay_s": float(self.radio_delay_s),
                "radio_jitter_s": float(self.radio_jitter_s),
                "onboard_estimate": bool(self.onboard_estimate),
                **({"integrator_gain": [float(v) for v in self.integrator_gain],
                    "integrator_limit": [float(v) for v in self.integrator_limit]}
                   if self.integrates else {}),
                "motor_factors": self.motor_factors().tolist()}
