"""Config leaf: schemas (ConfigStore), value rules, validation and the one-line command-line
guard. ``CONF_DIR`` is the repository's config directory (the tasks' ``config_path``)."""

from pathlib import Path

CONF_DIR = Path(__file__).resolve().parents[2] / "conf"
