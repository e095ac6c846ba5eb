"""BehaviorTree.CPP's Groot2 protocol (version 2): the byte layouts, and a built tree as Groot2 sees it.

Written from BehaviorTree.CPP's ``include/behaviortree_cpp/loggers/groot2_protocol.h``,
``src/loggers/groot2_publisher.cpp`` and ``WriteTreeToXML`` in ``src/xml_parsing.cpp``:

* A request is a ZMQ multipart message whose first part is the 6-byte :class:`RequestHeader` (protocol byte,
  request type character, 4-byte unique id); some requests carry a second part (a JSON hook, the names of
  the blackboards to dump, ``start`` or ``stop``).
* A reply's first part is the 22-byte :class:`ReplyHeader` (the request's header with protocol 2, then the
  publisher's 16-byte tree id); an error reply is the two parts ``error`` and a message instead.
* Nodes are numbered by ``_uid`` from 1 in creation order (depth first, a ``<SubTree>`` before the tree it
  calls); every ``<SubTree>`` instance is written as a ``<BehaviorTree>`` of its own with ``_fullpath``.
* Status codes are BehaviorTree.CPP's ``NodeStatus``: IDLE 0, RUNNING 1, SUCCESS 2, FAILURE 3, SKIPPED 4. In
  the live status buffer a node that went back to IDLE is ``10 + the status it left`` (``IDLE_FROM_SUCCESS``
  and the like), so that Groot2 can still show how it ended; the file log keeps the plain codes.

All integers are little-endian (BehaviorTree.CPP copies them from memory on little-endian machines).
"""

from __future__ import annotations

import struct
from dataclasses import dataclass, field, replace
from typing import TYPE_CHECKING, Final
from xml.sax.saxutils import quoteattr

from dream_bt.nodes.base import BTNode, Status
from dream_bt.registry import model_from_class
from dream_bt.treemodel import NodeModel
from dream_bt.xml_format import model_to_xml_lines

if TYPE_CHECKING:
    from uuid import UUID

    from dream_bt.blackboard import Scope
    from dream_bt.builder import BuiltTree

#: The protocol version this module speaks (``kProtocolID``).
PROTOCOL_ID: Final = 2
#: BehaviorTree.CPP's default server port; the PUB socket (breakpoint notifications) is on the next one.
DEFAULT_PORT: Final = 1667

# Request types (``RequestType``), each one ASCII character.
FULLTREE: Final = ord("T")
STATUS: Final = ord("S")
BLACKBOARD: Final = ord("B")
HOOK_INSERT: Final = ord("I")
HOOK_REMOVE: Final = ord("R")
BREAKPOINT_REACHED: Final = ord("N")
BREAKPOINT_UNLOCK: Final = ord("U")
HOOKS_DUMP: Final = ord("D")
REMOVE_ALL_HOOKS: Final = ord("A")
DISABLE_ALL_HOOKS: Final = ord("X")
TOGGLE_RECORDING: Final = ord("r")
GET_TRANSITIONS: Final = ord("t")

#: Every request type by its name in BehaviorTree.CPP's ``ToString``.
REQUEST_NAMES: Final = {
    FULLTREE: "full_tree",
    STATUS: "status",
    BLACKBOARD: "blackboard",
    HOOK_INSERT: "hook_insert",
    HOOK_REMOVE: "hook_remove",
    BREAKPOINT_REACHED: "breakpoint_reached",
    BREAKPOINT_UNLOCK: "breakpoint_unlock",
    HOOKS_DUMP: "hooks_dump",
    REMOVE_ALL_HOOKS: "hooks_remove_all",
    DISABLE_ALL_HOOKS: "disable_hooks",
    TOGGLE_RECORDING: "toggle_recording",
    GET_TRANSITIONS: "get_transitions",
}

# BehaviorTree.CPP's NodeStatus codes.
IDLE: Final = 0
RUNNING: Final = 1
SUCCESS: Final = 2
FAILURE: Final = 3
SKIPPED: Final = 4
#: Added to the status a node left when it goes back to IDLE, in the live status buffer only.
IDLE_FROM: Final = 10

