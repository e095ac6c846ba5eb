"""A finished run, read back from its log folder for ``dream-bt view``: the same page, in replay mode.

The timeline and the tree's statuses come from ``events.jsonl`` (the tree line, every status change and note,
the result); the map, the camera and the blackboard at the scrubbed time come from the ``viz/`` snapshots that
``dream-bt run --viz`` recorded (a run without them shows the tree and the timeline only).
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

from dream_bt.livepage.snapshots import read_index
from dream_bt.livepage.state import REPLAY, LiveState

#: The event kinds the page's timeline shows (a log's ``tick`` lines are only the clock).
TIMELINE_EVENTS = ("status", "note")


class ReplayError(ValueError):
    """A log folder that cannot be shown; the message says which and what was expected."""


def _read_events(events_path: Path) -> list[dict[str, Any]]:
    try:
        lines = events_path.read_text(encoding="utf-8").splitlines()
    except (OSError, UnicodeDecodeError) as exc:
        raise ReplayError(f"{events_path}: cannot be read ({exc})") from None
    events = []
    for number, line in enumerate(lines, 1):
        if not line.strip():
            continue
        try:
            event = json.loads(line)
        except json.JSONDecodeError as exc:
            if number == len(lines):  # a run cut short mid-line: the lines before it still count
                break
            raise ReplayError(
                f"{events_path}:{number}: not a JSON line ({exc.msg}); expected a dream-bt event log"
            ) from None
        if not isinstance(event, dict) or "event" not in event:
            raise ReplayError(f"{events_path}:{number}: not an event; expected a dream-bt event log")
        events.append(event)
    return events


def _title(log_dir: Path) -> str:
    try:
        task = json.loads((log_dir / "task.json").read_text(encoding="utf-8"))
        return str(task.get("instruction", "")) if isinstance(task, dict) else ""
    except (OSError, ValueError):
        return ""


def load_replay(log_dir: Path) -> LiveState:
    """The page's state for a finished (or cut short) run.

    Args:
        log_dir: a run folder of ``dream-bt run`` (with ``events.jsonl``).

    Raises:
        ReplayError: no such folder, no event log in it, or a log that is not one.
    """
    if not log_dir.is_dir():
        what = "is not a folder" if log_dir.exists() else "does not exist"
        raise ReplayError(f"{log_dir} {what}; expected the log folder of a run (runs/<time>-<object>)")
    events_path = log_dir / "events.jsonl"
    if not events_path.is_file():
        raise ReplayError(
            f"{log_dir} has no events.jsonl; expected the log folder of a run of dream-bt run (runs/<time>-<object>)"
        )
    events = _read_events(events_path)
    trees = [e for e in events if e["event"] == "tree"]
    if not trees or not isinstance(trees[0].get("nodes"), list):
        raise ReplayError(f"{events_path}: no tree line; expected a dream-bt event log that starts with the tree")
    state = LiveState(REPLAY, viz_dir=log_dir / "viz")
    state.title = _title(log_dir)
    state.set_tree(trees[0])
    state.add_events([e for e in events if e["event"] in TIMELINE_EVENTS])
    for entry in read_index(log_dir / "viz"):
        state.add_viz(entry)
    results = [e for e in events if e["event"] == "result"]
    last_t = max((float(e.get("t", 0.0)) for e in events if "t" in e), default=0.0)
    if results:
        result = {k: v for k, v in results[-1].items() if k not in ("event", "wall")}
    else:
        result = {"status": "UNKNOWN", "reason": "the log ends without a result (the run was cut short)"}
    result.setdefault("robot_time_s", last_t)
    state.set_result(result)
    return state
