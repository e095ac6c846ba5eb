"""Suite-wide fixtures: where the shared third-party data lies, and a DDS that stays on this machine."""

from __future__ import annotations

import os
from pathlib import Path

import pytest

# DDS discovery must never leave this machine, for any test that may start a ROS 2 node.
os.environ["ROS_AUTOMATIC_DISCOVERY_RANGE"] = "LOCALHOST"

REPO_ROOT = Path(__file__).resolve().parents[1]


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
