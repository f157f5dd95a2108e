"""Thin Hydra entry points: python -m tasks.<name> [overrides]."""
