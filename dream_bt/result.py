"""How a run ended: :class:`RunResult`, written as ``result.json`` and printed as one paragraph.

It is its own module so that the runner and the views that show a result (the live view) both read it
without importing each other.
"""

from __future__ import annotations

import json
import os
import sys
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any, TextIO

from dream_bt.exit_status import ExitStatus

#: The parts of a run whose fault ends it with ERROR (``RunResult.cause``). "tree" is the tree as written (a
#: script, a port without a value: bad input, exit 2); "leaf" is a node's own code raising; "setup" a leaf's
#: ``setup`` raising before the first tick.
CAUSES = ("tree", "leaf", "setup", "clock", "step", "event log", "live view", "halt", "on_stop", "runner")


@dataclass
class RunResult:
    """How a run ended.

    Attributes:
        status: SUCCESS, FAILURE, INTERRUPTED, ERROR or TIMEOUT.
        reason: why, in words (a failed leaf's feedback message, the error of a fault).
        failed_node: the path of the node that failed or raised, when one did.
        ticks: ticks run.
        robot_time_s: robot time at the end.
        wall_time_s: wall-clock time the run took.
        tree: the ID of the tree that ran.
        cause: for ERROR, which part faulted (one of :data:`CAUSES`).
        errors: everything that went wrong while stopping and closing, after the first cause (a leaf whose
            ``terminate`` raised, an ``on_stop`` that failed, an event log that could not be closed).
        extra: what the backend adds (the simulator's summary).
    """

    status: str
    reason: str = ""
    failed_node: str | None = None
    ticks: int = 0
    robot_time_s: float = 0.0
    wall_time_s: float = 0.0
    tree: str = ""
    cause: str = ""
    errors: list[str] = field(default_factory=list)
    extra: dict[str, Any] = field(default_factory=dict)

    @property
    def exit_code(self) -> int:
        """The process exit status for this result (see :class:`~dream_bt.exit_status.ExitStatus`)."""
        if self.status == "SUCCESS":
            return ExitStatus.SUCCESS
        if self.status == "INTERRUPTED":
            return ExitStatus.INTERRUPTED
        if self.status == "ERROR" and self.cause == "tree":
            return ExitStatus.BAD_INPUT  # a script or port error: the same status as under `dream-bt tick`
        return ExitStatus.FAILURE

    def to_dict(self) -> dict[str, Any]:
        """The result as a JSON-able dict."""
        return asdict(self)


def write_result(result: RunResult, run_dir: Path) -> Path:
    """Write ``result.json`` atomically into the run folder."""
    run_dir.mkdir(parents=True, exist_ok=True)
    path = run_dir / "result.json"
    tmp = path.with_suffix(".json.tmp")
    tmp.write_text(json.dumps(result.to_dict(), indent=2, default=str) + "\n", encoding="utf-8")
    os.replace(tmp, path)
    return path


def print_result(result: RunResult, stream: TextIO = sys.stderr) -> None:
    """One paragraph: how the run ended and, if it did not succeed, which node failed and why."""
    line = f"dream-bt: {result.status} after {result.ticks} ticks ({result.robot_time_s:.1f} s robot time)"
    if result.status != "SUCCESS":
        line += f": {result.reason}"
        if result.failed_node:
            line += f" (node {result.failed_node})"
    print(line, file=stream)
