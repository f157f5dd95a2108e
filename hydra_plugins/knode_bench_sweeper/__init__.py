"""Hydra plugin entry: Hydra loads a sweeper only from a class defined in the hydra_plugins
namespace, so this is the skipping sweeper of knode_bench.experiments.sweeper, named here."""

from knode_bench.experiments import sweeper as _sweeper


class SkippingSweeper(_sweeper.SkippingSweeper):
    """Hydra's basic sweeper that leaves out done jobs before launch (see the base class)."""
