"""A Groot2 publisher: Groot2 connects to a running tree as it does to a BehaviorTree.CPP program.

:class:`Groot2Publisher` is a :class:`~dream_bt.runner.RunView` that serves BehaviorTree.CPP's Groot2
protocol (:mod:`dream_bt.groot2_protocol`) on a ZMQ REP socket, from a thread of its own, as
BehaviorTree.CPP's ``Groot2Publisher`` does, with a PUB socket on the next port where BehaviorTree.CPP
announces breakpoints. What it answers:

* ``T`` the tree XML (``_uid``, ``_fullpath``, the TreeNodesModel), ``S`` every node's status, ``B`` the
  blackboards Groot2 names (msgpack), ``r`` / ``t`` start or stop recording and the transitions recorded;
* ``D`` an empty hook list, ``A`` and ``X`` nothing to do: there are never hooks;
* ``I``, ``R``, ``U`` (hooks and breakpoints) an error reply saying they are not supported, as the publisher
  answers a request it does not know; a malformed request gets an error too, and the server goes on.

Unlike BehaviorTree.CPP, which binds every interface, the sockets are bound to 127.0.0.1 unless told
otherwise: the protocol has no authentication, and a hook could stop a robot's tree.
"""

from __future__ import annotations

import errno
import threading
import time
import uuid
from collections import deque
from collections.abc import Callable, Mapping
from typing import TYPE_CHECKING, Any

import msgpack
import zmq
from py_trees.blackboard import Blackboard

from dream_bt import groot2_protocol as proto
from dream_bt.groot2_protocol import Groot2Tree, RequestHeader, describe_tree, live_status_code, status_code
from dream_bt.nodes.base import BTNode, Status

if TYPE_CHECKING:
    from dream_bt.builder import BuiltTree
    from dream_bt.result import RunResult

#: How long the server waits for a request before it checks whether it should stop (BehaviorTree.CPP: 100 ms).
POLL_MS = 100
#: The most transitions kept while recording (BehaviorTree.CPP keeps 1000).
MAX_RECORDED = 1000
_UNSUPPORTED = {
    proto.HOOK_INSERT: "hooks (breakpoints and node replacement) are not supported by dream-bt",
    proto.HOOK_REMOVE: "hooks (breakpoints and node replacement) are not supported by dream-bt",
    proto.BREAKPOINT_UNLOCK: "breakpoints are not supported by dream-bt",
    proto.BREAKPOINT_REACHED: "breakpoint_reached is a notification of the PUB socket, not a request",
}


class Groot2Error(Exception):
    """The publisher cannot serve: its port is taken or the address cannot be bound (one line, no traceback)."""