_REQUEST = struct.Struct("<BBI")  # protocol, type, unique id
REQUEST_HEADER_SIZE: Final = _REQUEST.size  # 6
TREE_ID_SIZE: Final = 16
REPLY_HEADER_SIZE: Final = REQUEST_HEADER_SIZE + TREE_ID_SIZE  # 22
_STATUS_ENTRY = struct.Struct("<HB")  # uid, status: 3 bytes per node in the 'S' reply
_TRANSITION = struct.Struct("<IHHB")  # 6-byte timestamp (low 4 + high 2 bytes), uid, status
TRANSITION_SIZE: Final = 9

_CODES: Final = {Status.INVALID: IDLE, Status.RUNNING: RUNNING, Status.SUCCESS: SUCCESS, Status.FAILURE: FAILURE}


@dataclass(frozen=True)
class RequestHeader:
    """The first part of every request (6 bytes).

    Args:
        type: the request type, one of the module's request constants (``FULLTREE``...).
        unique_id: chosen by the client; the reply carries it back.
        protocol: the client's protocol version.
    """

    type: int
    unique_id: int
    protocol: int = PROTOCOL_ID

    def pack(self) -> bytes:
        """The 6 bytes: protocol, type, unique id (uint32)."""
        return _REQUEST.pack(self.protocol, self.type, self.unique_id)

    @classmethod
    def unpack(cls, data: bytes) -> RequestHeader:
        """Read a request header.

        Raises:
            ValueError: data that is not exactly 6 bytes long.
        """
        if len(data) != REQUEST_HEADER_SIZE:
            raise ValueError(f"a request header is {REQUEST_HEADER_SIZE} bytes, not {len(data)}")
        protocol, kind, unique_id = _REQUEST.unpack(data)
        return cls(kind, unique_id, protocol)


@dataclass(frozen=True)
class ReplyHeader:
    """The first part of every reply but an error (22 bytes): the request's header, then the tree's id.

    Args:
        request: the request answered, with the protocol the publisher speaks.
        tree_id: the publisher's 16-byte id (a random UUID, new for every publisher).
    """

    request: RequestHeader
    tree_id: bytes

    def pack(self) -> bytes:
        """The 22 bytes."""
        if len(self.tree_id) != TREE_ID_SIZE:
            raise ValueError(f"a tree id is {TREE_ID_SIZE} bytes, not {len(self.tree_id)}")
        return self.request.pack() + self.tree_id

    @classmethod
    def unpack(cls, data: bytes) -> ReplyHeader:
        """Read a reply header.

        Raises:
            ValueError: data that is not exactly 22 bytes long.
        """
        if len(data) != REPLY_HEADER_SIZE:
            raise ValueError(f"a reply header is {REPLY_HEADER_SIZE} bytes, not {len(data)}")
        return cls(RequestHeader.unpack(data[:REQUEST_HEADER_SIZE]), data[REQUEST_HEADER_SIZE:])


def reply_header(request: RequestHeader, tree_id: UUID) -> bytes:
    """The reply header answering ``request`` (protocol set to ours, as the publisher does)."""
    return ReplyHeader(replace(request, protocol=PROTOCOL_ID), tree_id.bytes).pack()


def status_code(status: Status) -> int:
    """BehaviorTree.CPP's code of a status (py_trees' INVALID is IDLE)."""
    return _CODES[status]


def live_status_code(old: Status, new: Status) -> int:
    """The status buffer's code for a change: the new code, or ``10 + old`` for a return to IDLE."""
    if new == Status.INVALID and old != Status.INVALID:
        return IDLE_FROM + status_code(old)
    return status_code(new)


def pack_statuses(entries: list[tuple[int, int]]) -> bytes:
    """The 'S' reply's body: 3 bytes per node, its uid (uint16) then its status code."""
    return b"".join(_STATUS_ENTRY.pack(uid, code) for uid, code in entries)


