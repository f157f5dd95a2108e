# @package _global_
# Gap analysis, open loop: one factor at a time around the paper's protocol
# (conf/protocol/paper.yaml; each ablation=<level> changes one factor: conf/ablation/), for
# the paper's method (its KNODE recipe and its GP) against nominal, on a reduced grid
# (both families x r 2, 4, 7 m x 0.5, 1, 1.75 m/s) x 3 seeds. Each level that changes the
# plant gets its own data and models (cached per training setup). The closed-loop half is
# protocol_ablation; the report sets each level's headline numbers beside the
# paper's.
#   python -m tasks.open_loop -m +experiment=protocol_ablation_open_loop
defaults:
  - /protocol: paper
  - /ablation: base
  # the screening's centre: the constant rotor drag as printed with our starting sizes
  # (drag=paper_constant), whatever sizes protocol=paper has taken from this study's verdict
  - override /drag: paper_constant
  - override /hydra/launcher: joblib_batched   # short jobs: 4 per dispatch
  - override /hydra/sweeper: skipping   # done jobs left out before launch

study: protocol_ablation_open_loop
progress: false

meta:                 # study metadata: the pipeline and the report read it (in no hash)
  title: "Gap analysis: the paper's headline numbers, one factor at a time (open loop)"
  scope: "beyond"
  section: "protocol_ablation_open_loop"
  order: 91
  task: "open_loop"
  baseline: "nominal"
  rival: "gp"
  primary: "knode_paper"
  description: "Open-loop DTW and RMSE over nominal's on the same flight, per ablation level around the paper protocol."
  quick: ["seed=0", "traj=circle", "radius=4", "speed=1.0", "ablation=base,drag_linear"]

hydra:
  sweep:
    dir: ${study_root}/${study}
    subdir: ${dirname:${hydra.job.override_dirname}}
  job:
    config:
      override_dirname:
        exclude_keys: [experiment, study_root, progress]
  sweeper:
    # the level varies slowest: each level's models are trained by its first jobs and the
    # rest reuse them; model and seed fastest (see closed_loop_grid)
    params:
      ablation: base,drag_linear,rotor_cd_pos,rotor_cd_mid,rotor_cd_large,fuselage_double,rotor_cd_large_fuselage_double,dtw_coarse,window_long,data_phases,data_laps,inputs_velocity
      traj: circle,lemniscate
      radius: 2,4,7
      speed: 0.5,1.0,1.75
      model: gp,knode_paper
      seed: 0,1,2
