# @package _global_
# The calibration's reference candidates: members of cf_knode's class fitted on the
# clean data of cf_knode_ref (conf/model/cf_knode_ref_*.yaml) flown as physical_analog flies
# (its lab, cascade, run seeds and training-seed cycle, taken from it below), on the
# training circle only. The report sets them beside physical_analog's reference and nominal
# MPC (the same run seeds, so paired) and says which candidate gains most.
#   python -m tasks.cascade -m +experiment=physical_reference
defaults:
  - physical_analog   # everything a run is; this file changes the grid and the metadata
  - _self_

study: physical_reference

meta:                 # study metadata: the pipeline and the report read it (in no hash)
  title: "Calibration: the clean-data reference candidates"
  scope: "paper"
  section: "physical_reference"
  order: 71
  task: "cascade"
  baseline: "cf_nominal"
  primary: "cf_knode_ref"     # every key of physical_analog's meta is set here (none inherited)
  rival: ""
  reference: "cf_knode_ref"
  training: "training_circle"
  description: "Clean-data members of cf_knode's class reading more of the state than the reference, 15 run seeds on the training circle, 3 training seeds."
  quick: ["mpc.solver.jit=false", "seed=0", "duration=8"]

hydra:
  sweep:
    dir: ${study_root}/${study}
    subdir: ${dirname:${hydra.job.override_dirname}}
  job:
    config:
      override_dirname:
        exclude_keys: [experiment, study_root, progress]
  sweeper:
    params:           # physical_analog's order: scenario, seed, model
      scenario: training_circle
      seed: range(15)
      model: cf_knode_ref_state,cf_knode_ref_vel
