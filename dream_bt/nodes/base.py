"""The base classes of every dream-bt node: BehaviorTree.CPP's tick semantics on py_trees behaviours.

py_trees gives the behaviour life cycle (``initialise`` / ``update`` / ``terminate``, ``stop`` to halt), the
composites and decorators to hang children on, typed ports, and the blackboard. What BehaviorTree.CPP files
need beyond that lives here:

* :meth:`BTNode.execute_tick` is BehaviorTree.CPP's ``executeTick()``: the precondition attributes
  (``_failureIf``, ``_successIf``, ``_skipIf``, ``_while``) may decide the result without ticking the node,
  the node ticks, and the postcondition scripts (``_onSuccess``, ``_onFailure``, ``_post``) run on completion.
  A skipped node keeps its status and returns :data:`SKIPPED` to its parent.
* Parents reset completed children to IDLE (py_trees ``INVALID``) and halt running ones, as BehaviorTree.CPP's
  ``resetChildren()`` / ``haltChild()`` do; ``_onHalted`` runs when a running node is halted.
* Every status change is reported to the tree's observers as it happens (the event log, the live view), so a
  node that fails and is reset within one tick is still seen failing.
* :meth:`BTNode.tick` is py_trees' tick generator: like py_trees' own composites and decorators it yields every
  node it visits (children first, then itself) as they finish their part of the tick, so py_trees' visitors
  (``SnapshotVisitor``, ``DebugVisitor``), ``py_trees.display`` and a ``BehaviourTree``'s tick handlers see the
  whole traversal. The generator's return value is the tick's result, which a parent takes with
  ``result = yield from child.tick()``.
"""

from __future__ import annotations

from collections.abc import Callable, Generator
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any, ClassVar, Final, cast

from py_trees import behaviour, common, composites, decorators
from py_trees.ports import PortInformation, PortsMixin

from dream_bt.blackboard import Scope, ScopeEnvironment
from dream_bt.clock import Clock, SimulatedClock
from dream_bt.errors import SourceLocation, TreeRuntimeError
from dream_bt.ports import coerce, type_name
from dream_bt.scripting import Script, ScriptError, is_truthy

if TYPE_CHECKING:
    from dream_bt.treemodel import NodeSpec

Status = common.Status

#: What :meth:`BTNode.execute_tick` returns for a skipped node. A node's own status is never "skipped":
#: BehaviorTree.CPP keeps the previous status and only tells the parent; py_trees' INVALID plays that part
#: at this one boundary because a tick can never legitimately return IDLE.
SKIPPED: Final = Status.INVALID

StatusObserver = Callable[["BTNode", Status, Status], None]

#: What a node's tick generator is: it yields the behaviours it visits and returns the tick's result.
TickSteps = Generator[behaviour.Behaviour, None, Status]


def run_to_end(steps: TickSteps) -> Status:
    """Drive a tick generator to its end and return its result (for callers that ignore the visited nodes)."""
    while True:
        try:
            next(steps)
        except StopIteration as done:
            result: Status = done.value
            return result


def is_status_completed(status: Status) -> bool:
    """BehaviorTree.CPP's ``isStatusCompleted()``: SUCCESS or FAILURE. RUNNING and SKIPPED have not completed."""
    return status in (Status.SUCCESS, Status.FAILURE)


def status_name(status: Status) -> str:
    """BehaviorTree.CPP's name of a status (py_trees' INVALID is IDLE)."""
    return "IDLE" if status == Status.INVALID else status.name


@dataclass
class TreeContext:
    """What all nodes of one built tree share: the clock, the status observers, the scripting enums."""

    clock: Clock = field(default_factory=SimulatedClock)
    observers: list[StatusObserver] = field(default_factory=list)
    enums: dict[str, int] = field(default_factory=dict)


@dataclass
class NodeBinding:
    """Where a node sits: its spec in the file, its path in the tree, its blackboard scope, its conditions."""

    path: str
    scope: Scope
    context: TreeContext
    spec: NodeSpec | None = None
    preconditions: list[tuple[str, Script]] = field(default_factory=list)
    postconditions: dict[str, Script] = field(default_factory=dict)

    @property
    def location(self) -> SourceLocation:
        """The file and line the node was written on."""
        return self.spec.location if self.spec is not None else SourceLocation()


