"""Training data from real flights (``data=nanodrone``): the imported flights of the plant's
train and val splits as a dataset on the quaternion layout (physics.layout.QUATERNION_LAYOUT).

u = [thrust, moments] comes from the recorded rotor speeds through the vehicle's mixer
(physics.quaternion.rotor_wrench). Repeated state rows (a group of signals that had no new
message when the logs were resampled) would be one-step pairs with a zero increment: they
are filled by linear interpolation between their neighbours, the quaternion renormalised
(plants.nanodrone.fill_repeats). The rows go to the dataset cache only, never into the project.
"""

from __future__ import annotations

import logging

import numpy as np
import pandas as pd
from hydra.utils import instantiate
from omegaconf import DictConfig

from knode_bench.physics.layout import INPUT_NAMES, QUATERNION_LAYOUT
from knode_bench.physics.quaternion import rotor_wrench
from knode_bench.plants.nanodrone import fill_repeats
from knode_bench.records.flight_log import ROTOR_SPEEDS

log = logging.getLogger(__name__)
STATE = QUATERNION_LAYOUT.state  # a v2 log's state columns, in the layout's order


def generate(spec: DictConfig) -> tuple[pd.DataFrame, object]:
    """One row per sample of every train and val flight of spec.plant: traj_id (the
    flight's stem), split, t (s), the 13 states and the 4 inputs [N, N*m]."""
    vehicle = instantiate(spec.vehicle)
    plant = instantiate(spec.plant, _convert_="all")
    rows = []
    for split in ("train", "val"):
        for stem, flight in plant.flights(split).items():
            rep = flight["state_repeat"].to_numpy(bool)
            x = flight[list(STATE)].to_numpy(float)
            if spec.fill_repeats:
                x = fill_repeats(x, rep)
            u = rotor_wrench(flight[list(ROTOR_SPEEDS)].to_numpy(float), vehicle)
            frame = pd.DataFrame(x, columns=list(STATE))
            for j, name in enumerate(INPUT_NAMES):
                frame[name] = u[:, j]
            frame.insert(0, "t", flight["t"].to_numpy(float))
            frame.insert(0, "speed", np.nan)
            frame.insert(0, "radius", np.nan)
            frame.insert(0, "split", split)
            frame.insert(0, "traj_id", stem)
            log.info(f"{split} flight {stem}: {len(frame)} samples, {int(rep.sum())} repeated "
                     f"state rows {'interpolated' if spec.fill_repeats else 'kept'}")
            rows.append(frame)
    return pd.concat(rows, ignore_index=True), QUATERNION_LAYOUT


generate.plant_interfaces = ("rotor_logs",)  # type: ignore[attr-defined]
