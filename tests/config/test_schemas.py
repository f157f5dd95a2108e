"""One declaration per setting: every structured config agrees with its target's signature,
and a nominal-model run never imports torch or scikit-learn."""

from __future__ import annotations

import dataclasses
import subprocess
import sys

import pytest
from hydra.core.config_store import ConfigStore
from hydra.utils import get_object
from omegaconf import MISSING, OmegaConf

from knode_bench.config import schema
from knode_bench.config.structured import signature_defaults
from tests.conftest import ROOT

pytestmark = pytest.mark.unit

# Parameters a task passes at run time (not config keys), and config-only keys.
RUNTIME_ONLY = {"model", "vehicle", "force", "progress"}
CONFIG_ONLY = {"_target_", "_partial_", "_recursive_", "display", "name"}


def registered_schemas() -> list[tuple[str, type]]:
    schema.register_configs()
    out = []
    repo = ConfigStore.instance().repo
    for group, entries in repo.items():
        if not isinstance(entries, dict):
            continue
        for name, node in entries.items():
            if name.endswith("_schema.yaml"):
                out += _with_targets(f"{group}/{name}", node.node)
    return out


def _with_targets(name: str, node) -> list[tuple[str, object]]:
    """The node and every nested node that has a _target_ (e.g. mpc.weights)."""
    found = [(name, node)] if "_target_" in node and not OmegaConf.is_missing(node, "_target_") \
        else []
    for key in node.keys():
        child = node._get_node(key)
        if OmegaConf.is_dict(child) and not child._is_missing() and not child._is_none():
            found += _with_targets(f"{name}:{key}", child)
    return found


SCHEMAS = registered_schemas()


def test_every_component_schema_is_checked():
    names = {n for n, _ in SCHEMAS}
    assert len(SCHEMAS) >= 15 and "mpc/mpc_schema.yaml" in names and "model/knode_schema.yaml" in names


@pytest.mark.parametrize("name,node", SCHEMAS, ids=[n for n, _ in SCHEMAS])
def test_schema_matches_its_targets_signature(name, node):
    """Every key is a parameter of the target (or config-only metadata) and every default the
    target declares is the schema's default too (interpolations aside)."""
    target = get_object(node["_target_"])
    params = signature_defaults(target)
    keys = set(node.keys())
    assert keys - CONFIG_ONLY <= set(params), f"{name}: keys the target does not take: " \
        f"{sorted(keys - CONFIG_ONLY - set(params))}"
    for key, default in params.items():
        if key in RUNTIME_ONLY or key not in node:
            continue
        value = node._get_node(key)._value()
        if default is MISSING or (isinstance(value, str) and value.startswith("${")):
            continue  # no runtime default, or one the config interpolates
        got = OmegaConf.to_container(node[key]) if OmegaConf.is_config(node[key]) else node[key]
        if isinstance(default, tuple):
            default = list(default)
        if dataclasses.is_dataclass(default) or (default is None and isinstance(got, dict)):
            continue  # a nested component (checked as its own schema)
        assert got == default, f"{name}.{key}: schema {got!r} != runtime default {default!r}"


def test_the_cli_and_the_python_api_run_the_same_solver():
    from knode_bench.control.solvers import RTISolver

    from tests.conftest import compose_cfg

    cfg = compose_cfg("closed_loop")
    runtime = RTISolver()
    for key in ("qp_solver", "iterations", "jit", "riccati", "hold_residual_jacobian",
                "compiled_residual"):
        assert cfg.mpc.solver[key] == getattr(runtime, key), key


@pytest.mark.integration
def test_a_nominal_run_imports_neither_torch_nor_sklearn(tmp_path):
    code = f"""
import sys
from tests.conftest import compose_cfg
from tasks.closed_loop import BODY
from knode_bench.experiments.jobs import run_job
cfg = compose_cfg("closed_loop", ["duration=0.2", "rrd=false", "progress=false",
                                  "output_dir={tmp_path / 'out'}"])
assert run_job(cfg, BODY)["status"] == "ok"
heavy = sorted(m for m in ("torch", "sklearn", "rotorpy") if m in sys.modules)
print("heavy:", heavy)
assert not heavy, heavy
"""
    proc = subprocess.run([sys.executable, "-c", code], cwd=ROOT, capture_output=True,
                          text=True, timeout=300)
    assert proc.returncode == 0, proc.stderr[-2000:]
    assert "heavy: []" in proc.stdout


def test_generated_schemas_pickle_by_reference():
    """Schemas made by builds() are importable by name, so sweep results coming back from a
    worker do not overwrite them in the launching process (cloudpickle re-applies a class it
    sent by value), and the pipeline can register them again for its next study."""
    import pickle

    import cloudpickle

    from knode_bench.config import schema

    generated = [v for v in vars(schema).values() if isinstance(v, type)
                 and dataclasses.is_dataclass(v) and v.__module__ == schema.__name__]
    assert schema.MPCConf in generated and schema.VehicleConf in generated
    for cls in generated:
        assert pickle.loads(pickle.dumps(cls)) is cls
        assert pickle.loads(cloudpickle.dumps(cls)) is cls
    first = dataclasses.fields(schema.MPCConf)[0]
    assert first.default_factory is dataclasses.MISSING
    schema.register_configs()  # again: idempotent
