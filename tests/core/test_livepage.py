"""The live page's server and run view (``dream-bt run --viz``, ``dream-bt view``), without a browser.

The server answers on 127.0.0.1 with our own page (nothing from the internet), streams a run's status changes as
server-sent events at most a few times a second, releases its port when closed, and a finished run's log folder
is served again in replay mode; a bad log folder is one paragraph and exit status 2.
"""

from __future__ import annotations

import json
import re
import socket
import threading
import time
import urllib.request
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from cli_helpers import run_cli, write_skill_rules

from dream_bt.builder import BuiltTree, build_tree
from dream_bt.clock import SimulatedClock
from dream_bt.eventlog import EventLog
from dream_bt.livepage import CameraFrame, LivePage, LiveServer, LiveState, MapFrame
from dream_bt.livepage.encode import map_payload
from dream_bt.livepage.replay import ReplayError, load_replay
from dream_bt.livepage.server import STATIC_DIR, ServerError
from dream_bt.nodes.base import TreeContext
from dream_bt.registry import default_registry
from dream_bt.runner import Runner
from dream_bt.testing import library_from_source

TREE = """<root BTCPP_format="4"><BehaviorTree ID="T">
  <Sequence name="main"><Sleep name="wait" msec="1000"/><AlwaysSuccess name="done"/></Sequence>
</BehaviorTree></root>"""


def _tree() -> BuiltTree:
    return build_tree(library_from_source(TREE), default_registry(), context=TreeContext(clock=SimulatedClock()))


def _get(url: str) -> tuple[int, str, bytes]:
    with urllib.request.urlopen(url, timeout=5) as reply:
        return reply.status, reply.headers.get("Content-Type", ""), reply.read()


class FakeSource:
    """A map with one obstacle and a camera image, as the simulator's source gives them."""

    def map_frame(self, tree: BuiltTree) -> MapFrame:
        occupancy = np.zeros((20, 10), np.int8)
        occupancy[19, 0] = 1
        values = {"recency": np.linspace(0, 1, 200).reshape(20, 10)}
        path = np.array([[0.1, 0.1], [0.5, 0.4]])
        return MapFrame((0.0, 0.0), 0.1, occupancy, values, (0.5, 0.4, 0.0), path, path, (1.5, 0.5), (1.2, 0.5))

    def camera_frame(self, tree: BuiltTree) -> CameraFrame:
        rgb = np.full((48, 64, 3), 120, np.uint8)
        return CameraFrame(rgb, np.full((48, 64), 1.5), 0.0, rgb, (8, 8, 32, 24), "a green bowl", "green bowl")


@pytest.fixture
def server() -> Any:
    state = LiveState()
    served = LiveServer(state, port=0)
    served.start()
    yield served
    served.close()


def test_the_server_serves_our_page_on_127_0_0_1(server: LiveServer) -> None:
    assert server.address is not None and server.address[0] == "127.0.0.1"
    assert server.url == f"http://127.0.0.1:{server.port}/"
    status, kind, body = _get(server.url)
    assert status == 200 and kind.startswith("text/html")
    for script in ("tree.js", "map.js", "app.js"):
        assert f'src="/static/{script}"' in body.decode()
        assert _get(f"{server.url}static/{script}")[0] == 200
    hello = json.loads(_get(f"{server.url}api/hello")[2])
    assert hello["mode"] == "live" and hello["result"] is None


def test_the_page_loads_nothing_from_the_internet() -> None:
    # Every asset ships with the project: no address but the SVG namespace appears in the page's files.
    for path in STATIC_DIR.iterdir():
        addresses = set(re.findall(r"https?://[^\s\"'`)]+", path.read_text(encoding="utf-8")))
        assert addresses <= {"http://www.w3.org/2000/svg"}, (path.name, addresses)


def test_the_port_is_released_on_close_and_a_port_in_use_is_an_error() -> None:
    first = LiveServer(LiveState(), port=0)
    first.start()
    with pytest.raises(ServerError, match=f"127.0.0.1:{first.port} is in use; choose another with --port"):
        LiveServer(LiveState(), port=first.port).start()
    first.close()
    with socket.socket() as probe:  # the port can be bound again at once
        probe.bind(("127.0.0.1", first.port))


def _read_stream(url: str, into: list[tuple[float, str, Any]]) -> None:
    with urllib.request.urlopen(url, timeout=15) as reply:
        kind = ""
        for raw in reply:
            line = raw.decode().rstrip("\n")
            if line.startswith("event: "):
                kind = line[7:]
            elif line.startswith("data: "):
                into.append((time.monotonic(), kind, json.loads(line[6:])))


