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
    look = registry.get("LookAround")
    assert look is not None and look.origin == "skills" and look.implemented
    # A parameter port is named after its configuration key and shows the configuration's default.
    assert look.model.ports["look_pitch"].default == "15.0"
    assert look.model.ports["look_pitch"].type_name == "double"
    assert look.model.ports["error_code"].direction == "output"
    assert look.model.ports["target"].type_name == "Target"
    pickup = registry.get("Pickup")
    assert pickup is not None and pickup.implemented and pickup.origin == "skills"
    assert pickup.model.ports["two_stage"].default == "true" and pickup.model.ports["target"].type_name == "Target"


def test_an_inout_port_is_read_and_written_back() -> None:
    import pytest
    from py_trees.common import Status
    from py_trees.ports import PortInformation

    from dream_bt.nodes.base import BTAction
    from dream_bt.registry import model_from_class
    from dream_bt.testing import tick_trace

    class Refine(BTAction):
        """Append '!' to the text it reads."""

        INPUT_PORTS = {"text": PortInformation(data_type=str, description="read, then written back")}
        OUTPUT_PORTS: dict[str, PortInformation] = {}
        INOUT_PORTS = frozenset({"text"})

        def update(self) -> Status:
            self.write("text", self.read("text") + "!")
            return Status.SUCCESS

    assert model_from_class(Refine).ports["text"].direction == "inout"
    registry = default_registry()
    registry.register(Refine, origin="test")
    tree = (
        '<root BTCPP_format="4"><BehaviorTree ID="T"><Sequence>'
        '<SetBlackboard output_key="t" value="go"/><Refine text="{t}"/><Refine text="{t}"/>'
        "</Sequence></BehaviorTree></root>"
    )
    assert tick_trace(tree, registry=registry)[-1].blackboard["t"] == "go!!"
    with pytest.raises(TypeError, match="INOUT_PORTS"):

        class Both(BTAction):  # the same name in both dictionaries: py_trees refuses it, we say what to do
            INPUT_PORTS = {"x": PortInformation(data_type=str)}
            OUTPUT_PORTS = {"x": PortInformation(data_type=str)}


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
    from dream_bt.treemodel import NodeModel

    class Wave(BTAction):  # a leaf declared by its model before its class exists
        def update(self) -> Status:
            return Status.SUCCESS

    registry = default_registry()
    registry.declare(NodeModel("Wave", "Action", {}, "wave a hand"), origin="palette", unavailable="not built yet")
    assert not registry.get("Wave").implemented
    registry.register(Wave, origin="test")
    wave = registry.get("Wave")
    assert wave is not None and wave.implemented and wave.cls is Wave

    class Sequence(BTAction):
        def update(self) -> Status:
            return Status.SUCCESS

    with pytest.raises(ValueError, match="registered twice"):
        registry.register(Sequence, origin="test")
