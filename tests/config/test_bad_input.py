"""Every bad value is refused once, up front: exit 2, one line naming key and allowed values,
no traceback, nothing written. Malformed overrides across all tasks, as a new user types them."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

from knode_bench.config.cli import preflight
from tests.conftest import ROOT


def _options(group: str) -> str:
    """A config group's options as the error lists them: its YAMLs, sorted."""
    return ", ".join(sorted(p.stem for p in (ROOT / "conf" / group).glob("*.yaml")))

pytestmark = pytest.mark.unit

KNODE = ["model=knode"]
GP = ["model=gp"]
# (task, overrides, expected fragment of the one line)
BAD = [
    # numbers that are not finite, or off their range
    ("closed_loop", ["radius=inf"], "radius=inf is invalid; allowed: a number > 0 (m)"),
    ("closed_loop", ["speed=inf"], "speed=inf is invalid; allowed: a number > 0 (m/s)"),
    ("closed_loop", ["radius=nan"], "radius=nan is invalid"),
    ("closed_loop", ["duration=1e9"], "duration=1000000000.0 is invalid; allowed: a number in (0, 3600] (s)"),
    ("closed_loop", ["duration=0"], "duration=0.0 is invalid"),
    ("closed_loop", ["duration=-5"], "duration=-5.0 is invalid"),
    ("closed_loop", ["dtw_dt=0"], "dtw_dt=0.0 is invalid; allowed: a number > 0 (s)"),
    ("closed_loop", ["seed=-1"], "seed=-1 is invalid; allowed: an integer >= 0"),
    ("closed_loop", ["seed=abc"], "seed=abc"),
    ("closed_loop", ["radius=abc"], "radius=abc"),
    ("closed_loop", ["traj.height=inf"], "traj.height=inf is invalid; allowed: a finite number"),
    # cost weights
    ("closed_loop", ["mpc.weights.pos=[1,2]"], "mpc.weights.pos=[1.0, 2.0] is invalid; allowed: a list of 3 items"),
    ("closed_loop", ["mpc.weights.pos=[-1,-1,-1]"], "mpc.weights.pos=[-1.0, -1.0, -1.0] is invalid; allowed: a list of 3 items, each a number >= 0"),
    ("closed_loop", ["mpc.weights.thrust=-1"], "mpc.weights.thrust=-1.0 is invalid; allowed: a number >= 0 (1/N^2)"),
    ("closed_loop", ["mpc.weights.moments=[1,2,3,4]"], "mpc.weights.moments=[1.0, 2.0, 3.0, 4.0] is invalid"),
    ("closed_loop", ["mpc.weights.terminal_scale=-1"], "mpc.weights.terminal_scale=-1.0 is invalid"),
    # vehicle and drag
    ("closed_loop", ["vehicle.mass=0"], "vehicle.mass=0.0 is invalid; allowed: a number > 0 (kg)"),
    ("closed_loop", ["vehicle.Jxx=0"], "vehicle.Jxx=0.0 is invalid; allowed: a number > 0 (kg*m^2)"),
    ("closed_loop", ["vehicle.rotor_speed_max=0"], "vehicle.rotor_speed_max=0.0 is invalid; allowed: a number > 0 (rad/s)"),
    ("closed_loop", ["vehicle.rotor_speed_min=3000"], "vehicle.rotor_speed_min=3000.0 is invalid; allowed: a number in [0, rotor_speed_max=2500.0)"),
    ("closed_loop", ["vehicle.gravity=-9.81"], "vehicle.gravity=-9.81 is invalid"),
    ("closed_loop", ["vehicle.k_thrust=0"], "vehicle.k_thrust=0.0 is invalid"),
    ("closed_loop", ["drag.fuselage_cd=-1"], "drag.fuselage_cd=-1.0 is invalid; allowed: a number >= 0 (kg/m)"),
    ("closed_loop", ["drag.rotor_form=quadratic"], "drag.rotor_form=quadratic is invalid; allowed: linear, constant"),
    ("closed_loop", ["drag.rotor_k=-0.1"], "drag.rotor_k=-0.1 is invalid"),
    # MPC and solvers
    ("closed_loop", ["mpc.solver.qp_solver=foo"], "mpc.solver.qp_solver=foo is invalid; allowed: a CasADi QP plugin available here: qrqp"),
    ("closed_loop", ["mpc.solver.iterations=0"], "mpc.solver.iterations=0 is invalid; allowed: an integer >= 1"),
    ("closed_loop", ["mpc.horizon=0"], "mpc.horizon=0 is invalid; allowed: an integer >= 1"),
    ("closed_loop", ["mpc.horizon=2.5"], "mpc.horizon=2.5"),
    ("closed_loop", ["mpc.dt=0"], "mpc.dt=0.0 is invalid; allowed: a number > 0 (s)"),
    ("closed_loop", ["mpc.dt=0.051"], "mpc.dt=0.051 is invalid; allowed: a multiple of plant.sample_dt=0.002"),
    ("closed_loop", ["mpc.tilt_max_deg=95"], "mpc.tilt_max_deg=95.0 is invalid; allowed: null or a number in (0, 90) (deg)"),
    ("closed_loop", ["mpc=exact", "mpc.solver.plugin=foo"], "mpc.solver.plugin=foo is invalid; allowed: a CasADi NLP plugin"),
    ("closed_loop", ["mpc=fast"], "mpc=fast is not an option; allowed: cascade, exact, rti, sqp"),
    # the motor model (mpc/motor, the vehicle's and the plant's rotors)
    ("closed_loop", ["vehicle.motor_tau=0"], "vehicle.motor_tau=0.0 is invalid; allowed: a number > 0 (s)"),
    ("closed_loop", ["mpc/motor=first_order", "mpc.motor.tau_scale=-1"],
     "mpc.motor.tau_scale=-1.0 is invalid; allowed: a number > 0 (1)"),
    ("closed_loop", ["mpc/motor=first_order", "mpc.motor.delay=0.003"],
     "mpc.motor.delay=0.003 is invalid; allowed: a multiple of plant.sample_dt=0.002 s"),
    ("closed_loop", ["plant.motor_tau=0.03", "plant.motor_delay=0.005"],
     "plant.motor_delay=0.005 is invalid; allowed: a multiple of plant.sample_dt=0.002 s"),
    ("closed_loop", ["plant.motor_tau=-1"], "plant.motor_tau=-1.0 is invalid; allowed: null or a number > 0 (s)"),
    ("closed_loop", ["mpc/motor=lagged"], "mpc/motor=lagged is not an option; allowed: first_order, none"),
    ("closed_loop", ["model=cf_nominal"],
     "model=TranslationalModel is invalid for tasks.closed_loop (6 states: a cascade model)"),
    ("closed_loop", ["model=cf_nominal", "mpc/motor=first_order"],
     "mpc/motor=first_order is invalid for model=TranslationalModel (not the 12-state rigid body); allowed: mpc/motor=none"),
    ("closed_loop", ["model=knode_online", "mpc/motor=first_order"],
     "mpc/motor=first_order is invalid for model=knode_online (it refines its compiled residual in flight); allowed: mpc/motor=none"),
    ("cascade", ["mpc/motor=first_order"],
     "mpc/motor=first_order is invalid with the cascade's MPC (a translational model, acceleration commands); allowed: mpc/motor=none"),
    # plant and trajectory
    ("closed_loop", ["plant.sample_dt=0"], "plant.sample_dt=0.0 is invalid; allowed: a number > 0 (s)"),
    ("closed_loop", ["plant.rtol=0"], "plant.rtol=0.0 is invalid"),
    ("closed_loop", ["plant.integrator=euler"], "plant.integrator=euler is invalid; allowed: compiled, scipy"),
    ("closed_loop", ["mpc.solver.kernel_weights=baked"],
     "mpc.solver.kernel_weights=baked is invalid; allowed: runtime, literal"),
    ("closed_loop", ["plant=rotorpy_se3"], "plant=rotorpy_se3 is invalid for tasks.closed_loop; allowed: rotorpy, rotorpy_brushless, sim_drag, sim_nodrag"),
    ("closed_loop", ["plant=recorded"], "plant=recorded is invalid for tasks.closed_loop; allowed: rotorpy, rotorpy_brushless, sim_drag, sim_nodrag"),
    ("closed_loop", ["traj=foo"], f"traj=foo is not an option; allowed: {_options('traj')}"),
    ("closed_loop", ["traj.ramp_time=-1"], "traj.ramp_time=-1.0 is invalid; allowed: a number >= 0 (s)"),
    ("closed_loop", ["traj._target_=no.such.Path"], "traj._target_=no.such.Path is invalid; allowed: an importable class or function"),
    ("closed_loop", ["raduis=3"], "unknown key 'raduis'"),
    ("closed_loop", ["traj.radus=3"], "unknown key 'traj.radus'"),
    ("closed_loop", ["-m", "radius=2,-3"], "radius=-3.0 is invalid"),
    # learned models
    ("closed_loop", ["model=foo"], "model=foo is not an option; allowed: cf_gp, cf_knode"),
    ("closed_loop", [*KNODE, "model.architecture.hidden=[-4]"], "model.architecture.hidden=[-4] is invalid; allowed: a list of items, each an integer >= 1"),
    ("closed_loop", [*KNODE, "model.architecture.hidden=[0]"], "model.architecture.hidden=[0] is invalid"),
    ("closed_loop", [*KNODE, "model.architecture.activation=relu"], "model.architecture.activation=relu is invalid; allowed: tanh"),
    ("closed_loop", [*KNODE, "model.architecture.inputs=[foo]"], "model.architecture.inputs=[foo] is invalid; allowed: a non-empty list of x, y, z"),
    ("closed_loop", [*KNODE, "model.architecture.outputs=[]"], "model.architecture.outputs=[] is invalid"),
    ("closed_loop", [*KNODE, "model.training.epochs=0"], "model.training.epochs=0 is invalid; allowed: an integer >= 1"),
    ("closed_loop", [*KNODE, "model.training.lr=0"], "model.training.lr=0.0 is invalid"),
    ("closed_loop", [*KNODE, "model.training.batch_size=-1"], "model.training.batch_size=-1 is invalid; allowed: an integer >= 0"),
    ("closed_loop", [*KNODE, "model.data_fraction=0"], "model.data_fraction=0.0 is invalid; allowed: a number in (0, 1]"),
    ("closed_loop", [*KNODE, "model.data_fraction=1.5"], "model.data_fraction=1.5 is invalid"),
    ("closed_loop", [*KNODE, "model.subsample=thin"],
     "model.subsample=thin is invalid; allowed: strided, random, prefix"),
    ("closed_loop", [*KNODE, "model.budget=time"], "model.budget=time is invalid; allowed: steps"),
    ("closed_loop", [*KNODE, "model.checkpoint=/no/such/model"], "model.checkpoint=/no/such/model is invalid; allowed: null or an existing model file"),
    ("closed_loop", [*KNODE, "model.data.duration=1e9"], "model.data.duration=1000000000.0 is invalid"),
    ("closed_loop", ["model=knode_extended", "model.data.train=[]"], "model.data.train=[] is invalid; allowed: a list of at least 1 items"),
    ("closed_loop", ["model=knode_extended", "model.data.train=[{radius:-1,speed:1}]"], "model.data.train="),
    ("closed_loop", [*KNODE, "model.data.flights=0"], "model.data.flights=0 is invalid; allowed: an integer >= 1"),
    ("closed_loop", ["model=knode_lofo", "model.data.leave_out=helix"], "model.data.leave_out=helix is invalid; allowed: none, knode_bench.trajectories.Circle"),
    # in-flight events and the online learner (#16)
    ("closed_loop", ["event=storm"], f"event=storm is not an option; allowed: {_options('event')}"),
    ("closed_loop", ["event=payload", "event.mass=-1"], "event.mass=-1 is invalid; allowed: a number > 0 (kg)"),
    ("closed_loop", ["event=motor_loss", "event.motor=4"], "event.motor=4 is invalid; allowed: 0, 1, 2, 3"),
    ("closed_loop", ["event=wind", "event.velocity=[1,2]"], "event.velocity=[1, 2] is invalid; allowed: a list of 3 items"),
    ("closed_loop", ["event=payload", "event.time=7.99"], "event.time=7.99 is invalid; allowed: a multiple of mpc.dt=0.05 below duration=20.0 (s)"),
    ("closed_loop", ["event=payload", "event.time=30"], "event.time=30 is invalid; allowed: a multiple of mpc.dt=0.05 below duration=20.0 (s)"),
    ("closed_loop", ["event=payload", "plant=sim_nodrag", "drag.wind=[1,2,3,4]"], "drag.wind=[1.0, 2.0, 3.0, 4.0] is invalid; allowed: a list of 3 items"),
    ("closed_loop", ["+rotational=com_1mm", "plant.mismatch.inertia_scale=0"], "plant.mismatch.inertia_scale=0.0 is invalid; allowed: a number > 0 (1)"),
    ("closed_loop", ["+rotational=motor_94", "plant.mismatch.motor_gains=[1,1]"], "plant.mismatch.motor_gains=[1.0, 1.0] is invalid; allowed: a list of 4 items"),
    ("closed_loop", ["model=knode_online", "model.online.period=0"], "model.online.period=0.0 is invalid; allowed: a number > 0 (s)"),
    ("closed_loop", ["model=knode_online", "model.online.start=warm"], "model.online.start=warm is invalid; allowed: offline, zero"),
    ("closed_loop", ["model=knode_online", "model.online.rule=euler"], "model.online.rule=euler is invalid; allowed: rk4, derivative"),
    ("closed_loop", ["model=knode_rot_online", "model.online.layers=first"], "model.online.layers=first is invalid; allowed: all, last"),
    ("closed_loop", ["model=knode_online", "model.online.anchor=-1"], "model.online.anchor=-1.0 is invalid; allowed: a number >= 0 (1)"),
    ("closed_loop", ["model=knode_online", "model.offline.training.epochs=0"], "model.offline.training.epochs=0 is invalid; allowed: an integer >= 1"),
    ("closed_loop", [*GP, "model.n_points=0"], "model.n_points=0 is invalid; allowed: an integer >= 1"),
    ("closed_loop", [*GP, "model.restarts=-1"], "model.restarts=-1 is invalid; allowed: an integer >= 0"),
    ("closed_loop", [*GP, "model.inputs=[vx,nope]"], "model.inputs=[vx, nope] is invalid"),
    # the other tasks
    ("open_loop", ["window=0"], "window=0.0 is invalid; allowed: null or a number > 0 (s)"),
    ("open_loop", ["window=-1"], "window=-1.0 is invalid"),
    ("open_loop", ["plant=rotorpy_se3"], "plant=rotorpy_se3 is invalid for tasks.open_loop; allowed: rotorpy, rotorpy_brushless, sim_drag, sim_nodrag"),
    ("train", ["model.training.epochs=0"], "model.training.epochs=0 is invalid"),
    ("train", ["model=cf_knode"], "plant=sim_drag is invalid for the training data (model.data); allowed: recorded, rotorpy_se3"),
    ("train", ["plant=rotorpy_se3"], "plant=rotorpy_se3 is invalid for the training data (model.data); allowed: rotorpy, rotorpy_brushless, sim_drag, sim_nodrag"),
    ("generate_data", ["data.duration=0"], "data.duration=0.0 is invalid; allowed: a number in (0, 3600] (s)"),
    ("generate_data", ["data=foo"], f"data=foo is not an option; allowed: {_options('data')}"),
    ("generate_data", ["plant=rotorpy_se3"], "plant=rotorpy_se3 is invalid for the training data (data); allowed: rotorpy, rotorpy_brushless, sim_drag, sim_nodrag"),
    ("cascade", ["plant=sim_drag"], "plant=sim_drag is invalid for tasks.cascade; allowed: rotorpy_se3"),
    ("cascade", ["mocap.rate_hz=0"], "mocap.rate_hz=0.0 is invalid; allowed: a number > 0 (Hz)"),
    ("cascade", ["mocap.latency_frames=-1"], "mocap.latency_frames=-1 is invalid; allowed: an integer >= 0"),
    ("cascade", ["mocap.vel_cutoff_hz=60"], "mocap.vel_cutoff_hz=60.0 is invalid; allowed: null or a number in (0, rate_hz/2 = 49)"),
    ("cascade", ["plant.inner_rate_hz=500"], "plant.inner_rate_hz=500.0 is invalid; allowed: a multiple of mocap.rate_hz=98.0"),
    ("cascade", ["plant.kp_pos=[1,2]"], "plant.kp_pos=[1.0, 2.0] is invalid; allowed: a list of 3 items"),
    ("cascade", ["+plant.param_overrides.mas=1"], "plant.param_overrides=['mas'] is invalid; allowed: keys of RotorPy's quad_params"),
    ("cascade", ["plant.param_overrides={mas: 1}"], "plant.param_overrides cannot be replaced as a whole; allowed: +plant.param_overrides={mas: 1}"),
    ("cascade", ["scenario=foo"], "scenario=foo is not an option"),
    ("cascade", ["plant.engine=rotorpy"], "plant.engine=rotorpy is invalid with a lab (crazyflie); allowed: compiled (or plant/lab=ideal)"),
    ("cascade", ["plant.lab.battery_thrust=[0.98,0.92]"], "plant.lab.battery_thrust=[0.98, 0.92] is invalid; allowed: [low, high] with low <= high"),
    ("cascade", ["plant.lab.radio_delay_s=-0.01"], "plant.lab.radio_delay_s=-0.01 is invalid; allowed: a number >= 0 (s)"),
    ("cascade", ["plant/lab=foo"], "plant/lab=foo is not an option"),
    ("cascade", ["mpc.actuation.max_acc=0"], "mpc.actuation.max_acc=0.0 is invalid; allowed: a number > 0 (m/s^2)"),
    ("cascade", ["duration=1e9"], "duration=1000000000.0 is invalid"),
    ("cascade_open_loop", ["plant=sim_drag"], "plant=sim_drag is invalid for tasks.cascade_open_loop; allowed: recorded, rotorpy_se3"),
    ("cascade_open_loop", ["window=0"], "window=0.0 is invalid"),
    ("cascade_open_loop", ["plant=recorded"], "plant.flights is not set; allowed: a list of {path, split} flight logs"),
    # real flights: a wrong data path, prediction-only models, logs in closed loop
    ("multistep", ["plant.root=/nonexistent"], "plant.root=/nonexistent is invalid; allowed: the nano-drone dataset's directory"),
    ("multistep", ["horizon=0"], "horizon=0 is invalid; allowed: an integer >= 1"),
    ("multistep", ["plant=rotorpy_se3"], "plant=rotorpy_se3 is invalid for tasks.multistep; allowed: nanodrone, rotorpy, rotorpy_brushless, sim_drag, sim_nodrag"),
    ("import_flights", ["source.root=/nonexistent"], "source.root=/nonexistent is invalid; allowed: the nano-drone dataset's directory"),
    ("closed_loop", ["model=hold"], "model=hold is invalid for tasks.closed_loop"),
    ("closed_loop", ["model=physics_rates_held"], "model=physics_rates_held is invalid for tasks.closed_loop"),
    ("closed_loop", ["plant=nanodrone"], "plant=nanodrone is invalid for tasks.closed_loop"),
    ("open_loop", ["model=hold"], "model=hold is invalid for tasks.open_loop"),
]


