"""Dataclass schemas (ConfigStore), validation and the one-line-error command-line guard."""
