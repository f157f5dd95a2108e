# Hydra's basic sweeper that leaves out, before launch, the jobs whose results already exist
# (knode_bench.experiments.sweeper; Hydra loads sweepers only from the hydra_plugins
# namespace). Every study selects it (`override /hydra/sweeper: skipping`) and sets its grid
# in `params`. `seed_free`: the jobs (key=value, several joined by commas) whose results
# cannot depend on the seed; they run for the sweep's first seed only. `cell_keys`: the
# overrides that only pick where a job evaluates; jobs differing only in them share their
# trained models, and the first job of each such group is launched first (so distinct models
# train side by side; the order changes no result). The keys and defaults
# are SkippingSweeper's arguments (tests/experiments/test_seed_free.py checks they match).
_target_: hydra_plugins.knode_bench_sweeper.SkippingSweeper
max_batch_size: null
params: null
seed_free: []
cell_keys: [traj, radius, speed, scenario, event]
