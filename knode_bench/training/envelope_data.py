"""Envelope-covering training data (#14): seeded random smooth closed 3-D paths.

``data=envelope`` is designed from the flight envelope the grids use, not from their
trajectories: each flight follows a random closed curve (a few Fourier harmonics in x, y
and z, :class:`RandomSmoothPath`), flown by nominal MPC at a path speed drawn across the
grids' speeds, so the data sweeps every heading, vertical speeds of both signs and the
grids' accelerations. No evaluation family is instantiated here (``traj=`` options live in
``knode_bench.trajectories``; this path is not one of them); tests/training/
test_envelope_data.py checks geometrically that no training flight follows any evaluation
reference. Speeds and sizes are stratified (Latin-hypercube: flight k draws from the k-th
of N equal slices, in a shuffled order) so that a few flights cover the ranges evenly.
The design is fixed by the spec's own ``seed`` (like the cascade data's), not by a run's
seed: every model seed of a study sees the same flights.
"""

from __future__ import annotations

import logging

import numpy as np
import pandas as pd
from hydra.utils import instantiate
from omegaconf import DictConfig

from knode_bench.config.checks import (Rule, declare, flight_duration, in_range, integer,
                                       is_number, one_of, positive)
from knode_bench.models.physical import NominalModel
from knode_bench.trajectories.base import ArcLengthPath
from knode_bench.training.data import INPUT_SOURCES, flight_frame, record_flight

log = logging.getLogger(__name__)
GRID = 2048  # curve samples per lap for the acceptance checks of a drawn curve


@declare(dz=in_range(0.0, 5.0, "m"))
class RandomSmoothPath(ArcLengthPath):
    """A closed curve c(phi) = height e_z + sum_k (a_k cos k phi + b_k sin k phi), k = 1..K,
    with coefficient vectors ``coefficients`` (K, 2, 3) in units of (radius, radius, dz):
    x and y scale with ``radius`` (m), z with ``dz`` (m); flown at the exact path speed."""

    name = "random_smooth"

    def __init__(self, radius: float, speed: float, coefficients: np.ndarray, dz: float = 1.0,
                 **kwargs) -> None:
        self.coefficients = np.asarray(coefficients, float)
        self.dz = float(dz)
        self._unit = np.array([radius, radius, self.dz])
        super().__init__(radius, speed, **kwargs)

    def curve(self, phi):
        return fourier_curve(np.asarray(phi, float), self.coefficients, self._unit,
                             self.height)


def fourier_curve(phi: np.ndarray, coefficients: np.ndarray, unit: np.ndarray,
                  height: float):
    """c, dc/dphi, d2c/dphi2 (P, 3) of the Fourier curve at phi (P,) rad: coefficients
    (K, 2, 3) in units ``unit`` (3,) m, lifted by height (m)."""
    k = np.arange(1, len(coefficients) + 1)
    arg = np.outer(phi, k)  # (P, K)
    a, b = coefficients[:, 0, :] * unit, coefficients[:, 1, :] * unit  # (K, 3), m
    cos, sin = np.cos(arg), np.sin(arg)
    c = cos @ a + sin @ b
    dc = (-sin * k) @ a + (cos * k) @ b
    d2c = (-cos * k**2) @ a + (-sin * k**2) @ b
    c[:, 2] += height
    return c, dc, d2c


def draw_coefficients(rng: np.random.Generator, harmonics: int) -> np.ndarray:
    """Coefficients (K, 2, 3) of one curve: the first harmonic an ellipse of semi-axes 1 and
    0.4-1 in a random orientation, every harmonic's other entries normal with std 0.3 / k
    (x, y) and 0.5 / k (z): smooth, with the curvature bounded by the acceptance check."""
    k = np.arange(1, harmonics + 1)[:, None, None]
    coef = rng.normal(0.0, 1.0, (harmonics, 2, 3)) * np.array([0.3, 0.3, 0.5]) / k
    angle, aspect = rng.uniform(0.0, 2 * np.pi), rng.uniform(0.4, 1.0)
    coef[0, :, :2] = [[np.cos(angle), np.sin(angle)],
                      [-aspect * np.sin(angle), aspect * np.cos(angle)]]
    return coef


def _acceptable(coefficients: np.ndarray, unit: np.ndarray, speed: float, max_acc: float,
                max_climb_deg: float) -> bool:
    """The curve's acceleration at the path speed (m/s) stays below max_acc (m/s^2), its
    slope below max_climb_deg, and it has no near-cusp (|c'| >= 20 % of its mean)."""
    phi = np.linspace(0.0, 2 * np.pi, GRID, endpoint=False)
    _, dc, d2c = fourier_curve(phi, coefficients, unit, 0.0)
    rate = np.linalg.norm(dc, axis=1)
    curvature = np.linalg.norm(np.cross(dc, d2c), axis=1) / rate**3
    slope = np.degrees(np.arcsin(np.clip(np.abs(dc[:, 2]) / rate, 0.0, 1.0)))
    return (rate.min() >= 0.2 * rate.mean() and speed**2 * curvature.max() <= max_acc
            and slope.max() <= max_climb_deg)


