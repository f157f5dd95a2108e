# @package _global_
# Leave one family out, closed loop, default drag: how much seeing a shape helps.
# model=knode_lofo is trained on the envelope data plus one flight along every trajectory
# family but the one it flies (six models: its data.leave_out follows traj); knode_shapes saw
# all six; knode (the recommended model) saw none. Same cells as the generalisation study.
# One seed: seven trainings of ~1 min each are most of the study's time; its intervals are
# over cells only (the report says so).
#   python -m tasks.closed_loop -m +experiment=generalisation_lofo
defaults:
  - override /hydra/launcher: joblib_batched   # short jobs: 4 per dispatch
  - override /hydra/sweeper: skipping   # done jobs left out before launch

study: generalisation_lofo
progress: false
rrd: false

meta:                 # study metadata: the pipeline and the report read it (in no hash)
  title: "Generalisation: leave one trajectory family out of the training data (closed loop)"
  scope: "beyond"
  section: "generalisation_lofo"
  order: 97
  task: "closed_loop"
  baseline: "nominal"
  rival: "knode_shapes"
  primary: "knode_lofo"
  description: "Closed-loop DTW and RMSE over nominal MPC's of KNODE trained with and without the flown family's shape."
  quick: ["traj=helix", "radius=3", "speed=1.0"]   # make reproduce-quick: two trainings

hydra:
  sweep:
    dir: ${study_root}/${study}
    subdir: ${dirname:${hydra.job.override_dirname}}
  job:
    config:
      override_dirname:
        exclude_keys: [experiment, study_root, progress]
  sweeper:
    # the family varies fastest, so the two workers train different knode_lofo models at once
    params:
      drag: linear_quadratic
      model: nominal,knode,knode_shapes,knode_lofo
      seed: 0
      radius: 3,6
      speed: 0.5,1.0,1.75
      traj: circle,lemniscate,helix,wavy_circle,tilted_lemniscate,trefoil
