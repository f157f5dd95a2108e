"""The KNODE MLP as generated C (the MPC's fast path) equals the network written once."""

from __future__ import annotations

import casadi as ca
import numpy as np
import pytest

from knode_bench import codegen
from knode_bench.control.mpc import MPC
from knode_bench.control.ocp import CostWeights, TranslationalWeights, acceleration_command, build_ocp
from knode_bench.control.riccati import rk4_linearisation, rk4_linearisation_kernel
from knode_bench.control.solvers import RTISolver
from knode_bench.evaluation.closed_loop import fly
from knode_bench.models.mlp_kernel import MLPKernel
from knode_bench.models.physical import TranslationalModel
from knode_bench.models.residual import KNODEModel, ResidualSpec, mlp_forward
from knode_bench.physics.ops import ops_for
from knode_bench.physics.params import DragParams, VehicleParams
from knode_bench.plants import SimulatedPlant
from knode_bench.trajectories import Circle

pytestmark = pytest.mark.unit


@pytest.fixture(autouse=True)
def cache(tmp_path, monkeypatch):
    monkeypatch.setenv("KNODE_BENCH_CACHE", str(tmp_path / "cache"))


def random_layers(dims, rng, gain=0.5):
    return [(gain * rng.normal(size=(o, i)) / np.sqrt(i), 0.1 * rng.normal(size=o))
            for i, o in zip(dims[:-1], dims[1:])]


def load(kernel: MLPKernel, name: str):
    return codegen.external_library(name, kernel.c_source(name), (f"{name}_val", f"{name}_jac"))


@pytest.mark.parametrize("dims", [[3, 64, 16, 3], [16, 32, 3], [3, 3], [4, 5, 6, 7, 2]])
def test_kernel_equals_the_network_and_its_jacobian(dims, rng):
    layers = random_layers(dims, rng)
    kernel = MLPKernel(layers)
    val, jac = load(kernel, f"probe_{'_'.join(map(str, dims))}")
    z_sym = ca.SX.sym("z", dims[0])
    y_sym = mlp_forward(ops_for(z_sym), z_sym, layers)
    ref = ca.Function("ref", [z_sym], [y_sym, ca.jacobian(y_sym, z_sym)])
    theta = kernel.parameters()
    assert theta.shape == (kernel.n_parameters,)
    for _ in range(5):
        z = rng.normal(size=dims[0]) * 2.0
        y_ref, j_ref = (np.array(a) for a in ref(z))
        y, j = (np.array(a) for a in jac(z, theta))
        np.testing.assert_allclose(y, y_ref, rtol=1e-12, atol=1e-14)
        np.testing.assert_allclose(j, j_ref, rtol=1e-12, atol=1e-14)
        np.testing.assert_allclose(np.array(val(z, theta)), y_ref, rtol=1e-12, atol=1e-14)
        y_np, j_np = kernel.evaluate(z)
        np.testing.assert_allclose(y_np, y_ref.ravel(), rtol=1e-12, atol=1e-14)
        np.testing.assert_allclose(j_np, j_ref, rtol=1e-12, atol=1e-14)


def test_bad_weights_and_activations_are_refused(rng):
    layers = random_layers([3, 4, 3], rng)
    layers[0][0][1, 2] = np.nan
    with pytest.raises(ValueError, match="not finite"):
        MLPKernel(layers).parameters()
    with pytest.raises(ValueError, match="no C kernel for activation 'relu'; allowed: tanh"):
        MLPKernel(random_layers([3, 3], rng), act="relu")


def knode(rng, inputs=("vx", "vy", "vz"), hidden=(64, 16), base=None, outputs=("vx", "vy", "vz")):
    k = len(inputs)
    spec = ResidualSpec(tuple(inputs), tuple(outputs), 0.1 * rng.normal(size=k),
                        rng.uniform(0.3, 2.0, k), rng.uniform(0.05, 0.5, len(outputs)))
    return KNODEModel(VehicleParams(), spec, random_layers([k, *hidden, len(outputs)], rng),
                      base=base)


def test_one_library_per_architecture_weights_at_run_time(rng):
    """Two trained models of one architecture share the kernel's name and code; their
    weights differ only in the runtime input, and the compiled code gives each model's own
    network; another architecture or another input set gets other code."""
    a, b = knode(np.random.default_rng(1)), knode(np.random.default_rng(2))
    ka, kb = a.residual_kernel(), b.residual_kernel()
    assert ka.name == kb.name and ka.core.c_source(ka.name) == kb.core.c_source(kb.name)
    assert not np.array_equal(ka.parameters(), kb.parameters())
    assert knode(rng, hidden=(32, 16)).residual_kernel().name != ka.name
    assert knode(rng, inputs=("vx", "vy", "thrust")).residual_kernel().name != ka.name
    val, _ = load(ka.core, ka.name)
    z = rng.normal(size=3)
    for k in (ka, kb):
        np.testing.assert_allclose(np.array(val(z, k.core.parameters())).ravel(),
                                   k.core.evaluate(z)[0], rtol=1e-12, atol=1e-14)


