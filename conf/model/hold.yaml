# The naive predictor: every state held at its start value (the benchmark's "naive" row).
# Prediction only (tasks.multistep); the closed-loop tasks refuse it.
defaults:
  - hold_schema
  - _self_
_target_: knode_bench.models.multistep.HoldPredictor
name: hold
display:
  label: "hold (naive)"
  colour: "tab:brown"
