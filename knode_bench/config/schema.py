"""Structured-config schemas registered in Hydra's ConfigStore (BenchMARL style).

Every option YAML in ``conf/<group>/`` starts from one of these schemas (its defaults list
names ``<group>_schema`` or a more specific one), so a misspelt key fails at composition.
``???`` marks choices with no sensible default.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, Dict, List, Optional

from hydra.core.config_store import ConfigStore
from omegaconf import MISSING


@dataclass
class VehicleConf:
    _target_: str = "knode_bench.physics.params.VehicleParams"
    mass: float = MISSING  # kg
    Jxx: float = MISSING  # kg*m^2
    Jyy: float = MISSING  # kg*m^2
    Jzz: float = MISSING  # kg*m^2
    arm_length: float = MISSING  # m
    k_thrust: float = MISSING  # N/(rad/s)^2
    k_drag: float = MISSING  # N*m/(rad/s)^2
    rotor_speed_min: float = 0.0  # rad/s
    rotor_speed_max: float = MISSING  # rad/s
    gravity: float = 9.81  # m/s^2


@dataclass
class DragConf:
    _target_: str = "knode_bench.physics.params.DragParams"
    fuselage_cd: float = MISSING  # kg/m
    rotor_form: str = MISSING  # linear | constant
    rotor_k: float = 0.0  # kg/s
    rotor_cd: float = 0.0  # m/s^2


@dataclass
class PlantConf:
    _target_: str = MISSING
    name: str = MISSING
    vehicle: Any = "${vehicle}"
    drag: Any = None
    sample_dt: float = 0.002  # s
    rtol: float = 1e-8
    atol: float = 1e-10


@dataclass
class NominalModelConf:
    _target_: str = "knode_bench.models.NominalModel"
    vehicle: Any = "${vehicle}"


@dataclass
class OracleModelConf:
    _target_: str = "knode_bench.models.OracleModel"
    vehicle: Any = "${vehicle}"
    drag: Any = "${drag}"


@dataclass
class TrajConf:
    _target_: str = MISSING
    radius: float = "${radius}"  # type: ignore[assignment]  # m
    speed: float = "${speed}"  # type: ignore[assignment]  # m/s along the path
    height: float = 1.0  # m
    phase: float = 0.0  # rad, start point on the curve
    ramp_time: float = 2.0  # s, smooth start from hover


@dataclass
class WeightsConf:
    _target_: str = "knode_bench.control.ocp.CostWeights"
    pos: List[float] = field(default_factory=lambda: [20.0, 20.0, 20.0])
    vel: List[float] = field(default_factory=lambda: [2.0, 2.0, 2.0])
    euler: List[float] = field(default_factory=lambda: [1.0, 1.0, 1.0])
    rates: List[float] = field(default_factory=lambda: [0.1, 0.1, 0.1])
    thrust: float = 10.0
    moments: List[float] = field(default_factory=lambda: [1e4, 1e4, 1e4])
    terminal_scale: float = 5.0


@dataclass
class RTISolverConf:
    _target_: str = "knode_bench.control.solvers.RTISolver"
    qp_solver: str = "qrqp"
    iterations: int = 1
    jit: bool = True
    riccati: bool = True
    hold_residual_jacobian: bool = True  # learned residual's Jacobian held over an RK4 step
    compiled_residual: bool = True  # KNODE MLP as generated C loops in the compiled step
    qp_options: Dict[str, Any] = field(default_factory=dict)


@dataclass
class NLPSolverConf:
    _target_: str = "knode_bench.control.solvers.NLPSolver"
    plugin: str = "ipopt"
    options: Dict[str, Any] = field(default_factory=dict)


@dataclass
class MPCConf:
    _target_: str = "knode_bench.control.mpc.MPC"
    _partial_: bool = True  # the model and vehicle are passed in at run time
    horizon: int = 20
    dt: float = 0.05  # s
    tilt_max_deg: Optional[float] = None  # deg
    weights: WeightsConf = field(default_factory=WeightsConf)
    solver: Any = MISSING


@dataclass
class FlightConf:
    radius: float = MISSING  # m
    speed: float = MISSING  # m/s
    phase: float = 0.0  # rad, start point on the circle (sets which headings are flown)
    duration: Optional[float] = None  # s; null = the dataset's duration


@dataclass
class DataTrajConf:
    _target_: str = "knode_bench.trajectories.Circle"
    height: float = 1.0  # m
    phase: float = 0.0  # rad
    ramp_time: float = 2.0  # s


@dataclass
class DataConf:
    train: List[FlightConf] = MISSING
    validation: List[FlightConf] = MISSING
    duration: float = 8.0  # s per flight
    traj: DataTrajConf = field(default_factory=DataTrajConf)
    plant: Any = "${plant}"
    vehicle: Any = "${vehicle}"
    mpc: Any = MISSING


@dataclass
class ArchitectureConf:
    inputs: List[str] = MISSING  # state/input names the residual sees
    outputs: List[str] = MISSING  # state-derivative components it adds to
    hidden: List[int] = field(default_factory=lambda: [64, 16])
    activation: str = "tanh"


@dataclass
class KNODETrainingConf:
    _target_: str = "knode_bench.training.knode.KNODETraining"
    epochs: int = 100
    lr: float = 3e-2
    lr_final: float = 1e-5
    batch_size: int = 1000  # 0 = full batch
    val_every: int = 5
    weight_decay: float = 0.0
    last_layer_init: float = 0.1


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


@dataclass
class KNODEModelConf(LearnedModelConf):
    _target_: str = "knode_bench.training.build.knode_model"
    name: str = "knode"
    data_fraction: float = 1.0  # of every training trajectory (sample-complexity study)
    architecture: ArchitectureConf = field(default_factory=ArchitectureConf)
    training: KNODETrainingConf = field(default_factory=KNODETrainingConf)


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
class RotorPyPlantConf:
    _target_: str = "knode_bench.cascade.rotorpy_plant.RotorPyPlant"
    name: str = "rotorpy"
    inner_rate_hz: float = 490.0  # Hz, geometric controller + motor-command hold
    aero: bool = True  # RotorPy's aerodynamic wrench
    param_overrides: Dict[str, Any] = field(default_factory=dict)  # RotorPy quad_params keys
    kp_pos: List[float] = field(default_factory=lambda: [6.5, 6.5, 15.0])  # 1/s^2
    kd_pos: List[float] = field(default_factory=lambda: [4.0, 4.0, 9.0])  # 1/s


@dataclass
class RecordedFlightConf:
    path: str = MISSING  # parquet flight log
    split: str = MISSING  # train | val | test
    radius: Optional[float] = None  # m, for the records only
    speed: Optional[float] = None  # m/s, for the records only


@dataclass
class RecordedPlantConf:
    _target_: str = "knode_bench.cascade.recorded.RecordedPlant"
    name: str = "recorded"
    flights: List[RecordedFlightConf] = MISSING


@dataclass
class MocapConf:
    _target_: str = "knode_bench.cascade.mocap.MotionCapture"
    rate_hz: float = 98.0  # Hz
    pos_noise_std: float = 3e-4  # m
    att_noise_std: float = 2e-3  # rad
    latency_frames: int = 1  # frames (1 / rate_hz s each)
    vel_cutoff_hz: Optional[float] = 12.0  # Hz, causal filter of the velocity estimate
    vel_filter_order: int = 2


@dataclass
class TranslationalWeightsConf:
    _target_: str = "knode_bench.control.ocp.TranslationalWeights"
    pos: List[float] = field(default_factory=lambda: [20.0, 20.0, 20.0])  # 1/m^2
    vel: List[float] = field(default_factory=lambda: [2.0, 2.0, 2.0])  # 1/(m/s)^2
    acc: List[float] = field(default_factory=lambda: [0.1, 0.1, 0.1])  # 1/(m/s^2)^2
    terminal_scale: float = 5.0


@dataclass
class AccelerationCommandConf:
    _target_: str = "knode_bench.control.ocp.acceleration_command"
    max_acc: float = 5.0  # m/s^2 per axis


@dataclass
class CascadeMPCConf:
    _target_: str = "knode_bench.control.mpc.MPC"
    _partial_: bool = True
    horizon: int = 50
    dt: float = 1.0 / 98.0  # s, = the mocap period (one solve per frame)
    tilt_max_deg: Optional[float] = None
    weights: TranslationalWeightsConf = field(default_factory=TranslationalWeightsConf)
    actuation: AccelerationCommandConf = field(default_factory=AccelerationCommandConf)
    solver: Any = MISSING


@dataclass
class FilterConf:
    order: int = 5  # fifth-order Butterworth (paper)
    cutoff_hz: float = 5.0  # Hz
    commands: bool = False  # filter the acceleration commands too


@dataclass
class CascadeDataConf:
    generator: str = "knode_bench.cascade.data.generate"
    train: List[FlightConf] = MISSING
    validation: List[FlightConf] = MISSING
    duration: float = 76.0  # s per flight (paper: ~76 s)
    seed: int = 1000  # noise seed of the first data flight (flight k uses seed + k)
    velocity: str = "from_positions"  # from_positions | logged
    latency_frames: int = 0  # mocap frames between pose capture and command (log alignment)
    filter: FilterConf = field(default_factory=FilterConf)
    traj: DataTrajConf = field(default_factory=DataTrajConf)
    plant: Any = "${plant}"
    vehicle: Any = "${vehicle}"
    mocap: Any = MISSING
    mpc: Any = MISSING


@dataclass
class TaskConf:
    """Keys every task shares."""

    task: str = MISSING
    seed: int = 0
    output_dir: Optional[str] = None  # default: Hydra's run directory
    study: Optional[str] = None  # set by conf/experiment/<study>.yaml
    study_root: str = "outputs/studies"  # where a study's sweep directory goes
    progress: bool = True
    vehicle: Any = MISSING
    drag: Any = MISSING
    plant: Any = MISSING


@dataclass
class ClosedLoopConf(TaskConf):
    task: str = "closed_loop"
    radius: float = 4.0  # m
    speed: float = 1.0  # m/s
    duration: float = 20.0  # s
    dtw_dt: float = 0.01  # s, resampling interval of the DTW metric
    rrd: bool = True  # write run.rrd
    model: Any = MISSING
    traj: Any = MISSING
    mpc: Any = MISSING


@dataclass
class OpenLoopConf(ClosedLoopConf):
    task: str = "open_loop"
    window: Optional[float] = 1.0  # s, re-initialisation interval; null = the whole flight


@dataclass
class TrainConf(TaskConf):
    task: str = "train"
    model: Any = MISSING


@dataclass
class CascadeConf(ClosedLoopConf):
    """Physical-experiment analog: MPC over the geometric controller on RotorPy."""

    task: str = "cascade"
    scenario: str = "training_circle"  # label of the test scenario (conf/scenario/)
    model_seed: int = 0  # training seed of the learned model (seed only sets the run's noise)
    radius: float = 0.5  # m
    speed: float = 0.5  # m/s
    drag: Any = None
    mocap: Any = MISSING


@dataclass
class CascadeOpenLoopConf(CascadeConf):
    task: str = "cascade_open_loop"
    window: Optional[float] = 0.5  # s, re-initialisation interval (the MPC horizon)


@dataclass
class GenerateDataConf(TaskConf):
    task: str = "generate_data"
    data: Any = MISSING


def register_configs() -> None:
    """Register every schema; idempotent (the store keys are fixed)."""
    cs = ConfigStore.instance()
    cs.store(name="closed_loop_schema", node=ClosedLoopConf)
    cs.store(name="open_loop_schema", node=OpenLoopConf)
    cs.store(name="train_schema", node=TrainConf)
    cs.store(name="generate_data_schema", node=GenerateDataConf)
    cs.store(name="cascade_schema", node=CascadeConf)
    cs.store(name="cascade_open_loop_schema", node=CascadeOpenLoopConf)
    cs.store(group="plant", name="rotorpy_schema", node=RotorPyPlantConf)
    cs.store(group="plant", name="recorded_schema", node=RecordedPlantConf)
    cs.store(group="mocap", name="mocap_schema", node=MocapConf)
    cs.store(group="mpc", name="cascade_mpc_schema", node=CascadeMPCConf)
    cs.store(group="data", name="cascade_data_schema", node=CascadeDataConf)
    cs.store(group="vehicle", name="vehicle_schema", node=VehicleConf)
    cs.store(group="drag", name="drag_schema", node=DragConf)
    cs.store(group="plant", name="plant_schema", node=PlantConf)
    cs.store(group="model", name="nominal_schema", node=NominalModelConf)
    cs.store(group="model", name="oracle_schema", node=OracleModelConf)
    cs.store(group="model", name="knode_schema", node=KNODEModelConf)
    cs.store(group="model", name="gp_schema", node=GPModelConf)
    cs.store(group="data", name="data_schema", node=DataConf)
    cs.store(group="traj", name="traj_schema", node=TrajConf)
    cs.store(group="mpc", name="mpc_schema", node=MPCConf)
    cs.store(group="mpc/solver", name="rti_schema", node=RTISolverConf)
    cs.store(group="mpc/solver", name="nlp_schema", node=NLPSolverConf)
