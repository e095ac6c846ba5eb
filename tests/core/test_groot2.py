"""The Groot2 publisher, checked by a client written from BehaviorTree.CPP's own sources, not from ours.

The client follows ``tests/groot2_test_utils.hpp`` (a REQ socket, linger 0, 2 s timeouts, connected to
127.0.0.1) and packs its requests as ``SerializeHeader`` in ``include/behaviortree_cpp/loggers/groot2_protocol.h``
does: protocol byte, request type character, 4-byte unique id. The replies are checked against the same
header and against ``src/loggers/groot2_publisher.cpp``: a 22-byte reply header echoing the request, the tree
XML written by ``WriteTreeToXML(tree, true, true)``, 3 bytes (uid, status) per node, msgpack blackboards, and
``error`` + message for what the publisher refuses. Groot2 itself cannot be installed here.
"""

from __future__ import annotations

import random
import socket
import struct
import xml.etree.ElementTree as ET
from pathlib import Path
from typing import Any

import msgpack
import pytest
import zmq

from dream_bt.blackboard import ScopeEnvironment
from dream_bt.builder import BuiltTree, build_tree
from dream_bt.clock import SimulatedClock
from dream_bt.eventlog import EventLog
from dream_bt.groot2_publisher import Groot2Error, Groot2Publisher
from dream_bt.nodes.base import BTNode, Status, TreeContext
from dream_bt.registry import default_registry
from dream_bt.result import RunResult
from dream_bt.runner import Runner
from dream_bt.testing import library_from_source
from dream_bt.views import ViewGroup

# From groot2_protocol.h: RequestType and NodeStatus, as BehaviorTree.CPP defines them.
FULLTREE, STATUS, BLACKBOARD = b"T", b"S", b"B"
HOOK_INSERT, HOOK_REMOVE, BREAKPOINT_REACHED, BREAKPOINT_UNLOCK = b"I", b"R", b"N", b"U"
HOOKS_DUMP, REMOVE_ALL_HOOKS, DISABLE_ALL_HOOKS = b"D", b"A", b"X"
TOGGLE_RECORDING, GET_TRANSITIONS = b"r", b"t"
IDLE, RUNNING, SUCCESS, FAILURE = 0, 1, 2, 3
IDLE_FROM_SUCCESS, IDLE_FROM_FAILURE = 12, 13  # groot2_publisher.cpp: 10 + the status left

TREE = """<root BTCPP_format="4" main_tree_to_execute="Main">
  <BehaviorTree ID="Main">
    <Sequence name="main_seq">
      <Sleep name="wait" msec="200"/>
      <SubTree ID="Child" name="kid" note="{label}"/>
      <SubTree ID="Child"/>
    </Sequence>
  </BehaviorTree>
  <BehaviorTree ID="Child">
    <Fallback>
      <ScriptedStatus name="try" pattern="F"/>
      <AlwaysSuccess name="fine"/>
    </Fallback>
  </BehaviorTree>
</root>"""


class Client:
    """Groot2's side of the protocol (groot2_test_utils.hpp's ``Client``)."""

    def __init__(self, port: int, host: str = "127.0.0.1") -> None:
        self.context = zmq.Context()
        self.socket = self.context.socket(zmq.REQ)
        self.socket.setsockopt(zmq.LINGER, 0)
        self.socket.setsockopt(zmq.RCVTIMEO, 2000)
        self.socket.setsockopt(zmq.SNDTIMEO, 2000)
        self.socket.connect(f"tcp://{host}:{port}")

    def raw(self, first: bytes, *payload: bytes) -> list[bytes]:
        self.socket.send_multipart([first, *payload])
        return self.socket.recv_multipart()

    def request(self, kind: bytes, *payload: bytes) -> tuple[tuple[int, int, int, bytes], list[bytes]]:
        """Send one request; return the reply header (protocol, type, unique id, tree id) and the other parts."""
        unique_id = random.getrandbits(32)
        reply = self.raw(struct.pack("<BcI", 2, kind, unique_id), *payload)
        assert len(reply[0]) == 22, reply  # ReplyHeader::size(): the request header and a 16-byte tree id
        protocol, kind_back, id_back = struct.unpack("<BcI", reply[0][:6])
        assert (protocol, kind_back, id_back) == (2, kind, unique_id)
        return (protocol, kind_back[0], id_back, reply[0][6:]), reply[1:]

    def close(self) -> None:
        self.socket.close(linger=0)
        self.context.term()


def built(clock: SimulatedClock | None = None) -> BuiltTree:
    context = TreeContext(clock=clock or SimulatedClock())
    return build_tree(library_from_source(TREE), default_registry(), context=context)


