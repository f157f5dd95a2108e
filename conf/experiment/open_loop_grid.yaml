# @package _global_
# Paper Fig. 3 (Sec. IV-B): open-loop prediction on circles and lemniscates, r 2-7 m,
# 0.5-1.75 m/s. Each job records one nominal-MPC flight on the plant and predicts it with
# the nominal model and with the job's learned model (DTW normalised by nominal's).
#   python -m tasks.open_loop -m +experiment=open_loop_grid
defaults:
  - /protocol: paper   # the paper's protocol first (conf/protocol/paper.yaml)
  - override /hydra/launcher: joblib_batched   # short jobs: 4 per dispatch
  - override /hydra/sweeper: skipping   # done jobs left out before launch

study: open_loop_grid
progress: false

meta:                 # study metadata: the pipeline and the report read it (in no hash)
  title: "Fig. 3: open-loop prediction"
  scope: "paper"
  section: "open_loop_grid"
  order: 20
  task: "open_loop"
  baseline: "nominal"
  rival: "gp"
  primary: "knode"
  description: "DTW of each learned model's prediction over nominal's, on circles and lemniscates, r 2-7 m, 0.5-1.75 m/s."
  quick: ["seed=0", "radius=3", "speed=0.5,1.0"]   # make reproduce-quick

hydra:
  sweep:
    dir: ${study_root}/${study}
    subdir: ${dirname:${hydra.job.override_dirname}}
  job:
    config:
      override_dirname:
        exclude_keys: [experiment, study_root, progress]
  sweeper:
    params:           # first key varies slowest; model and seed fastest (see closed_loop_grid)
      traj: circle,lemniscate
      radius: 2,3,4,5,6,7
      speed: 0.5,0.75,1.0,1.25,1.5,1.75
      model: gp,knode,knode_paper
      seed: 0,1,2
