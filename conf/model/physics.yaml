# Rigid-body physics on the quaternion state, driven by the recorded rotor speeds through
# the vehicle's mixer (thrust and the three torques). Prediction only (tasks.multistep).
defaults:
  - rigid_body_schema
  - _self_
_target_: knode_bench.models.multistep.RigidBodyPredictor
name: physics
hold_rates: false
display:
  label: "physics (mixer torques)"
  colour: "tab:gray"