def test_a_run_streams_status_changes_state_and_the_result(tmp_path: Path) -> None:
    state = LiveState(viz_dir=tmp_path / "viz")
    server = LiveServer(state, port=0)
    server.start()
    page = LivePage(state, server, FakeSource(), tmp_path / "viz", record_every_s=0.5, record_min_wall_s=0.0)
    tree = _tree()
    runner = Runner(tree, live=page, realtime=True, max_time_s=5.0, event_log=EventLog(tmp_path / "events.jsonl"))
    received: list[tuple[float, str, Any]] = []
    reader = threading.Thread(target=_read_stream, args=(f"{server.url}api/stream", received), daemon=True)
    reader.start()
    deadline = time.monotonic() + 5
    while state.clients == 0 and time.monotonic() < deadline:
        time.sleep(0.01)
    result = runner.run()
    reader.join(10)
    assert result.status == "SUCCESS" and not reader.is_alive()  # the stream ends when the run does
    kinds = [kind for _, kind, _ in received]
    assert {"events", "state", "map", "camera", "result"} <= set(kinds)
    changes = [(e["node"].rsplit("/", 1)[-1], e["to"]) for _, k, d in received if k == "events" for e in d]
    assert ("wait", "RUNNING") in changes and ("wait", "SUCCESS") in changes and ("done", "SUCCESS") in changes
    # At most four tree updates a second (the run lasts one second of wall time at 10 Hz).
    states = [t for t, kind, _ in received if kind == "state"]
    assert 2 <= len(states) <= 8
    assert min(np.diff(states)) > 0.15
    maps = [d for _, k, d in received if k == "map"]
    assert maps[0]["layers"]["occupancy"].startswith("data:image/png;base64,") and maps[0]["dock"] == [1.2, 0.5]
    cameras = [d for _, k, d in received if k == "camera"]
    assert cameras[0]["box"] == [0.125, 0.1667, 0.5, 0.5] and cameras[0]["answer"] == "a green bowl"
    assert received[-1][1] == "result" and received[-1][2]["status"] == "SUCCESS"


def test_with_no_page_open_the_run_copies_nothing(tmp_path: Path) -> None:
    state = LiveState()
    calls: list[str] = []

    class CountingSource(FakeSource):
        def map_frame(self, tree: BuiltTree) -> MapFrame:
            calls.append("map")
            return super().map_frame(tree)

    page = LivePage(state, None, CountingSource(), viz_dir=None)
    Runner(_tree(), live=page, max_time_s=5.0).run()
    hello = state.hello()
    assert calls == [] and hello["map"] is None  # no page, no recording: the source was never asked
    assert len([e for e in hello["events"] if e["event"] == "status"]) >= 6  # the timeline is still kept


def _finished_run(tmp_path: Path) -> Path:
    state = LiveState(viz_dir=tmp_path / "viz")
    page = LivePage(state, None, FakeSource(), tmp_path / "viz", record_every_s=0.5, record_min_wall_s=0.0)
    Runner(_tree(), live=page, max_time_s=5.0, event_log=EventLog(tmp_path / "events.jsonl"), realtime=True).run()
    (tmp_path / "task.json").write_text(json.dumps({"instruction": "wait a second"}))
    return tmp_path


def test_a_finished_run_is_served_again_from_its_log_folder(tmp_path: Path) -> None:
    run_dir = _finished_run(tmp_path)
    state = load_replay(run_dir)
    hello = state.hello()
    assert hello["mode"] == "replay" and hello["title"] == "wait a second"
    assert [n["path"].rsplit("/", 1)[-1] for n in hello["tree"]["nodes"]] == ["main", "wait", "done"]
    logged = [json.loads(line) for line in (run_dir / "events.jsonl").read_text().splitlines()]
    assert len(hello["events"]) == len([e for e in logged if e["event"] == "status"])
    assert hello["result"]["status"] == "SUCCESS" and hello["result"]["robot_time_s"] == pytest.approx(1.0)
    times = [entry["t"] for entry in hello["viz"]]
    assert times[0] == 0.0 and times[-1] == pytest.approx(1.0) and len(times) >= 3  # every 0.5 s, and the end
    server = LiveServer(state, port=0)
    server.start()
    try:
        snapshot = json.loads(_get(f"{server.url}api/viz/1")[2])
        assert snapshot["t"] == pytest.approx(0.5) and snapshot["map"]["size"] == [20, 10]
        assert snapshot["blackboard"] == {}
        with pytest.raises(urllib.error.HTTPError):
            _get(f"{server.url}api/viz/999")
    finally:
        server.close()


