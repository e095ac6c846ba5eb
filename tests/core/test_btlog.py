"""The Groot2 ``.btlog`` of a run, read back by a reader written from BehaviorTree.CPP's FileLogger2, not ours.

``src/loggers/bt_file_logger_v2.cpp`` writes ``BTCPP4-FileLogger2``, the version byte 1, the XML's length
(int32) and the XML, the first timestamp (int64 microseconds since 1970), then per transition 6 bytes of
microseconds since that timestamp, the node's uid (uint16) and the new status (uint8); little-endian. The
reader below does exactly that, and the transitions must be the event log's status changes, in order.
"""

from __future__ import annotations

import struct
import time
import xml.etree.ElementTree as ET
from pathlib import Path

import pytest

from dream_bt.btlog import BtLogWriter, parse_btlog, read_btlog
from dream_bt.builder import BuiltTree, build_tree
from dream_bt.clock import SimulatedClock
from dream_bt.eventlog import EventLog
from dream_bt.nodes.base import TreeContext
from dream_bt.registry import default_registry
from dream_bt.runner import Runner
from dream_bt.testing import library_from_source

CODES = {"IDLE": 0, "RUNNING": 1, "SUCCESS": 2, "FAILURE": 3, "SKIPPED": 4}  # BT::NodeStatus

TREE = """<root BTCPP_format="4" main_tree_to_execute="Main">
  <BehaviorTree ID="Main">
    <Sequence name="main_seq">
      <Sleep name="wait" msec="300"/>
      <Fallback name="choose">
        <ScriptedStatus name="first" pattern="RF"/>
        <SubTree ID="Child" name="kid"/>
      </Fallback>
    </Sequence>
  </BehaviorTree>
  <BehaviorTree ID="Child">
    <ScriptedStatus name="inner" pattern="S"/>
  </BehaviorTree>
</root>"""


def file_logger2(data: bytes) -> tuple[str, int, list[tuple[int, int, int]]]:
    """FileLogger2's layout, read as its writer writes it."""
    assert data[:18] == b"BTCPP4-FileLogger2" and data[18] == 1
    (size,) = struct.unpack_from("<i", data, 19)
    xml = data[23 : 23 + size].decode()
    (first,) = struct.unpack_from("<q", data, 23 + size)
    body = data[23 + size + 8 :]
    assert len(body) % 9 == 0
    records = [body[i : i + 9] for i in range(0, len(body), 9)]
    return xml, first, [(int.from_bytes(r[:6], "little"), int.from_bytes(r[6:8], "little"), r[8]) for r in records]


def run_logged(tmp_path: Path) -> tuple[BuiltTree, EventLog, Path]:
    tree = build_tree(library_from_source(TREE), default_registry(), context=TreeContext(clock=SimulatedClock()))
    log = EventLog()
    path = tmp_path / "tree.btlog"
    result = Runner(tree, rate_hz=10, event_log=log, live=BtLogWriter(path)).run()
    assert result.status == "SUCCESS"
    return tree, log, path


def test_a_run_reads_back_as_the_event_logs_transitions_in_order(tmp_path: Path) -> None:
    before = time.time_ns() // 1000
    tree, log, path = run_logged(tmp_path)
    xml, first, transitions = file_logger2(path.read_bytes())
    assert before <= first <= time.time_ns() // 1000
    # The uids are those of the tree XML: every node has one; uid n is the n-th node in creation order.
    uid_of = {node.bt.path: number for number, node in enumerate(tree.nodes, start=1)}
    elements = {int(e.get("_uid", "0")): e for t in ET.fromstring(xml).findall("BehaviorTree") for e in t.iter()}
    assert sorted(uid for uid in elements if uid) == sorted(uid_of.values())
    assert [elements[uid_of[node.bt.path]].tag for node in tree.nodes] == [
        "Sequence",
        "Sleep",
        "Fallback",
        "ScriptedStatus",
        "SubTree",
        "ScriptedStatus",
    ]
    expected = [
        (round(e["t"] * 1_000_000), uid_of[e["node"]], CODES[e["to"]]) for e in log.events if e["event"] == "status"
    ]
    assert transitions == expected
    assert len(expected) > 10 and expected[-1] == (400_000, uid_of["Main/main_seq"], CODES["IDLE"])
    tree.dispose()


def test_read_btlog_gives_what_the_source_reader_gives(tmp_path: Path) -> None:
    tree, _, path = run_logged(tmp_path)
    xml, first, transitions = file_logger2(path.read_bytes())
    log = read_btlog(path)
    assert (log.xml, log.first_timestamp_us, log.trailing_bytes) == (xml, first, 0)
    assert [(t.timestamp_us, t.uid, t.status) for t in log.transitions] == transitions
    # A log cut short mid-record: the whole records are still read.
    cut = parse_btlog(path.read_bytes()[:-4])
    assert cut.transitions == log.transitions[:-1] and cut.trailing_bytes == 5
    tree.dispose()


def test_bad_logs_and_names_are_refused(tmp_path: Path) -> None:
    with pytest.raises(ValueError, match=r"must end in \.btlog"):
        BtLogWriter(tmp_path / "tree.log")
    with pytest.raises(ValueError, match="not a Groot2 log"):
        parse_btlog(b"BTCPP3-FileLogger\x01")
    with pytest.raises(ValueError, match="version 2"):
        parse_btlog(b"BTCPP4-FileLogger2\x02" + struct.pack("<i", 0) + struct.pack("<q", 0))
    with pytest.raises(ValueError, match="cut short"):
        parse_btlog(b"BTCPP4-FileLogger2\x01" + struct.pack("<i", 100) + b"<root/>")


def test_timestamps_keep_the_low_48_bits_as_the_writer_does() -> None:
    from dream_bt.groot2_protocol import pack_transition, unpack_transitions

    record = pack_transition((1 << 48) + 5, 513, 2)
    assert record == (5).to_bytes(6, "little") + (513).to_bytes(2, "little") + b"\x02"
    assert unpack_transitions(pack_transition(2**40 + 7, 3, 1)) == [(2**40 + 7, 3, 1)]
