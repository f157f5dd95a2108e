"""make bench: our MLP C kernel against l4casadi on the same KNODE-MPC solve (measure only).

The KNODE-MPC's RTI step (control/riccati.py) calls the residual's network through a
"core": (z, theta) -> y and (z, theta) -> (y, dy/dz). Ours is the C kernel of
models/mlp_kernel.py, compiled with the step into one native library. Here the same step is
built with the network as an l4casadi function instead (libtorch behind a CasADi external,
weights copied from the model), evaluated by CasADi's VM: l4casadi's functions do not go
into our native library. For a like-for-like reference the C kernel is timed in the same VM
step too. Every step of one recorded KNODE-MPC flight (4 m circle, 1 m/s, 20 s) is solved by
each; the table gives median solve time, the ratio to ours, and agreement (max |delta u|
over the flight's first controls).

l4casadi is an optional, bench-only extra (``make bench-extra``: it builds against the
installed torch). Where it is absent or does not build, one line says why.

The only code that reaches into the solver's internals (``_riccati``, ``_theta``, ``_ocp``):
a benchmark of one part of it.
"""

from __future__ import annotations

import time

import numpy as np


def _torch_net(model):
    """The model's MLP (normalised features -> normalised residual) as a torch module, in
    float32: l4casadi traces its functions with float32 example inputs (a float64 module
    does not trace), so it computes the network in single precision."""
    import torch

    mods = []
    for k, (W, b) in enumerate(model.layers):
        lin = torch.nn.Linear(W.shape[1], W.shape[0])
        with torch.no_grad():
            lin.weight.copy_(torch.as_tensor(np.asarray(W, float)))
            lin.bias.copy_(torch.as_tensor(np.asarray(b, float)))
        mods.append(lin)
        if k < len(model.layers) - 1:
            mods.append(torch.nn.Tanh())
    return torch.nn.Sequential(*mods)


def _l4c_core(model, n_in: int, n_theta: int, build_dir: str):
    """(val, jac) core functions of the step with the network in l4casadi (its traced
    library in ``build_dir``)."""
    import casadi as ca
    import l4casadi as l4c

    net = l4c.L4CasADi(_torch_net(model), device="cpu", name="knode_l4c", build_dir=build_dir)
    z, th = ca.MX.sym("z", n_in), ca.MX.sym("theta", n_theta)
    y = net(z.T).T  # l4casadi v2: a row per sample
    val = ca.Function("l4c_val", [z, th], [y])
    jac = ca.Function("l4c_jac", [z, th], [y, ca.jacobian(y, z)])
    return val, jac


def bench_l4casadi(duration: float = 20.0, model_name: str = "knode") -> None:
    """Print the comparison, or one line saying why l4casadi is not measured."""
    try:
        import l4casadi  # noqa: F401
    except Exception as exc:  # not installed, or a build that does not load
        print(f"  l4casadi: not measured ({type(exc).__name__}: {exc}; install it with "
              "`make bench-extra`, which builds it against the installed torch)")
        return
    from hydra import compose, initialize_config_dir
    from hydra.utils import instantiate

    from knode_bench.config import CONF_DIR
    from knode_bench.control.riccati import riccati_step_function
    from knode_bench.evaluation.closed_loop import fly
    from knode_bench.experiments.common import build

    with initialize_config_dir(config_dir=str(CONF_DIR), version_base="1.3"):
        cfg = compose(config_name="closed_loop", overrides=[f"model={model_name}"])
    vehicle, model = instantiate(cfg.vehicle), build(cfg, "model")
    mpc = instantiate(cfg.mpc, _convert_="all")(model=model, vehicle=vehicle)
    solver = mpc.solver
    calls = []
    inner = solver.solve

    def record(w0, p, lam):  # the flight's solver inputs, for the replay below
        calls.append((np.array(w0, float), np.array(p, float)))
        return inner(w0, p, lam)

    solver.solve = record
    fly(instantiate(cfg.plant, _convert_="all"), mpc, instantiate(cfg.traj, _convert_="all"),
        duration)
    ocp, kern = solver._ocp, solver._ocp.residual_kernel
    theta = solver._theta
    ours_native = solver._riccati
    import tempfile

    build_dir = tempfile.mkdtemp(prefix="l4c_")  # l4casadi's traces, never the working tree
    try:
        l4c_core = _l4c_core(model, len(kern.in_idx), kern.n_parameters, build_dir)
    except Exception as exc:  # noqa: BLE001 - say why in one line
        print(f"  l4casadi: not measured (building the network failed: {type(exc).__name__}: "
              f"{str(exc).splitlines()[0] if str(exc) else ''})")
        return
    from knode_bench.codegen import external_library

    lib = kern.name
    ours_core = external_library(lib, kern.c_source(lib, literal=False),
                                 (f"{lib}_val", f"{lib}_jac"))
    steps = {"ours, C kernel (native, as flown)": ours_native,
             "ours, C kernel (CasADi VM)": riccati_step_function(ocp, solver.hold_residual_jacobian,
                                                                 ours_core),
             "l4casadi (CasADi VM)": riccati_step_function(ocp, solver.hold_residual_jacobian,
                                                           l4c_core)}
    nu, nx = ocp.nf, ocp.nx
    times = {k: [] for k in steps}
    first = {k: [] for k in steps}
    for w, p in calls:
        for label, fn in steps.items():  # interleaved: a slow spell hits each alike
            t0 = time.perf_counter()
            dw, _ = fn(w, p, *theta)
            times[label].append(time.perf_counter() - t0)
            first[label].append(np.asarray(dw).ravel()[nx:nx + nu])
    ref = np.array(first["ours, C kernel (native, as flown)"])
    base = float(np.median(times["ours, C kernel (native, as flown)"]))
    print(f"  {'RTI step of KNODE-MPC (model=' + model_name + ')':44s} {'median ms':>9s} "
          f"{'x ours':>7s} {'max |du| vs ours':>17s}")
    for label in steps:
        med = float(np.median(times[label]))
        du = float(np.max(np.abs(np.array(first[label]) - ref)))
        print(f"  {label:44s} {1e3 * med:9.3f} {med / base:7.2f} {du:17.2e}")
    import shutil

    shutil.rmtree(build_dir, ignore_errors=True)
    print(f"  ({len(calls)} steps of one {duration:.0f} s flight; du: the first control's "
          "step, motor forces in N; l4casadi computes the network in float32, its tracing "
          "default)")