class BTNode(PortsMixin):
    """The mixin every dream-bt node has first in its bases (before a py_trees class).

    Subclasses set :attr:`BT_ID` (the node type in tree files; the class name by default),
    :attr:`BT_CATEGORY`, the number of children they accept, and their ports.
    """

    BT_ID: ClassVar[str] = ""
    BT_CATEGORY: ClassVar[str] = "Action"
    MIN_CHILDREN: ClassVar[int] = 0
    MAX_CHILDREN: ClassVar[int | None] = 0
    INPUT_PORTS: dict[str, PortInformation] = {}
    OUTPUT_PORTS: dict[str, PortInformation] = {}
    #: Ports whose text is handed to the node as written, never resolved as a {key} reference.
    RAW_PORTS: ClassVar[frozenset[str]] = frozenset()
    #: Input ports the node also writes back (BehaviorTree.CPP's ``InOut`` ports, e.g. a target it refines).
    #: py_trees allows a name in only one of ``INPUT_PORTS`` / ``OUTPUT_PORTS``: declare it as an input, name it here.
    INOUT_PORTS: ClassVar[frozenset[str]] = frozenset()

    def __init_subclass__(cls, **kwargs: Any) -> None:
        both = set(cls.__dict__.get("INPUT_PORTS", {})) & set(cls.__dict__.get("OUTPUT_PORTS", {}))
        if both:
            raise TypeError(
                f"{cls.__name__}: port(s) {', '.join(sorted(both))} in both INPUT_PORTS and OUTPUT_PORTS; declare an "
                "in/out port in INPUT_PORTS only and name it in INOUT_PORTS (BehaviorTree.CPP's InOut port)"
            )
        # dream-bt keeps its own registry (with categories and palettes), so py_trees' is left alone.
        kwargs.setdefault("register", False)
        super().__init_subclass__(**kwargs)
        if "BT_ID" not in cls.__dict__:
            cls.BT_ID = cls.__name__
        unknown = cls.INOUT_PORTS - set(cls.INPUT_PORTS)
        if unknown:
            raise TypeError(f"{cls.__name__}: INOUT_PORTS {', '.join(sorted(unknown))} are not in INPUT_PORTS")

    def setup_ports(self, port_remappings: dict[str, str] | None = None, *args: Any, **kwargs: Any) -> None:
        """py_trees' port set-up, then write access for the in/out ports (to the same blackboard entry)."""
        super().setup_ports(port_remappings, *args, **kwargs)
        client = self.blackboard_client
        for port in self.INOUT_PORTS:
            absolute = client.absolute_name(port)
            client.register_key(key=port, access=common.Access.WRITE, remap_to=client.remappings[absolute])

    # The builder attaches the binding right after construction.
    bt: NodeBinding

    @property
    def status(self) -> Status:
        """The node's status (py_trees' INVALID is BehaviorTree.CPP's IDLE)."""
        return self.__dict__.get("_status", Status.INVALID)

    @status.setter
    def status(self, value: Status) -> None:
        old = self.__dict__.get("_status", Status.INVALID)
        self.__dict__["_status"] = value
        binding = self.__dict__.get("bt")
        if binding is not None and old != value:
            for observer in binding.context.observers:
                observer(self, old, value)

    # ------------------------------------------------------------------ ticking
    def tick(self) -> TickSteps:
        """py_trees' tick generator: BehaviorTree.CPP's ``executeTick()``, yielding every node it visits.

        The preconditions may decide the result without ticking the node; otherwise :meth:`tick_node` runs
        (yielding what its children visit). A completed result runs the postconditions. The node yields
        itself last, with its new status, and the generator returns the result, or :data:`SKIPPED`.
        """
        decided = self._check_preconditions()
        if decided is not None:
            new_status = decided
        else:
            new_status = yield from self.tick_node()
        if new_status != SKIPPED:
            self.status = new_status
            if new_status in (Status.SUCCESS, Status.FAILURE):
                self._run_postconditions(new_status)
        self.__dict__["_last_result"] = new_status
        yield cast(behaviour.Behaviour, self)  # every concrete BTNode is a py_trees Behaviour too
        return new_status

    def execute_tick(self) -> Status:
        """Tick once with preconditions and postconditions; return the status, or :data:`SKIPPED`."""
        return run_to_end(self.tick())

    @property
    def last_result(self) -> Status:
        """What the last tick returned (:data:`SKIPPED` included; IDLE before the first tick)."""
        return self.__dict__.get("_last_result", Status.INVALID)

    def tick_node(self) -> TickSteps:
        """The node's own tick (BehaviorTree.CPP's ``tick()``): yields the nodes it visits below it and returns
        RUNNING, SUCCESS, FAILURE or SKIPPED."""
        raise NotImplementedError

    def halt_node(self) -> None:
        """Halt this node (and what runs below it) and leave it IDLE, as BehaviorTree.CPP's ``haltNode()``."""
        was_running = self.status == Status.RUNNING
        self.stop(Status.INVALID)
        if was_running:
            script = self.bt.postconditions.get("_onHalted") if hasattr(self, "bt") else None
            if script is not None:
                self._run_script("_onHalted", script)

    def reset_status(self) -> None:
        """Set IDLE without halting (for a node that is already completed)."""
        self.status = Status.INVALID

    def _check_preconditions(self) -> Status | None:
        binding = self.__dict__.get("bt")
        if binding is None or not binding.preconditions:
            return None
        for attribute, script in binding.preconditions:
            if self.status == Status.INVALID:
                value = is_truthy(self._run_script(attribute, script))
                if value:
                    if attribute == "_failureIf":
                        return Status.FAILURE
                    if attribute == "_successIf":
                        return Status.SUCCESS
                    if attribute == "_skipIf":
                        return SKIPPED
                elif attribute == "_while":
                    return SKIPPED
            elif (
                self.status == Status.RUNNING
                and attribute == "_while"
                and not is_truthy(self._run_script(attribute, script))
            ):
                self.halt_node()
                return SKIPPED
        return None

    def _run_postconditions(self, status: Status) -> None:
        post = self.bt.postconditions if "bt" in self.__dict__ else {}
        if not post:
            return
        key = "_onSuccess" if status == Status.SUCCESS else "_onFailure"
        if key in post:
            self._run_script(key, post[key])
        if "_post" in post:
            self._run_script("_post", post["_post"])

    def _run_script(self, what: str, script: Script) -> Any:
        try:
            return script.evaluate(self.script_environment())
        except ScriptError as exc:
            raise self.runtime_error(f"{what} script '{script.source.strip()}' failed: {exc}") from None

    # ------------------------------------------------------------------ data
    def script_environment(self) -> ScopeEnvironment:
        """The scripting environment over this node's blackboard scope."""
        return ScopeEnvironment(self.bt.scope, self.bt.context.enums)

    def runtime_error(self, message: str) -> TreeRuntimeError:
        """An error that names this node, its path and where it was written."""
        binding = self.__dict__.get("bt")
        if binding is None:
            return TreeRuntimeError(message, self.name)
        return TreeRuntimeError(message, binding.path, binding.location)

    def read(self, port: str) -> Any:
        """The value of an input port, converted to the port's type as BehaviorTree.CPP does.

        Raises:
            TreeRuntimeError: when the port has no value or the value cannot be the port's type.
        """
        info = self.input_ports()[port]
        if port in self.RAW_PORTS:
            spec = self.bt.spec
            if spec is not None and port in spec.attributes:
                return spec.attributes[port]
            if info.has_default:
                return info.default_value
            raise self.runtime_error(f"input port '{port}' is not set")
        client = self.blackboard_client
        if not client.exists(port):
            if info.has_default:
                return info.default_value
            raise self.runtime_error(f"input port '{port}' has no value (its blackboard entry is not set)")
        value = client.get(port)
        try:
            return coerce(value, info.data_type)
        except TypeError as exc:
            raise self.runtime_error(f"input port '{port}' expects {type_name(info.data_type)}: {exc}") from None

    def write(self, port: str, value: Any) -> None:
        """Write an output port."""
        self.blackboard_client.set(port, value)

    @property
    def clock(self) -> Clock:
        """The tree's clock."""
        return self.bt.context.clock


