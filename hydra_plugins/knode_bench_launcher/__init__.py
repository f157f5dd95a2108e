"""Hydra plugin entry: the launcher of knode_bench.experiments.launcher, named in the
hydra_plugins namespace (where Hydra finds its plugins), as the sweeper is."""

from knode_bench.experiments import launcher as _launcher


class BatchedJoblibLauncher(_launcher.BatchedJoblibLauncher):
    """Hydra's joblib launcher with a batch size that suits each sweep (see the base class)."""
