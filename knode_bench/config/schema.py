"""Structured-config schemas registered in Hydra's ConfigStore (BenchMARL style).

Every option YAML in ``conf/<group>/`` starts from one of these schemas (its defaults list
names ``<group>_schema`` or a more specific one), so a misspelt key fails at composition.
``???`` marks choices with no sensible default. Component schemas are generated from the
runtime classes' signatures (``builds``); the composite ones below (MPC, learned models,
data specs) are checked against their targets' signatures by a test. Task schemas carry
their value rules (``rules``, ``cross``) and the plant interfaces they can fly.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any, ClassVar, List, Mapping, Optional, Sequence

from hydra.core.config_store import ConfigStore
from hydra.utils import get_object
from omegaconf import MISSING, DictConfig, OmegaConf

from knode_bench.config.resolvers import register_resolvers
from knode_bench.config.checks import (Rule, event_rule as _event_rule, flight_duration, integer,
                                       list_of, is_multiple as _multiple, one_of, optional,
                                       positive)
from knode_bench.config.schema_data import (CascadeDataConf, DataConf, EnvelopeDataConf,
                                            RealDataConf)
from knode_bench.config.structured import (budgeted, builds, make_importable,
                                           signature_defaults)



# Component schemas generated from the runtime signatures (config/structured.py): the
# runtime class is the one declaration of every default.
P = "knode_bench."
VehicleConf = builds(P + "physics.params.VehicleParams")
DragConf = builds(P + "physics.params.DragParams")
RotationalMismatchConf = builds(P + "physics.params.RotationalMismatch")
# plant.mismatch is typed: a rotational level (conf/rotational/) may set any of its keys
PlantConf = builds(P + "plants.sim.SimulatedPlant", vehicle=(Any, "${vehicle}"), drag=(Any, None),
                   mismatch=(Optional[RotationalMismatchConf], None))
TrajConf = builds(P + "trajectories.base.PathReference", radius=(float, "${radius}"),
                  speed=(float, "${speed}"))


def _family_confs() -> dict[str, type]:
    """A schema per exported path family (``knode_bench.trajectories.__all__``) whose
    constructor adds keys to PathReference's (its signature, with PathReference's keys that
    it passes on through ``**kwargs``: signature_defaults). Stored as
    ``traj/<family name>_schema``; a family without keys of its own uses ``traj_schema``."""
    import importlib

    base_cls = get_object(P + "trajectories.base.PathReference")
    base = set(signature_defaults(base_cls))
    package = importlib.import_module(P + "trajectories")
    confs = {}
    for export in package.__all__:
        cls = getattr(package, export)
        if (isinstance(cls, type) and issubclass(cls, base_cls)
                and set(signature_defaults(cls)) - base):
            confs[cls.name] = builds(P + f"trajectories.{export}", radius=(float, "${radius}"),
                                     speed=(float, "${speed}"))
    return confs


TRAJ_FAMILY_CONFS = _family_confs()
globals().update({conf.__name__: conf for conf in TRAJ_FAMILY_CONFS.values()})
WeightsConf = builds(P + "control.ocp.CostWeights")
RTISolverConf = builds(P + "control.solvers.RTISolver")
NLPSolverConf = builds(P + "control.solvers.NLPSolver")
NominalModelConf = builds(P + "models.NominalModel", vehicle=(Any, "${vehicle}"),
                          display=(Any, None))
OracleModelConf = builds(P + "models.OracleModel", vehicle=(Any, "${vehicle}"),
                         drag=(Any, "${drag}"), display=(Any, None))
# +train_epochs=N (a top-level key; conf/quick.yaml sets it) replaces every KNODE model's
# epochs, e.g. for quick runs; unset, the runtime default (or the model YAML's own number)
_KNODE_TRAINING = P + "training.knode.KNODETraining"
KNODETrainingConf = builds(_KNODE_TRAINING, epochs=(int, budgeted(
    "train_epochs", signature_defaults(get_object(_KNODE_TRAINING))["epochs"])))
RotorPyPlantConf = builds(P + "plants.rotorpy.RotorPyPlant")
LabConf = builds(P + "plants.lab.Lab")
RotorPyMotorPlantConf = builds(P + "plants.rotorpy_motors.RotorPyMotorPlant")
RecordedPlantConf = builds(P + "plants.recorded.RecordedPlant")
NanodronePlantConf = builds(P + "plants.nanodrone_plant.NanodronePlant", root=(str, MISSING))
HoldPredictorConf = builds(P + "models.multistep.HoldPredictor", display=(Any, None))
RigidBodyPredictorConf = builds(P + "models.multistep.RigidBodyPredictor",
                                vehicle=(Any, "${vehicle}"), display=(Any, None))
MocapConf = builds(P + "sensors.mocap.MotionCapture")
TranslationalWeightsConf = builds(P + "control.ocp.TranslationalWeights")
AccelerationCommandConf = builds(P + "control.ocp.acceleration_command")


# the model and vehicle are passed in at run time (_partial_); the actuation is the cascade's
MPCConf = builds(P + "control.mpc.MPC", exclude=("model", "vehicle", "actuation"),
                 _partial_=(bool, True), weights=(Any, WeightsConf), solver=(Any, MISSING),
                 motor=(Any, None))
FirstOrderMotorConf = builds(P + "control.motor.FirstOrderMotor")


@dataclass
class ArchitectureConf:
    inputs: List[str] = MISSING  # state/input names the residual sees
    outputs: List[str] = MISSING  # state-derivative components it adds to
    hidden: List[int] = field(default_factory=lambda: [64, 16])
    activation: str = "tanh"


@dataclass
class LearnedModelConf:
    """Keys every learned model shares; built by its _target_ (load or train)."""

    _target_: str = MISSING
    _recursive_: bool = False
    name: str = MISSING
    vehicle: Any = "${vehicle}"
    checkpoint: Optional[str] = None  # a model file; null = build (or reuse) from the config
    seed: int = "${seed}"  # type: ignore[assignment]
    data: Any = MISSING
    base: Any = None  # physics part (config with _target_); null = the 12-D nominal model
    display: Any = None  # {label, mpc_label, colour, note, recipe, differs}: report only, no hash


@dataclass
class KNODEModelConf(LearnedModelConf):
    _target_: str = "knode_bench.training.build.knode_model"
    name: str = "knode"
    data_fraction: float = 1.0  # of every training trajectory (sample-complexity study)
    subsample: str = "strided"  # a fraction < 1: strided | random (pairs) | prefix (samples)
    budget: str = "steps"  # a fraction < 1: the full data's gradient steps, or its epochs
    architecture: ArchitectureConf = field(default_factory=ArchitectureConf)
    training: KNODETrainingConf = field(default_factory=KNODETrainingConf)
    loss: Any = None  # null: the paper's one-step loss; or e.g. training.multistep_loss


OnlineSettingsConf = builds(P + "training.online.OnlineSettings")


@dataclass
class OnlineKNODEModelConf:
    """An offline KNODE (``offline``: a model=knode-like node, trained or reused under its
    own name) refined in flight by the learner of ``online`` (training.online)."""

    _target_: str = "knode_bench.training.online.online_knode"
    _recursive_: bool = False
    name: str = "knode_online"
    offline: Any = MISSING
    online: Any = field(default_factory=OnlineSettingsConf)
    display: Any = None


@dataclass
class GPModelConf(LearnedModelConf):
    _target_: str = "knode_bench.training.build.gp_model"
    name: str = "gp"
    inputs: List[str] = MISSING
    outputs: List[str] = MISSING
    n_points: int = 80
    restarts: int = 2
    ard: bool = False  # one RBF length scale per input (True) or one for all (paper, sklearn)


@dataclass
class CascadeMPCConf(MPCConf):
    weights: Any = field(default_factory=TranslationalWeightsConf)
    actuation: Any = field(default_factory=AccelerationCommandConf)


def _get(cfg: DictConfig, key: str) -> Any:
    return OmegaConf.select(cfg, key, default=None)



@dataclass
class TaskConf:
    """Keys every task shares.

    Class attributes (not config keys): ``rules`` for the task's own keys, ``cross`` for
    rules relating components, ``plant_interfaces`` the plants it can use (empty: decided
    by the data spec's generator).
    """

    rules: ClassVar[Mapping[str, Rule]] = {
        "seed": integer(0), "train_together": optional(list_of(integer(0), min_length=1))}
    plant_interfaces: ClassVar[Sequence[str]] = ()

    @classmethod
    def cross(cls, cfg: DictConfig) -> Optional[str]:
        """The first violated rule that relates several components, or None."""
        return None

    task: str = MISSING
    seed: int = 0
    output_dir: Optional[str] = None  # default: Hydra's run directory
    study: Optional[str] = None  # set by conf/experiment/<study>.yaml
    meta: Any = None  # the study's metadata (title, scope, report section): in no hash
    study_root: str = "outputs/studies"  # where a study's sweep directory goes
    progress: bool = True
    # a KNODE this job has to train trains with these seeds as one ensemble: how work is
    # grouped, never what it computes (in no hash; experiments.common.build_model)
    train_together: Optional[List[int]] = None
    vehicle: Any = MISSING
    drag: Any = MISSING
    plant: Any = MISSING
    # changes to the paper's recipe for the gap analysis's levels (conf/ablation/data_*.yaml,
    # inputs_velocity.yaml): keys of PAPER_RECIPE_KEYS, read by conf/data/paper.yaml and
    # conf/model/knode_paper.yaml; null = the recipe as printed
    paper_recipe: Any = None


# what a gap-analysis level may change in the paper's recipe (TaskConf.paper_recipe)
PAPER_RECIPE_KEYS = ("train", "inputs", "epochs")


FLIGHT_RULES: Mapping[str, Rule] = {
    "radius": positive("m"), "speed": positive("m/s"),
    "duration": flight_duration(), "dtw_dt": positive("s"),
    "window": optional(positive("s"))}


@dataclass
class ClosedLoopConf(TaskConf):
    rules: ClassVar[Mapping[str, Rule]] = {**TaskConf.rules, **FLIGHT_RULES}
    plant_interfaces: ClassVar[Sequence[str]] = ("sampled",)

    @classmethod
    def cross(cls, cfg: DictConfig) -> Optional[str]:
        mpc_dt, sample_dt = _get(cfg, "mpc.dt"), _get(cfg, "plant.sample_dt")
        if mpc_dt and sample_dt and not _multiple(mpc_dt, sample_dt):
            return (f"mpc.dt={mpc_dt} is invalid; allowed: a multiple of "
                    f"plant.sample_dt={sample_dt}")
        for key in ("mpc.motor.delay", "plant.motor_delay", "vehicle.motor_delay"):  # s
            delay = _get(cfg, key)
            if delay and sample_dt and not _multiple(delay, sample_dt):
                return (f"{key}={delay} is invalid; allowed: a multiple of "
                        f"plant.sample_dt={sample_dt} s")
        return _event_rule(cfg)

    task: str = "closed_loop"
    radius: float = 4.0  # m
    speed: float = 1.0  # m/s
    duration: float = 20.0  # s
    dtw_dt: float = 0.01  # s, resampling interval of the DTW metric
    rrd: bool = True  # write run.rrd
    model: Any = MISSING
    traj: Any = MISSING
    mpc: Any = MISSING
    event: Any = None  # a change of the plant in flight (conf/event/, plants/events.py)


@dataclass
class OpenLoopConf(ClosedLoopConf):
    task: str = "open_loop"
    window: Optional[float] = 1.0  # s, re-initialisation interval; null = the whole flight


@dataclass
class MultistepConf(TaskConf):
    """Open-loop prediction of recorded flights h = 1...horizon samples ahead."""

    rules: ClassVar[Mapping[str, Rule]] = {**TaskConf.rules, "horizon": integer(1),
                                           "bootstrap": integer(1),
                                           "split": one_of("test", "val"),
                                           "log_dt": positive("s"), **FLIGHT_RULES}
    plant_interfaces: ClassVar[Sequence[str]] = ("rotor_logs", "sampled")

    task: str = "multistep"
    horizon: int = 50  # samples (0.5 s at 100 Hz)
    bootstrap: int = 1000  # block-bootstrap resamples of the intervals
    split: str = "test"  # the flights predicted: test, or val (to choose a best model)
    # a sampled (simulated) plant: one nominal-MPC flight along traj, logged every log_dt
    radius: float = 4.0  # m
    speed: float = 1.0  # m/s
    duration: float = 20.0  # s
    log_dt: float = 0.01  # s, the log's sample time (the real flights': 100 Hz)
    traj: Any = None
    mpc: Any = None
    drag: Any = None
    model: Any = MISSING


@dataclass
class ImportFlightsConf(TaskConf):
    """Import a source's recorded flights into the cache as flight logs v2."""

    task: str = "import_flights"
    vehicle: Any = None
    drag: Any = None
    plant: Any = None
    source: Any = MISSING


@dataclass
class TrainConf(TaskConf):
    rules: ClassVar[Mapping[str, Rule]] = {**TaskConf.rules,
                                           "seeds": optional(list_of(integer(0), min_length=1))}
    task: str = "train"
    model: Any = MISSING
    seeds: Optional[List[int]] = None  # in one job (a KNODE's as one ensemble); null: [seed]


@dataclass
class CascadeConf(ClosedLoopConf):
    """Physical-experiment analog: MPC over the geometric controller on RotorPy."""

    plant_interfaces: ClassVar[Sequence[str]] = ("setpoint",)

    @classmethod
    def cross(cls, cfg: DictConfig) -> Optional[str]:
        """One MPC solve per mocap frame, whole inner-loop periods per frame."""
        rate = _get(cfg, "mocap.rate_hz")
        if not rate:
            return None
        inner = _get(cfg, "plant.inner_rate_hz")
        if inner and not _multiple(inner, rate, 1e-6):
            return (f"plant.inner_rate_hz={inner} is invalid; allowed: a multiple of "
                    f"mocap.rate_hz={rate}")
        dt = _get(cfg, "mpc.dt")
        if dt and not math.isclose(dt, 1.0 / rate, abs_tol=1e-6):
            return (f"mpc.dt={dt} is invalid; allowed: 1/mocap.rate_hz = {1.0 / rate:.6g} s "
                    "(one MPC solve per mocap frame)")
        return None

    task: str = "cascade"
    scenario: str = "training_circle"  # label of the test scenario (conf/scenario/)
    model_seed: int = 0  # training seed of the learned model (seed only sets the run's noise)
    # (the physical analog: ${mod:${seed},3}, its three trained models five runs each)
    radius: float = 0.5  # m
    speed: float = 0.5  # m/s
    drag: Any = None
    mocap: Any = MISSING


@dataclass
class CascadeOpenLoopConf(CascadeConf):
    plant_interfaces: ClassVar[Sequence[str]] = ("setpoint", "logs")

    task: str = "cascade_open_loop"
    window: Optional[float] = 0.5  # s, re-initialisation interval (the MPC horizon)


@dataclass
class GenerateDataConf(TaskConf):
    task: str = "generate_data"
    data: Any = MISSING


make_importable(globals(), __name__)  # the generated schemas pickle by reference

TASK_SCHEMAS: Mapping[str, type] = {
    "closed_loop": ClosedLoopConf, "open_loop": OpenLoopConf, "train": TrainConf,
    "generate_data": GenerateDataConf, "cascade": CascadeConf,
    "cascade_open_loop": CascadeOpenLoopConf, "multistep": MultistepConf,
    "import_flights": ImportFlightsConf}


def register_configs() -> None:
    """Register every schema and the config resolvers; idempotent (the keys are fixed)."""
    register_resolvers()
    cs = ConfigStore.instance()
    for task, schema in TASK_SCHEMAS.items():
        cs.store(name=f"{task}_schema", node=schema)
    cs.store(group="plant", name="rotorpy_schema", node=RotorPyPlantConf)
    cs.store(group="plant/lab", name="lab_schema", node=LabConf)
    cs.store(group="plant", name="rotorpy_motors_schema", node=RotorPyMotorPlantConf)
    cs.store(group="plant", name="recorded_schema", node=RecordedPlantConf)
    cs.store(group="plant", name="nanodrone_schema", node=NanodronePlantConf)
    cs.store(group="model", name="hold_schema", node=HoldPredictorConf)
    cs.store(group="model", name="rigid_body_schema", node=RigidBodyPredictorConf)
    cs.store(group="mocap", name="mocap_schema", node=MocapConf)
    cs.store(group="mpc", name="cascade_mpc_schema", node=CascadeMPCConf)
    cs.store(group="data", name="cascade_data_schema", node=CascadeDataConf)
    cs.store(group="data", name="envelope_data_schema", node=EnvelopeDataConf)
    cs.store(group="data", name="real_data_schema", node=RealDataConf)
    cs.store(group="vehicle", name="vehicle_schema", node=VehicleConf)
    cs.store(group="drag", name="drag_schema", node=DragConf)
    cs.store(group="plant", name="plant_schema", node=PlantConf)
    cs.store(group="model", name="nominal_schema", node=NominalModelConf)
    cs.store(group="model", name="oracle_schema", node=OracleModelConf)
    cs.store(group="model", name="knode_schema", node=KNODEModelConf)
    cs.store(group="model", name="gp_schema", node=GPModelConf)
    cs.store(group="model", name="knode_online_schema", node=OnlineKNODEModelConf)
    cs.store(group="data", name="data_schema", node=DataConf)
    cs.store(group="traj", name="traj_schema", node=TrajConf)
    for family, conf in TRAJ_FAMILY_CONFS.items():
        cs.store(group="traj", name=f"{family}_schema", node=conf)
    cs.store(group="mpc", name="mpc_schema", node=MPCConf)
    cs.store(group="mpc/solver", name="rti_schema", node=RTISolverConf)
    cs.store(group="mpc/motor", name="first_order_schema", node=FirstOrderMotorConf)
    cs.store(group="mpc/solver", name="nlp_schema", node=NLPSolverConf)