def unpack_statuses(data: bytes) -> list[tuple[int, int]]:
    """(uid, status code) of each node of an 'S' reply body.

    Raises:
        ValueError: a body whose length is not a multiple of 3.
    """
    if len(data) % _STATUS_ENTRY.size:
        raise ValueError(f"a status body is 3 bytes per node; {len(data)} bytes is not")
    return [(uid, code) for uid, code in _STATUS_ENTRY.iter_unpack(data)]


def pack_transition(timestamp_us: int, uid: int, status: int) -> bytes:
    """One 9-byte transition: the low 48 bits of the microseconds since the start, the uid, the status."""
    stamp = max(0, timestamp_us) & 0xFFFF_FFFF_FFFF
    return _TRANSITION.pack(stamp & 0xFFFF_FFFF, stamp >> 32, uid, status)


def unpack_transitions(data: bytes) -> list[tuple[int, int, int]]:
    """(microseconds, uid, status) of each whole 9-byte transition in ``data``, in order."""
    whole = len(data) - len(data) % TRANSITION_SIZE
    return [(low | high << 32, uid, status) for low, high, uid, status in _TRANSITION.iter_unpack(data[:whole])]


# ------------------------------------------------------------------------------------------ the tree
@dataclass
class SubtreeInstance:
    """One tree instance, as BehaviorTree.CPP's ``Tree::Subtree``: the main tree or one ``<SubTree>`` call.

    Args:
        tree_id: the ``<BehaviorTree ID>`` it instantiates.
        fullpath: BehaviorTree.CPP's instance name (``""`` for the main tree, ``outer/inner`` for nested
            calls, ``ID::uid`` for a call without a name); Groot2 asks for blackboards by it.
        scope: its blackboard.
        nodes: its own nodes in creation order (a ``<SubTree>`` node belongs to the tree that calls it).
    """

    tree_id: str
    fullpath: str
    scope: Scope
    nodes: list[BTNode] = field(default_factory=list)

    @property
    def blackboard_name(self) -> str:
        """The name Groot2's blackboard request uses: the instance name, or the tree id for the main tree."""
        return self.fullpath or self.tree_id


@dataclass
class Groot2Tree:
    """A built tree as the Groot2 protocol describes it: uids, tree instances and the tree XML.

    Args:
        uids: each node's ``_uid`` by its py_trees id.
        subtrees: the tree instances, in creation order (the status buffer's order).
        xml: ``WriteTreeToXML(tree, add_metadata=true, add_builtin_models=true)``'s document.
    """

    uids: dict[UUID, int]
    subtrees: list[SubtreeInstance]
    xml: str = ""
    #: The instance name of the tree each ``<SubTree>`` node calls, by the node's py_trees id.
    calls: dict[UUID, str] = field(default_factory=dict)

    def uid(self, node: BTNode) -> int:
        """A node's ``_uid``.

        Raises:
            KeyError: a node of another tree.
        """
        return self.uids[node.id]

    def ordered_nodes(self) -> list[BTNode]:
        """Every node, instance by instance: the order of the status buffer."""
        return [node for subtree in self.subtrees for node in subtree.nodes]


def describe_tree(tree: BuiltTree) -> Groot2Tree:
    """Number a built tree's nodes and split it into instances the way BehaviorTree.CPP does, and write its XML."""
    uids = {node.id: number for number, node in enumerate(tree.nodes, start=1)}
    described = Groot2Tree(uids, [])
    _collect(described, tree.root, tree.tree_id, "")
    described.xml = tree_xml(tree, described)
    return described


def _collect(described: Groot2Tree, root: BTNode, tree_id: str, fullpath: str) -> None:
    """Add the instance whose root is ``root``, then the instances its ``<SubTree>`` nodes call, in creation order.

    BehaviorTree.CPP appends an instance when its creation starts, so a nested call's instance follows its
    caller's and comes before the caller's later calls; the recursion below keeps that order.
    """
    instance = SubtreeInstance(tree_id, fullpath, root.bt.scope)
    described.subtrees.append(instance)
    pending = [root]
    while pending:
        node = pending.pop()
        instance.nodes.append(node)
        if node.BT_CATEGORY == "SubTree":
            path = _instance_path(described, node, fullpath)
            described.calls[node.id] = path
            _collect(described, node.children[0], _called_tree(node), path)  # type: ignore[arg-type]
        else:
            pending.extend(reversed(node.children))  # type: ignore[arg-type]


