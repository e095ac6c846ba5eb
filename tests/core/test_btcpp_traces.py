"""Tick-by-tick trace tests: the executable specification of BehaviorTree.CPP v4's built-in nodes.

Every case lives in a YAML file under ``tests/core/traces/``; each file covers one node (or one
mechanism, like preconditions) and holds a list of cases. A case names a small BT.CPP v4 tree, how
many ticks to run at most, and what BT.CPP 4.10 reports after each ``tickExactlyOnce()``: the root's
result, the status of every node, and root-blackboard values. The expected traces were derived by
reading BT.CPP's source (see ``docs/btcpp-semantics.md``); the ``why`` field of a case says which
lines of the source decide the non-obvious steps.

Case format (keys not listed here are rejected, so that typos do not silently weaken a case)::

    node: Sequence                 # what the file specifies
    source: src/controls/...       # where BT.CPP (or Nav2) implements it
    cases:
      - description: one line, used in the test id
        why: optional reasoning, with source references
        deliberate_difference: optional; true where dream-bt knowingly departs from BT.CPP
        xml: |                     # a whole <root> document, or only the body of tree "Main"
          <Sequence name="S"> ... </Sequence>
        tree_id: optional tree to run (else the document's main tree)
        ticks: 12                  # the most ticks to run (the run stops at SUCCESS/FAILURE; SKIPPED goes on)
        period_ms: 100             # optional simulated time between ticks
        expect:                    # one entry per tick that must happen, no more and no fewer
          - root: RUNNING          # the root's result of that tick
            statuses: {S: RUNNING} # every node listed has that status; EVERY node not listed is IDLE
            blackboard: {ticks_A: 1}   # these root-blackboard entries, type-exact (1 is not 1.0)
            absent: [halted_A]     # these root-blackboard keys must not exist

The module imports ``dream_bt.testing`` inside the test, so that collection works before it exists.
"""

from __future__ import annotations

import math
import xml.etree.ElementTree as ET
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import pytest
import yaml

TRACES_DIR = Path(__file__).parent / "traces"
STATUSES = ("IDLE", "RUNNING", "SUCCESS", "FAILURE")
ROOT_RESULTS = ("RUNNING", "SUCCESS", "FAILURE", "SKIPPED")
FILE_KEYS = {"node", "source", "cases"}
CASE_KEYS = {"description", "why", "deliberate_difference", "xml", "tree_id", "ticks", "period_ms", "expect"}
TICK_KEYS = {"root", "statuses", "blackboard", "absent"}
# Elements that are not tree nodes: structure of the document, not things that get a status.
NON_NODE_TAGS = {"root", "BehaviorTree", "TreeNodesModel", "include"}


@dataclass(frozen=True)
class TraceCase:
    """One trace case, as read from a YAML file."""

    file: str
    description: str
    xml: str
    tree_id: str | None
    ticks: int
    period_ms: int
    expect: list[dict[str, Any]]
    deliberate_difference: bool

    @property
    def case_id(self) -> str:
        return f"{self.file}: {self.description}"


def _wrap(xml: str) -> str:
    """A bare tree body becomes the single tree "Main" of a BTCPP_format 4 document."""
    text = xml.strip()
    if text.startswith("<root") or text.startswith("<?xml"):
        return text
    head = '<root BTCPP_format="4" main_tree_to_execute="Main">\n<BehaviorTree ID="Main">'
    return f"{head}\n{text}\n</BehaviorTree>\n</root>"


def _load_cases() -> list[TraceCase]:
    cases: list[TraceCase] = []
    for path in sorted(TRACES_DIR.glob("*.yaml")):
        data = yaml.safe_load(path.read_text())
        if not isinstance(data, dict) or set(data) - FILE_KEYS or "cases" not in data:
            raise ValueError(f"{path}: expected a mapping with keys {sorted(FILE_KEYS)}")
        for index, raw in enumerate(data["cases"]):
            where = f"{path.name} case {index}"
            if not isinstance(raw, dict) or set(raw) - CASE_KEYS:
                raise ValueError(f"{where}: unknown keys {sorted(set(raw) - CASE_KEYS)}")
            for required in ("description", "xml", "ticks", "expect"):
                if required not in raw:
                    raise ValueError(f"{where}: missing key {required!r}")
            for tick_index, tick in enumerate(raw["expect"]):
                if not isinstance(tick, dict) or set(tick) - TICK_KEYS or "root" not in tick:
                    raise ValueError(f"{where} tick {tick_index + 1}: expected keys within {sorted(TICK_KEYS)}")
            cases.append(
                TraceCase(
                    file=path.stem,
                    description=str(raw["description"]),
                    xml=_wrap(str(raw["xml"])),
                    tree_id=raw.get("tree_id"),
                    ticks=int(raw["ticks"]),
                    period_ms=int(raw.get("period_ms", 100)),
                    expect=list(raw["expect"]),
                    deliberate_difference=bool(raw.get("deliberate_difference", False)),
                )
            )
    return cases


