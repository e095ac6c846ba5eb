"""A run in the simulator: the tree's clock and the simulator agree, perception fills the memory, a stop stops."""

from __future__ import annotations

import json
from pathlib import Path
from types import SimpleNamespace

import pytest
from cli_helpers import run_cli, write_skill_rules  # type: ignore[import-not-found]
from py_trees.common import Status

from dream_bt.builder import build_tree
from dream_bt.clock import SimulatedClock
from dream_bt.nodes.base import BTAction, TreeContext
from dream_bt.registry import default_registry
from dream_bt.runner import Runner
from dream_bt.testing import library_from_source
from memory.logformat import LogReader
from skills.session import SimSession


class DriveForward(BTAction):
    """Drives the base forward until halted; checks the simulator's time against the tree's clock."""

    BT_ID = "DriveForward"
    clock_gaps: list[float] = []

    def setup(self, **resources: object) -> None:
        assert {"robot", "memory", "localizer", "config"} <= set(resources)
        self.robot = resources["robot"]

    def update(self) -> Status:
        self.robot.base.set_velocity(0.2, 0.0, 0.0)  # type: ignore[attr-defined]
        DriveForward.clock_gaps.append(abs(self.robot.clock.now() - self.clock.now()))  # type: ignore[attr-defined]
        return Status.RUNNING

    def terminate(self, new_status: Status) -> None:
        if new_status == Status.INVALID:
            self.robot.base.stop()  # type: ignore[attr-defined]


def test_a_simulated_run_keeps_clocks_together_feeds_the_memory_and_stops_the_robot() -> None:
    DriveForward.clock_gaps = []
    registry = default_registry()
    registry.register(DriveForward, origin="test")
    library = library_from_source('<root BTCPP_format="4"><BehaviorTree ID="T"><DriveForward/></BehaviorTree></root>')
    tree = build_tree(library, registry, context=TreeContext(clock=SimulatedClock()))
    session = SimSession.start("S1", seed=0, width=160, height=120)
    tree.setup(**session.resources())
    start = session.sim.ground_truth.base_pose()
    stops: list[str] = []

    def on_stop(reason: str) -> None:
        stops.append(reason)
        session.stop(reason)

    result = Runner(tree, max_time_s=2.0, step=session.step, on_stop=on_stop).run()
    assert result.status == "TIMEOUT"
    assert max(DriveForward.clock_gaps) < 1e-6  # the simulator is at the tick's time
    moved = session.sim.ground_truth.base_pose()
    assert abs(moved.x - start.x) + abs(moved.y - start.y) > 0.1  # it drove
    assert stops and session.robot.base.velocity().vx == 0.0  # and is stopped
    assert session.perception.integrated >= 8  # 5 Hz over 2 s
    assert len(session.memory) > 0


def test_run_in_the_simulator_with_scripted_skills(tmp_path: Path, repo_root: Path) -> None:
    rules = write_skill_rules(tmp_path / "rules.yaml", Navigate="RRRRS")
    run_dir = tmp_path / "run"
    result = run_cli(
        "run",
        "put the orange into the green bowl",
        "--mock",
        str(rules),
        "--run-dir",
        str(run_dir),
        "--quiet",
        "--scene",
        "S2",
        cwd=repo_root,
        timeout=300,
    )
    assert result.returncode == 0, result.stderr
    saved = json.loads((run_dir / "result.json").read_text())
    assert saved["status"] == "SUCCESS"
    assert saved["extra"]["simulator"]["scene"] == "S2"
    assert saved["extra"]["simulator"]["frames_integrated"] >= 3
    # The memory's final maps with the robot's path, and the run as an RGB-D log that replays into a memory.
    assert (run_dir / "maps.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    log = LogReader(run_dir / "rgbd")
    assert len(log) == saved["extra"]["simulator"]["frames_integrated"]
    replayed = run_cli("replay", str(run_dir / "rgbd"), "--json", str(tmp_path / "replay.json"), timeout=300)
    assert replayed.returncode == 0, replayed.stderr
    assert json.loads((tmp_path / "replay.json").read_text())["frames"] == len(log)


def test_a_bad_scene_is_reported_at_its_line(tmp_path: Path, repo_root: Path) -> None:
    rules = write_skill_rules(tmp_path / "rules.yaml")
    scene = tmp_path / "bad.yaml"
    scene.write_text("name: X\nsize: [4, four]\n")
    result = run_cli(
        "run",
        "put the orange into the green bowl",
        "--mock",
        str(rules),
        "--run-dir",
        str(tmp_path / "run"),
        "--quiet",
        "--scene",
        str(scene),
        cwd=repo_root,
        timeout=300,
    )
    assert result.returncode == 2
    assert result.stderr.startswith(f"{scene}:") and "Traceback" not in result.stderr


def test_a_device_that_fails_to_stop_does_not_keep_the_others_moving() -> None:
    stopped: list[str] = []

    class Jammed:
        def stop(self) -> None:
            raise OSError("the base controller does not answer")

    class Recorder:
        def __init__(self, name: str) -> None:
            self.name = name

        def stop(self) -> None:
            stopped.append(self.name)

    robot = SimpleNamespace(base=Jammed(), arm=Recorder("arm"), gripper=Recorder("gripper"))
    session = SimSession(SimpleNamespace(robot=robot), None, None, None)  # type: ignore[arg-type]
    with pytest.raises(RuntimeError, match=r"the base \(OSError: the base controller does not answer\)"):
        session.stop("test")
    assert stopped == ["arm", "gripper"]
