"""``dream-bt serve --backend ros2`` against ``dream-bt sim-node``: three processes that share nothing but topics.

As in test_ros2_end_to_end: ``ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST``, a random ``ROS_DOMAIN_ID`` and every topic
under a random prefix. A test node sends the server instructions and listens to what it publishes:

* "find the cup" (S1, started 1.5 m from the side table): state messages with every node's status, an
  OccupancyGrid with known cells, and a SUCCESS result;
* words that are no task: a result with the parse error, and the server goes on;
* "put the orange into the green bowl" then a cancel while it runs: an INTERRUPTED result marked cancelled, the
  base's last Twist zero;
* Ctrl-C (SIGINT) between tasks: exit status 130.
"""

from __future__ import annotations

import json
import signal
import subprocess
import sys
import threading
import time
from collections.abc import Callable, Iterator
from pathlib import Path
from typing import Any

import pytest

from drivers.ros2.config import load_ros2_config

sys.path.insert(0, str(Path(__file__).resolve().parent))
from test_ros2_end_to_end import DREAM_BT, ROOT, running_sim_node


def test_the_grid_is_row_major_with_x_fastest() -> None:
    import numpy as np

    from dream_bt.app.ros2_monitor import occupancy_data

    class Maps:  # (ni, nj) = (3 along x, 2 along y)
        obstacle = np.zeros((3, 2), bool)
        navigable = np.zeros((3, 2), bool)

    Maps.obstacle[2, 0] = True  # x = 2, y = 0
    Maps.navigable[0, 1] = True  # x = 0, y = 1
    assert occupancy_data(Maps).tolist() == [-1, -1, 100, 0, -1, -1]


@pytest.fixture()
def robot(tmp_path: Path) -> Iterator[tuple[Path, dict[str, str], int]]:
    with running_sim_node(tmp_path) as started:
        yield started


class Listener:
    """The test's node: what the server publishes, and the base's velocity commands."""

    def __init__(self, topics: Path, domain: int) -> None:
        from geometry_msgs.msg import Twist
        from nav_msgs.msg import OccupancyGrid
        from std_msgs.msg import Empty, String

        from drivers.ros2.node import RosNode

        cfg = load_ros2_config(topics)
        self.node = RosNode.start("serve_test", domain_id=domain)
        self.lock = threading.Lock()
        self.states: list[dict[str, Any]] = []
        self.results: list[dict[str, Any]] = []
        self.maps: list[Any] = []
        self.twists: list[Any] = []
        m = cfg.monitor
        self.node.subscribe(m.state, String, lambda msg: self._keep(self.states, json.loads(msg.data)), "t", "state")
        self.node.subscribe(m.result, String, lambda msg: self._keep(self.results, json.loads(msg.data)), "t", "r")
        self.node.subscribe(m.map, OccupancyGrid, lambda msg: self._keep(self.maps, msg), "t", "map")
        self.node.subscribe(cfg.base.cmd_vel, Twist, lambda msg: self._keep(self.twists, msg), "t", "cmd_vel")
        self.instruction = self.node.publisher(m.instruction, String)
        self.cancel = self.node.publisher(m.cancel, Empty)
        self._string, self._empty = String, Empty

    def _keep(self, into: list[Any], item: Any) -> None:
        with self.lock:
            into.append(item)

    def send(self, text: str) -> None:
        self.instruction.publish(self._string(data=text))

    def wait(self, what: Callable[[], Any], timeout: float, message: str) -> Any:
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline:
            with self.lock:
                found = what()
            if found:
                return found
            time.sleep(0.1)
        raise AssertionError(message)


@pytest.mark.slow
def test_serve_runs_refuses_and_cancels_tasks(robot: tuple[Path, dict[str, str], int], tmp_path: Path) -> None:
    topics, env, domain = robot
    log = (tmp_path / "serve.log").open("w")
    server = subprocess.Popen(
        [*DREAM_BT, "serve", "--backend", "ros2", "--topics", str(topics), "--log-dir", str(tmp_path / "runs")],
        cwd=ROOT,
        env=env,
        stdout=log,
        stderr=subprocess.STDOUT,
    )
    listener = Listener(topics, domain)

    def logs() -> str:
        return (
            (tmp_path / "serve.log").read_text(encoding="utf-8")
            + "\n--- sim node:\n"
            + (tmp_path / "sim_node.log").read_text(encoding="utf-8")
        )

    try:
        listener.wait(lambda: listener.instruction.get_subscription_count() > 0, 60, "serve never subscribed")
        listener.send("find the cup")
        first = listener.wait(lambda: listener.results[:1], 90, f"no result for the cup\n{logs()}")[0]
        assert first["status"] == "SUCCESS", logs()
        assert first["instruction"] == "find the cup" and Path(first["run_dir"], "result.json").is_file()
        ticks = [s for s in listener.states if s.get("event") == "tick"]
        assert ticks and all({"path", "status"} <= set(n) for n in ticks[-1]["nodes"])
        assert any(s.get("running") for s in ticks)  # the running leaves and their feedback
        assert any(s.get("event") == "end" and s["result"]["status"] == "SUCCESS" for s in listener.states)
        grid = listener.maps[-1]
        assert grid.header.frame_id == "map" and grid.info.width * grid.info.height == len(grid.data)
        assert sum(1 for v in grid.data if v == 0) > 10 and sum(1 for v in grid.data if v == 100) > 0

        listener.send("sing a song")
        bad = listener.wait(lambda: listener.results[1:2], 20, f"no result for the bad instruction\n{logs()}")[0]
        assert bad["status"] == "ERROR" and bad["cause"] == "instruction" and "not an instruction" in bad["reason"]

        listener.send("put the orange into the green bowl")  # minutes long: still running when cancelled
        started = len(listener.states)
        listener.wait(
            lambda: [s for s in listener.states[started:] if s.get("event") == "tick" and s["tick"] > 5],
            30,
            f"the second task never ran\n{logs()}",
        )
        listener.cancel.publish(listener._empty())
        stopped = listener.wait(lambda: listener.results[2:3], 20, f"no result after the cancel\n{logs()}")[0]
        assert stopped["status"] == "INTERRUPTED" and stopped["cancelled"], stopped
        time.sleep(1.0)
        last = listener.twists[-1]
        assert (last.linear.x, last.linear.y, last.angular.z) == (0.0, 0.0, 0.0)

        server.send_signal(signal.SIGINT)
        assert server.wait(timeout=20) == 130, logs()
        assert "Traceback" not in logs()
    finally:
        listener.node.close()
        if server.poll() is None:
            server.kill()
            server.wait()
        log.close()
