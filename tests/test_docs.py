"""The documentation names only files and modules that exist (README.md and docs/*.md).

A path with a folder and a suffix (``dream_bt/runner.py``, ``docs/DEVELOPING.md``, ``../shared/...``) must be a
file of the repository (or of the shared data beside it); a dotted name of a module (``dream_bt.runner``,
``memory.localizer.pipeline.HybridLocalizer``) must import as written up to its first capitalised part.
Generated paths (``runs/<time>-<object>/``, globs), fenced code blocks (examples of file formats and
commands, not references) and method calls on a variable (``memory.save(path)``) are skipped.
"""

from __future__ import annotations

import re
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
DOCS = [ROOT / "README.md", *sorted((ROOT / "docs").glob("*.md"))]
SUFFIXES = "py|md|xml|yaml|yml|json|toml|sh|txt|urdf|cfg|ini"
PATH = re.compile(rf"(?<![\w/.<>*-])((?:\.\./)*[\w.-]+(?:/[\w.-]+)+\.(?:{SUFFIXES}))(?![\w/*<>-])")
MODULE = re.compile(r"`((?:dream_bt|skills|memory|drivers)(?:\.\w+)+)(?![\w(])")


def _module_exists(dotted: str) -> bool:
    parts = dotted.split(".")
    path = ROOT
    for part in parts:
        if part[:1].isupper():  # a class or constant: what comes before it was a module
            return True
        if (path / part).is_dir():
            path = path / part
        elif (path / f"{part}.py").is_file():
            return True  # a module; what follows is a name inside it
        else:
            return path != ROOT and (path / "__init__.py").is_file() and part.islower() and _is_name(path, part)
    return True


def _is_name(package: Path, name: str) -> bool:
    """Whether a package's ``__init__`` names ``name`` (a function or value re-exported there)."""
    return re.search(rf"\b{re.escape(name)}\b", (package / "__init__.py").read_text(encoding="utf-8")) is not None


def stale_references(doc: Path) -> list[str]:
    stale = []
    fenced = False
    for number, line in enumerate(doc.read_text(encoding="utf-8").splitlines(), start=1):
        if line.lstrip().startswith("```"):
            fenced = not fenced
            continue
        if fenced:
            continue
        for match in PATH.finditer(line):
            reference = match.group(1)
            if reference.startswith("runs/"):
                continue
            for base in (ROOT, doc.parent):
                if (base / reference).exists():
                    break
            else:
                stale.append(f"{doc.relative_to(ROOT)}:{number}: no file {reference}")
        for match in MODULE.finditer(line):
            if not _module_exists(match.group(1)):
                stale.append(f"{doc.relative_to(ROOT)}:{number}: no module {match.group(1)}")
    return stale


@pytest.mark.parametrize("doc", DOCS, ids=lambda d: str(d.relative_to(ROOT)))
def test_docs_name_only_files_that_exist(doc: Path) -> None:
    stale = stale_references(doc)
    assert stale == [], "\n".join(stale)
