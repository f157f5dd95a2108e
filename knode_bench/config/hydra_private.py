"""The one adapter to Hydra's private modules (``hydra._internal``): nothing else imports them.

Hydra 1.3 has no public equivalent of these four, which the suite needs:

* ``ConfigLoaderImpl``: the config loader the preflight and the composition memo
  (config.loader) subclass, so that a sweep composes each base once;
* ``get_overrides_dirname``: the job directory name Hydra gives an override list
  (``hydra.job.override_dirname``), so that a re-run finds a job's directory before launch;
* ``BasicSweeper``: the sweeper the skipping sweeper extends, and its
  ``split_arguments`` (a sweep's jobs, expanded exactly as Hydra expands them);
* ``detect_calling_file_or_module_from_task_function`` and ``detect_task_name``: the job
  name ``hydra.main`` gives a task, so that the preflight composes under the same name.

``tests/config/test_hydra_private.py`` checks every name and signature used here, so an
incompatible Hydra fails there, loudly, rather than deep inside a sweep.
"""

from __future__ import annotations

from typing import Any

from hydra._internal.config_loader_impl import ConfigLoaderImpl, get_overrides_dirname
from hydra._internal.utils import (detect_calling_file_or_module_from_task_function,
                                   detect_task_name)


def __getattr__(name: str) -> Any:
    """``BasicSweeper`` on first use, not at import: Hydra's plugin scan executes its core
    plugins' modules again, and a task that imported one first would see two copies of the
    class (tests/experiments/test_closed_loop_task.py)."""
    if name == "BasicSweeper":
        from hydra._internal.core_plugins.basic_sweeper import BasicSweeper

        return BasicSweeper
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


__all__ = ["BasicSweeper", "ConfigLoaderImpl", "detect_calling_file_or_module_from_task_function",
           "detect_task_name", "get_overrides_dirname"]
