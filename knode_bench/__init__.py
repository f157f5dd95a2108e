"""knode-bench: a reproducible benchmark for learning-augmented MPC of quadrotors."""

__version__ = "0.1.0"
