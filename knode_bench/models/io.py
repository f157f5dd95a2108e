"""Model files without pickles: weights as .npz (allow_pickle=False) plus JSON metadata.

A model file is the pair ``<stem>.npz`` + ``<stem>.json``. The JSON holds the format
version, the model kind, the state/input layout, the residual's inputs/outputs, the
architecture, the array names and shapes, and the training-config and dataset hashes.
Loading checks all of it and fails with one message naming the file and the mismatch.
"""

from __future__ import annotations

import json
import os
from pathlib import Path
from typing import Any

import numpy as np

from typing import Optional

from knode_bench.models.base import DynamicsModel
from knode_bench.models.physical import NominalModel
from knode_bench.models.residual import GPModel, KNODEModel, ResidualModel, ResidualSpec
from knode_bench.physics.params import VehicleParams

FORMAT = "knode-bench-model/1"


class ModelFileError(ValueError):
    """A model file that is missing, corrupted, or made for another model or layout."""


def _stem(path: Path) -> Path:
    path = Path(path)
    return path.with_suffix("") if path.suffix in (".npz", ".json") else path


def save_model(model: ResidualModel, path: Path, extra: dict[str, Any]) -> Path:
    """Write <stem>.npz and <stem>.json atomically; returns the .npz path."""
    stem = _stem(path)
    stem.parent.mkdir(parents=True, exist_ok=True)
    arrays = model.arrays()
    meta = {
        "format": FORMAT, "kind": type(model).__name__, "name": model.name,
        "layout": model.layout.as_dict(), "base": type(model.base).__name__,
        "residual": model.spec.as_dict(),
        "arrays": {k: list(np.shape(v)) for k, v in arrays.items()}, **extra,
    }
    if isinstance(model, KNODEModel):
        meta["architecture"] = {"layers": len(model.layers), "activation": model.act,
                                "hidden": [int(W.shape[0]) for W, _ in model.layers[:-1]]}
    tmp_npz = stem.parent / f".{stem.name}.{os.getpid()}.npz"
    np.savez(tmp_npz, **arrays)
    os.replace(tmp_npz, stem.with_suffix(".npz"))
    tmp_json = stem.parent / f".{stem.name}.{os.getpid()}.json"
    tmp_json.write_text(json.dumps(meta, indent=2, default=str))
    os.replace(tmp_json, stem.with_suffix(".json"))
    return stem.with_suffix(".npz")


def read_meta(path: Path) -> dict:
    stem = _stem(path)
    meta_path = stem.with_suffix(".json")
    if not meta_path.exists() or not stem.with_suffix(".npz").exists():
        raise ModelFileError(f"model file {stem}.npz/.json not found; allowed: a path written by "
                             "tasks.train (both files)")
    try:
        meta = json.loads(meta_path.read_text())
    except json.JSONDecodeError as exc:
        raise ModelFileError(f"{meta_path}: not valid JSON ({exc.msg})") from exc
    if meta.get("format") != FORMAT:
        raise ModelFileError(f"{meta_path}: format {meta.get('format')!r}, expected {FORMAT!r}")
    return meta


def load_model(path: Path, vehicle: VehicleParams, expect_kind: str | None = None,
               base: Optional[DynamicsModel] = None) -> ResidualModel:
    """Load a model file, checking kind, layout (that of ``base``) and array shapes.

    ``base`` is the physics part the config asks for (default: the 12-D nominal model).
    """
    stem = _stem(path)
    meta = read_meta(stem)
    base = base if base is not None else NominalModel(vehicle)
    if expect_kind and meta["kind"] != expect_kind:
        raise ModelFileError(f"{stem}.json holds a {meta['kind']}, but this config needs a "
                             f"{expect_kind}")
    if meta["layout"] != base.layout.as_dict():
        raise ModelFileError(f"{stem}.json was made for state layout {meta['layout']}, "
                             f"not {base.layout.as_dict()} (model.base: {type(base).__name__})")
    try:
        with np.load(stem.with_suffix(".npz"), allow_pickle=False) as npz:
            arrays = {k: npz[k] for k in npz.files}
    except Exception as exc:  # zipfile/np errors for a corrupted file
        raise ModelFileError(f"{stem}.npz: cannot be read ({type(exc).__name__}: {exc})") from exc
    for key, shape in meta["arrays"].items():
        if key not in arrays or list(arrays[key].shape) != shape:
            raise ModelFileError(f"{stem}.npz: array {key!r} missing or not of shape {shape}")
    res = meta["residual"]
    spec = ResidualSpec(tuple(res["inputs"]), tuple(res["outputs"]), arrays["in_offset"],
                        arrays["in_scale"], arrays["out_scale"])
    if meta["kind"] not in _LOADERS:
        raise ModelFileError(f"{stem}.json: unknown model kind {meta['kind']!r}; allowed: "
                             f"{', '.join(_LOADERS)}")
    model = _LOADERS[meta["kind"]](vehicle, spec, arrays, meta, base)
    if meta.get("train_seconds") is not None:
        model.train_seconds = float(meta["train_seconds"])
    return model


def _load_knode(vehicle, spec, arrays, meta, base) -> KNODEModel:
    layers = [(arrays[f"W{k}"], arrays[f"b{k}"]) for k in range(meta["architecture"]["layers"])]
    return KNODEModel(vehicle, spec, layers, meta["architecture"]["activation"], meta["name"],
                      base)


def _load_gp(vehicle, spec, arrays, meta, base) -> GPModel:
    return GPModel(vehicle, spec, arrays["X"], arrays["alpha"], arrays["length_scale"],
                   float(arrays["constant"][0]), arrays["y_mean"], arrays["y_std"], meta["name"],
                   base)


_LOADERS = {"KNODEModel": _load_knode, "GPModel": _load_gp}
