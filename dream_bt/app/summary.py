"""What a run did, stage by stage: read back from its event log after the run, printed and kept as ``summary.json``.

A *stage* is one of the task's motion leaves (Navigate, Pickup, Place) at one place in the tree: the paper's
task is four stages (navigate to the object, pick it up, navigate to the container, place it). For each: how
often it ran, whether it succeeded, the robot time it took and the last thing it said. The relocations the
backend reports (the simulator's human) are matched to the events that followed them: which leaf noticed the
object was gone, and which found it again.
"""

from __future__ import annotations

import json
from collections.abc import Iterable, Mapping
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any, TextIO

STAGE_LEAVES = ("Navigate", "Pickup", "Place")
"""The leaves whose runs are the task's stages."""

SEARCH_LEAVES = ("Localize", "Reacquire")
"""The leaves whose success means the target was found (again): LookAround, Explore and Revisit succeed by
looking, whether or not they saw it."""

MOCKS = ("ScriptedStatus", "AlwaysSuccess", "AlwaysFailure")
"""What ``--mock`` puts in a leaf's place: such a node is still a stage when its name is a stage's."""


def _leaf_type(event: Mapping[str, Any]) -> str | None:
    """The stage leaf an event's node is (by its type, or for a mocked leaf by its name), or None."""
    leaf = str(event.get("id", ""))
    if leaf in STAGE_LEAVES:
        return leaf
    if leaf in MOCKS:
        name = str(event.get("node", "")).rsplit("/", 1)[-1]
        return next((s for s in STAGE_LEAVES if s.lower() == name.lower()), None)
    return None


@dataclass
class Stage:
    """One stage leaf at one place in the tree.

    Attributes:
        label: "Navigate (navigate_to_object)": the leaf's type and the subtree it runs in.
        node: the node's path.
        attempts: how many times it started.
        successes: how many of them succeeded.
        time_s: the robot time spent in it, all attempts together.
        last: its last feedback (on failure, the reason).
    """

    label: str
    node: str
    attempts: int = 0
    successes: int = 0
    time_s: float = 0.0
    last: str = ""
    _started: float | None = field(default=None, repr=False)

    @property
    def succeeded(self) -> bool:
        """Whether its last attempt succeeded (a stage that failed and then succeeded on a retry did)."""
        return self.successes > 0

    def to_dict(self) -> dict[str, Any]:
        """The stage as JSON-able values."""
        record = asdict(self)
        record.pop("_started")
        record["success"] = self.succeeded
        return record


@dataclass
class RelocationNote:
    """A relocation and how the tree handled it.

    Attributes:
        time_s: when the object was moved (robot time).
        description: what moved, from where to where (the backend's words).
        noticed: the first failure after it ("t=23.0 s navigate: ... no longer there"), or "".
        found_again: the first search success after that, or "".
    """

    time_s: float
    description: str
    noticed: str = ""
    found_again: str = ""


@dataclass
class RunSummary:
    """Stages, relocations and replans of one run."""

    stages: list[Stage]
    relocations: list[RelocationNote]
    replans: int
    log_dir: str
    targets: dict[str, str] = field(default_factory=dict)
    """What the tree holds at the end, by blackboard key ("pick_target": "orange at (5.05, 0.41, 0.94)")."""
    arrivals: list[float] = field(default_factory=list)
    """The robot times at which a Navigate leaf succeeded (where the base docked)."""

    def to_dict(self) -> dict[str, Any]:
        """The summary as JSON-able values."""
        return {
            "stages": [s.to_dict() for s in self.stages],
            "relocations": [asdict(r) for r in self.relocations],
            "replans": self.replans,
            "targets": self.targets,
            "log_dir": self.log_dir,
        }


def _label(node: str, leaf: str) -> str:
    """The leaf's type and the nearest named part of the tree above it that says what for."""
    parts = node.split("/")[:-1]
    for part in reversed(parts):
        if part.startswith(("navigate_to_", "approach_and_", "deliver", "fetch", "go_to")):
            return f"{leaf} ({part})"
    return leaf