@pytest.fixture
def served() -> Any:
    tree = built()
    publisher = Groot2Publisher(0)
    publisher.start(tree)
    client = Client(publisher.port)
    yield tree, publisher, client
    client.close()
    publisher.close()
    tree.dispose()


def nodes_of(xml: str) -> list[ET.Element]:
    root = ET.fromstring(xml)
    return [element for tree in root.findall("BehaviorTree") for element in tree.iter() if element is not tree]


def test_the_full_tree_has_every_node_with_its_uid_each_instance_with_its_path_and_the_models(served: Any) -> None:
    tree, publisher, client = served
    header, parts = client.request(FULLTREE)
    assert len(parts) == 1 and header[3] == publisher.tree_id.bytes
    root = ET.fromstring(parts[0].decode())
    assert root.tag == "root" and root.get("BTCPP_format") == "4"
    # Every instance is a <BehaviorTree> of its own: the main tree (path ""), then each call in creation order.
    instances = [(t.get("ID"), t.get("_fullpath")) for t in root.findall("BehaviorTree")]
    assert instances == [("Main", ""), ("Child", "kid"), ("Child", "Child::7")]
    nodes = nodes_of(parts[0].decode())
    assert sorted(int(n.get("_uid", "0")) for n in nodes) == list(range(1, len(tree.nodes) + 1))
    by_uid = {int(n.get("_uid", "0")): n for n in nodes}
    assert [by_uid[i].tag for i in range(1, 9)] == [
        *("Sequence", "Sleep", "SubTree", "Fallback", "ScriptedStatus", "AlwaysSuccess", "SubTree", "Fallback"),
    ]
    assert by_uid[1].get("name") == "main_seq" and by_uid[2].get("msec") == "200"
    # A call: its tree's ID, its instance path and its remapping, no name and no children (xml_parsing.cpp).
    call = by_uid[3]
    assert (call.get("ID"), call.get("_fullpath"), call.get("note")) == ("Child", "kid", "{label}")
    assert call.get("name") is None
    assert list(call) == [] and by_uid[7].get("_fullpath") == "Child::7"  # a call without a name: ID::uid
    models = {m.get("ID"): m.tag for m in root.find("TreeNodesModel") or []}
    assert models == {
        "AlwaysSuccess": "Action",
        "Fallback": "Control",
        "ScriptedStatus": "Action",
        "Sequence": "Control",
        "Sleep": "Action",
    }
    sleep_ports = [p.get("name") for p in root.findall("TreeNodesModel/Action[@ID='Sleep']/input_port")]
    assert sleep_ports == ["msec"]
    again, _ = client.request(FULLTREE)
    assert again[3] == header[3]  # one tree id for the publisher's life


def statuses(client: Client) -> dict[int, int]:
    _, parts = client.request(STATUS)
    body = parts[0]
    assert len(body) % 3 == 0
    return {uid: code for uid, code in struct.iter_unpack("<HB", body)}


class Probe:
    """A view after the publisher: asks Groot2's status request after each tick, as Groot2 polls."""

    def __init__(self, client: Client) -> None:
        self.client = client
        self.seen: list[dict[int, int]] = []

    def start(self, tree: BuiltTree) -> None:
        self.seen.append(statuses(self.client))

    def on_status(self, node: BTNode, old: Status, new: Status) -> None:
        pass

    def update(self, tree: BuiltTree, robot_time: float, tick: int) -> None:
        self.seen.append(statuses(self.client))

    def close(self, tree: BuiltTree, result: RunResult) -> None:
        pass


def test_statuses_follow_the_ticks_of_a_run() -> None:
    tree = built(SimulatedClock())
    with Groot2Publisher(0) as publisher:
        client = Client(publisher.port)
        probe = Probe(client)
        result = Runner(tree, rate_hz=10, event_log=EventLog(), live=ViewGroup([publisher, probe])).run()
        assert publisher._closed  # the run's end closed it
        client.close()
    tree.dispose()
    assert result.status == "SUCCESS" and result.ticks == 3
    first, tick1, _, tick3 = probe.seen
    assert set(first) == set(range(1, len(tree.nodes) + 1))
    assert set(first.values()) == {IDLE}
    # Tick 1: the sequence and the sleep run, nothing else has started.
    assert (tick1[1], tick1[2], tick1[3]) == (RUNNING, RUNNING, IDLE)
    # Tick 3: the sleep ended, both calls ran; their Fallbacks succeeded after "try" failed, and the root was reset.
    assert tick3[1] == IDLE_FROM_SUCCESS and tick3[2] == IDLE_FROM_SUCCESS
    assert tick3[5] == IDLE_FROM_FAILURE and tick3[6] == IDLE_FROM_SUCCESS


