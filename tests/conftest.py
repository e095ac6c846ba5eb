"""Suite-wide fixtures: where the shared third-party data lies, and a DDS that stays on this machine."""

from __future__ import annotations

import os
import sys
from pathlib import Path

import pytest

# DDS discovery must never leave this machine, for any test that may start a ROS 2 node.
os.environ["ROS_AUTOMATIC_DISCOVERY_RANGE"] = "LOCALHOST"

REPO_ROOT = Path(__file__).resolve().parents[1]

# Shared helpers (tests/cli_helpers.py) import as top-level modules in every room's tests.
sys.path.insert(0, str(Path(__file__).parent))


def _shared_dir() -> Path:
    configured = os.environ.get("DREAM_BT_SHARED")
    return Path(configured) if configured else REPO_ROOT.parent / "shared"


@pytest.fixture(scope="session")
def shared_dir() -> Path:
    """The folder of third-party test data (`../shared` beside the checkout, or `$DREAM_BT_SHARED`)."""
    path = _shared_dir()
    if not path.is_dir():
        pytest.fail(f"the shared test data folder {path} is missing; set DREAM_BT_SHARED to where it lies")
    return path


@pytest.fixture(scope="session")
def repo_root() -> Path:
    """The repository's root folder."""
    return REPO_ROOT
