"""Training data generation, KNODE training, GP fitting, and the load-or-build cache."""