def test_the_status_buffer_lists_the_nodes_instance_by_instance(served: Any) -> None:
    _, _, client = served
    _, parts = client.request(STATUS)
    order = [uid for uid, _ in struct.iter_unpack("<HB", parts[0])]
    assert order == [1, 2, 3, 7, 4, 5, 6, 8, 9, 10]  # Main's own nodes (its calls too), then kid's, then Child::7's


def test_blackboards_are_msgpack_by_instance_name(served: Any) -> None:
    tree, _, client = served
    ScopeEnvironment(tree.scope).set("label", "orange")
    ScopeEnvironment(tree.scope).set("pose", (1.5, 2, None))
    _, parts = client.request(BLACKBOARD, b"Main;kid;nobody")
    dump = msgpack.unpackb(parts[0])
    assert dump["Main"] == {"label": "orange", "pose": [1.5, 2, None]}
    assert dump["kid"] == {} and "nobody" not in dump
    error = client.raw(struct.pack("<BcI", 2, BLACKBOARD, 7))
    assert error == [b"error", b"must be 2 parts message"]


def test_hooks_and_breakpoints_are_refused_with_an_error_and_the_rest_answered_empty(served: Any) -> None:
    _, _, client = served
    hook = b'{"enabled":true,"uid":2,"mode":0,"once":false,"desired_status":"FAILURE","position":0}'
    for kind, payload in ((HOOK_INSERT, hook), (HOOK_REMOVE, b'{"uid":2,"position":0}'), (BREAKPOINT_UNLOCK, hook)):
        reply = client.raw(struct.pack("<BcI", 2, kind, 1), payload)
        assert reply[0] == b"error" and len(reply) == 2
        assert b"not supported by dream-bt" in reply[1]
    assert client.raw(struct.pack("<BcI", 2, BREAKPOINT_REACHED, 1))[0] == b"error"
    _, dumped = client.request(HOOKS_DUMP)
    assert dumped == [b"[]"]
    assert client.request(REMOVE_ALL_HOOKS)[1] == [] and client.request(DISABLE_ALL_HOOKS)[1] == []


def test_a_bad_request_gets_an_error_and_the_server_keeps_serving(served: Any) -> None:
    _, _, client = served
    assert client.raw(b"\x02T") == [b"error", b"wrong request header"]
    assert client.raw(struct.pack("<BcI", 2, b"Z", 5)) == [b"error", b"Request not recognized"]
    assert client.raw(b"") == [b"error", b"wrong request header"]
    _, parts = client.request(FULLTREE)
    assert parts[0].startswith(b'<root BTCPP_format="4">')


def test_recording_returns_the_transitions_since_it_started(served: Any) -> None:
    tree, publisher, client = served
    tree.context.observers.append(publisher.on_status)  # what the runner does with its views
    _, started = client.request(TOGGLE_RECORDING, b"start")
    assert int(started[0]) > 1_700_000_000_000_000  # microseconds since 1970
    tree.tick()
    _, parts = client.request(GET_TRANSITIONS)
    records = [parts[0][i : i + 9] for i in range(0, len(parts[0]), 9)]
    assert len(parts[0]) % 9 == 0 and records
    decoded = [(int.from_bytes(r[:6], "little"), int.from_bytes(r[6:8], "little"), r[8]) for r in records]
    assert decoded[:2] == [(decoded[0][0], 1, RUNNING), (decoded[1][0], 2, RUNNING)]
    assert client.request(GET_TRANSITIONS)[1] == [b""]  # taken once
    assert client.request(TOGGLE_RECORDING, b"stop")[1] == []


def test_it_binds_only_the_loopback_address_and_releases_both_ports_on_close() -> None:
    publisher = Groot2Publisher(0)
    port = publisher.port
    for sock, expected in ((publisher._server, port), (publisher._publisher, port + 1)):
        assert sock.getsockopt(zmq.LAST_ENDPOINT) == f"tcp://127.0.0.1:{expected}".encode()
    outside = _outside_address()
    if outside is not None:  # reachable on loopback only
        with socket.socket() as probe:
            probe.settimeout(1)
            assert probe.connect_ex((outside, port)) != 0
    with pytest.raises(Groot2Error, match=f"port {port} on 127.0.0.1 is in use"):
        Groot2Publisher(port)
    publisher.close()
    publisher.close()  # twice is harmless
    again = Groot2Publisher(port)  # both ports are free again
    assert (again.port, again.publisher_port) == (port, port + 1)
    again.close()


def _outside_address() -> str | None:
    """An address of this machine that is not loopback, if it has one."""
    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as udp:
        try:
            udp.connect(("10.255.255.255", 1))  # no packet is sent: this only picks the outgoing interface
            address: str = udp.getsockname()[0]
        except OSError:
            return None
    return None if address.startswith("127.") else address


