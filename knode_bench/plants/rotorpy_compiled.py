"""RotorPy's inner loop as one compiled function: SE3Control + Multirotor ODE + RK4 step.

Used only for speed: :class:`~knode_bench.plants.rotorpy.RotorPyPlant` with
``engine="compiled"`` steps this instead of calling RotorPy's Python objects (``SE3Control.update``
and four ``Multirotor._s_dot_fn`` per period, each building scipy ``Rotation`` objects: ~80 %
of the physical analog's time). It transcribes, as CasADi expressions,

* ``rotorpy.controllers.quadrotor_control.SE3Control.update`` (motor-speed output),
* ``rotorpy.vehicles.multirotor.Multirotor._s_dot_fn`` and ``compute_body_wrench`` (rigid
  body, first-order motors, parasitic and rotor drag, induced inflow, translational lift,
  flapping moment; no ground contact: ``enable_ground=False`` as we build the vehicle),
* the plant's own step: motor commands clipped to the rotor limits, held over one classical
  RK4 step, quaternion renormalised.

Every number (masses, inertias, rotor geometry, coefficients, gains, the allocation matrix)
is read from the RotorPy objects themselves, so parameter overrides carry over. RotorPy itself
stays the reference: tests compare this step with ``engine="rotorpy"`` on random states and
on whole cascade flights.
"""

from __future__ import annotations

import hashlib

import casadi as ca
import numpy as np

from knode_bench.codegen import native
from knode_bench.plants.base import ESTIMATE

STATE = 20  # RotorPy's state vector: x (3), v (3), q (4, [i, j, k, w]), w (3), wind (3), rotors (4)
SETPOINT = 10  # pos (3) m, vel (3) m/s, acc (3) m/s^2, yaw (1) rad


def _dm(a) -> ca.DM:
    return ca.DM(np.asarray(a, dtype=float))


def rotation_matrix(q: ca.SX) -> ca.SX:
    """scipy's ``Rotation.from_quat(q).as_matrix()`` for q = [x, y, z, w] (normalised first)."""
    n = ca.sqrt(ca.sumsqr(q))
    x, y, z, w = q[0] / n, q[1] / n, q[2] / n, q[3] / n
    x2, y2, z2, w2 = x * x, y * y, z * z, w * w
    xy, zw, xz, yw, yz, xw = x * y, z * w, x * z, y * w, y * z, x * w
    return ca.vertcat(
        ca.horzcat(x2 - y2 - z2 + w2, 2 * (xy - zw), 2 * (xz + yw)),
        ca.horzcat(2 * (xy + zw), -x2 + y2 - z2 + w2, 2 * (yz - xw)),
        ca.horzcat(2 * (xz - yw), 2 * (yz + xw), -x2 - y2 + z2 + w2))


def _hat(s) -> ca.SX:
    return ca.vertcat(ca.horzcat(0, -s[2], s[1]), ca.horzcat(s[2], 0, -s[0]),
                      ca.horzcat(-s[1], s[0], 0))


def state_derivative(vehicle, s: ca.SX, cmd: ca.SX, rotor_scale=None) -> ca.SX:
    """``Multirotor._s_dot_fn(t, s, cmd)`` (s (20,), cmd (4,) rad/s) as CasADi expressions.

    ``rotor_scale`` (4,), 1: per-rotor factors on the thrust and yaw-moment coefficients
    (k_eta, k_m) of a lab's vehicle (:mod:`.lab`); None: RotorPy's as they are."""
    v, q, w, wind, rotors = s[3:6], s[6:10], s[10:13], s[13:16], s[16:20]
    R = rotation_matrix(q)
    rotor_accel = (1 / vehicle.tau_m) * (cmd - rotors)
    q0, q1, q2, q3 = q[0], q[1], q[2], q[3]
    G = ca.vertcat(ca.horzcat(q3, q2, -q1, -q0), ca.horzcat(-q2, q3, q0, -q1),
                   ca.horzcat(q1, -q0, q3, -q2))
    q_dot = 0.5 * ca.mtimes(G.T, w)
    v_body = ca.mtimes(R.T, v - wind)
    geometry = np.asarray(vehicle.rotor_geometry, dtype=float)  # (4, 3) m
    forces, moments = ca.SX.zeros(3), ca.SX.zeros(3)
    drag = -ca.sqrt(ca.sumsqr(v_body)) * ca.mtimes(_dm(vehicle.drag_matrix), v_body)
    for k in range(vehicle.num_rotors):
        r = _dm(geometry[k])
        local = v_body + ca.cross(w, r)  # airspeed at the hub (body frame)
        omega = rotors[k]
        k_eta = vehicle.k_eta if rotor_scale is None else vehicle.k_eta * rotor_scale[k]
        k_m = vehicle.k_m if rotor_scale is None else vehicle.k_m * rotor_scale[k]
        thrust = ca.vertcat(0, 0, k_eta * omega**2)
        if vehicle.aero:
            h_force = -omega * ca.mtimes(_dm(vehicle.rotor_drag_matrix), local)
            flap = -vehicle.k_flap * omega * ca.vertcat(local[1], -local[0], 0)
            thrust = thrust + ca.vertcat(0, 0, vehicle.k_h * (local[0]**2 + local[1]**2))
        else:
            h_force, flap = ca.SX.zeros(3), ca.SX.zeros(3)
        yaw = vehicle.rotor_dir[k] * ca.vertcat(0, 0, k_m * omega**2)
        forces = forces + thrust + h_force
        moments = moments + ca.cross(r, thrust + h_force) + yaw + flap
    if vehicle.aero:
        forces = forces + drag
    v_dot = (_dm(vehicle.weight) + ca.mtimes(R, forces)) / vehicle.mass
    inertia = _dm(vehicle.inertia)
    w_dot = ca.mtimes(_dm(vehicle.inv_inertia), moments - ca.mtimes(_hat(w), ca.mtimes(inertia, w)))
    return ca.vertcat(v, v_dot, q_dot, w_dot, ca.SX.zeros(3), rotor_accel)