def test_literal_weights_kernel_is_the_same_network(rng):
    """The benchmark's reference kernel (weights compiled in) computes the same network."""
    kernel = MLPKernel(random_layers([3, 64, 16, 3], rng))
    name = "probe_literal"
    val, jac = codegen.external_library(name, kernel.c_source(name, literal=True),
                                        (f"{name}_val", f"{name}_jac"))
    z, ignored = rng.normal(size=3), np.zeros(kernel.n_parameters)
    y, j = (np.array(a) for a in jac(z, ignored))
    y_np, j_np = kernel.evaluate(z)
    np.testing.assert_allclose(y.ravel(), y_np, rtol=1e-12, atol=1e-14)
    np.testing.assert_allclose(j, j_np, rtol=1e-12, atol=1e-14)


CASES = {
    "velocity residual (model=knode)": dict(),
    "[x, u] inputs, 12 outputs (knode_paper)": dict(
        inputs=("x", "y", "z", "vx", "vy", "vz", "phi", "theta", "psi", "p", "q", "r",
                "thrust", "mx", "my", "mz"),
        outputs=("x", "y", "z", "vx", "vy", "vz", "phi", "theta", "psi", "p", "q", "r")),
    "cascade: translational base, [v, a] inputs": dict(
        inputs=("vx", "vy", "vz", "ax", "ay", "az"), hidden=(32,), base=TranslationalModel()),
}


@pytest.mark.parametrize("case", list(CASES))
@pytest.mark.parametrize("hold", [True, False])
def test_kernel_linearisation_equals_the_casadi_one(case, hold, rng):
    model = knode(rng, **CASES[case])
    v = VehicleParams()
    translational = model.layout.nx == 6
    ocp = build_ocp(model, v, 3, 0.02 if translational else 0.05,
                    TranslationalWeights() if translational else CostWeights(),
                    actuation=acceleration_command() if translational else None)
    kern = ocp.residual_kernel
    core = codegen.external_library(kern.name, kern.c_source(kern.name),
                                    (f"{kern.name}_val", f"{kern.name}_jac"))
    base, residual = ocp.split
    sx = rk4_linearisation(base, ocp.dt, residual, hold)
    ours = rk4_linearisation_kernel(base, ocp.dt, kern, ocp.mixing, core, hold)
    xs, fs = ca.SX.sym("x", ocp.nx), ca.SX.sym("F", ocp.nf)
    xn = ocp.stage_step(xs, fs)
    ad = ca.Function("ad", [xs, fs], [xn, ca.jacobian(xn, xs), ca.jacobian(xn, fs)])
    for _ in range(4):
        x = rng.normal(size=ocp.nx) * 0.3
        F = rng.uniform(-1, 1, 3) if translational else rng.uniform(0.05, 0.1, 4)
        theta = kern.parameters()
        for a, b in zip(sx(x, F), ours(x, F, theta)):
            np.testing.assert_allclose(np.array(b), np.array(a), rtol=1e-10, atol=1e-12)
        if not hold:  # the exact scheme is automatic differentiation of the RK4 step
            for a, b in zip(ad(x, F), ours(x, F, theta)):
                np.testing.assert_allclose(np.array(b), np.array(a), rtol=1e-10, atol=1e-12)


def short_knode_flight(model, solver, duration=0.3):
    v = VehicleParams()
    return fly(SimulatedPlant(v, DragParams()), MPC(model, v, solver), Circle(4.0, 1.0), duration)


def test_knode_mpc_flies_the_same_with_and_without_the_kernel(rng):
    model = knode(rng, hidden=(16, 8))  # small: its CasADi form compiles in seconds
    fast = short_knode_flight(model, RTISolver(hold_residual_jacobian=True))
    ref = short_knode_flight(model, RTISolver(hold_residual_jacobian=True, compiled_residual=False))
    np.testing.assert_allclose(fast.u, ref.u, rtol=1e-8, atol=1e-12)
    assert fast.success.all()


