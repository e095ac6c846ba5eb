"""``dream-bt run --bag DIR``: a simulated run written as a rosbag2 (MCAP) folder reads back with rosbags."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
from cli_helpers import run_cli, write_skill_rules  # type: ignore[import-not-found]
from rosbags.rosbag2 import Reader
from rosbags.typesys import Stores, get_typestore

from dream_bt.app.bag import (
    COLOR,
    DEPTH,
    INFO,
    MAP,
    ODOM,
    PATH,
    PLAN,
    TOPICS,
    TREE_STATE,
    BagRecorder,
    check_bag_dir,
)
from dream_bt.app.common import CommandError
from dream_bt.builder import build_tree
from dream_bt.clock import SimulatedClock
from dream_bt.nodes.base import TreeContext
from dream_bt.registry import default_registry
from dream_bt.runner import Runner
from dream_bt.testing import library_from_source
from skills.session import SimSession

RUN = ("run", "put the orange into the green bowl", "--quiet", "--no-rgbd", "--camera", "160x120")


@pytest.fixture(scope="module")
def bag_run(tmp_path_factory: pytest.TempPathFactory, repo_root: Path) -> tuple[Path, dict]:  # type: ignore[type-arg]
    tmp = tmp_path_factory.mktemp("bag")
    rules = write_skill_rules(tmp / "rules.yaml", Navigate="R" * 30 + "S")  # 3 s of robot time per Navigate
    result = run_cli(
        *RUN, "--mock", str(rules), "--run-dir", str(tmp / "run"), "--bag", str(tmp / "bag"), cwd=repo_root, timeout=120
    )
    assert result.returncode == 0, result.stderr
    return tmp / "bag", json.loads((tmp / "run" / "result.json").read_text())


def test_a_run_reads_back_with_its_topics_types_and_counts(bag_run: tuple[Path, dict]) -> None:  # type: ignore[type-arg]
    bag, saved = bag_run
    robot_time = float(saved["robot_time_s"])
    assert robot_time > 5.0  # two Navigates of 3 s
    assert "storage_identifier: mcap" in (bag / "metadata.yaml").read_text()
    assert [p.suffix for p in bag.glob("*.mcap")] == [".mcap"]
    store = get_typestore(Stores.ROS2_JAZZY)
    with Reader(bag) as reader:
        types = {c.topic: c.msgtype for c in reader.connections}
        counts = {c.topic: c.msgcount for c in reader.connections}
        assert types == TOPICS
        # 5 Hz of robot time for the tree state (and one at the end), odometry and the camera; 1 Hz for the map.
        assert abs(counts[TREE_STATE] - (robot_time * 5 + 2)) <= 2
        assert abs(counts[ODOM] - robot_time * 5) <= 2
        assert 0.6 * robot_time * 5 <= counts[COLOR] <= robot_time * 5 + 1  # each new frame (5 Hz), capped
        assert counts[COLOR] == counts[DEPTH] == counts[INFO]
        assert abs(counts[MAP] - (robot_time + 2)) <= 2 and counts[PATH] == counts[MAP]
        assert counts[PLAN] == 0  # scripted leaves plan nothing
        assert 0 <= reader.duration / 1e9 <= robot_time + 0.01  # stamps in robot time
        last: dict[str, object] = {}
        for connection, stamp, raw in reader.messages():
            last[connection.topic] = store.deserialize_cdr(raw, connection.msgtype)
            assert stamp <= (robot_time + 0.01) * 1e9
    color = last[COLOR]
    assert (color.encoding, color.width, color.height, color.step) == ("rgb8", 160, 120, 480)  # type: ignore[attr-defined]
    pixels = color.data.reshape(120, 160, 3)  # type: ignore[attr-defined]
    assert pixels.std() > 5  # a picture, not a blank
    depth = last[DEPTH]
    assert depth.encoding == "32FC1"  # type: ignore[attr-defined]
    metres = np.frombuffer(depth.data.tobytes(), np.float32)  # type: ignore[attr-defined]
    assert np.nanmax(metres) > 0.3 and np.nanmax(metres) < 15.0
    info = last[INFO]
    assert info.k[0] > 0 and info.k[8] == 1.0 and info.width == 160  # type: ignore[attr-defined]
    grid = last[MAP]
    cells = grid.data  # type: ignore[attr-defined]
    assert len(cells) == grid.info.width * grid.info.height > 0  # type: ignore[attr-defined]
    assert set(np.unique(cells)) <= {-1, 0, 100} and (cells == 0).any() and (cells == -1).any()
    assert abs(grid.info.resolution - 0.1) < 1e-6 and grid.header.frame_id == "map"  # type: ignore[attr-defined]
    state = json.loads(last[TREE_STATE].data)  # type: ignore[attr-defined]
    assert state["result"]["status"] == "SUCCESS"
    assert set(state["statuses"].values()) <= {"IDLE", "RUNNING", "SUCCESS", "FAILURE", "SKIPPED"}
    assert state["statuses"] and all(isinstance(p, str) for p in state["statuses"])
    odom = last[ODOM]
    assert odom.header.frame_id == "map" and odom.child_frame_id == "base_link"  # type: ignore[attr-defined]
    assert abs(np.hypot(odom.pose.pose.orientation.z, odom.pose.pose.orientation.w) - 1) < 1e-6  # type: ignore[attr-defined]


def test_a_running_leaf_shows_in_the_tree_state(bag_run: tuple[Path, dict]) -> None:  # type: ignore[type-arg]
    store = get_typestore(Stores.ROS2_JAZZY)
    with Reader(bag_run[0]) as reader:
        states = [
            json.loads(store.deserialize_cdr(raw, c.msgtype).data)
            for c, _, raw in reader.messages(connections=[c for c in reader.connections if c.topic == TREE_STATE])
        ]
    leaves = {s["current_leaf"] for s in states if s["current_leaf"]}
    assert any(leaf.endswith("Navigate") or "navigate" in leaf for leaf in leaves), leaves
    assert [s["time"] for s in states] == sorted(s["time"] for s in states)


def test_a_bad_bag_folder_is_one_line_and_exit_2(tmp_path: Path, repo_root: Path) -> None:
    target = tmp_path / "out"
    target.write_text("x")  # a file, not a folder
    rules = write_skill_rules(tmp_path / "rules.yaml")
    result = run_cli(
        *RUN, "--mock", str(rules), "--run-dir", str(tmp_path / "run"), "--bag", str(target), cwd=repo_root
    )
    assert result.returncode == 2, result.stderr
    assert "Traceback" not in result.stderr
    assert result.stderr.strip() == f"dream-bt run --bag: {target} is a file; give a folder for the bag (it is created)"


@pytest.mark.parametrize(("content", "error"), [("metadata.yaml", "holds a bag already"), ("notes.txt", "not empty")])
def test_an_existing_bag_or_a_full_folder_is_refused_and_an_empty_one_is_used(
    tmp_path: Path, content: str, error: str
) -> None:
    full = tmp_path / "full"
    full.mkdir()
    (full / content).write_text("x")
    with pytest.raises(CommandError, match=error):
        check_bag_dir(full)
    (tmp_path / "empty").mkdir()
    assert check_bag_dir(tmp_path / "empty") == tmp_path / "empty"
    assert check_bag_dir(tmp_path / "new" / "bag") == tmp_path / "new" / "bag"


def test_the_recorder_costs_little_per_tick(tmp_path: Path) -> None:
    registry = default_registry()
    forever = "<KeepRunningUntilFailure><AlwaysSuccess/></KeepRunningUntilFailure>"
    library = library_from_source(f'<root BTCPP_format="4"><BehaviorTree ID="T">{forever}</BehaviorTree></root>')
    tree = build_tree(library, registry, context=TreeContext(clock=SimulatedClock()))
    session = SimSession.start("S1", seed=0, width=320, height=240)
    tree.setup(**session.resources())
    recorder = BagRecorder(tmp_path / "bag", session)
    try:
        Runner(tree, max_time_s=3.0, step=session.step, live=recorder).run()
    finally:
        session.close()
    assert recorder.counts[COLOR] >= 10 and recorder.counts[MAP] >= 3
    cost = np.asarray(recorder.tick_seconds)
    print(f"bag recorder per tick: mean {cost.mean() * 1e3:.2f} ms, max {cost.max() * 1e3:.2f} ms over {len(cost)}")
    assert cost.mean() < 0.02  # well under a 10 Hz tick's 100 ms