def motor_command(controller, vehicle, s: ca.SX, sp: ca.SX) -> ca.SX:
    """``SE3Control.update(...)["cmd_motor_speeds"]`` (zero jerk, snap and yaw rate), then
    clipped to the vehicle's rotor limits."""
    speeds = se3_command(controller, vehicle, s[0:3], s[3:6], rotation_matrix(s[6:10]),
                         s[10:13], sp)
    return ca.fmin(ca.fmax(speeds, vehicle.rotor_speed_min), vehicle.rotor_speed_max)


def se3_command(controller, vehicle, x, v, R, w, sp: ca.SX) -> ca.SX:
    """:func:`motor_command` before the clip, from the state the controller believes:
    position x m, velocity v m/s, attitude R (3, 3) and body rates w rad/s."""
    pos, vel, acc, yaw = sp[0:3], sp[3:6], sp[6:9], sp[9]
    kp, kd = _dm(controller.kp_pos), _dm(controller.kd_pos)
    f_des = controller.mass * (-kp * (x - pos) - kd * (v - vel) + acc + _dm([0, 0, controller.g]))
    u1 = ca.dot(f_des, R[:, 2])
    b3 = f_des / ca.norm_2(f_des)
    c1 = ca.vertcat(ca.cos(yaw), ca.sin(yaw), 0)
    b2 = ca.cross(b3, c1)
    b2 = b2 / ca.norm_2(b2)
    b1 = ca.cross(b2, b3)
    R_des = ca.horzcat(b1, b2, b3)
    S = 0.5 * (ca.mtimes(R_des.T, R) - ca.mtimes(R.T, R_des))
    att_err = ca.vertcat(-S[1, 2], S[0, 2], -S[0, 1])
    inertia = _dm(controller.inertia)
    kp_att = _dm(np.broadcast_to(controller.kp_att, 3))
    kd_att = _dm(np.broadcast_to(controller.kd_att, 3))
    u2 = ca.mtimes(inertia, -kp_att * att_err - kd_att * w) + ca.cross(w, ca.mtimes(inertia, w))
    thrusts = ca.mtimes(_dm(controller.TM_to_f), ca.vertcat(u1, u2))
    speeds = thrusts / controller.k_eta
    return ca.sign(speeds) * ca.sqrt(ca.fabs(speeds))


def held_step(vehicle, s: ca.SX, cmd: ca.SX, h: float, rotor_scale=None) -> ca.SX:
    """RotorPy's state (20,) after one classical RK4 step of h s with the motor-speed command
    cmd (4,) rad/s held, the quaternion renormalised (as RotorPy's ``step``)."""
    f = lambda y: state_derivative(vehicle, y, cmd, rotor_scale)  # noqa: E731
    k1 = f(s)
    k2 = f(s + 0.5 * h * k1)
    k3 = f(s + 0.5 * h * k2)
    k4 = f(s + h * k3)
    nxt = s + h / 6.0 * (k1 + 2 * k2 + 2 * k3 + k4)
    q = nxt[6:10] / ca.sqrt(ca.sumsqr(nxt[6:10]))
    return ca.vertcat(nxt[0:6], q, nxt[10:20])


