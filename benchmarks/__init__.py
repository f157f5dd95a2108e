"""Performance benchmarks (make bench): figures and ratios, never timed unit tests."""
