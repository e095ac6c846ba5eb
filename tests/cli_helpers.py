"""Helpers that several test rooms share: running the CLI in a child process, scripting the skill leaves."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

SKILLS = ("Localize", "Explore", "Navigate", "Reacquire", "Pickup", "Place")


def cli_env() -> dict[str, str]:
    """The environment of a child `dream-bt`: DDS discovery stays on this machine."""
    return {**os.environ, "ROS_AUTOMATIC_DISCOVERY_RANGE": "LOCALHOST"}


def run_cli(*args: str, cwd: Path | None = None, timeout: float = 120) -> subprocess.CompletedProcess[str]:
    """Run `python -m dream_bt.app ARGS` (the `dream-bt` command) and return its exit status and output."""
    return subprocess.run(
        [sys.executable, "-m", "dream_bt.app", *args],
        capture_output=True,
        text=True,
        cwd=cwd,
        env=cli_env(),
        timeout=timeout,
    )


def write_skill_rules(path: Path, **patterns: str) -> Path:
    """Mock rules: each skill leaf type plays its pattern (``Navigate="RRS"``) or succeeds at once."""
    lines = []
    for skill in SKILLS:
        if skill in patterns:
            lines.append(f"- {{type: {skill}, with: ScriptedStatus, pattern: {patterns[skill]}}}\n")
        else:
            lines.append(f"- {{type: {skill}, with: AlwaysSuccess}}\n")
    path.write_text("".join(lines))
    return path