class BTAction(BTNode, behaviour.Behaviour):
    """A leaf: py_trees' ``initialise`` / ``update`` / ``terminate`` life cycle, ticked as BehaviorTree.CPP does.

    ``terminate(Status.INVALID)`` while RUNNING is a halt: a leaf that moves hardware stops it there.
    """

    BT_CATEGORY = "Action"

    def __init__(self, name: str) -> None:
        super().__init__(name=name)

    def tick_node(self) -> TickSteps:
        """Initialise when not running, update, and terminate on completion (a leaf visits nothing below it)."""
        yield from ()
        if self.status != Status.RUNNING:
            self.initialise()
        new_status = self.update()
        if new_status not in (Status.RUNNING, Status.SUCCESS, Status.FAILURE):
            raise self.runtime_error(f"update() returned {new_status}; a leaf returns RUNNING, SUCCESS or FAILURE")
        if new_status != Status.RUNNING:
            self.stop(new_status)
        return new_status

    def update(self) -> Status:
        """The leaf's work for one tick."""
        raise NotImplementedError


class BTCondition(BTAction):
    """A leaf that checks and never runs: it returns SUCCESS or FAILURE in the tick it is asked."""

    BT_CATEGORY = "Condition"


def halt_child(child: BTNode) -> None:
    """BehaviorTree.CPP's ``haltChild()``: halt the child if it is running, then leave it IDLE."""
    if child.status == Status.RUNNING:
        child.halt_node()
    child.reset_status()


