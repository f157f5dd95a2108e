# @package _global_
# Rotational uncertainty (the paper's future work): the true vehicle differs from the
# nominal model in its rotational dynamics (conf/rotational/: the centre of mass 1 or 2 mm
# off the rotors' centre, one motor at 97 or 94 % of its command; plant.mismatch,
# physics.params.RotationalMismatch), on top of the default drag. Each level's models are
# trained on that level's plant (their data specs fly it): the velocity-only model=knode and
# model=knode_rot, which adds the angular-rate derivatives. Nominal MPC beside them. Per run
# the closed-loop tracking and the model's derivative error along the flown states (v-dot and
# omega-dot: the open-loop error of one step). Inertia (rotational=inertia_220) is not swept:
# nominal MPC re-plans from the measured body rates every 50 ms, and in a check its tracking
# did not change with the inertia (docs/findings.md), so there is nothing to learn there.
#   python -m tasks.closed_loop -m +experiment=rotational_uncertainty
defaults:
  - /rotational: none
  - override /hydra/launcher: joblib_batched   # short jobs: 4 per dispatch
  - override /hydra/sweeper: skipping   # done jobs left out before launch

study: rotational_uncertainty
progress: false
rrd: false
radius: 4.0     # m

meta:                 # study metadata: the pipeline and the report read it (in no hash)
  title: "Rotational uncertainty: the true vehicle's centre of mass and motors differ"
  scope: "beyond"
  section: "rotational_uncertainty"
  order: 99
  task: "closed_loop"
  baseline: "nominal"
  rival: "knode"
  primary: "knode_rot"
  description: "Closed-loop RMSE and the models' v-dot / omega-dot error over nominal's, per rotational mismatch."
  # make reproduce-quick; MPCs uncompiled (CasADi VM): knode_rot's one flight costs less than its build
  quick: ["mpc.solver.jit=false", "seed=0", "traj=circle", "speed=1.5", "rotational=com_2mm", "model=nominal,knode_rot"]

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
      rotational: com_1mm,com_2mm,motor_97,motor_94
      traj: circle,lemniscate
      speed: 0.5,1.5
      model: nominal,knode,knode_rot
      seed: 0,1,2
    seed_free: [model=nominal]
