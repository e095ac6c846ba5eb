"""Importing the localizer's configuration stays light: the configuration file reader must not load torch."""

from __future__ import annotations

import subprocess
import sys


def test_config_import_loads_no_model_library() -> None:
    code = (
        "import sys, memory.localizer.config\n"
        "heavy = [m for m in ('torch', 'transformers', 'cv2', 'memory.spatial_memory') if m in sys.modules]\n"
        "assert not heavy, heavy\n"
        "from memory.localizer import LocalizerConfig\n"
        "assert LocalizerConfig.__module__ == 'memory.localizer.config'\n"
    )
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert done.returncode == 0, done.stderr


def test_names_resolve_to_their_modules_and_unknown_ones_fail() -> None:
    import memory.localizer as pkg
    from memory.localizer import pipeline

    assert pkg.HybridLocalizer is pipeline.HybridLocalizer and "NotFound" in dir(pkg)

    try:
        pkg.NoSuchThing  # noqa: B018
    except AttributeError as exc:
        assert "NoSuchThing" in str(exc)
    else:
        raise AssertionError("an unknown name resolved")