def test_a_log_cut_short_still_replays(tmp_path: Path) -> None:
    run_dir = _finished_run(tmp_path)
    lines = (run_dir / "events.jsonl").read_text().splitlines()
    (run_dir / "events.jsonl").write_text("\n".join(lines[:-3]) + '\n{"event": "sta')  # killed mid-line
    hello = load_replay(run_dir).hello()
    assert hello["result"]["status"] == "UNKNOWN" and "cut short" in hello["result"]["reason"]


@pytest.mark.parametrize(
    ("make", "message"),
    [
        (lambda d: d / "missing", "does not exist; expected the log folder of a run"),
        (lambda d: d, "has no events.jsonl; expected the log folder of a run of dream-bt run"),
        (lambda d: (d / "events.jsonl").write_text("not json\n{}\n") and d, "events.jsonl:1: not a JSON line"),
    ],
)
def test_a_bad_log_folder_is_one_paragraph_and_exit_2(tmp_path: Path, make: Any, message: str) -> None:
    log_dir = make(tmp_path)
    with pytest.raises(ReplayError, match=re.escape(message)):
        load_replay(log_dir)
    if message.startswith("does not"):  # the command says the same, with no traceback
        result = run_cli("view", str(log_dir), "--port", "0", timeout=60)
        assert result.returncode == 2, result.stderr
        assert result.stderr.startswith("dream-bt view: ") and message in result.stderr
        assert "Traceback" not in result.stderr and result.stderr.count("\n") == 1


def test_run_viz_on_a_port_in_use_is_bad_input(tmp_path: Path) -> None:
    rules = write_skill_rules(tmp_path / "rules.yaml")
    with socket.socket() as taken:
        taken.bind(("127.0.0.1", 0))
        taken.listen()
        port = str(taken.getsockname()[1])
        result = run_cli(
            "run", "put the orange into the green bowl", "--backend", "none", "--mock", str(rules), "--viz",
            "--port", port, "--run-dir", str(tmp_path / "run"), timeout=60,
        )  # fmt: skip
    assert result.returncode == 2, result.stderr
    assert f"dream-bt run --viz: the live page's address 127.0.0.1:{port} is in use" in result.stderr
    assert "Traceback" not in result.stderr


def test_run_viz_prints_the_address_and_records_snapshots(tmp_path: Path) -> None:
    rules = write_skill_rules(tmp_path / "rules.yaml", Pickup="RRRRRS")
    run_dir = tmp_path / "run"
    result = run_cli(
        "run", "put the orange into the green bowl", "--backend", "none", "--mock", str(rules), "--viz",
        "--port", "0", "--run-dir", str(run_dir), "--quiet", timeout=60,
    )  # fmt: skip
    assert result.returncode == 0, result.stderr
    assert re.search(r"^dream-bt: live page at http://127\.0\.0\.1:\d+/$", result.stderr, re.MULTILINE)
    index = (run_dir / "viz" / "index.jsonl").read_text().splitlines()
    assert index and json.loads(index[-1])["tick"] > 1  # the last snapshot is the end of the run


def test_the_map_picture_has_x_across_and_y_upwards() -> None:
    import base64
    import io

    from PIL import Image

    payload = map_payload(FakeSource().map_frame(_tree()))  # the obstacle is at the largest x, the smallest y
    data = base64.b64decode(payload["layers"]["occupancy"].split(",", 1)[1])
    picture = np.asarray(Image.open(io.BytesIO(data)))
    assert picture.shape == (10, 20, 4)  # nj rows (y), ni columns (x)
    assert tuple(picture[-1, -1, :3]) == (29, 31, 36) and picture[0, 0, 3] == 255  # bottom right: the obstacle


def test_a_source_that_raises_costs_the_map_not_the_run(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    class BrokenSource(FakeSource):
        def map_frame(self, tree: BuiltTree) -> MapFrame:
            raise RuntimeError("the memory is busy")

    page = LivePage(LiveState(), None, BrokenSource(), tmp_path / "viz", record_every_s=0.5, record_min_wall_s=0.0)
    result = Runner(_tree(), live=page, max_time_s=5.0).run()
    assert result.status == "SUCCESS" and page.source is None
    assert page.errors == ["the map and camera source raised RuntimeError: the memory is busy"]
    assert "warning: the live page shows no more maps" in capsys.readouterr().err
