# @package _global_
# Paper Fig. 5: 3-D flights of the three frameworks on the 6 m circle at 1 m/s.
#   python -m tasks.closed_loop -m +experiment=fig5_trajectories
defaults:
  - /protocol: paper   # the paper's protocol first (conf/protocol/paper.yaml)
  - override /traj: circle
  - override /hydra/launcher: joblib
  - override /hydra/sweeper: skipping   # done jobs left out before launch

study: fig5_trajectories
progress: false
radius: 6.0
speed: 1.0

meta:                 # study metadata: the pipeline and the report read it (in no hash)
  title: "Fig. 5: 3-D flights on the 6 m circle"
  scope: "paper"
  section: "trajectories_3d"
  order: 40
  task: "closed_loop"
  baseline: "nominal"
  description: "The frameworks' flights side by side."
  quick: ["seed=0"]   # make reproduce-quick

hydra:
  sweep:
    dir: ${study_root}/${study}
    subdir: ${dirname:${hydra.job.override_dirname}}
  job:
    config:
      override_dirname:
        exclude_keys: [experiment, study_root, progress]
  sweeper:
    params:
      seed: 0,1,2
      model: nominal,gp,knode