def inner_step(vehicle, controller, h: float):
    """(s (20,), setpoint (10,)) -> [s after one inner period h (s)]: command, RK4,
    renormalise. Compiled once per content (vehicle, controller, h) into the code cache and
    called natively (:func:`knode_bench.codegen.native`)."""
    return native(inner_function(vehicle, controller, h))


def inner_function(vehicle, controller, h: float) -> ca.Function:
    """The symbolic form of :func:`inner_step`."""
    s, sp = ca.SX.sym("s", STATE), ca.SX.sym("sp", SETPOINT)
    nxt = held_step(vehicle, s, motor_command(controller, vehicle, s, sp), h)
    probe = ca.Function("probe", [s, sp], [nxt])
    tag = hashlib.sha256(str(probe).encode() + repr(probe.serialize()).encode()).hexdigest()[:10]
    return ca.Function(f"rotorpy_inner_{tag}", [s, sp], [nxt])


def inner_periods(vehicle, controller, h: float, periods: int):
    """(s (20,), setpoints (10, periods)) -> [states (20, periods)]: ``periods`` inner
    periods in a row, each :func:`inner_function` (called, not inlined: the same code and
    numbers as stepping one period at a time, tested) with its own set-point column. One
    native call per mocap frame instead of one per period."""
    return chained(inner_function(vehicle, controller, h), SETPOINT, periods, "sp")


def chained(fn: ca.Function, rows: int, periods: int, name: str):
    """(s (20,), inputs (rows, periods)) -> [states (20, periods)]: ``fn`` (s, column) called
    ``periods`` times in a row, each on the last state and its own input column, compiled
    as one native function."""
    s, cols = ca.MX.sym("s", STATE), ca.MX.sym(name, rows, periods)
    states, x = [], s
    for j in range(periods):
        x = fn(x, cols[:, j])
        states.append(x)
    return native(ca.Function(f"{fn.name()}_x{periods}", [s, cols], [ca.horzcat(*states)]))


# a lab period's input row (:func:`lab_function`): the set-point, then what the lab adds
LAB_ESTIMATE = ESTIMATE  # on-board estimate: position m, velocity m/s (plants.base)
LAB_WIND = slice(ESTIMATE.stop, ESTIMATE.stop + 3)  # world-frame wind, m/s
LAB_NOISE = slice(LAB_WIND.stop, LAB_WIND.stop + 4)  # motor-speed noise, rad/s
LAB_THRUST = LAB_NOISE.stop  # battery's thrust factor, 1
LAB_ROW = LAB_THRUST + 1


def lab_function(vehicle, controller, h: float, motor_factors: np.ndarray,
                 trim: np.ndarray, onboard_estimate: bool) -> ca.Function:
    """(s (20,), row (LAB_ROW,)) -> [s after one inner period h s] on a lab's vehicle
    (:mod:`.lab`): the wind of the row in RotorPy's state (as its ``simulate`` sets it each
    step), SE3Control on the estimated attitude R @ trim (and, with ``onboard_estimate``, the
    row's estimated position and velocity), thrust and yaw-moment coefficients scaled per rotor by
    ``motor_factors`` (4,) times the row's thrust factor, RK4 as :func:`held_step`, then the
    row's motor noise added to the rotor speeds and clipped (as ``Multirotor.step``)."""
    s_in, row = ca.SX.sym("s", STATE), ca.SX.sym("row", LAB_ROW)
    s = ca.vertcat(s_in[0:13], row[LAB_WIND], s_in[16:20])
    R_est = ca.mtimes(rotation_matrix(s[6:10]), _dm(trim))
    est = row[LAB_ESTIMATE]
    x, v = (est[0:3], est[3:6]) if onboard_estimate else (s[0:3], s[3:6])
    speeds = se3_command(controller, vehicle, x, v, R_est, s[10:13], row[0:SETPOINT])
    cmd = ca.fmin(ca.fmax(speeds, vehicle.rotor_speed_min), vehicle.rotor_speed_max)
    nxt = held_step(vehicle, s, cmd, h, _dm(motor_factors) * row[LAB_THRUST])
    rotors = ca.fmin(ca.fmax(nxt[16:20] + row[LAB_NOISE], vehicle.rotor_speed_min),
                     vehicle.rotor_speed_max)
    nxt = ca.vertcat(nxt[0:16], rotors)
    probe = ca.Function("probe", [s_in, row], [nxt])
    tag = hashlib.sha256(str(probe).encode() + repr(probe.serialize()).encode()).hexdigest()[:10]
    return ca.Function(f"rotorpy_lab_{tag}", [s_in, row], [nxt])