class BTControl(BTNode, composites.Composite):
    """A node with one or more children (Sequence, Fallback, Parallel...)."""

    BT_CATEGORY = "Control"
    MIN_CHILDREN = 1
    MAX_CHILDREN: ClassVar[int | None] = None

    def __init__(self, name: str, children: list[behaviour.Behaviour] | None = None) -> None:
        super().__init__(name=name, children=children)

    @property
    def bt_children(self) -> list[BTNode]:
        """The children, typed as dream-bt nodes."""
        return self.children  # type: ignore[return-value]

    def reset_children(self) -> None:
        """BehaviorTree.CPP's ``resetChildren()``: halt running children, set every child IDLE."""
        for child in self.bt_children:
            halt_child(child)

    def update(self) -> Status:
        """Unused: a control's work is :meth:`tick_node` (py_trees requires the method)."""
        return self.status

    def on_halt(self) -> None:
        """Reset the node's own bookkeeping (current child, counters) when it is halted."""

    def stop(self, new_status: Status = Status.INVALID) -> None:
        """Halting (``new_status`` INVALID) halts the children first, as BehaviorTree.CPP's ``halt()``."""
        if new_status == Status.INVALID:
            self.reset_children()
            self.on_halt()
            self.current_child = None
        self.terminate(new_status)
        self.status = new_status
        self.iterator = self.tick()


class BTDecorator(BTNode, decorators.Decorator):
    """A node with exactly one child."""

    BT_CATEGORY = "Decorator"
    MIN_CHILDREN = 1
    MAX_CHILDREN = 1

    def __init__(self, name: str, child: behaviour.Behaviour) -> None:
        super().__init__(name=name, child=child)

    @property
    def child(self) -> BTNode:
        """The decorated child."""
        return self.decorated  # type: ignore[return-value]

    def reset_child(self) -> None:
        """BehaviorTree.CPP's ``resetChild()``."""
        halt_child(self.child)

    def update(self) -> Status:
        """Unused: a decorator's work is :meth:`tick_node` (py_trees requires the method)."""
        return self.status

    def on_halt(self) -> None:
        """Reset the node's own bookkeeping when it is halted."""

    def stop(self, new_status: Status = Status.INVALID) -> None:
        """Halting halts the child first."""
        if new_status == Status.INVALID:
            self.reset_child()
            self.on_halt()
        self.terminate(new_status)
        self.status = new_status
        self.iterator = self.tick()
