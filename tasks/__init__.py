"""Thin Hydra entry points: python -m tasks.<name> [overrides].

Third-party telemetry is off where the suite starts it: Ray (hydra/launcher=ray) reads
RAY_USAGE_STATS_ENABLED when its cluster starts.
"""

import os

os.environ.setdefault("RAY_USAGE_STATS_ENABLED", "0")
