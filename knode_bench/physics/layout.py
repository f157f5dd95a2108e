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
    """A named state/input layout; model files record it so mismatches fail loudly."""

    state: tuple[str, ...] = STATE_NAMES
    inputs: tuple[str, ...] = INPUT_NAMES

    def as_dict(self) -> dict[str, list[str]]:
        return {"state": list(self.state), "inputs": list(self.inputs)}


QUADROTOR_LAYOUT = Layout()
