# Rigid-body physics with the body rates held at their start value: attitude integrated
# from them, translation driven by the mixer's thrust. Prediction only (tasks.multistep).
defaults:
  - rigid_body_schema
  - _self_
_target_: knode_bench.models.multistep.RigidBodyPredictor
name: physics_rates_held
hold_rates: true
display:
  label: "physics, rates held"
  colour: "tab:olive"
