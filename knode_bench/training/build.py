"""Learned models from config: a given model file, the cached build, or a fresh build.

``model.checkpoint=PATH`` loads that file. Otherwise the model is identified by the hash of
its resolved training setup (architecture, optimiser, seed, data spec: flights, plant,
vehicle, data-collection MPC) and looked up in ``$KNODE_BENCH_CACHE/models``; a model that
is not there yet is built (its dataset first, if needed), with a message saying so.

A new learned model reuses all of this through :func:`load_or_build`: its config factory
(the YAML's ``_target_``) gathers its settings with :func:`setup_node` and hands over a
function that trains it (docs/extending.md).
"""

from __future__ import annotations

import logging
from pathlib import Path
from typing import Callable, Optional

from hydra.utils import instantiate
from omegaconf import DictConfig, OmegaConf

from knode_bench.config.checks import (Rule, boolean, declare, field_value, in_range, integer,
                                       list_of, one_of, optional)
from knode_bench.models.io import load_model, model_file_exists, read_meta, save_model
from knode_bench.models.physical import NominalModel
from knode_bench.models.residual import ACTIVATIONS, ResidualModel
from knode_bench.records.cache import cache_root, spec_hash
from knode_bench.records.locks import exclusive, try_exclusive
from knode_bench.records.progress import Progress
from knode_bench.training.data import cached_content_hash, dataset_meta_path, load_or_generate
from knode_bench.training.knode import BUDGETS, SUBSAMPLES

log = logging.getLogger(__name__)
MODEL_VERSION = "1"
FRACTION_KEYS = ("subsample", "budget")  # how a data fraction < 1 is drawn and trained


def _setup(cfg: DictConfig) -> dict:
    """The training setup: the resolved model config without checkpoint and Hydra keys."""
    node = OmegaConf.to_container(cfg, resolve=True)
    whole = float(node.get("data_fraction", 1.0)) >= 1.0
    return {k: v for k, v in node.items() if k != "checkpoint" and not k.startswith("_")
            and not (k in ("base", "loss") and v is None)  # the 12-D nominal, the one-step
            # loss (the hashes of models trained before either was a setting)
            and not (whole and k in FRACTION_KEYS)}  # no effect on the full data (old hashes)


def model_key(kind: str, cfg: DictConfig) -> str:
    return spec_hash(_setup(cfg), salt=f"{kind}-v{MODEL_VERSION}")


def cached_model_path(kind: str, cfg: DictConfig) -> Path:
    """Where the cache keeps the model of this training setup (stem of the .npz/.json)."""
    return cache_root() / "models" / f"{cfg.name}_{model_key(kind, cfg)}"


def base_model(cfg: DictConfig):
    """The physics part of a hybrid model: cfg.base (by _target_), or the 12-D nominal model."""
    vehicle = instantiate(cfg.vehicle)
    return instantiate(cfg.base, vehicle=vehicle) if cfg.get("base") else NominalModel(vehicle)


def setup_node(**settings) -> DictConfig:
    """The config node of a learned model from its factory's arguments (a null base or loss
    is left out: the 12-D nominal model and the one-step loss, as in the hashes of earlier
    model files)."""
    for key in ("base", "loss"):
        if settings.get(key) is None:
            settings.pop(key, None)
    return OmegaConf.create(settings)


def residual_names(node) -> Optional[str]:
    """Cross rule of every residual model: its inputs are features and its outputs states
    of its base model's layout (``base._target_``'s ``layout``; default the 12-D model)."""
    from hydra.utils import get_object

    base = field_value(node, "base")
    layout = (get_object(base["_target_"]) if base else NominalModel).layout
    key = "architecture." if field_value(node, "architecture") is not None else ""
    inputs, outputs = field_value(node, f"{key}inputs"), field_value(node, f"{key}outputs")
    for name, given, allowed in (("inputs", inputs, layout.features),
                                 ("outputs", outputs, layout.state)):
        if given is not None and (not given or not set(given) <= set(allowed)):
            return (f"{key}{name}=[{', '.join(map(str, given))}] is invalid; allowed: a "
                    f"non-empty list of {', '.join(allowed)}")
    return None


