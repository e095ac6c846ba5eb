"""A run's status changes as a Groot2 ``.btlog``: BehaviorTree.CPP's ``FileLogger2`` layout, which Groot2 replays.

Written from BehaviorTree.CPP's ``src/loggers/bt_file_logger_v2.cpp`` (the writer is the authority; the
header's comment there is older than it). The file is, little-endian throughout:

1. the 18 ASCII bytes ``BTCPP4-FileLogger2`` and the format's version byte, 1;
2. the length of the tree XML (int32), then the XML itself, uncompressed: the same document the Groot2
   publisher sends (``_uid``, ``_fullpath``, the TreeNodesModel; :func:`dream_bt.groot2_protocol.tree_xml`);
3. the first timestamp (int64): microseconds since 1970 when the run started;
4. one 9-byte transition per status change, in order: microseconds since the first timestamp (the low 48
   bits, 6 bytes), the node's ``_uid`` (uint16), and the *new* status's code (IDLE 0, RUNNING 1, SUCCESS 2,
   FAILURE 3, SKIPPED 4; returns to IDLE are logged, as ``FileLogger2`` enables them).

BehaviorTree.CPP stamps transitions with the wall clock; here they carry the tree's robot time since the
run's first tick, which is the wall clock on a real robot and the simulated time in the simulator, so a
simulated run replays at the pace the robot lived it.
"""

from __future__ import annotations

import struct
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import IO, TYPE_CHECKING, Final

from dream_bt.groot2_protocol import TRANSITION_SIZE, Groot2Tree, describe_tree, pack_transition, status_code
from dream_bt.groot2_protocol import unpack_transitions as _unpack_transitions
from dream_bt.nodes.base import BTNode, Status

if TYPE_CHECKING:
    from dream_bt.builder import BuiltTree
    from dream_bt.result import RunResult

#: The file's first bytes: FileLogger2's name and the version of its layout.
MAGIC: Final = b"BTCPP4-FileLogger2"
VERSION: Final = 1
SUFFIX: Final = ".btlog"
_LENGTH = struct.Struct("<i")
_TIMESTAMP = struct.Struct("<q")


@dataclass(frozen=True)
class Transition:
    """One status change in a ``.btlog``.

    Args:
        timestamp_us: microseconds since the log's first timestamp.
        uid: the node's ``_uid`` in the log's XML.
        status: the new status's BehaviorTree.CPP code.
    """

    timestamp_us: int
    uid: int
    status: int


@dataclass
class BtLog:
    """A ``.btlog`` read back: the tree XML, the first timestamp, the transitions in order."""

    xml: str
    first_timestamp_us: int
    transitions: list[Transition] = field(default_factory=list)
    #: Bytes after the last whole transition (a log cut short mid-write); they are not read.
    trailing_bytes: int = 0


class BtLogWriter:
    """A :class:`~dream_bt.runner.RunView` writing the run's transitions as a ``.btlog``.

    The header is written when the run starts, each transition when it happens, and the file is flushed
    after every tick (like the event log, a crash loses at most one tick).

    Args:
        path: the file; Groot2 opens only files named ``*.btlog``.

    Raises:
        ValueError: a path that does not end in ``.btlog`` (BehaviorTree.CPP's FileLogger2 refuses it too).
    """

    def __init__(self, path: Path) -> None:
        if path.suffix != SUFFIX:
            raise ValueError(f"{path}: a Groot2 log's name must end in {SUFFIX} (Groot2 opens no other)")
        self.path = path
        self._file: IO[bytes] | None = None
        self._tree: Groot2Tree | None = None
        self._clock_start = 0.0
        self._built: BuiltTree | None = None

    def start(self, tree: BuiltTree) -> None:
        """Write the header: the magic, the tree XML and the first timestamp.

        Raises:
            OSError: the file cannot be written (the runner ends the run, as for a broken event log).
        """
        self._tree = describe_tree(tree)
        self._built = tree
        self._clock_start = float(tree.context.clock.now())
        xml = self._tree.xml.encode("utf-8")
        self.path.parent.mkdir(parents=True, exist_ok=True)
        self._file = self.path.open("wb")
        header = MAGIC + bytes([VERSION]) + _LENGTH.pack(len(xml)) + xml + _TIMESTAMP.pack(time.time_ns() // 1000)
        self._file.write(header)

    def on_status(self, node: BTNode, old: Status, new: Status) -> None:
        """Append one transition stamped with the robot time since the start."""
        if self._file is None or self._tree is None or self._built is None:
            return
        elapsed = float(self._built.context.clock.now()) - self._clock_start
        stamp = round(elapsed * 1_000_000)
        self._file.write(pack_transition(stamp, self._tree.uid(node), status_code(new)))

    def update(self, tree: BuiltTree, robot_time: float, tick: int) -> None:
        """Flush the tick's transitions to disk."""
        if self._file is not None:
            self._file.flush()

    def close(self, tree: BuiltTree | None = None, result: RunResult | None = None) -> None:
        """Flush and close the file (safe to call more than once)."""
        if self._file is not None:
            self._file.close()
            self._file = None


def read_btlog(path: Path) -> BtLog:
    """Read a ``.btlog``: the tree XML, the first timestamp and every whole transition.

    Raises:
        ValueError: a file that is not a FileLogger2 log of version 1, or whose header is cut short.
        OSError: the file cannot be read.
    """
    data = path.read_bytes()
    return parse_btlog(data, str(path))


def parse_btlog(data: bytes, name: str = "the log") -> BtLog:
    """:func:`read_btlog` on bytes already read.

    Raises:
        ValueError: bytes that are not a FileLogger2 log of version 1, or whose header is cut short.
    """
    if not data.startswith(MAGIC):
        raise ValueError(f"{name}: not a Groot2 log (it does not start with {MAGIC.decode()})")
    offset = len(MAGIC)
    if len(data) < offset + 1 + _LENGTH.size:
        raise ValueError(f"{name}: the header is cut short")
    if data[offset] != VERSION:
        raise ValueError(f"{name}: FileLogger2 version {data[offset]}; this reader knows version {VERSION}")
    offset += 1
    (length,) = _LENGTH.unpack_from(data, offset)
    offset += _LENGTH.size
    if length < 0 or len(data) < offset + length + _TIMESTAMP.size:
        raise ValueError(f"{name}: the tree XML or the first timestamp is cut short")
    xml = data[offset : offset + length].decode("utf-8")
    offset += length
    (first,) = _TIMESTAMP.unpack_from(data, offset)
    offset += _TIMESTAMP.size
    body = data[offset:]
    transitions = [Transition(*record) for record in _unpack_transitions(body)]
    return BtLog(xml, first, transitions, len(body) % TRANSITION_SIZE)