def read_stages(events: Iterable[Mapping[str, Any]]) -> list[Stage]:
    """The stage leaves' runs from a run's status events, in the order they first started."""
    stages: dict[str, Stage] = {}
    for event in events:
        leaf = _leaf_type(event) if event.get("event") == "status" else None
        if leaf is None:
            continue
        node, now = str(event["node"]), float(event.get("t", 0.0))
        stage = stages.setdefault(node, Stage(_label(node, leaf), node))
        before, after = event.get("from"), event.get("to")
        if before == "IDLE" and after != "IDLE":
            stage.attempts += 1
            stage._started = now
        if after in ("SUCCESS", "FAILURE") and before != after:
            stage.successes += after == "SUCCESS"
            if stage._started is not None:
                stage.time_s = round(stage.time_s + now - stage._started, 1)
                stage._started = None
            stage.last = str(event.get("feedback", ""))
        elif after == "IDLE" and before == "RUNNING" and stage._started is not None:  # halted
            stage.time_s = round(stage.time_s + now - stage._started, 1)
            stage._started = None
    return list(stages.values())


def match_relocations(
    events: list[Mapping[str, Any]], relocations: Iterable[Mapping[str, Any]]
) -> list[RelocationNote]:
    """Each relocation with the first failure of a stage after it (the stage that noticed it) and the first search
    success after that failure (the leaf that found the object again)."""
    notes = []
    for move in relocations:
        note = RelocationNote(float(move["time_s"]), str(move["description"]))
        noticed_at = None
        for event in events:
            if event.get("event") != "status" or float(event.get("t", 0.0)) < note.time_s:
                continue
            what = f"t={float(event['t']):.1f} s {str(event['node']).rsplit('/', 1)[-1]}: {event.get('feedback', '')}"
            changed = event.get("from") != event.get("to")
            if noticed_at is None and event.get("id") in STAGE_LEAVES and event.get("to") == "FAILURE" and changed:
                note.noticed, noticed_at = what, float(event["t"])
            elif (
                noticed_at is not None and event.get("id") in SEARCH_LEAVES and event.get("to") == "SUCCESS" and changed
            ):
                note.found_again = what
                break
        notes.append(note)
    return notes


def summarize(
    run_dir: Path,
    relocations: Iterable[Mapping[str, Any]] = (),
    leaf_stats: Mapping[str, Mapping[str, int]] = {},
    targets: Mapping[str, str] = {},
) -> RunSummary:
    """Read a run folder's ``events.jsonl`` into a summary.

    Args:
        run_dir: the run folder.
        relocations: the backend's relocations (``time_s`` and ``description`` each).
        leaf_stats: each leaf's counters by node path (Navigate's ``replans``).
        targets: the targets the tree holds at the end, in words, by blackboard key.
    """
    path = run_dir / "events.jsonl"
    events = [json.loads(line) for line in path.read_text(encoding="utf-8").splitlines() if line.strip()]
    replans = sum(int(stats.get("replans", 0)) for stats in leaf_stats.values())
    stages, moves = read_stages(events), match_relocations(events, relocations)
    arrivals = [
        float(e.get("t", 0.0))
        for e in events
        if e.get("event") == "status" and _leaf_type(e) == "Navigate" and e.get("to") == "SUCCESS"
        and e.get("from") != "SUCCESS"
    ]  # fmt: skip
    return RunSummary(stages, moves, replans, str(run_dir), dict(targets), arrivals)


def print_summary(summary: RunSummary, stream: TextIO) -> None:
    """The stages as a small table, then the relocations, the replans and where the logs are."""
    if summary.stages:
        width = max(len(s.label) for s in summary.stages)
        print(f"{'stage':<{width}}  result   attempts  time", file=stream)
        for s in summary.stages:
            result = "success" if s.succeeded else "failed "
            print(f"{s.label:<{width}}  {result}  {s.attempts:>8}  {s.time_s:5.1f} s", file=stream)
    else:
        print("no stage started", file=stream)
    for r in summary.relocations:
        print(f"relocation at {r.time_s:.1f} s: {r.description}", file=stream)
        print(f"  noticed: {r.noticed or 'not noticed'}", file=stream)
        print(f"  found again: {r.found_again or 'not found again'}", file=stream)
    for key, target in summary.targets.items():
        print(f"{key}: {target}", file=stream)
    print(f"replans: {summary.replans}; logs in {summary.log_dir}", file=stream)
