"""State and input layouts with named slices (no magic indices anywhere else).

State x in R^12 (paper Sec. III-A):
    POS   r = [x, y, z]            m       (world frame, z up)
    VEL   rdot = [vx, vy, vz]      m/s     (world frame)
    EULER [phi, theta, psi]        rad     (roll, pitch, yaw; Z-X-Y convention, R = Rz Rx Ry)
    OMEGA w = [p, q, r]            rad/s   (body frame)
Input u in R^4:
    THRUST  u1                     N       (sum of the four motor forces)
    MOMENTS u2 = [Mx, My, Mz]      N*m     (body frame)
"""

from __future__ import annotations

from dataclasses import dataclass

POS = slice(0, 3)
VEL = slice(3, 6)
EULER = slice(6, 9)
OMEGA = slice(9, 12)
NX = 12

THRUST = 0
MOMENTS = slice(1, 4)
NU = 4

STATE_NAMES: tuple[str, ...] = (
    "x", "y", "z", "vx", "vy", "vz", "phi", "theta", "psi", "p", "q", "r",
)
INPUT_NAMES: tuple[str, ...] = ("thrust", "mx", "my", "mz")
STATE_UNITS: tuple[str, ...] = ("m",) * 3 + ("m/s",) * 3 + ("rad",) * 3 + ("rad/s",) * 3
INPUT_UNITS: tuple[str, ...] = ("N", "N*m", "N*m", "N*m")


@dataclass(frozen=True)
class Layout:
    """A named state/input layout; model files record it so mismatches fail loudly.

    ``groups`` are the slices of physically alike state components (positions, velocities,
    angles, rates): training scales its loss per group.
    """

    state: tuple[str, ...] = STATE_NAMES
    inputs: tuple[str, ...] = INPUT_NAMES
    groups: tuple[slice, ...] = (POS, VEL, EULER, OMEGA)

    @property
    def nx(self) -> int:
        return len(self.state)

    @property
    def nu(self) -> int:
        return len(self.inputs)

    @property
    def features(self) -> tuple[str, ...]:
        """State then input names: what a learned residual may read."""
        return self.state + self.inputs

    def as_dict(self) -> dict[str, list[str]]:
        return {"state": list(self.state), "inputs": list(self.inputs)}


QUADROTOR_LAYOUT = Layout()

# Translational layout of the cascade (paper Sec. IV-A, physical experiments): the MPC's
# model is the position/velocity dynamics driven by a world-frame acceleration command
# (gravity excluded) that a geometric controller on board turns into thrust and attitude.
T_POS = slice(0, 3)  # m
T_VEL = slice(3, 6)  # m/s
ACC_CMD = slice(0, 3)  # m/s^2
TRANSLATIONAL_LAYOUT = Layout(state=STATE_NAMES[:6], inputs=("ax", "ay", "az"),
                              groups=(T_POS, T_VEL))


# Quaternion layout of real flights (physics/quaternion.py): the attitude as a unit
# quaternion [qx, qy, qz, qw] (1, body to world, scalar last) instead of Z-X-Y Euler angles,
# which are singular at roll +-pi/2 (real aggressive flights reach 1.4 rad).
Q_QUAT = slice(6, 10)  # 1
Q_OMEGA = slice(10, 13)  # rad/s
QUATERNION_LAYOUT = Layout(state=(*STATE_NAMES[:6], "qx", "qy", "qz", "qw", "p", "q", "r"),
                           inputs=INPUT_NAMES, groups=(POS, VEL, Q_QUAT, Q_OMEGA))


KNOWN_LAYOUTS: tuple[Layout, ...] = (QUADROTOR_LAYOUT, TRANSLATIONAL_LAYOUT, QUATERNION_LAYOUT)


def layout_from_dict(d: dict) -> Layout:
    """The known layout written as ``d`` (Layout.as_dict); ValueError naming the allowed ones."""
    for lay in KNOWN_LAYOUTS:
        if lay.as_dict() == d:
            return lay
    raise ValueError(f"unknown state/input layout {d}; allowed: "
                     + "; ".join(str(lay.as_dict()) for lay in KNOWN_LAYOUTS))
