"""Vehicle and drag parameters: plain dataclasses with a unit on every field.

The values live in ``conf/vehicle/*.yaml`` and ``conf/drag/*.yaml``; these classes only give
them types, units and derived quantities (motor mixing, thrust limits).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Optional

import numpy as np

from knode_bench.config.checks import (declare, enforce, field_value, is_number, list_of,
                                       non_negative, number, one_of, positive)

ROTOR_FORMS = ("linear", "constant")
# Eq. 3's + (rotors on the body axes) | x (between them, RotorPy's order) | x_crazyflie
# (between them, Bitcraze's numbering: M1 front right, then clockwise seen from above)
ROTOR_LAYOUTS = ("plus", "x", "x_crazyflie")


@declare(mass=positive("kg"), Jxx=positive("kg*m^2"), Jyy=positive("kg*m^2"),
         Jzz=positive("kg*m^2"), arm_length=positive("m"), k_thrust=positive("N/(rad/s)^2"),
         k_drag=non_negative("N*m/(rad/s)^2"), rotor_speed_min=non_negative("rad/s"),
         rotor_speed_max=positive("rad/s"), gravity=positive("m/s^2"), motor_tau=positive("s"),
         motor_delay=non_negative("s"),
         rotor_layout=one_of(*ROTOR_LAYOUTS))
@dataclass(frozen=True)
class VehicleParams:
    """Rigid-body and rotor parameters (defaults: Crazyflie 2.x, as in the paper)."""
    reusable = True  # immutable: one object may serve many jobs (experiments.common.build_node)

    mass: float = 0.03  # kg
    Jxx: float = 1.43e-5  # kg*m^2
    Jyy: float = 1.43e-5  # kg*m^2
    Jzz: float = 2.89e-5  # kg*m^2
    arm_length: float = 0.046  # m, rotor centre to body centre (L in Eq. 3)
    k_thrust: float = 2.3e-8  # N/(rad/s)^2, rotor thrust coefficient
    k_drag: float = 7.8e-11  # N*m/(rad/s)^2, rotor drag-torque coefficient
    rotor_speed_min: float = 0.0  # rad/s
    rotor_speed_max: float = 2500.0  # rad/s
    gravity: float = 9.81  # m/s^2
    rotor_layout: str = "plus"  # "plus" (Eq. 3) | "x" (RotorPy's) | "x_crazyflie" (Bitcraze's)
    # s, the rotors' first-order time constant (physics.motors): read only by a motor-aware
    # MPC (mpc/motor=first_order) and a plant with motors; RotorPy's Crazyflie 2.0 file
    motor_tau: float = 0.072
    motor_delay: float = 0.0  # s, from a command to the rotors (a motor-aware MPC's default)

    def __post_init__(self) -> None:
        enforce(self, "vehicle")

    @staticmethod
    def __config_cross__(node) -> Optional[str]:
        """rotor_speed_min < rotor_speed_max (node: a config node or an instance)."""
        lo, hi = field_value(node, "rotor_speed_min"), field_value(node, "rotor_speed_max")
        if is_number(lo) and is_number(hi) and not lo < hi:
            return (f"rotor_speed_min={lo} is invalid; allowed: a number in [0, "
                    f"rotor_speed_max={hi}) (rad/s)")
        return None

    @property
    def gamma(self) -> float:
        """Moment/thrust ratio gamma = k_drag / k_thrust, in m (Eq. 3)."""
        return self.k_drag / self.k_thrust

    @property
    def motor_force_min(self) -> float:
        """Per-motor thrust lower limit, N."""
        return self.k_thrust * self.rotor_speed_min**2

    @property
    def motor_force_max(self) -> float:
        """Per-motor thrust upper limit, N."""
        return self.k_thrust * self.rotor_speed_max**2

    @property
    def hover_thrust(self) -> float:
        """Total thrust that balances gravity, N."""
        return self.mass * self.gravity

    @property
    def mixing(self) -> np.ndarray:
        """(4, 4) matrix A with u = A @ F, F the motor forces in N (Eq. 3 plus u1 = sum F):
        roll = sum y_i F_i, pitch = -sum x_i F_i, yaw = gamma sum s_i F_i with the rotors at
        arm_length on the body axes (+: (L, 0), (0, L), (-L, 0), (0, -L)) or between them
        (x: (d, d), (d, -d), (-d, -d), (-d, d), d = L / sqrt 2, RotorPy's order;
        x_crazyflie: (d, -d), (-d, -d), (-d, d), (d, d), the Crazyflie firmware's M1..M4,
        as the nano-drone benchmark's mixer), spin signs s = (1, -1, 1, -1)."""
        L, g = self.arm_length, self.gamma
        if self.rotor_layout == "x_crazyflie":
            d = L / np.sqrt(2.0)
            return np.array([
                [1.0, 1.0, 1.0, 1.0],
                [-d, -d, d, d],
                [-d, d, d, -d],
                [g, -g, g, -g],
            ])
        if self.rotor_layout == "x":
            d = L / np.sqrt(2.0)
            return np.array([
                [1.0, 1.0, 1.0, 1.0],
                [d, -d, -d, d],
                [-d, -d, d, d],
                [g, -g, g, -g],
            ])
        return np.array([
            [1.0, 1.0, 1.0, 1.0],
            [0.0, L, 0.0, -L],
            [-L, 0.0, L, 0.0],
            [g, -g, g, -g],
        ])

    @property
    def hover_input(self) -> np.ndarray:
        """(4,) input u at hover: [m g, 0, 0, 0]."""
        return np.array([self.hover_thrust, 0.0, 0.0, 0.0])


@declare(fuselage_cd=non_negative("kg/m"), rotor_form=one_of(*ROTOR_FORMS),
         rotor_k=non_negative("kg/s"), rotor_cd=number("m/s^2"),
         wind=list_of(number("m/s"), length=3))
@dataclass(frozen=True)
class DragParams:
    """Translational aerodynamic drag of the true plant (paper Sec. IV-A).

    D_total^B = D_rotor^B + D_fuselage^B (body-frame acceleration, m/s^2), with
    D_fuselage^B = -C_D * sign(v_B) * v_B^2 / m and, by ``rotor_form``:
      * "linear":   D_rotor^B = -k_rotor * [v_Bx, v_By, 0] / m  (Torrente et al. 2021)
      * "constant": D_rotor^B = [C_D_rotor, C_D_rotor, 0]       (as printed in the paper)
    Both act on the velocity relative to the air, v_B = R^T (rdot - wind); ``wind`` (world
    frame) is still air unless an event (plants.events.Wind) sets it.
    """
    reusable = True  # immutable: one object may serve many jobs (experiments.common.build_node)

    fuselage_cd: float = 0.0105  # kg/m, C_D (quadratic fuselage drag)
    rotor_form: str = "linear"  # "linear" | "constant"
    rotor_k: float = 0.0075  # kg/s, k_rotor (linear rotor drag, x/y body axes)
    rotor_cd: float = 0.0  # m/s^2, C_D,rotor (constant body-frame term, "constant" form)
    wind: tuple[float, float, float] = (0.0, 0.0, 0.0)  # m/s, world-frame air velocity

    def __post_init__(self) -> None:
        enforce(self, "drag")
        object.__setattr__(self, "wind", tuple(float(w) for w in self.wind))  # hashable

    @property
    def has_wind(self) -> bool:
        """Whether the air moves (still air keeps the drag's expressions as they were)."""
        return any(w != 0.0 for w in self.wind)


@declare(inertia_scale=positive("1"), com_x=number("m"), com_y=number("m"),
         motor_gains=list_of(positive("1"), length=4))
@dataclass(frozen=True)
class RotationalMismatch:
    """What the true vehicle has and the nominal model does not, in its rotational
    dynamics (#16; the paper's simulated mismatch is translational only, Sec. IV-A).

    ``inertia_scale``: J_true = inertia_scale * J on all three axes (Eq. 2); published
    Crazyflie inertias span ~2x (1.43e-5 kg m^2 in Förster 2015, the paper and RotorPy
    3.0.0's crazyflie_params; 3.3e-5 in its crazyfliebrushless_params). ``com_x``, ``com_y``: the centre of mass off the
    rotors' centre in the body frame (a battery or deck mounted off-centre), so that the
    thrust has a moment about it (Eq. 3 about the true centre). ``motor_gains``: each
    motor's thrust and drag torque per commanded (motor spread, a worn propeller).
    The identity (1, 0, 0, (1, 1, 1, 1)) is the nominal vehicle.
    """
    reusable = True

    inertia_scale: float = 1.0  # 1
    com_x: float = 0.0  # m
    com_y: float = 0.0  # m
    motor_gains: tuple[float, float, float, float] = (1.0, 1.0, 1.0, 1.0)  # 1

    def __post_init__(self) -> None:
        enforce(self, "plant.mismatch")
        object.__setattr__(self, "motor_gains", tuple(float(g) for g in self.motor_gains))

    @property
    def identity(self) -> bool:
        return (self.inertia_scale == 1.0 and self.com_x == 0.0 and self.com_y == 0.0
                and self.motor_gains == (1.0, 1.0, 1.0, 1.0))

    def true_vehicle(self, vehicle: VehicleParams) -> VehicleParams:
        """The vehicle with its true inertia."""
        import dataclasses

        k = self.inertia_scale
        return dataclasses.replace(vehicle, Jxx=k * vehicle.Jxx, Jyy=k * vehicle.Jyy,
                                   Jzz=k * vehicle.Jzz)

    def input_map(self, vehicle: VehicleParams) -> np.ndarray:
        """(4, 4) M with u_true = M u: the commanded input's motor forces F = A^-1 u, scaled
        by the motor gains, mixed about the true centre of mass (roll = sum (y_i - y_c) F_i,
        pitch = -sum (x_i - x_c) F_i, in the vehicle's rotor layout)."""
        mix = vehicle.mixing
        true_mix = mix.copy()
        true_mix[1] -= self.com_y
        true_mix[2] += self.com_x
        return true_mix @ np.diag(self.motor_gains) @ np.linalg.inv(mix)