CHECKPOINT = optional(Rule(model_file_exists, "an existing model file (.npz + .json written by "
                                              "tasks.train)"))


def load_or_build(kind: str, cfg: DictConfig, build: Callable[[], tuple[ResidualModel, dict]],
                  force: bool = False) -> ResidualModel:
    """The model of this setup: cfg.checkpoint, else the cached file, else ``build()``
    (model, extra metadata for the file), saved to the cache first."""
    vehicle = instantiate(cfg.vehicle)
    base = base_model(cfg)
    if cfg.get("checkpoint"):  # load_model names the file and the problem if it is bad
        return load_model(Path(cfg.checkpoint), vehicle, expect_kind=kind, base=base)
    key = model_key(kind, cfg)
    path = cached_model_path(kind, cfg)
    with exclusive(path):  # concurrent workers: one builds, the others wait and load
        return _cached_or_built(kind, cfg, build, force, key, path, vehicle, base)


def _cached_or_built(kind, cfg, build, force, key, path, vehicle, base) -> ResidualModel:
    if path.with_suffix(".json").exists() and not force:
        built_on = read_meta(path).get("dataset_hash")
        current = cached_content_hash(cfg.data)
        if current is None or built_on == current:
            model = load_model(path, vehicle, expect_kind=kind, base=base)
            # a process may reuse it while neither its file nor the dataset's changes
            model.source_files = (*model.source_files, dataset_meta_path(cfg.data))
            return model
        log.info(f"model {cfg.name} ({key}) was trained on dataset content {built_on}, but the "
                 f"cached dataset is now {current}: rebuilding it")
    log.info(f"model {cfg.name} ({key}) is not built yet for this training setup: "
             f"{'re' if force else ''}building it -> {path}.npz")
    model, extra = build()
    save_model(model, path, {"config_hash": key, **extra,
                             "setup": _setup(cfg)})
    return load_model(path, vehicle, expect_kind=kind, base=base)


def _build_together(cfg: DictConfig, seeds: list[int], force: bool, progress: bool):
    """Train the KNODE models of ``cfg`` for every seed of ``seeds`` that its cache lacks
    (all of them with ``force``) as one vectorised ensemble (training.knode.
    train_knode_ensemble), save each under its own training setup's cache entry, and return
    the build of ``cfg.seed``'s (model, metadata), for :func:`load_or_build`. The other
    seeds' entries are locked while they train; one that another process holds is left to
    it (no wait, so two such builds never wait on each other)."""
    from contextlib import ExitStack

    from knode_bench.training.knode import train_knode_ensemble  # torch: only when training

    own = int(cfg.seed)
    others = {}  # seed -> (its training setup, its cache stem)
    for s in sorted(set(int(v) for v in seeds) - {own}):
        node = cfg.copy()
        node.seed = s
        others[s] = (node, cached_model_path("KNODEModel", node))
    with ExitStack() as stack:
        todo = [s for s, (_, path) in others.items()
                if stack.enter_context(try_exclusive(path))
                and (force or not path.with_suffix(".json").exists())]
        name, arch = str(cfg.name), cfg.architecture
        dataset = load_or_generate(cfg.data)
        members = [own, *todo]
        results = train_knode_ensemble(
            dataset, instantiate(cfg.vehicle), list(arch.inputs), list(arch.outputs),
            list(arch.hidden), arch.activation, instantiate(cfg.training), members, name,
            Progress(f"train {name} seed{'s' if len(members) > 1 else ''} "
                     f"{', '.join(map(str, members))}", progress),
            float(cfg.data_fraction), base_model(cfg), str(cfg.subsample), str(cfg.budget),
            instantiate(cfg.loss) if cfg.get("loss") else None)
        built = {}
        for s, res in zip(members, results):
            log.info(f"trained {name} seed {s} in {res.seconds:.1f} s (an ensemble of "
                     f"{len(members)}: its wall time per member), best validation loss "
                     f"{res.best_val:.4e}")
            built[s] = (res.model, {"dataset_hash": dataset.content_hash,
                                    "train_seconds": res.seconds, "best_val_loss": res.best_val,
                                    "seed": s, "history": res.history,
                                    "trained_with": members})
        for s in todo:
            node, path = others[s]
            save_model(built[s][0], path, {"config_hash": model_key("KNODEModel", node),
                                           **built[s][1], "setup": _setup(node)})
    return built[own]


