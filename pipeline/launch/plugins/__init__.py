"""Puts the project's Hydra plugins (``pipeline/launch/plugins/hydra_plugins/lsd_study``) on Hydra's
``hydra_plugins`` namespace.

Hydra finds sweepers and launchers by scanning the ``hydra_plugins`` namespace package with
pkgutil. An editable install (PEP 660) serves the project through an import hook that pkgutil
cannot list, so a plugin inside the project package would be missed; a second, regular
package was the old workaround, and only the Makefile installed it. Instead, :func:`use`
appends this folder to ``sys.path`` before Hydra's first scan: ``hydra_plugins`` is a PEP 420
namespace package, so every ``sys.path`` entry holding a ``hydra_plugins`` folder is a portion
of it, whatever else (joblib, submitit) is installed, and whichever way the project is.
"""

from __future__ import annotations

import sys
from pathlib import Path

FOLDER = str(Path(__file__).resolve().parent)


def use() -> None:
    """Make the project's plugins visible to Hydra's plugin scan (idempotent)."""
    if FOLDER not in sys.path:
        sys.path.append(FOLDER)