def _strata(rng: np.random.Generator, n: int, lo: float, hi: float) -> np.ndarray:
    """n values in [lo, hi], one from each of n equal slices, in a random order."""
    return lo + (hi - lo) * (rng.permutation(n) + rng.uniform(0.0, 1.0, n)) / n


def design(spec: DictConfig, split: str, count: int) -> list[RandomSmoothPath]:
    """The split's paths: the same spec and seed give the same paths."""
    rng = np.random.default_rng([int(spec.seed), 0 if split == "train" else 1])
    radii = _strata(rng, count, *map(float, spec.radii))
    speeds = _strata(rng, count, *map(float, spec.speeds))
    paths = []
    for radius, speed in zip(radii, speeds):
        unit = np.array([radius, radius, float(spec.dz)])
        for _ in range(1000):
            coef = draw_coefficients(rng, int(spec.harmonics))
            phase = float(rng.uniform(0, 2 * np.pi))
            if _acceptable(coef, unit, float(speed), float(spec.max_acc),
                           float(spec.max_climb_deg)):
                paths.append(RandomSmoothPath(float(radius), float(speed), coef,
                                              dz=float(spec.dz), phase=phase))
                break
        else:
            raise ValueError(f"no random path of size {radius:.2f} m at {speed:.2f} m/s meets "
                             f"max_acc={spec.max_acc} m/s^2 and max_climb_deg="
                             f"{spec.max_climb_deg} in 1000 draws")
    return paths


def _range(unit: str) -> Rule:
    return Rule(lambda v: (len(v) == 2 and all(is_number(x) and x > 0 for x in v)
                           and v[0] <= v[1]),
                f"[lo, hi] with 0 < lo <= hi ({unit})")


NO_SHAPE = "none"  # leave_out: every shape of spec.shapes is flown


def leave_out_rule(node) -> str | None:
    """Cross rule: ``leave_out`` is NO_SHAPE or the ``_target_`` of one of ``shapes``."""
    shapes = node.get("shapes") or {}
    allowed = [NO_SHAPE, *dict.fromkeys(str(s["_target_"]) for s in shapes.values())]
    leave_out = str(node.get("leave_out", NO_SHAPE))
    if leave_out not in allowed:
        return f"leave_out={leave_out} is invalid; allowed: {', '.join(allowed)}"
    return None


def shape_flights(spec: DictConfig) -> list:
    """The references of spec.shapes (name -> a trajectory config with its own radius and
    speed), in the spec's order, but the one whose ``_target_`` is spec.leave_out: extra
    training flights along evaluation families (the leave-one-family-out models, #14).
    data=envelope has no shapes, so it instantiates no evaluation family."""
    shapes = spec.get("shapes") or {}
    leave_out = str(spec.get("leave_out", NO_SHAPE))
    return [instantiate(node, _convert_="all") for node in shapes.values()
            if str(node["_target_"]) != leave_out]


@declare(flights=integer(1), validation_flights=integer(1), duration=flight_duration(),
         speeds=_range("m/s"), radii=_range("m"), dz=in_range(0.0, 5.0, "m"),
         harmonics=integer(1), max_acc=positive("m/s^2"),
         max_climb_deg=in_range(0.0, 60.0, "deg", lo_open=True), seed=integer(0),
         inputs=one_of(*INPUT_SOURCES))
def generate(spec: DictConfig) -> pd.DataFrame:
    """Fly spec.flights random paths for training and spec.validation_flights to validate,
    then one training flight along each of spec.shapes but spec.leave_out, each for
    spec.duration s under nominal MPC on spec.plant; one row per 2 ms sample."""
    vehicle = instantiate(spec.vehicle)
    plant = instantiate(spec.plant, _convert_="all")
    flights = [("train", k, path)
               for k, path in enumerate(design(spec, "train", int(spec.flights)))]
    flights += [("val", k, path)
                for k, path in enumerate(design(spec, "val", int(spec.validation_flights)))]
    flights += [("train", int(spec.flights) + k, path)
                for k, path in enumerate(shape_flights(spec))]
    rows = []
    for split, k, path in flights:
        mpc = instantiate(spec.mpc, _convert_="all")(model=NominalModel(vehicle), vehicle=vehicle)
        log.info(f"flying {split} {path.name} {k}: size {path.radius:.2f} m, "
                 f"{path.speed:.2f} m/s for {spec.duration} s")
        t, x, u, rotors = record_flight(plant, mpc, path, float(spec.duration),
                                        str(spec.get("inputs", "commanded")))
        rows.append(flight_frame(f"{split}{k}_{path.name}_r{path.radius:.3g}_v{path.speed:.3g}",
                                 split, path.radius, path.speed, t, x, u, plant, rotors))
    return pd.concat(rows, ignore_index=True)


generate.plant_interfaces = ("sampled",)  # type: ignore[attr-defined]
generate.__config_cross__ = leave_out_rule  # type: ignore[attr-defined]
