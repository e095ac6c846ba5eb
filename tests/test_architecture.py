"""The import rules of the rooms (docs/DEVELOPING.md, "Rooms"), checked on the source with ``ast``.

* The engine (``dream_bt`` outside its composition roots ``dream_bt.app`` and ``dream_bt.testing.sim``:
  formats, nodes, builder, runner, display) imports nothing of ``skills``, ``memory``, ``drivers`` or the roots.
* ``memory`` and ``drivers`` import nothing of ``skills``, and of ``dream_bt`` only the user-file reader
  (``dream_bt.userfile``, a leaf module); they do not import each other.
* ``skills`` imports only the engine's leaf-author API of ``dream_bt``.
* No two files import each other, directly or around a circle, at module level.

Every import counts: inside functions (lazy imports), under ``if TYPE_CHECKING:`` and in ``try`` blocks; the
cycle rule counts what runs when a module is imported (everything but function bodies), type-checking imports
included, since a circle there is a circle in the design.
"""

from __future__ import annotations

import ast
from dataclasses import dataclass
from functools import cache
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
ROOMS = ("dream_bt", "skills", "memory", "drivers")

#: What a skill leaf may use of the engine: the leaf base classes, the tree model (ports), the registry it
#: registers with, the errors it raises, the clock it reads, and the user-file reader.
LEAF_AUTHOR_API = frozenset(
    {"dream_bt.nodes.base", "dream_bt.nodes.action_node", "dream_bt.treemodel", "dream_bt.registry"}
    | {"dream_bt.errors", "dream_bt.clock"}
    | {"dream_bt.userfile"}
)
USER_FILE_MODULE = "dream_bt.userfile"


@dataclass(frozen=True)
class Import:
    """One import of a project module by a project file."""

    source: str  # the importing module
    target: str  # the imported module (a file of the project)
    line: int
    module_level: bool  # runs when the importing module is imported (not inside a function)

    def __str__(self) -> str:
        return f"{module_path(self.source)}:{self.line}: imports {self.target}"


def module_path(module: str) -> str:
    base = ROOT / Path(*module.split("."))
    return str((base / "__init__.py" if base.is_dir() else base.with_suffix(".py")).relative_to(ROOT))


@cache
def project_modules() -> dict[str, Path]:
    modules: dict[str, Path] = {}
    for room in ROOMS:
        for path in sorted((ROOT / room).rglob("*.py")):
            parts = list(path.relative_to(ROOT).with_suffix("").parts)
            if parts[-1] == "__init__":
                parts = parts[:-1]
            modules[".".join(parts)] = path
    return modules


def _resolve(name: str) -> str | None:
    """The project module an import names (``a.b.c`` may be a module, or a name in module ``a.b``)."""
    modules = project_modules()
    while name:
        if name in modules:
            return name
        name = name.rpartition(".")[0]
    return None


class _Collector(ast.NodeVisitor):
    def __init__(self, module: str, is_package: bool) -> None:
        self.module = module
        self.package = module if is_package else module.rpartition(".")[0]
        self.imports: list[Import] = []
        self.depth = 0  # inside a function body

    def _add(self, name: str, line: int) -> None:
        target = _resolve(name)
        if target is not None and target != self.module:
            self.imports.append(Import(self.module, target, line, self.depth == 0))

    def visit_FunctionDef(self, node: ast.FunctionDef | ast.AsyncFunctionDef) -> None:
        self.depth += 1
        self.generic_visit(node)
        self.depth -= 1

    visit_AsyncFunctionDef = visit_FunctionDef  # noqa: N815 (ast.NodeVisitor's naming)

    def visit_Import(self, node: ast.Import) -> None:
        for alias in node.names:
            self._add(alias.name, node.lineno)

    def visit_ImportFrom(self, node: ast.ImportFrom) -> None:
        if node.level:
            base = self.package.split(".")
            base = base[: len(base) - (node.level - 1)]
            prefix = ".".join(base + ([node.module] if node.module else []))
        else:
            prefix = node.module or ""
        for alias in node.names:
            self._add(f"{prefix}.{alias.name}", node.lineno)  # a submodule, or a name in the module


@cache
def all_imports() -> tuple[Import, ...]:
    found: list[Import] = []
    for module, path in project_modules().items():
        collector = _Collector(module, path.name == "__init__.py")
        collector.visit(ast.parse(path.read_text(encoding="utf-8"), str(path)))
        found.extend(collector.imports)
    return tuple(found)


