"""Mangled tree files never crash a command: each gets an error naming the file, or works."""

from __future__ import annotations

import contextlib
import io
import random
from pathlib import Path

import pytest

from dream_bt.app.cli import main

ALPHABET = '<>/="{}&;\n \t@_-:aZ0'


def mangle(text: str, rng: random.Random) -> str:
    chars = list(text)
    for _ in range(rng.randint(1, 8)):
        roll, pos = rng.random(), rng.randrange(len(chars))
        if roll < 0.4:
            del chars[pos : pos + rng.randint(1, 20)]
        elif roll < 0.8:
            chars.insert(pos, rng.choice(ALPHABET))
        else:
            chars[pos:pos] = chars[rng.randrange(len(chars)) :][: rng.randint(1, 40)]
    return "".join(chars)


@pytest.mark.parametrize("suffix", [".xml", ".yaml"])
def test_mangled_trees_get_a_file_error_or_work(repo_root: Path, tmp_path: Path, monkeypatch, suffix: str) -> None:  # type: ignore[no-untyped-def]
    monkeypatch.setenv("DREAM_BT_DEBUG", "1")  # an unexpected exception must fail this test, not be summarised
    source = (repo_root / "trees" / f"pick_and_place{suffix}").read_text()
    rng = random.Random(7)
    for index in range(120):
        path = tmp_path / f"t{index}{suffix}"
        path.write_text(mangle(source, rng))
        for command in (["validate", str(path)], ["show", str(path)], ["tick", str(path), "--ticks", "2"]):
            err = io.StringIO()
            with contextlib.redirect_stderr(err), contextlib.redirect_stdout(io.StringIO()):
                code = main(command)
            assert code in (0, 1, 2), (command, err.getvalue())
            if code == 1:  # only a tree that cannot run here (unimplemented leaves), as documented
                assert "have no behaviour here" in err.getvalue(), err.getvalue()
            if code == 2:
                first = err.getvalue().splitlines()[0]
                assert first.startswith((str(path), "dream-bt tick:")), first
