# GP baseline (Sec. III-E, IV-A): ConstantKernel x RBF on [x, u], 80 regularly spaced points
# of the paper's training circles, labels = finite-difference minus nominal derivative on
# the velocity components.
defaults:
  - gp_schema
  - /data@data: paper
  - _self_
_target_: knode_bench.training.build.gp_model
name: gp
inputs: [x, y, z, vx, vy, vz, phi, theta, psi, p, q, r, thrust, mx, my, mz]
outputs: [vx, vy, vz]
n_points: 80
restarts: 2
ard: false      # one RBF length scale (sklearn's RBF(), the paper's kernel); true: one per input
display:             # the report's label and colour (no effect on any result)
  label: "GP"
  mpc_label: "GP-MPC"
  colour: "tab:blue"
  recipe: "paper"    # the paper's method: the report's first table
