# Hydra's joblib launcher (loky processes, one per core) that hands each worker several jobs
# per dispatch. Every dispatch pickles the Hydra context, the sweep config and Hydra's
# singleton state (~0.1 s to write in the launching process, ~0.15 s to read in the worker).
# So grids of short jobs (about 1-3 s each) ship them in batches. Results are the same
# (each job is still composed and run on its own); the tail of a sweep is at most one batch
# longer. batch_size is a ceiling: a sweep too small to give each worker 4 batches gets
# smaller ones (knode_bench.experiments.launcher). Studies of a few long jobs (training)
# keep plain `joblib`.
defaults:
  - joblib

_target_: hydra_plugins.knode_bench_launcher.BatchedJoblibLauncher
batch_size: 4
