# @package _global_
# Online adaptation: the plant changes in flight (conf/event/: a payload picked up, a
# steady wind, one motor weakening; 8 s into a 20 s flight) and nobody tells the controllers.
# Nominal MPC, the offline KNODE (model=knode), the same KNODE refined in flight
# (model=knode_online: training/online.py), GP-MPC, and the KNODE with an angular part
# offline and online (model=knode_rot, knode_rot_online: a weak motor is a moment, which a
# velocity-only residual cannot represent), on two trajectories x 3 seeds. The
# models are trained before the event, on the plant without it (their data specs fly
# plant=sim_drag). The report gives the error after each event, the time to recover (the 1 s
# trailing RMS back within 2x its pre-event level) and the error over time around the event.
#   python -m tasks.closed_loop -m +experiment=online_adaptation
defaults:
  - override /hydra/launcher: joblib_batched   # short jobs: 4 per dispatch
  - override /hydra/sweeper: skipping   # done jobs left out before launch

study: online_adaptation
progress: false
rrd: false
radius: 4.0     # m
speed: 1.0      # m/s
duration: 20.0  # s

meta:                 # study metadata: the pipeline and the report read it (in no hash)
  title: "Online adaptation: the plant changes in flight"
  scope: "beyond"
  section: "online_adaptation"
  order: 98
  task: "closed_loop"
  baseline: "nominal"
  rival: "knode"      # the offline KNODE the online one starts from
  primary: "knode_online"
  pairs: [[knode_online, knode], [knode_rot_online, knode_rot]]  # (online, its offline start)
  description: "Closed-loop error after an in-flight change of the plant and the time to recover, offline vs online KNODE."
  quick: ["seed=0", "traj=circle", "event=payload", "event.time=4.0", "duration=6.0", "model=nominal,knode,knode_online"]

hydra:
  sweep:
    dir: ${study_root}/${study}
    subdir: ${dirname:${hydra.job.override_dirname}}
  job:
    config:
      override_dirname:
        exclude_keys: [experiment, study_root, progress]
  sweeper:
    # model and seed fastest (see closed_loop_grid); the models are the default-drag ones
    # of the generalisation study (reused from the cache when it ran first)
    params:
      event: payload,wind,motor_loss
      traj: circle,lemniscate
      model: nominal,gp,knode,knode_online,knode_rot,knode_rot_online
      seed: 0,1,2
    seed_free: [model=nominal]
