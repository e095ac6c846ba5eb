"""The ROS 2 path end to end, over a real DDS graph: ``dream-bt sim-node`` as the robot, ``dream-bt run --backend
ros2`` as the executive, two processes that share nothing but topics.

Both run as subprocesses with ``ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST``, a random ``ROS_DOMAIN_ID`` and a topics
file whose names are under a random prefix, so that concurrent runs on this machine do not hear each other. The
task is "find the cup" on S1 with the robot started 1.5 m from the side table that holds it (trees/find.xml:
Localize on the empty memory, LookAround, Localize again): a short run that needs every topic. The camera and
SLAM feed the memory on the executive's perception thread, the arm's joint states place the camera, the base and
the arm obey. Without a sim node the run must name the silent topics and exit 1 without a traceback.
"""

from __future__ import annotations

import contextlib
import json
import os
import random
import subprocess
import sys
import uuid
from collections.abc import Iterator
from pathlib import Path

import pytest

from drivers.ros2.config import DEFAULT_TOPICS_FILE

ROOT = Path(__file__).resolve().parents[2]
DREAM_BT = [sys.executable, "-m", "dream_bt.app.cli"]


def _environment(domain: int) -> dict[str, str]:
    env = dict(os.environ)  # the wheels' start-up hook re-executes Python with the library path: keep it
    env["ROS_AUTOMATIC_DISCOVERY_RANGE"] = "LOCALHOST"  # DDS never leaves this machine
    env["ROS_DOMAIN_ID"] = str(domain)
    return env


def _topics_file(path: Path, startup_timeout_s: float, prefix: str = "") -> Path:
    """The shipped topics file with every name under a prefix (a fresh one by default), and the start-up wait."""
    prefix = prefix or f"/e2e{uuid.uuid4().hex[:8]}"
    text = DEFAULT_TOPICS_FILE.read_text(encoding="utf-8").replace("name: /", f"name: {prefix}/")
    text = text.replace("startup_timeout_s: 5.0", f"startup_timeout_s: {startup_timeout_s}")
    path.write_text(text, encoding="utf-8")
    return path


@contextlib.contextmanager
def running_sim_node(tmp_path: Path) -> Iterator[tuple[Path, dict[str, str], int]]:
    """`dream-bt sim-node` on S1 started facing the side table (the cup 1.5 m ahead), on a random domain with a
    prefixed topics file: (the topics file, the environment, the domain id), stopped at the end."""
    domain = random.SystemRandom().randint(101, 200)
    env = _environment(domain)
    topics = _topics_file(tmp_path / "topics.yaml", 20.0)
    scene = tmp_path / "S1_side_table.yaml"
    text = (ROOT / "drivers" / "sim" / "scenes" / "S1.yaml").read_text(encoding="utf-8")
    assert "start: [4, 3.5, 90]" in text
    scene.write_text(text.replace("start: [4, 3.5, 90]", "start: [2.6, 2.0, 180]"), encoding="utf-8")
    log = (tmp_path / "sim_node.log").open("w")
    process = subprocess.Popen(
        [*DREAM_BT, "sim-node", "--scene", str(scene), "--topics", str(topics), "--camera", "320x240"],
        cwd=ROOT,
        env=env,
        stdout=log,
        stderr=subprocess.STDOUT,
    )
    try:
        yield topics, env, domain
    finally:
        process.terminate()
        try:
            process.wait(timeout=10)
        except subprocess.TimeoutExpired:
            process.kill()
            process.wait()
        log.close()


@pytest.fixture()
def sim_node(tmp_path: Path) -> Iterator[tuple[Path, dict[str, str]]]:
    with running_sim_node(tmp_path) as (topics, env, _):
        yield topics, env


def test_find_succeeds_over_ros2_against_the_sim_node(sim_node: tuple[Path, dict[str, str]], tmp_path: Path) -> None:
    topics, env = sim_node
    run_dir = tmp_path / "run"
    command = [*DREAM_BT, "run", "--backend", "ros2", "find the cup", "--topics", str(topics)]
    done = subprocess.run(
        [*command, "--log-dir", str(run_dir), "--quiet", "--max-time", "75"],
        cwd=ROOT,
        env=env,
        capture_output=True,
        text=True,
        timeout=150,
    )
    node_log = (tmp_path / "sim_node.log").read_text(encoding="utf-8")
    assert done.returncode == 0, f"{done.stderr}\n--- sim node:\n{node_log}"
    result = json.loads((run_dir / "result.json").read_text(encoding="utf-8"))
    assert result["status"] == "SUCCESS"
    backend = result["extra"]["simulator"]
    assert backend["backend"] == "ros2" and backend["frames_integrated"] > 5 and backend["voxels"] > 1000
    assert "cup at" in done.stdout + done.stderr  # the target the tree holds at the end
    assert (run_dir / "maps.png").is_file()


def test_a_silent_robot_is_named_not_waited_on(tmp_path: Path) -> None:
    env = _environment(random.SystemRandom().randint(201, 232))
    prefix = f"/e2e{uuid.uuid4().hex[:8]}"
    topics = _topics_file(tmp_path / "topics.yaml", 1.5, prefix)
    done = subprocess.run(
        [*DREAM_BT, "run", "--backend", "ros2", "find the orange", "--topics", str(topics), "--quiet"],
        cwd=tmp_path,
        env=env,
        capture_output=True,
        text=True,
        timeout=90,
    )
    assert done.returncode == 1, done.stderr
    assert "Traceback" not in done.stderr
    assert f"{prefix}/odom (base odometry)" in done.stderr
    assert f"{prefix}/camera/camera/color/image_raw (wrist colour image)" in done.stderr
    assert len([line for line in done.stderr.splitlines() if line.strip()]) == 1  # one paragraph
