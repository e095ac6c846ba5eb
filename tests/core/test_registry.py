"""The node registry: built-ins, plugins through entry points, placeholders from palettes."""

from __future__ import annotations

from dream_bt.nodes import BUILTIN_NODES
from dream_bt.registry import default_registry
from dream_bt.treemodel import NodeModel, PortModel

REQUIRED_BUILTINS = {
    "Sequence",
    "SequenceWithMemory",
    "ReactiveSequence",
    "Fallback",
    "ReactiveFallback",
    "Parallel",
    "IfThenElse",
    "WhileDoElse",
    "Inverter",
    "ForceSuccess",
    "ForceFailure",
    "RetryUntilSuccessful",
    "Repeat",
    "Timeout",
    "Delay",
    "RunOnce",
    "KeepRunningUntilFailure",
    "AlwaysSuccess",
    "AlwaysFailure",
    "Sleep",
    "SetBlackboard",
    "Script",
    "ScriptCondition",
    "RecoveryNode",
    "PipelineSequence",
    "RoundRobin",
    "RateController",
    "SubTree",
}


def test_every_builtin_the_issue_lists_is_registered_and_implemented() -> None:
    registry = default_registry()
    for node_id in REQUIRED_BUILTINS:
        node_type = registry.get(node_id)
        assert node_type is not None and node_type.implemented, node_id


def test_every_builtin_documents_an_xml_example() -> None:
    import importlib

    for cls in BUILTIN_NODES:
        module = importlib.import_module(cls.__module__)
        assert ".. code-block:: xml" in (module.__doc__ or ""), cls.BT_ID


def test_skill_leaves_come_from_the_entry_point_with_typed_ports() -> None:
    registry = default_registry()
    navigate = registry.get("Navigate")
    assert navigate is not None and navigate.origin == "skills" and not navigate.implemented
    assert navigate.model.ports["docking_distance"] == PortModel(
        "docking_distance", "input", "double", "0.85", "manipulation range d_m of the docking point (m)"
    )
    assert "navigation skills" in navigate.unavailable


def test_placeholders_do_not_override_registered_nodes() -> None:
    registry = default_registry().with_placeholders(
        [NodeModel("Sleep", "Action", {}), NodeModel("Talk", "Action", {"text": PortModel("text")})], origin="p"
    )
    sleep = registry.get("Sleep")
    talk = registry.get("Talk")
    assert sleep is not None and sleep.implemented
    assert talk is not None and not talk.implemented and "p" in talk.unavailable


def test_closest_names() -> None:
    assert default_registry().closest("reactivesequense")[0] == "ReactiveSequence"


def test_an_implementation_replaces_a_declared_type_but_not_another_implementation() -> None:
    import pytest
    from py_trees.common import Status

    from dream_bt.nodes.base import BTAction

    class Navigate(BTAction):
        def update(self) -> Status:
            return Status.SUCCESS

    registry = default_registry()
    registry.register(Navigate, origin="test")
    navigate = registry.get("Navigate")
    assert navigate is not None and navigate.implemented and navigate.cls is Navigate

    class Sequence(BTAction):
        def update(self) -> Status:
            return Status.SUCCESS

    with pytest.raises(ValueError, match="registered twice"):
        registry.register(Sequence, origin="test")