class Groot2Publisher:
    """Serve the Groot2 protocol for one run.

    The sockets are bound when the publisher is made, so that a port in use is reported before the run
    starts; the server thread starts with the run (:meth:`start`) and :meth:`close` releases both ports.

    Args:
        port: the REP socket's port (the PUB socket takes ``port + 1``); 0 picks a free pair.
        bind: the address to bind, 127.0.0.1 by default (``0.0.0.0`` for every interface).

    Raises:
        Groot2Error: a port that is in use, out of range, or an address that cannot be bound.
    """

    def __init__(self, port: int = proto.DEFAULT_PORT, *, bind: str = "127.0.0.1") -> None:
        if not 0 <= port <= 65534:
            raise Groot2Error(f"the Groot2 port must be 1 to 65534 (the PUB socket takes the next), or 0; not {port}")
        self.bind = bind
        self.tree_id = uuid.uuid4()
        self._context = zmq.Context()
        self._server = self._socket(zmq.REP)
        self._publisher = self._socket(zmq.PUB)
        try:
            self.port = self._bind_pair(port)
        except Groot2Error:
            self._close_sockets()
            raise
        self.publisher_port = self.port + 1
        self._lock = threading.Lock()  # guards the statuses and the recording, shared with the tick thread
        self._tree: Groot2Tree | None = None
        self._slots: dict[int, int] = {}  # uid -> its index in _codes
        self._order: list[int] = []
        self._codes = bytearray()
        self._scopes: dict[str, str] = {}  # blackboard name -> py_trees namespace
        self._recording = False
        self._recording_start = 0
        self._recorded: deque[tuple[int, int, int]] = deque(maxlen=MAX_RECORDED)
        self._stop = threading.Event()
        self._thread: threading.Thread | None = None
        self._closed = False
        self._handlers: Mapping[int, Callable[[list[bytes]], list[bytes] | str]] = {
            proto.FULLTREE: self._full_tree,
            proto.STATUS: self._statuses,
            proto.BLACKBOARD: self._blackboards,
            proto.HOOKS_DUMP: lambda parts: [b"[]"],
            proto.REMOVE_ALL_HOOKS: lambda parts: [],
            proto.DISABLE_ALL_HOOKS: lambda parts: [],
            proto.TOGGLE_RECORDING: self._toggle_recording,
            proto.GET_TRANSITIONS: self._transitions,
        }

    @property
    def address(self) -> str:
        """Where Groot2 connects: ``HOST:PORT`` of the REP socket."""
        return f"{self.bind}:{self.port}"

    # ------------------------------------------------------------------------------------------ sockets
    def _socket(self, kind: int) -> zmq.Socket[bytes]:
        socket: zmq.Socket[bytes] = self._context.socket(kind)
        socket.setsockopt(zmq.LINGER, 0)  # close() must not wait for a client that went away
        socket.setsockopt(zmq.SNDTIMEO, 1000)
        return socket

    def _bind_pair(self, port: int) -> int:
        """Bind the REP socket to ``port`` and the PUB socket to the next; with 0, the first free pair."""
        if port != 0:
            self._bind(self._server, port)
            self._bind(self._publisher, port + 1)
            return port
        for _ in range(50):
            try:
                chosen = self._server.bind_to_random_port(f"tcp://{self.bind}", min_port=20000, max_port=60000)
            except zmq.ZMQError as exc:  # ZMQBindError (no free port) is one too
                raise Groot2Error(f"cannot bind the Groot2 publisher to {self.bind}: {exc}") from None
            try:
                self._bind(self._publisher, chosen + 1)
            except Groot2Error:
                self._server.unbind(f"tcp://{self.bind}:{chosen}")
                continue
            return chosen
        raise Groot2Error(f"found no two free ports in a row on {self.bind} for the Groot2 publisher")

    def _bind(self, socket: zmq.Socket[bytes], port: int) -> None:
        try:
            socket.bind(f"tcp://{self.bind}:{port}")
        except zmq.ZMQError as exc:
            if exc.errno == errno.EADDRINUSE:
                raise Groot2Error(
                    f"port {port} on {self.bind} is in use (another dream-bt run, or a BehaviorTree.CPP program's "
                    "Groot2 publisher?); choose other ports with --groot PORT (it takes PORT and PORT+1)"
                ) from None
            raise Groot2Error(f"cannot bind the Groot2 publisher to {self.bind}:{port}: {exc}") from None

    def _close_sockets(self) -> None:
        self._server.close(linger=0)
        self._publisher.close(linger=0)
        self._context.term()

    # ------------------------------------------------------------------------------------------ the run
    def start(self, tree: BuiltTree) -> None:
        """Describe the tree, every node IDLE, and start answering requests."""
        described = describe_tree(tree)
        with self._lock:
            self._tree = described
            self._order = [described.uid(node) for node in described.ordered_nodes()]
            self._slots = {uid: index for index, uid in enumerate(self._order)}
            self._codes = bytearray(len(self._order))
            self._scopes = {sub.blackboard_name: sub.scope.namespace for sub in described.subtrees}
        if self._thread is None and not self._closed:
            self._thread = threading.Thread(target=self._serve, name="groot2-publisher", daemon=True)
            self._thread.start()

    def on_status(self, node: BTNode, old: Status, new: Status) -> None:
        """Keep the node's status for the next ``S`` request (and record the change while recording)."""
        tree = self._tree
        if tree is None:
            return
        uid = tree.uid(node)
        with self._lock:
            self._codes[self._slots[uid]] = live_status_code(old, new)
            if self._recording:
                stamp = (time.monotonic_ns() - self._recording_start) // 1000
                self._recorded.append((stamp, uid, status_code(new)))

    def update(self, tree: BuiltTree, robot_time: float, tick: int) -> None:
        """Nothing to do after a tick: statuses are kept as they change."""

    def close(self, tree: BuiltTree | None = None, result: RunResult | None = None) -> None:
        """Stop the server and release both ports (safe to call more than once)."""
        if self._closed:
            return
        self._closed = True
        self._stop.set()
        if self._thread is not None:
            self._thread.join(timeout=5)
        self._close_sockets()

    def __enter__(self) -> Groot2Publisher:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    # ------------------------------------------------------------------------------------------ serving
    def _serve(self) -> None:
        """Answer requests until closed: every request gets exactly one reply (a REP socket's rule)."""
        poller = zmq.Poller()
        poller.register(self._server, zmq.POLLIN)
        while not self._stop.is_set():
            if not poller.poll(POLL_MS):
                continue
            try:
                parts = self._server.recv_multipart(zmq.NOBLOCK)
            except zmq.Again:
                continue
            except zmq.ZMQError:
                return  # the context was terminated under us: closing
            try:
                self._server.send_multipart(self.answer(parts))
            except zmq.ZMQError:
                continue  # the client went away; the next request starts afresh

    def answer(self, parts: list[bytes]) -> list[bytes]:
        """The reply to one request's parts (the server thread's work, callable directly in tests)."""
        try:
            header = RequestHeader.unpack(parts[0])
        except ValueError:
            return _error("wrong request header")
        handler = self._handlers.get(header.type)
        if handler is None:
            return _error(_UNSUPPORTED.get(header.type, "Request not recognized"))
        if self._tree is None:
            return _error("the run has not started yet")
        try:
            body = handler(parts)
        except Exception as exc:  # a bug or a bad payload must not end the server
            return _error(f"{proto.REQUEST_NAMES[header.type]} failed: {type(exc).__name__}: {exc}")
        if isinstance(body, str):
            return _error(body)
        return [proto.reply_header(header, self.tree_id), *body]

    def _full_tree(self, parts: list[bytes]) -> list[bytes]:
        assert self._tree is not None
        return [self._tree.xml.encode("utf-8")]

    def _statuses(self, parts: list[bytes]) -> list[bytes]:
        with self._lock:
            codes = bytes(self._codes)
        return [proto.pack_statuses(list(zip(self._order, codes, strict=True)))]

    def _blackboards(self, parts: list[bytes]) -> list[bytes] | str:
        if len(parts) != 2:
            return "must be 2 parts message"
        names = [name for name in parts[1].decode("utf-8", "replace").split(";") if name]
        # A copy of py_trees' store: the tick thread may add entries meanwhile, and a dict copied under the
        # GIL is consistent, where iterating the live dict could fail.
        storage = dict(Blackboard.storage)
        dump = {name: _entries(storage, self._scopes[name]) for name in names if name in self._scopes}
        return [msgpack.packb(dump, default=str)]

    def _toggle_recording(self, parts: list[bytes]) -> list[bytes] | str:
        if len(parts) != 2:
            return "must be 2 parts message"
        command = parts[1].decode("utf-8", "replace")
        if command == "start":
            with self._lock:
                self._recording = True
                self._recording_start = time.monotonic_ns()
                self._recorded.clear()
            return [str(time.time_ns() // 1000).encode()]  # the client's time origin, microseconds since 1970
        if command == "stop":
            with self._lock:
                self._recording = False
        return []

    def _transitions(self, parts: list[bytes]) -> list[bytes]:
        with self._lock:
            recorded = list(self._recorded)
            self._recorded.clear()
        return [b"".join(proto.pack_transition(*transition) for transition in recorded)]


def _error(message: str) -> list[bytes]:
    return [b"error", message.encode("utf-8")]


def _entries(storage: Mapping[str, Any], namespace: str) -> dict[str, Any]:
    """One blackboard's own entries (not its subtrees' nor the nodes' literal ports), as msgpack can carry."""
    prefix = namespace.rstrip("/") + "/"
    out: dict[str, Any] = {}
    for key, value in storage.items():
        if key.startswith(prefix) and "/" not in key[len(prefix) :]:
            out[key[len(prefix) :]] = plain(value)
    return out


def plain(value: Any, depth: int = 0) -> Any:
    """A value as JSON-like data: numbers, text, lists and maps as they are, anything else as its text."""
    if value is None or isinstance(value, bool | float | str):
        return value
    if isinstance(value, int):
        return value if -(2**63) <= value < 2**64 else str(value)
    if depth < 8 and isinstance(value, list | tuple):
        return [plain(item, depth + 1) for item in value]
    if depth < 8 and isinstance(value, dict):
        return {str(key): plain(item, depth + 1) for key, item in list(value.items())}
    tolist = getattr(value, "tolist", None)  # NumPy arrays and scalars
    if depth < 8 and callable(tolist):
        try:
            return plain(tolist(), depth + 1)
        except Exception:
            return str(value)
    return str(value)