def _called_tree(node: BTNode) -> str:
    spec = node.bt.spec
    return spec.attributes.get("ID", node.name) if spec is not None else node.name


def _instance_path(described: Groot2Tree, node: BTNode, caller_path: str) -> str:
    """A called tree's instance name: the caller's path, then the ``<SubTree>``'s name or ``ID::uid``."""
    spec = node.bt.spec
    name = spec.attributes.get("name") if spec is not None else None
    own = name or f"{_called_tree(node)}::{described.uid(node)}"
    return f"{caller_path}/{own}" if caller_path else own


def tree_xml(tree: BuiltTree, described: Groot2Tree) -> str:
    """The full tree document Groot2 receives: one ``<BehaviorTree>`` per instance, then the node models."""
    lines = ['<root BTCPP_format="4">']
    for instance in described.subtrees:
        lines.append(f"  <BehaviorTree ID={quoteattr(instance.tree_id)} _fullpath={quoteattr(instance.fullpath)}>")
        _node_xml(instance.nodes[0], described, lines, 2)
        lines.append("  </BehaviorTree>")
    lines.append("  <TreeNodesModel>")
    for model in tree_models(tree):
        lines.extend(model_to_xml_lines(model, indent=2))
    lines.append("  </TreeNodesModel>")
    lines.append("</root>")
    return "\n".join(lines) + "\n"


def _node_xml(node: BTNode, described: Groot2Tree, lines: list[str], depth: int) -> None:
    """One node and, but for a ``<SubTree>`` (whose tree is an instance of its own), its children."""
    pad = "  " * depth
    spec = node.bt.spec
    written = dict(spec.attributes) if spec is not None else {}
    node_id = spec.id if spec is not None else node.BT_ID
    uid = described.uid(node)
    if node.BT_CATEGORY == "SubTree":
        # BehaviorTree.CPP writes a call's ID and instance path instead of its name.
        path = described.calls[node.id]
        head = f'SubTree ID={quoteattr(_called_tree(node))} _fullpath={quoteattr(path)} _uid="{uid}"'
        skipped = {"ID", "name", "_uid", "_fullpath"}
        children: list[BTNode] = []
    else:
        head = f'{node_id} name={quoteattr(node.name)} _uid="{uid}"'
        skipped = {"name", "_uid", "_fullpath"}
        written = {**_port_defaults(node), **written}
        children = list(node.children)  # type: ignore[arg-type]
    attributes = "".join(f" {key}={quoteattr(value)}" for key, value in written.items() if key not in skipped)
    tag = head.split(" ", 1)[0]
    if not children:
        lines.append(f"{pad}<{head}{attributes}/>")
        return
    lines.append(f"{pad}<{head}{attributes}>")
    for child in children:
        _node_xml(child, described, lines, depth + 1)
    lines.append(f"{pad}</{tag}>")


def _port_defaults(node: BTNode) -> dict[str, str]:
    """The input ports the file leaves out but that have a default: BehaviorTree.CPP writes them with it."""
    model = model_from_class(type(node))
    return {
        name: port.default
        for name, port in model.ports.items()
        if port.default is not None and port.direction != "output"
    }


def tree_models(tree: BuiltTree) -> list[NodeModel]:
    """The models of every node type the tree uses, built-in ones included, and the file's own, by ID.

    BehaviorTree.CPP sends every registered type; the types a tree uses are what Groot2 needs to draw it,
    and a file's ``<TreeNodesModel>`` (subtree ports, other projects' nodes) is kept as written.
    """
    models: dict[str, NodeModel] = dict(tree.library.models)
    for node in tree.nodes:
        spec = node.bt.spec
        node_id = spec.id if spec is not None else node.BT_ID
        if node.BT_CATEGORY == "SubTree" or node_id in models:
            continue
        models[node_id] = replace(model_from_class(type(node)), id=node_id)
    return [models[key] for key in sorted(models)]
