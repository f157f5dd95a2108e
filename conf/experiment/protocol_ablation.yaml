# @package _global_
# Gap analysis, closed loop: one factor at a time around the paper's protocol, then a
# 2 x 2 factorial on the two plant factors that can be crossed (meta.factorial)
# (conf/protocol/paper.yaml; each ablation=<level> changes one factor: conf/ablation/), for
# the paper's method (its KNODE recipe and its GP) against nominal MPC, on a reduced grid
# (both families x r 2, 4, 7 m x 0.5, 1, 1.75 m/s) x 3 seeds. Each level that changes the
# plant gets its own data and models (cached per training setup). The open-loop half is
# protocol_ablation_open_loop; the report sets each level's headline numbers beside the
# paper's.
#   python -m tasks.closed_loop -m +experiment=protocol_ablation
defaults:
  - /protocol: paper
  - /ablation: base
  # the screening's centre: the constant rotor drag as printed with our starting sizes
  # (drag=paper_constant), whatever sizes protocol=paper has taken from this study's verdict
  - override /drag: paper_constant
  - override /hydra/launcher: joblib_batched   # short jobs: 4 per dispatch
  - override /hydra/sweeper: skipping   # done jobs left out before launch

study: protocol_ablation
progress: false
rrd: false
# a level's first KNODE job trains the three seeds' models as one ensemble (each equal to
# its lone training); the seed 1 and 2 jobs load them. So the seed joins the sweeper's
# cell_keys: one job per level and model is launched first, and the two workers train two
# levels' ensembles side by side (not one ensemble while the other waits for it)
train_together: [0, 1, 2]

meta:                 # study metadata: the pipeline and the report read it (in no hash)
  title: "Gap analysis: the paper's headline numbers, one factor at a time (closed loop)"
  scope: "beyond"
  section: "protocol_ablation"
  order: 90
  task: "closed_loop"
  baseline: "nominal"
  rival: "gp"
  primary: "knode_paper"
  description: "Closed-loop DTW and RMSE over nominal MPC's, per ablation level around the paper protocol."
  # make reproduce-quick; its MPCs uncompiled (CasADi VM): each GP flies once, so compiling
  # its MPC (~9 s of gcc) costs more than the flight in the VM (~2 s)
  quick: ["mpc.solver.jit=false", "seed=0", "traj=circle", "radius=4", "speed=1.0", "ablation=base,drag_linear"]
  # second stage: the 2 x 2 factorial's corners besides base (factor A, factor B, both)
  factorial: ["rotor_cd_large", "fuselage_double", "rotor_cd_large_fuselage_double"]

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
      ablation: base,drag_linear,rotor_cd_pos,rotor_cd_mid,rotor_cd_large,fuselage_double,rotor_cd_large_fuselage_double,dtw_coarse,mpc_unit,data_phases,data_laps,inputs_velocity
      traj: circle,lemniscate
      radius: 2,4,7
      speed: 0.5,1.0,1.75
      model: nominal,gp,knode_paper
      seed: 0,1,2
    # Nominal MPC on the simulated plant trains nothing and draws nothing at random, so its
    # flights are the same for every seed (tests/test_seed_free.py): it runs for seed 0
    # only, and the report takes its one value per cell, as it does for several.
    seed_free: [model=nominal]
    cell_keys: [traj, radius, speed, scenario, event, seed]
