"""The backend seam: what ``dream-bt run`` needs of a session, whichever robot is behind it.

A session gives the tree its devices, memory, localizer and configuration (``tree.setup(**session.resources())``),
runs perception beside the tree, and stops the robot. Two implement it:

* `skills.session.SimSession`: the built-in simulator, stepped by the runner; perception runs in the tick (so
  that a seeded run is reproducible);
* `skills.ros2_session.Ros2Session`: the robot's ROS 2 drivers (`drivers.ros2`); the robot moves on its own
  clock and perception (frame integration, RMP) runs on a thread of its own, so that the tree keeps its rate.

The skills never see which: they receive the same `drivers.interfaces.Robot`, `memory.spatial_memory.SpatialMemory`
and `memory.localizer.pipeline.HybridLocalizer` from either.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from typing import Any, Protocol, runtime_checkable

from drivers.interfaces import Robot
from memory.localizer.pipeline import HybridLocalizer
from memory.spatial_memory import SpatialMemory


@runtime_checkable
class Session(Protocol):
    """A running backend: a robot with its perception, memory and localizer."""

    @property
    def robot(self) -> Robot:
        """The devices the leaves drive."""
        ...

    @property
    def memory(self) -> SpatialMemory:
        """The spatial memory perception feeds."""
        ...

    @property
    def localizer(self) -> HybridLocalizer:
        """The hybrid localizer over the memory."""
        ...

    @property
    def path(self) -> list[tuple[float, float, float]]:
        """(robot time, x, y) of the base as SLAM estimated it, every step."""
        ...

    def resources(self) -> dict[str, Any]:
        """What the leaves receive in ``setup(**resources)``: robot, memory, localizer, config."""
        ...

    def step(self, dt: float) -> None:
        """Called by the runner before each tick with the robot time since the last call; cheap on a robot."""
        ...

    def end_tick(self) -> None:
        """Called after each tick (a backend whose perception runs on its own thread gets the memory back)."""
        ...

    def stop(self, reason: str) -> None:
        """Stop every device that can move (the run ended other than by success).

        Raises:
            RuntimeError: naming each device that failed to stop (after all were told to).
        """
        ...

    def close(self) -> None:
        """Release the backend (an RGB-D log finished, a node destroyed)."""
        ...

    def summary(self) -> dict[str, Any]:
        """What the run's result records about the backend and the memory."""
        ...

    def relocations(self) -> list[dict[str, Any]]:
        """What a simulated human moved (for the summary, never for a skill); [] where there is none."""
        ...

    def save_map(
        self,
        path: Path,
        dock_times: Sequence[float] = (),
        targets: Sequence[tuple[str, tuple[float, float]]] = (),
        query: str = "",
    ) -> bool:
        """Draw the memory's maps with the robot's path as a PNG; False when the memory is still empty."""
        ...


def stop_devices(robot: Robot) -> None:
    """A session's ``stop``: tell the base, the arm and the gripper to stop; one that fails to stop does not keep
    the others moving.

    Raises:
        RuntimeError: naming each device that failed to stop (after all were told to).
    """
    failures = []
    for name in ("base", "arm", "gripper"):
        try:
            getattr(robot, name).stop()
        except Exception as exc:  # every device is told, whatever the one before did
            failures.append(f"the {name} ({type(exc).__name__}: {exc})")
    if failures:
        raise RuntimeError(f"could not stop {', '.join(failures)}")


def draw_session_maps(
    memory: SpatialMemory,
    path: Sequence[tuple[float, float, float]],
    text_encoder: Any,
    output: Path,
    dock_times: Sequence[float] = (),
    targets: Sequence[tuple[str, tuple[float, float]]] = (),
    query: str = "",
) -> bool:
    """A session's ``save_map``: the memory's maps with the path, the docking points and the targets, as a PNG.

    Args:
        memory: the memory to draw.
        path: (robot time, x, y) of the base.
        text_encoder: embeds `query` for its semantic map.
        output: the PNG to write.
        dock_times: robot times at which a Navigate leaf arrived (the docking points are the path there).
        targets: (label, (x, y)) of the targets to mark.
        query: the words whose semantic map is drawn.

    Returns:
        False when the memory is still empty (nothing is written).
    """
    import numpy as np

    from skills.run_maps import MapMarks, save_run_maps

    track = np.array([(x, y) for _, x, y in path]) if path else np.zeros((0, 2))
    times = np.array([t for t, _, _ in path])
    docks = [tuple(track[int(np.argmin(np.abs(times - t)))]) for t in dock_times] if len(times) else []
    marks = MapMarks(track, [(float(x), float(y)) for x, y in docks], targets, query)
    return save_run_maps(memory, marks, output, text_encoder)
