"""Model files without pickles: weights as .npz (allow_pickle=False) plus JSON metadata.

A model file is the pair ``<stem>.npz`` + ``<stem>.json``. The JSON holds the format
version, the model kind (its class name) and class (its dotted import path), the
state/input layout, the residual's inputs/outputs, the model's own metadata
(``file_meta()``, e.g. the KNODE architecture), the array names and shapes, and the
training-config and dataset hashes. Loading checks all of it and fails with one message
naming the file and the mismatch. The class is the registry: the file names it, and the
class rebuilds itself from the arrays (``ResidualModel.from_arrays``), so a model defined
outside this package loads like the built-in ones.
"""

from __future__ import annotations

import importlib
import json
import os
from pathlib import Path
from typing import Any, Optional

import numpy as np

from knode_bench.models.base import DynamicsModel
from knode_bench.models.physical import NominalModel
from knode_bench.models import residual
from knode_bench.models.residual import ResidualModel, ResidualSpec
from knode_bench.physics.params import VehicleParams

FORMAT = "knode-bench-model/1"


class ModelFileError(ValueError):
    """A model file that is missing, corrupted, or made for another model or layout."""


def _stem(path: Path) -> Path:
    path = Path(path)
    return path.with_suffix("") if path.suffix in (".npz", ".json") else path


def model_file_exists(path: Any) -> bool:
    """Both files of a model file exist (``path``: the stem, the .npz or the .json)."""
    stem = _stem(Path(str(path)))
    return stem.with_suffix(".npz").exists() and stem.with_suffix(".json").exists()


def class_path(cls: type) -> str:
    return f"{cls.__module__}.{cls.__qualname__}"


def model_class(meta: dict, where: str) -> type:
    """The class a model file names: its dotted ``class``, or (files before it was written)
    the built-in class of that ``kind``."""
    dotted = meta.get("class") or f"{residual.__name__}.{meta.get('kind')}"
    module, _, name = dotted.rpartition(".")
    try:
        cls = getattr(importlib.import_module(module), name)
    except (ImportError, AttributeError, ValueError):
        raise ModelFileError(f"{where}: model class {dotted!r} cannot be imported; allowed: a "
                             "ResidualModel subclass importable here (is its module on "
                             "PYTHONPATH?)") from None
    if not (isinstance(cls, type) and issubclass(cls, ResidualModel)):
        raise ModelFileError(f"{where}: {dotted!r} is not a ResidualModel")
    return cls


def save_model(model: ResidualModel, path: Path, extra: dict[str, Any]) -> Path:
    """Write <stem>.npz and <stem>.json atomically; returns the .npz path."""
    stem = _stem(path)
    stem.parent.mkdir(parents=True, exist_ok=True)
    arrays = model.arrays()
    meta = {
        "format": FORMAT, "kind": type(model).__name__, "class": class_path(type(model)),
        "name": model.name,
        "layout": model.layout.as_dict(), "base": type(model.base).__name__,
        "residual": model.spec.as_dict(),
        "arrays": {k: list(np.shape(v)) for k, v in arrays.items()}, **model.file_meta(),
        **extra,
    }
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
    model = model_class(meta, f"{stem}.json").from_arrays(vehicle, spec, arrays, meta, base)
    if meta.get("train_seconds") is not None:
        model.train_seconds = float(meta["train_seconds"])
    model.source_files = (stem.with_suffix(".npz"), stem.with_suffix(".json"))  # read from
    return model
