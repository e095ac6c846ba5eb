"""Where dream-bt's own data lies: the task trees in ``trees/`` at the top of the project."""

from __future__ import annotations

import os
from pathlib import Path

PROJECT_ROOT = Path(__file__).resolve().parents[2]


def trees_dir() -> Path:
    """The folder of task trees (``$DREAM_BT_TREES`` overrides it)."""
    configured = os.environ.get("DREAM_BT_TREES")
    return Path(configured) if configured else PROJECT_ROOT / "trees"


def default_tree_path() -> Path:
    """The pick-and-place tree that ``dream-bt run`` uses by default."""
    return trees_dir() / "pick_and_place.xml"
