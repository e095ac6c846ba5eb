"""``dream-bt run --groot [PORT]``: the Groot2 publisher of a run, and the ``.btlog`` every run writes.

The publisher (:class:`dream_bt.groot2_publisher.Groot2Publisher`) binds its ports before the backend's session
starts, so that a port in use is a one-line error before the robot moves; pyzmq is imported only then.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path
from typing import TYPE_CHECKING

from dream_bt.app.common import CommandError
from dream_bt.btlog import BtLogWriter

if TYPE_CHECKING:
    from dream_bt.builder import BuiltTree
    from dream_bt.groot2_publisher import Groot2Publisher

#: The Groot2 log in every run folder.
BTLOG_NAME = "tree.btlog"


def start_groot(args: argparse.Namespace, tree: BuiltTree) -> Groot2Publisher | None:
    """The publisher ``--groot [PORT]`` asks for, bound to ``--groot-bind``; ``None`` without the option.

    Raises:
        CommandError: a port in use, out of range, or an address that cannot be bound (exit 2, one line).
    """
    port = getattr(args, "groot", None)
    if port is None:
        return None
    from dream_bt.groot2_publisher import Groot2Error, Groot2Publisher

    try:
        publisher = Groot2Publisher(port, bind=getattr(args, "groot_bind", "127.0.0.1"))
    except Groot2Error as exc:
        tree.dispose()
        raise CommandError(f"dream-bt run --groot: {exc}") from None
    print(
        f"dream-bt: Groot2 can connect to {publisher.address} (PUB {publisher.publisher_port}); see docs/groot2.md",
        file=sys.stderr,
    )
    return publisher


def close_groot(publisher: Groot2Publisher | None) -> None:
    """Release the publisher's ports when the run ends before the runner (which closes it otherwise)."""
    if publisher is not None:
        publisher.close()


def btlog_writer(run_dir: Path) -> BtLogWriter:
    """The writer of the run folder's ``tree.btlog``, which Groot2 replays."""
    return BtLogWriter(run_dir / BTLOG_NAME)