def test_weight_swap_without_recompiling(rng):
    """set_parameters gives the compiled step another model's numbers: the flight equals
    the one with a solver built for that model, and nothing is compiled again."""
    a, b = knode(np.random.default_rng(1)), knode(np.random.default_rng(2))
    solver = RTISolver()
    v = VehicleParams()
    mpc = MPC(a, v, solver)
    # the libraries of this kernel's structure (its kernel and its Riccati step); another
    # test worker may compile other structures into the shared code cache meanwhile
    mine = f"*{mpc.ocp.residual_kernel.name}*.so"
    before = set(codegen.cache_dir().glob(mine))
    solver.set_parameters(MPC(b, v, RTISolver()).ocp.residual_kernel.parameters())
    assert before and set(codegen.cache_dir().glob(mine)) == before
    swapped = fly(SimulatedPlant(v, DragParams()), mpc, Circle(4.0, 1.0), 0.3)
    own = short_knode_flight(b, RTISolver())
    np.testing.assert_allclose(swapped.u, own.u, rtol=1e-10, atol=1e-14)
    with pytest.raises(ValueError, match="theta must be"):
        solver.set_parameters(np.zeros(3))


def test_literal_and_runtime_weights_fly_the_same(rng):
    model = knode(rng)
    lit = short_knode_flight(model, RTISolver(kernel_weights="literal"), duration=0.15)
    run = short_knode_flight(model, RTISolver(), duration=0.15)
    np.testing.assert_allclose(lit.u, run.u, rtol=1e-10, atol=1e-14)


def test_without_a_compiler_the_casadi_residual_is_used(rng, monkeypatch):
    model = knode(rng)
    ref = short_knode_flight(model, RTISolver(hold_residual_jacobian=True), duration=0.15)
    monkeypatch.setattr(codegen, "_compiler", lambda: None)
    solver = RTISolver(hold_residual_jacobian=True)
    flight = short_knode_flight(model, solver, duration=0.15)
    assert "kernel" not in solver._riccati.name()
    np.testing.assert_allclose(flight.u, ref.u, rtol=1e-8, atol=1e-12)


def test_a_process_builds_each_riccati_structure_once(rng, monkeypatch):
    """A sweep worker's next MPC of the same structure reuses the built step (any weights,
    with the kernel) and flies exactly as a freshly built one; another architecture, horizon
    or literal weights get their own."""
    from knode_bench.control import solvers

    a, b = knode(rng), knode(rng)
    v = VehicleParams()
    first, second = RTISolver(), RTISolver()
    MPC(a, v, first)
    MPC(b, v, second)
    assert second._riccati is first._riccati  # one build
    assert not np.array_equal(first._theta[0], second._theta[0])  # each its own weights
    reused = short_knode_flight(b, RTISolver(), duration=0.15)
    monkeypatch.setattr(solvers, "_BUILT", codegen.BuildMemo(16))  # an empty memo
    fresh_solver = RTISolver()
    fresh = short_knode_flight(b, fresh_solver, duration=0.15)
    assert fresh_solver._riccati is not first._riccati
    np.testing.assert_array_equal(reused.u, fresh.u)
    others = [MPC(knode(rng, hidden=(8,)), v, RTISolver()),
              MPC(a, v, RTISolver(), horizon=10),
              MPC(a, v, RTISolver(kernel_weights="literal"))]
    assert len({id(m.solver._riccati) for m in others} | {id(fresh_solver._riccati)}) == 4


@pytest.mark.parametrize("inputs", [("vx", "vy", "vz"), ("vx", "vy", "vz", "thrust", "mx")])
def test_motor_aware_kernel_step_equals_the_expression_step(rng, inputs):
    """The motor-aware MPC's Riccati step with the MLP as the C kernel (runtime weights)
    gives the inputs the CasADi-expression residual gives: a residual that reads [x, u], u the
    wrench of the actual rotor speeds, and one that reads the state only."""
    from knode_bench.control.motor import FirstOrderMotor

    model = knode(rng, inputs=inputs, hidden=(16,))
    v = VehicleParams(motor_tau=0.03)
    model.vehicle = v
    flights = []
    for compiled in (True, False):
        mpc = MPC(model, v, RTISolver(compiled_residual=compiled), motor=FirstOrderMotor())
        plant = SimulatedPlant(v, DragParams(), motor_tau=0.03)
        flights.append(fly(plant, mpc, Circle(4.0, 1.0), 0.3))
        assert bool(mpc.solver._theta) is compiled  # the kernel's weights: a runtime input
    np.testing.assert_allclose(flights[0].u, flights[1].u, rtol=1e-9, atol=1e-12)