def test_bad_ports_and_addresses_are_one_line_errors() -> None:
    with pytest.raises(Groot2Error, match="1 to 65534"):
        Groot2Publisher(65535)
    for port in (0, 1667):
        with pytest.raises(Groot2Error, match="cannot bind") as caught:
            Groot2Publisher(port, bind="256.1.1.1")
        assert "\n" not in str(caught.value)


def test_dream_bt_run_with_a_busy_groot_port_exits_2_with_one_line(tmp_path: Path, capsys: Any) -> None:
    from dream_bt.app.cli import main

    tree_file = tmp_path / "t.xml"
    tree_file.write_text('<root BTCPP_format="4"><BehaviorTree ID="T"><AlwaysSuccess/></BehaviorTree></root>')
    with Groot2Publisher(0) as busy:
        status = main(["run", "put the orange into the green bowl", "--tree", str(tree_file), "--backend", "none",
                       "--quiet", "--run-dir", str(tmp_path / "run"), "--groot", str(busy.port)])  # fmt: skip
    err = capsys.readouterr().err
    assert status == 2
    assert f"dream-bt run --groot: port {busy.port} on 127.0.0.1 is in use" in err and "Traceback" not in err


def test_dream_bt_run_serves_groot2_and_writes_the_btlog(tmp_path: Path, capsys: Any) -> None:
    from dream_bt.app.cli import main

    tree_file = tmp_path / "t.xml"
    tree_file.write_text('<root BTCPP_format="4"><BehaviorTree ID="T"><AlwaysSuccess/></BehaviorTree></root>')
    status = main(["run", "put the orange into the green bowl", "--tree", str(tree_file), "--backend", "none",
                   "--quiet", "--run-dir", str(tmp_path / "run"), "--groot", "0"])  # fmt: skip
    err = capsys.readouterr().err
    assert status == 0, err
    assert "Groot2 can connect to 127.0.0.1:" in err
    assert (tmp_path / "run" / "tree.btlog").read_bytes().startswith(b"BTCPP4-FileLogger2\x01")


# ------------------------------------------------------------------------------------------ ViewGroup
class Recorder:
    def __init__(self, name: str, log: list[str], fail_on: str = "") -> None:
        self.name, self.log, self.fail_on = name, log, fail_on

    def _note(self, what: str) -> None:
        self.log.append(f"{self.name}.{what}")
        if what == self.fail_on:
            raise RuntimeError(f"{self.name} broke in {what}")

    def start(self, tree: BuiltTree) -> None:
        self._note("start")

    def on_status(self, node: BTNode, old: Status, new: Status) -> None:
        self._note("on_status")

    def update(self, tree: BuiltTree, robot_time: float, tick: int) -> None:
        self._note("update")

    def close(self, tree: BuiltTree, result: RunResult) -> None:
        self._note("close")


def test_a_view_group_hands_every_call_to_each_view_in_order_and_skips_none() -> None:
    log: list[str] = []
    tree = built()
    group = ViewGroup([Recorder("a", log), None, Recorder("b", log)])
    assert len(group.views) == 2
    result = Runner(tree, event_log=EventLog(), live=group).run()
    tree.dispose()
    assert result.status == "SUCCESS"
    assert log[:2] == ["a.start", "b.start"] and log[-2:] == ["a.close", "b.close"]
    assert log[2:4] == ["a.on_status", "b.on_status"]
    assert log.count("a.update") == log.count("b.update") == result.ticks


def test_a_view_group_closes_every_view_when_one_raises_and_raises_the_first_error() -> None:
    log: list[str] = []
    group = ViewGroup([Recorder("a", log, "close"), Recorder("b", log, "close"), Recorder("c", log)])
    with pytest.raises(RuntimeError, match="a broke in close"):
        group.close(built(), RunResult("SUCCESS", ""))
    assert log == ["a.close", "b.close", "c.close"]


def test_a_view_that_raises_in_a_group_ends_the_run_as_a_live_view_fault() -> None:
    log: list[str] = []
    tree = built()
    publisher = Groot2Publisher(0)
    result = Runner(tree, event_log=EventLog(), live=ViewGroup([Recorder("a", log, "update"), publisher])).run()
    tree.dispose()
    assert (result.status, result.cause) == ("ERROR", "live view")
    # The runner sends nothing more to a broken view, close() included: whoever made the publisher closes it
    # (dream-bt run does, after the run), and then its ports are free.
    assert "a.close" not in log
    publisher.close()
    Groot2Publisher(publisher.port).close()
