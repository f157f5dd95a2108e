# The GP baseline (Sec. III-E: ConstantKernel x RBF, 80 regularly spaced points, one-step
# finite-difference labels) on the real flights, on the same physics part as our KNODE
# (the rates-held rigid body) and its inputs and outputs (no absolute position; v-dot and
# omega-dot). restarts: 0, so the fit draws nothing at random (seed-free in the study).
defaults:
  - gp_schema
  - /data@data: nanodrone
  - _self_
_target_: knode_bench.training.build.gp_model
name: gp_real
base: {_target_: knode_bench.models.physical.QuaternionNominalModel, hold_rates: true}
inputs: [vx, vy, vz, qx, qy, qz, qw, p, q, r, thrust, mx, my, mz]
outputs: [vx, vy, vz, p, q, r]
n_points: 80
restarts: 0
ard: false
display:
  label: "GP (rates-held physics + residual)"
  colour: "tab:blue"
  recipe: "variant"
