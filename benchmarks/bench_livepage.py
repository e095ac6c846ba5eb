"""Live page benchmark: the tick rate with and without ``--viz``, with no page open (and with one, for reference).

Run: ``.venv/bin/python benchmarks/bench_livepage.py [--robot-seconds 60] [--repeats 3] [--no-sim]``.

Two measurements, each repeated and alternated (the median is printed):

* the engine alone: the task tree (pick_and_place.xml, its skill leaves scripted to keep running) ticked as fast
  as the machine goes on the simulated clock, with no view, with the live page served but no page open, with
  the live page also recording ``viz/`` snapshots (what ``--viz`` does), and with a page reading the stream;
* the whole ``dream-bt run`` in the simulator (scripted skill leaves, so the robot stands and perception runs),
  without and with ``--viz``: ticks per wall second from ``result.json``. The commands are printed.

Prints numbers; not run by pytest.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
import threading
import time
import urllib.request
from collections.abc import Callable
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parents[1]
SKILLS = ("Localize", "Explore", "Navigate", "Reacquire", "Pickup", "Place", "LookAround", "Revisit")


def _rules(folder: Path, ticks: int) -> Path:
    path = folder / "rules.yaml"
    pattern = "R" * ticks + "S"
    path.write_text("".join(f"- {{type: {s}, with: ScriptedStatus, pattern: {pattern}}}\n" for s in SKILLS))
    return path


class _Timed:
    """A run view that times what another one costs on the tick thread (its status and tick hooks)."""

    def __init__(self, view: Any) -> None:
        self.view = view
        self.seconds = 0.0

    def start(self, tree: Any) -> None:
        self.view.start(tree)

    def on_status(self, node: Any, old: Any, new: Any) -> None:
        started = time.perf_counter()
        self.view.on_status(node, old, new)
        self.seconds += time.perf_counter() - started

    def update(self, tree: Any, robot_time: float, tick: int) -> None:
        started = time.perf_counter()
        self.view.update(tree, robot_time, tick)
        self.seconds += time.perf_counter() - started

    def close(self, tree: Any, result: Any) -> None:
        self.view.close(tree, result)


def _engine_run(
    rules: Path, robot_seconds: float, make_view: Callable[[Path], Any], folder: Path
) -> tuple[float, float]:
    """Ticks per wall second of the task tree on the simulated clock with the view ``make_view`` gives, and the
    view's own microseconds per tick on the tick thread."""
    from dream_bt.app.common import load_tree, registry_for
    from dream_bt.blackboard import ScopeEnvironment
    from dream_bt.builder import build_tree
    from dream_bt.clock import SimulatedClock
    from dream_bt.eventlog import EventLog
    from dream_bt.mocking import apply_mock_rules, load_mock_rules
    from dream_bt.nodes.base import TreeContext
    from dream_bt.runner import Runner

    library = load_tree(ROOT / "trees" / "pick_and_place.xml", [])
    registry = registry_for(library)
    library = apply_mock_rules(library, load_mock_rules(rules))
    tree = build_tree(library, registry, context=TreeContext(clock=SimulatedClock()))
    environment = ScopeEnvironment(tree.scope)
    for key, value in {"pick": "orange", "place": "green bowl"}.items():
        environment.set(key, value)
    made = make_view(folder)
    view = _Timed(made) if made is not None else None
    runner = Runner(tree, max_time_s=robot_seconds, live=view, event_log=EventLog(folder / "events.jsonl"))
    result = runner.run()
    tree.dispose()
    cost = 1e6 * view.seconds / result.ticks if view is not None else 0.0
    return result.ticks / result.wall_time_s, cost


def _no_view(folder: Path) -> None:
    return None


def _page(record: bool, reader: bool) -> Callable[[Path], Any]:
    def make(folder: Path) -> Any:
        from dream_bt.livepage import LivePage, LiveServer, LiveState

        state = LiveState(viz_dir=folder / "viz")
        server = LiveServer(state, port=0)
        server.start()
        if reader:
            threading.Thread(target=_read, args=(server.url + "api/stream",), daemon=True).start()
            while state.clients == 0:
                time.sleep(0.01)
        return LivePage(state, server, None, folder / "viz" if record else None)

    return make