@declare(checkpoint=CHECKPOINT, data_fraction=in_range(0, 1, lo_open=True),
         subsample=one_of(*SUBSAMPLES), budget=one_of(*BUDGETS),
         **{"architecture.hidden": list_of(integer(1)),
            "architecture.activation": one_of(*ACTIVATIONS)})
def knode_model(name: str, vehicle: DictConfig, checkpoint, seed: int, data_fraction: float,
                subsample: str, budget: str, architecture: DictConfig, training: DictConfig,
                data: DictConfig, base: Optional[DictConfig] = None,
                loss: Optional[DictConfig] = None, force: bool = False,
                progress: bool = True, together: Optional[list] = None) -> ResidualModel:
    """KNODE (Sec. III-D): train an MLP residual on the data spec's flights, or reuse it.

    ``data_fraction`` < 1 (Table I): ``subsample`` and ``budget`` say how the fraction is
    drawn and trained (training.knode.fraction_pairs, epochs_for); on the full data they do
    nothing and are left out of the model's training setup (its hash: FRACTION_KEYS).
    ``together``: other seeds of the same setup to train with this one, as one ensemble,
    when this one has to be built (those the cache lacks; every one with ``force``); each
    member keeps its own cache entry and equals its lone training. A runtime argument, in no
    hash: the train task passes it for ``seeds=[...]``. ``loss``: the training loss (a
    node with a _target_, e.g. training.multistep_loss.MultiStepLoss); null: the paper's
    one-step loss."""
    cfg = setup_node(name=name, vehicle=vehicle, checkpoint=checkpoint, seed=seed,
                     data_fraction=data_fraction, subsample=subsample, budget=budget,
                     architecture=architecture, training=training, data=data, base=base,
                     loss=loss)
    return load_or_build("KNODEModel", cfg,
                         lambda: _build_together(cfg, list(together or []), force, progress),
                         force)


knode_model.__config_cross__ = residual_names  # type: ignore[attr-defined]
# a loaded model is immutable: a process reuses it per node (experiments.common.build_node),
# unless the node asks for a rebuild
knode_model.reusable = lambda node: not node.get("force")  # type: ignore[attr-defined]


@declare(checkpoint=CHECKPOINT, n_points=integer(1), restarts=integer(0), ard=boolean())
def gp_model(name: str, vehicle: DictConfig, checkpoint, seed: int, inputs, outputs,
             n_points: int, restarts: int, data: DictConfig, ard: bool = False,
             base: Optional[DictConfig] = None, force: bool = False,
             progress: bool = True) -> ResidualModel:
    """GP baseline (Sec. III-E): fit the GP residual on the data spec's flights, or reuse it."""
    cfg = setup_node(name=name, vehicle=vehicle, checkpoint=checkpoint, seed=seed,
                     inputs=inputs, outputs=outputs, n_points=n_points, restarts=restarts,
                     data=data, ard=bool(ard), base=base)

    def build():
        from knode_bench.training.gp import fit_gp  # scikit-learn: only when fitting

        dataset = load_or_generate(cfg.data)
        # the samples of one held input (the data's MPC step); recorded flights: each sample
        hold = (int(round(cfg.data.mpc.dt / dataset.sample_dt)) if cfg.data.get("mpc")
                else 1)
        model, seconds, _ = fit_gp(dataset, instantiate(cfg.vehicle), list(inputs), list(outputs),
                                   int(n_points), int(restarts), int(seed), hold, name,
                                   ard=bool(ard), base=base_model(cfg))
        log.info(f"fitted {name} on {n_points} points in {seconds:.1f} s")
        return model, {"dataset_hash": dataset.content_hash, "train_seconds": seconds,
                       "seed": int(seed)}

    return load_or_build("GPModel", cfg, build, force)


gp_model.__config_cross__ = residual_names  # type: ignore[attr-defined]
gp_model.reusable = knode_model.reusable  # type: ignore[attr-defined]
