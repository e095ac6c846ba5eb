"""``dream-bt run``'s steps before the runner: what is started is stopped again when a step fails."""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path
from types import SimpleNamespace
from typing import Any

import pytest
from py_trees.common import Status

from dream_bt.app.config import DreamConfig
from dream_bt.app.instruction import Task
from dream_bt.app.run import start_session
from dream_bt.builder import build_tree
from dream_bt.exit_status import ExitStatus
from dream_bt.nodes.base import BTAction
from dream_bt.registry import default_registry
from dream_bt.result import RunResult
from dream_bt.testing import library_from_source


class NeedsACamera(BTAction):
    """A leaf whose setup fails (its device is missing)."""

    BT_ID = "NeedsACamera"

    def setup(self, **resources: Any) -> None:
        raise RuntimeError("no wrist camera")

    def update(self) -> Status:
        return Status.SUCCESS


class FakeSession:
    """Stands in for the simulator session (starting the real one takes seconds)."""

    stops: list[str] = []
    closed = False

    @classmethod
    def start(cls, *args: Any, **kwargs: Any) -> FakeSession:
        return cls()

    def resources(self) -> dict[str, Any]:
        return {"robot": object()}

    def stop(self, reason: str) -> None:
        FakeSession.stops.append(reason)

    def close(self) -> None:
        FakeSession.closed = True


def test_a_leaf_setup_that_raises_leaves_the_session_stopped_and_says_why(
    monkeypatch: pytest.MonkeyPatch, tmp_path: Path
) -> None:
    monkeypatch.setitem(sys.modules, "skills.session", SimpleNamespace(SimSession=FakeSession))
    registry = default_registry()
    registry.register(NeedsACamera, origin="test")
    library = library_from_source('<root BTCPP_format="4"><BehaviorTree ID="T"><NeedsACamera/></BehaviorTree></root>')
    tree = build_tree(library, registry)
    args = argparse.Namespace(backend="sim", scene="S1", seed=0, relocations=1, preset="dream", no_rgbd=True)
    FakeSession.stops = []
    result = start_session(args, Task("orange", "green bowl"), DreamConfig(), tree, tmp_path)
    assert isinstance(result, RunResult)
    assert FakeSession.stops == [result.reason] and FakeSession.closed
    assert "no wrist camera" in result.reason
    assert (result.status, result.cause, result.exit_code) == ("ERROR", "setup", ExitStatus.FAILURE)
    written = json.loads((tmp_path / "result.json").read_text())
    assert written["status"] == "ERROR" and written["cause"] == "setup" and "no wrist camera" in written["reason"]


def test_without_a_robot_there_is_no_session() -> None:
    library = library_from_source('<root BTCPP_format="4"><BehaviorTree ID="T"><AlwaysSuccess/></BehaviorTree></root>')
    tree = build_tree(library, default_registry())
    args = argparse.Namespace(backend="none")
    assert start_session(args, Task("orange", "green bowl"), DreamConfig(), tree, Path("unused")) is None
