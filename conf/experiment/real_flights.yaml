# @package _global_
# Real flights: predict a real Crazyflie 2.1 Brushless h = 1...50 samples (0.5 s) ahead on
# its recorded rotor speeds, from every valid start of the four held-out melon flights (the
# nano-drone benchmark's protocol and split), side by side with the published table.
# Models: hold, the two physics rows, the paper's KNODE recipe (knode_real_paper: one-step
# loss, the simulation recipe's 3 200 gradient steps) and ours (knode_real: rates-held
# physics + an acceleration residual, multi-step loss; knode_real_vel: its velocity part
# only, the body rates held), each KNODE for seeds 0-2 (trained
# together as one ensemble by its first job), and the GP on ours' physics part, inputs and
# outputs (gp_real: no restarts, so seed-free); every model predicts the validation flights
# (split=val: the report chooses the best model there) and the melon test flights.
# Needs the flights (KNODE_BENCH_REAL_DATA, or make real-data); without them the pipeline
# records the study as missing. seed: the model's and the bootstrap's.
#   python -m tasks.multistep -m +experiment=real_flights
defaults:
  - override /hydra/launcher: joblib_batched
  - override /hydra/sweeper: skipping

study: real_flights
progress: false
train_together: [0, 1, 2]

meta:
  title: "Real flights: multi-step prediction of a real Crazyflie"
  scope: "beyond"
  section: "real_flights"
  order: 110
  task: "multistep"
  baseline: "hold"
  description: "MAE of open-loop prediction h = 1...50 samples ahead on the melon test flights, against the published table."
  requires: {env: KNODE_BENCH_REAL_DATA, default: data/nanodrone-sysid, file: raw/SHA256SUMS,
             what: "the nano-drone benchmark's real flights",
             how: "set KNODE_BENCH_REAL_DATA, or run `make real-data`"}
  quick: ["bootstrap=100", "seed=0", "split=test"]
  # the published table (Busetto et al., Control Engineering Practice 2026, as the dataset's
  # README gives it): test = melon, MAE at h = 1, 10, 50 and summed over h = 1...50. Their
  # processing differs from ours: their rows are aligned to simulated references (not
  # published) with offsets removed
  published:
    source: "Busetto et al. 2026 (published; processed differently)"
    horizons: [1, 10, 50]
    rows:
      naive (hold): {position: [0.0143, 0.1430, 0.6797, 17.79], velocity: [0.0329, 0.3182, 1.4749, 38.92], rotation: [0.0071, 0.0692, 0.3041, 8.21], body_rate: [0.0796, 0.3596, 0.8837, 29.09]}
      physics: {position: [0.0013, 0.0126, 0.1269, 2.3223], velocity: [0.0080, 0.0570, 0.5781, 10.62], rotation: [0.0011, 0.0205, 0.2544, 5.10], body_rate: [0.0796, 0.3596, 0.8837, 29.09]}
      MLP: {position: [0.0032, 0.0305, 0.1712, 4.05], velocity: [0.0116, 0.0890, 0.5720, 12.58], rotation: [0.0022, 0.0331, 0.2268, 6.06], body_rate: [0.1138, 0.5949, 0.9005, 35.57]}
      physics + residual: {position: [0.0016, 0.0166, 0.1119, 2.3625], velocity: [0.0092, 0.0613, 0.5556, 10.40], rotation: [0.0027, 0.0376, 0.2306, 6.15], body_rate: [0.0912, 0.4880, 0.5979, 28.99]}
      LSTM: {position: [0.0079, 0.0390, 0.2572, 5.97], velocity: [0.0247, 0.1175, 0.7407, 16.72], rotation: [0.0066, 0.0372, 0.2325, 5.65], body_rate: [0.1021, 0.4292, 1.2407, 35.84]}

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
      model: hold,physics_rates_held,physics,knode_real_paper,knode_real,knode_real_vel,gp_real
      split: val,test
      seed: 0,1,2
    seed_free: [model=hold, model=physics_rates_held, model=physics, model=gp_real]
    cell_keys: [traj, radius, speed, scenario, event, seed, split]