def _read(url: str) -> None:
    try:
        with urllib.request.urlopen(url, timeout=600) as reply:
            for _ in reply:
                pass
    except OSError:
        pass


def _cli_run(rules: Path, robot_seconds: float, viz: bool, folder: Path) -> tuple[float, str]:
    run_dir = folder / ("viz" if viz else "plain")
    command = [
        sys.executable, "-m", "dream_bt.app", "run", "put the orange into the green bowl", "--mock", str(rules),
        "--max-time", str(robot_seconds), "--quiet", "--no-rgbd", "--run-dir", str(run_dir),
    ]  # fmt: skip
    if viz:
        command += ["--viz", "--port", "0"]
    env = {**os.environ, "ROS_AUTOMATIC_DISCOVERY_RANGE": "LOCALHOST"}
    subprocess.run(command, check=False, capture_output=True, env=env, cwd=ROOT)
    result = json.loads((run_dir / "result.json").read_text())
    return result["ticks"] / result["wall_time_s"], " ".join(command[1:])


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--robot-seconds", type=float, default=60.0, help="robot seconds per run (10 ticks each)")
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--no-sim", action="store_true", help="only the engine measurement")
    parser.add_argument("--no-engine", action="store_true", help="only the simulator measurement")
    args = parser.parse_args()
    os.environ.setdefault("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")
    with tempfile.TemporaryDirectory() as tmp:
        folder = Path(tmp)
        rules = _rules(folder, ticks=60_000)
        modes: dict[str, Callable[[Path], Any]] = {
            "no view": _no_view,
            "live page, no page open": _page(record=False, reader=False),
            "live page + viz/ snapshots, no page open (--viz)": _page(record=True, reader=False),
            "live page + viz/ snapshots, one page open": _page(record=True, reader=True),
        }
        if args.no_engine:
            modes = {}
        rates: dict[str, list[float]] = {name: [] for name in modes}
        costs: dict[str, list[float]] = {name: [] for name in modes}
        for repeat in range(args.repeats):
            order = list(modes.items())
            for name, make in order if repeat % 2 else order[::-1]:  # alternated: the machine's drift cancels
                run_folder = folder / f"{repeat}-{len(rates[name])}-{abs(hash(name))}"
                run_folder.mkdir()
                rate, cost = _engine_run(rules, args.robot_seconds, make, run_folder)
                rates[name].append(rate)
                costs[name].append(cost)
        if modes:
            print(f"engine alone, pick_and_place.xml with scripted leaves, {args.robot_seconds:g} robot s per run:")
        for name, values in rates.items():
            runs = ", ".join(f"{v:.0f}" for v in values)
            cost = statistics.median(costs[name])
            print(f"  {name:<50} {statistics.median(values):6.0f} ticks/s  view {cost:6.1f} us/tick  (runs: {runs})")
        if args.no_sim:
            return 0
        sim: dict[bool, list[float]] = {False: [], True: []}
        commands = {}
        sim_rules = _rules(folder, ticks=60_000)
        for repeat in range(args.repeats):
            for viz in (False, True) if repeat % 2 else (True, False):
                rate, commands[viz] = _cli_run(sim_rules, args.robot_seconds, viz, folder / f"sim{repeat}")
                sim[viz].append(rate)
        print(f"dream-bt run in the simulator (S1, scripted skill leaves), {args.robot_seconds:g} robot s per run:")
        for viz in (False, True):
            values = sim[viz]
            label = "with --viz, no page open" if viz else "without --viz"
            runs = ", ".join(f"{v:.1f}" for v in values)
            print(f"  {label:<50} {statistics.median(values):8.1f} ticks/s  (runs: {runs})")
            print(f"    {commands[viz]}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
