"""Command-line values the benchmarks share: the `--scenes` list, checked against the built-in scenes."""

from __future__ import annotations

from pathlib import Path


def comma_list(text: str) -> tuple[str, ...]:
    """The non-empty, stripped items of a comma-separated option ("S1, S3," -> ("S1", "S3"))."""
    return tuple(item.strip() for item in str(text).split(",") if item.strip())


def scenes_argument(text: str) -> tuple[str, ...]:
    """The scenes a `--scenes` value names: built-in scene names or scene files.

    Raises:
        ValueError: a name that is neither a built-in scene nor a file (the message lists the built-in ones).
    """
    from drivers.sim.scene import list_scenes

    scenes = comma_list(text)
    known = set(list_scenes())
    for s in scenes:
        if s not in known and not Path(s).is_file():
            raise ValueError(f"--scenes: unknown scene {s!r}; expected built-in scenes {', '.join(sorted(known))}")
    return scenes


__all__ = ["comma_list", "scenes_argument"]