def malformed_log(tmp: Path) -> Path:
    """A flight log without its command columns."""
    import pandas as pd

    path = tmp / "malformed.parquet"
    pd.DataFrame({"t": [0.0, 0.01], "x": [0.0, 0.0]}).to_parquet(path)
    return path


def test_at_least_fifty_cases_over_every_task():
    assert len(BAD) >= 50
    assert {task for task, _, _ in BAD} == {p.stem for p in (ROOT / "tasks").glob("*.py")
                                            if p.stem != "__init__"}


@pytest.mark.parametrize("task,argv,expected", BAD, ids=[" ".join(a) for _, a, _ in BAD])
def test_bad_value_is_one_line_exit_2(task, argv, expected, capsys):
    with pytest.raises(SystemExit) as exc:
        preflight(task, argv)
    err = capsys.readouterr().err
    assert exc.value.code == 2
    assert len(err.strip().splitlines()) == 1 and err.startswith("error: "), err
    assert "Traceback" not in err and expected in err, err


def test_malformed_recorded_log_is_one_line(tmp_path, capsys):
    log = malformed_log(tmp_path)
    with pytest.raises(SystemExit) as exc:
        preflight("cascade_open_loop", ["plant=recorded",
                                        f"plant.flights=[{{path:{log},split:test}}]"])
    err = capsys.readouterr().err
    assert exc.value.code == 2 and len(err.strip().splitlines()) == 1
    assert f"plant.flights[0].path={log} is invalid; allowed: a flight log (" in err
    assert "missing column(s)" in err


@pytest.mark.integration
@pytest.mark.parametrize("task,argv", [
    ("closed_loop", ["mpc.solver.qp_solver=foo"]), ("open_loop", ["window=0"]),
    ("train", ["model.architecture.hidden=[-4]"]), ("generate_data", ["data.duration=0"]),
    ("cascade", ["duration=1e9"]), ("cascade_open_loop", ["plant=sim_drag"])])
def test_command_line_refusal_writes_nothing(task, argv, tmp_path):
    """The real entry point: exit 2, one line on stderr, no traceback, no run directory."""
    run_dir = tmp_path / "run"
    proc = subprocess.run([sys.executable, "-m", f"tasks.{task}", *argv,
                           f"hydra.run.dir={run_dir}"], cwd=ROOT, capture_output=True,
                          text=True, timeout=120)
    assert proc.returncode == 2, proc.stderr[-2000:]
    assert len(proc.stderr.strip().splitlines()) == 1 and proc.stderr.startswith("error: ")
    assert "Traceback" not in proc.stderr + proc.stdout
    assert not run_dir.exists() and not list(tmp_path.iterdir())