#: Modules of ``dream_bt`` that compose every room, as the application does: the CLI and its configuration
#: (``dream_bt.app``), and the simulator session of the skill-test kit (``dream_bt.testing.sim``).
COMPOSITION_ROOTS = ("dream_bt.app", "dream_bt.testing.sim")


def room(module: str) -> str:
    if any(module == root or module.startswith(root + ".") for root in COMPOSITION_ROOTS):
        return "app"
    return module.split(".")[0]


def test_the_rules_see_every_kind_of_import() -> None:
    # The checker itself: function-level and TYPE_CHECKING imports are found (runner -> builder is top level,
    # app.run -> skills.session is inside a function, liveview -> result is under TYPE_CHECKING).
    imports = {(i.source, i.target): i for i in all_imports()}
    assert imports["dream_bt.runner", "dream_bt.builder"].module_level
    assert not imports["dream_bt.app.run", "skills.session"].module_level
    assert imports["dream_bt.liveview", "dream_bt.result"].module_level


def test_the_engine_imports_no_room_and_not_the_application() -> None:
    bad = [str(i) for i in all_imports() if room(i.source) == "dream_bt" and room(i.target) != "dream_bt"]
    assert bad == [], "\n".join(bad)


def test_memory_and_drivers_import_only_the_user_file_reader_of_the_layers_above() -> None:
    bad = [
        str(i)
        for i in all_imports()
        if room(i.source) in ("memory", "drivers")
        and room(i.target) in ("skills", "app", "dream_bt")
        and i.target != USER_FILE_MODULE
    ]
    assert bad == [], "\n".join(bad)


def test_memory_and_drivers_do_not_import_each_other() -> None:
    pairs = {("memory", "drivers"), ("drivers", "memory")}
    bad = [str(i) for i in all_imports() if (room(i.source), room(i.target)) in pairs]
    assert bad == [], "\n".join(bad)


def test_skills_use_only_the_leaf_author_api_of_the_engine() -> None:
    bad = [
        str(i)
        for i in all_imports()
        if room(i.source) == "skills" and room(i.target) in ("dream_bt", "app") and i.target not in LEAF_AUTHOR_API
    ]
    assert bad == [], "\n".join(bad)


def test_the_user_file_reader_is_a_leaf() -> None:
    imported = [str(i) for i in all_imports() if i.source == USER_FILE_MODULE]
    assert imported == [], "\n".join(imported)


def import_cycles() -> list[list[str]]:
    """The circles of module-level imports between files (strongly connected components, Tarjan)."""
    graph: dict[str, set[str]] = {m: set() for m in project_modules()}
    for i in all_imports():
        if i.module_level:
            graph[i.source].add(i.target)
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    on_stack: set[str] = set()
    cycles: list[list[str]] = []

    def visit(node: str) -> None:
        index[node] = low[node] = len(index)
        stack.append(node)
        on_stack.add(node)
        for nxt in sorted(graph[node]):
            if nxt not in index:
                visit(nxt)
                low[node] = min(low[node], low[nxt])
            elif nxt in on_stack:
                low[node] = min(low[node], index[nxt])
        if low[node] == index[node]:
            component = []
            while True:
                member = stack.pop()
                on_stack.discard(member)
                component.append(member)
                if member == node:
                    break
            if len(component) > 1:
                cycles.append(sorted(component))

    for node in sorted(graph):
        if node not in index:
            visit(node)
    return cycles


#: Circles that their rooms' owners broke while this test was written: each has its own test below, so that one
#: coming back is named.
KNOWN_CIRCLES = {
    "simulator and its device facades": {"drivers.sim.simulator", "drivers.sim.devices"},
    "snapshot and spatial memory": {"memory.snapshot", "memory.spatial_memory"},
}


def _in_circle(modules: set[str]) -> bool:
    return any(modules <= set(cycle) for cycle in import_cycles())


def test_no_import_circles_between_files() -> None:
    cycles = import_cycles()
    assert cycles == [], "\n".join(" <-> ".join(c) for c in cycles)


def test_the_simulator_and_its_device_facades_do_not_import_each_other() -> None:
    assert not _in_circle(KNOWN_CIRCLES["simulator and its device facades"])


def test_the_snapshot_and_the_spatial_memory_do_not_import_each_other() -> None:
    assert not _in_circle(KNOWN_CIRCLES["snapshot and spatial memory"])