CASES = _load_cases()


def _node_names(xml: str) -> list[str]:
    """The name of every node in the document: its ``name`` attribute, else its tag (the node ID)."""
    names: list[str] = []
    for element in ET.fromstring(xml).iter():
        if element.tag in NON_NODE_TAGS or element.tag.endswith("_port"):
            continue
        names.append(element.get("name", element.tag))
    return names


def _same(expected: Any, actual: Any) -> bool:
    """Type-exact equality: 1 and 1.0 and True are three different blackboard values."""
    if type(expected) is not type(actual):
        return False
    if isinstance(expected, float):
        return math.isclose(expected, actual, rel_tol=1e-9, abs_tol=1e-12)
    return bool(expected == actual)


def _show(value: Any) -> str:
    return f"{value!r} ({type(value).__name__})"


def _format_trace(records: list[Any]) -> str:
    lines = []
    for record in records:
        busy = {name: status for name, status in record.statuses.items() if status != "IDLE"}
        lines.append(f"  tick {record.tick}: root={record.root} statuses={busy} blackboard={record.blackboard}")
    return "\n".join(lines)


def _check_tick(expected: dict[str, Any], record: Any) -> list[str]:
    problems: list[str] = []
    if record.root != expected["root"]:
        problems.append(f"root: expected {expected['root']}, got {record.root}")
    if "statuses" in expected:
        wanted = {name: str(status) for name, status in (expected["statuses"] or {}).items()}
        for name in sorted(set(wanted) | set(record.statuses)):
            want = wanted.get(name, "IDLE")
            got = record.statuses.get(name, "<missing>")
            if want != got:
                problems.append(f"status of {name}: expected {want}, got {got}")
    for key, want in (expected.get("blackboard") or {}).items():
        if key not in record.blackboard:
            problems.append(f"blackboard[{key!r}]: expected {_show(want)}, but the entry does not exist")
        elif not _same(want, record.blackboard[key]):
            problems.append(f"blackboard[{key!r}]: expected {_show(want)}, got {_show(record.blackboard[key])}")
    for key in expected.get("absent") or []:
        if key in record.blackboard:
            problems.append(f"blackboard[{key!r}]: expected no entry, got {_show(record.blackboard[key])}")
    return problems


@pytest.mark.parametrize("case", CASES, ids=[case.case_id for case in CASES])
def test_trace_case_is_well_formed(case: TraceCase) -> None:
    """The case itself is consistent: XML parses, names are unique, expectations name real nodes."""
    names = _node_names(case.xml)
    duplicates = sorted({name for name in names if names.count(name) > 1})
    assert not duplicates, f"node names must be unique in a trace case; repeated: {duplicates}"
    assert 1 <= len(case.expect) <= case.ticks, "expect must list between 1 and `ticks` ticks"
    for index, tick in enumerate(case.expect, start=1):
        assert tick["root"] in ROOT_RESULTS, f"tick {index}: root must be one of {ROOT_RESULTS}"
        for name, status in (tick.get("statuses") or {}).items():
            assert name in names, f"tick {index}: no node named {name!r} in the tree (nodes: {names})"
            assert status in STATUSES, f"tick {index}: status of {name} must be one of {STATUSES}"
        # A SKIPPED root has not completed: like RUNNING, the run goes on (BT.CPP's isStatusCompleted).
        completed = tick["root"] in ("SUCCESS", "FAILURE")
        if index < len(case.expect):
            assert not completed, f"tick {index}: the run stops after a SUCCESS/FAILURE root"
        else:
            assert completed or index == case.ticks, (
                f"tick {index}: a run that is still RUNNING or SKIPPED goes on until `ticks` ({case.ticks})"
            )


@pytest.mark.parametrize("case", CASES, ids=[case.case_id for case in CASES])
def test_btcpp_trace(case: TraceCase) -> None:
    """dream-bt reproduces BT.CPP 4.10's trace of the case, tick by tick."""
    from dream_bt.testing import tick_trace

    records = tick_trace(case.xml, ticks=case.ticks, tree_id=case.tree_id, period_ms=case.period_ms)
    problems: list[str] = []
    for index, expected in enumerate(case.expect):
        if index >= len(records):
            problems.append(f"tick {index + 1}: expected root {expected['root']}, but the run had stopped")
            continue
        problems.extend(f"tick {index + 1}: {problem}" for problem in _check_tick(expected, records[index]))
    if len(records) > len(case.expect):
        problems.append(f"expected the run to stop after tick {len(case.expect)}, but it ran {len(records)} ticks")
    if problems:
        note = ""
        if case.deliberate_difference:
            note = " (a deliberate difference from BT.CPP, see docs/btcpp-semantics.md)"
        pytest.fail(
            f"trace differs from BT.CPP 4.10{note}:\n  "
            + "\n  ".join(problems)
            + f"\nactual trace:\n{_format_trace(records)}",
            pytrace=False,
        )
