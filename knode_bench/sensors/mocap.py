"""Motion-capture emulation (paper Sec. IV-A: Vicon at ~98 Hz, velocities from positions).

Each frame captures the true position and attitude, adds Gaussian noise, and is delivered
``latency_frames`` frames later. The base station's velocity estimate is the backward
difference of consecutive delivered positions passed through a causal low-pass
Butterworth filter (order ``vel_filter_order``, cutoff ``vel_cutoff_hz``); with
``vel_cutoff_hz`` null the raw difference is used.
"""

from __future__ import annotations

import math
from collections import deque
from dataclasses import dataclass
from typing import Optional

import numpy as np

from knode_bench.config.checks import (declare, enforce, field_value, integer, non_negative,
                                       optional, positive)


@dataclass(frozen=True)
class MocapFrame:
    """One delivered frame: t_capture s, pos m (3,), quat [qx, qy, qz, qw], vel m/s (3,)."""

    t_capture: float
    pos: np.ndarray
    quat: np.ndarray
    vel: np.ndarray


def _noisy_quat(q: np.ndarray, std: float, rng: np.random.Generator) -> np.ndarray:
    """q rotated by a small random rotation with per-axis angle std ``std`` rad.

    ``Rotation.from_rotvec(r) * Rotation.from_quat(q)`` written out (scipy's formulas:
    Taylor scale below 1e-3 rad, q normalised, Hamilton product, scalar last), without
    building Rotation objects at every frame (tested equal to scipy to rounding).
    """
    if std <= 0:
        return q
    r = rng.normal(0.0, std, 3)
    angle = math.sqrt(float(r @ r))
    if angle <= 1e-3:
        scale = 0.5 - angle**2 / 48 + angle**4 / 3840
    else:
        scale = math.sin(angle / 2) / angle
    p = np.array([r[0] * scale, r[1] * scale, r[2] * scale, math.cos(angle / 2)])
    q = np.asarray(q, dtype=float) / np.linalg.norm(q)
    c = (p[1] * q[2] - p[2] * q[1], p[2] * q[0] - p[0] * q[2], p[0] * q[1] - p[1] * q[0])
    return np.array([p[3] * q[0] + q[3] * p[0] + c[0], p[3] * q[1] + q[3] * p[1] + c[1],
                     p[3] * q[2] + q[3] * p[2] + c[2],
                     p[3] * q[3] - p[0] * q[0] - p[1] * q[1] - p[2] * q[2]])


@declare(rate_hz=positive("Hz"), pos_noise_std=non_negative("m"),
         att_noise_std=non_negative("rad"), latency_frames=integer(0),
         vel_cutoff_hz=optional(positive("Hz")), vel_filter_order=integer(1))
class MotionCapture:
    """Noisy, delayed pose at ``rate_hz`` and the base station's velocity estimate.

    Args:
        rate_hz: frame rate, Hz (paper: ~98 Hz); also the MPC's update rate.
        pos_noise_std: per-axis position noise, m.
        att_noise_std: per-axis attitude noise, rad.
        latency_frames: frames between capture and delivery (latency = frames / rate_hz).
        vel_cutoff_hz: cutoff of the causal velocity filter, Hz (null: unfiltered).
        vel_filter_order: order of that Butterworth filter.
    """

    def __init__(self, rate_hz: float = 98.0, pos_noise_std: float = 3e-4,
                 att_noise_std: float = 2e-3, latency_frames: int = 1,
                 vel_cutoff_hz: Optional[float] = 12.0, vel_filter_order: int = 2) -> None:
        self.rate_hz, self.pos_noise_std, self.att_noise_std = rate_hz, pos_noise_std, att_noise_std
        self.latency_frames, self.vel_cutoff_hz = latency_frames, vel_cutoff_hz
        self.vel_filter_order = vel_filter_order
        enforce(self, "mocap")
        self.rate_hz, self.period = float(rate_hz), 1.0 / float(rate_hz)
        self.pos_noise_std, self.att_noise_std = float(pos_noise_std), float(att_noise_std)
        from scipy import signal  # ~1 s to import: only where a mocap is built

        self._lfilter_zi = signal.lfilter_zi
        self._ba = (signal.butter(int(vel_filter_order), vel_cutoff_hz, fs=rate_hz)
                    if vel_cutoff_hz is not None else None)
        if self._ba is not None and not self._ba[1][0] == 1.0:  # filter_step's form
            self._ba = (self._ba[0] / self._ba[1][0], self._ba[1] / self._ba[1][0])
        self.reset(np.random.default_rng(0))

    @staticmethod
    def __config_cross__(node) -> Optional[str]:
        """The velocity filter's cutoff lies below the Nyquist rate of the frames."""
        rate, cut = field_value(node, "rate_hz"), field_value(node, "vel_cutoff_hz")
        if cut is not None and rate is not None and not cut < rate / 2:
            return (f"vel_cutoff_hz={cut} is invalid; allowed: null or a number in (0, "
                    f"rate_hz/2 = {rate / 2:g}) (Hz)")
        return None

    def reset(self, rng: np.random.Generator) -> None:
        """Forget all frames; noise from ``rng`` (one generator per run, from its seed)."""
        self.rng = rng
        self._queue: deque = deque()
        self._last_pos: Optional[np.ndarray] = None
        self._zi: Optional[np.ndarray] = None

    @property
    def latency(self) -> float:
        """Capture-to-delivery delay, s."""
        return self.latency_frames * self.period

    def capture(self, t: float, pos: np.ndarray, quat: np.ndarray) -> Optional[MocapFrame]:
        """Capture the true pose at t; return the frame delivered now (None while filling)."""
        noisy = (np.asarray(pos, float) + self.rng.normal(0.0, self.pos_noise_std, 3),
                 _noisy_quat(np.asarray(quat, float), self.att_noise_std, self.rng))
        self._queue.append((t, *noisy))
        if len(self._queue) <= self.latency_frames:
            return None
        t_cap, p, q = self._queue.popleft()
        return MocapFrame(t_cap, p, q, self._velocity(p))

    def _velocity(self, pos: np.ndarray) -> np.ndarray:
        raw = np.zeros(3) if self._last_pos is None else (pos - self._last_pos) / self.period
        self._last_pos = pos
        if self._ba is None:
            return raw
        b, a = self._ba
        if self._zi is None:  # start the filter at rest on the first difference
            self._zi = np.outer(self._lfilter_zi(b, a), raw)
        y, self._zi = filter_step(b, a, raw, self._zi)
        return y


def filter_step(b: np.ndarray, a: np.ndarray, x: np.ndarray, zi: np.ndarray
                ) -> tuple[np.ndarray, np.ndarray]:
    """One sample of ``scipy.signal.lfilter(b, a, x[None], axis=0, zi=zi)`` for every column
    of x (n,) at once: (y (n,), next zi (len(b) - 1, n)). scipy's transposed direct form II
    with its operations in its order (tested bit-equal), without its per-call overhead
    (~60 us a frame). b and a have equal lengths >= 2, a[0] = 1 (Butterworth)."""
    y = zi[0] + b[0] * x
    z = np.empty_like(zi)
    for n in range(len(b) - 2):
        z[n] = zi[n + 1] + x * b[n + 1] - y * a[n + 1]
    z[-1] = x * b[-1] - y * a[-1]
    return y, z
