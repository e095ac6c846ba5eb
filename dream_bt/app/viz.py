"""The live page's commands: ``dream-bt run --viz [--port N] [--viz-bind HOST]`` and ``dream-bt view LOG_DIR``.

``run --viz`` serves the page while the tree runs (it prints the page's address as soon as it serves) and
records map snapshots in the run folder's ``viz/``; ``view`` serves the same page for a finished run, from its
``events.jsonl`` and ``viz/``, until Ctrl-C. Both bind 127.0.0.1 unless told otherwise. The server and the
page are imported only when asked for (``dream_bt.livepage``).
"""

from __future__ import annotations

import argparse
import signal
import sys
import threading
from pathlib import Path
from types import FrameType
from typing import TYPE_CHECKING, Any

from dream_bt.app.common import CommandError
from dream_bt.exit_status import ExitStatus

if TYPE_CHECKING:
    from dream_bt.builder import BuiltTree
    from dream_bt.livepage.page import LivePage

DEFAULT_PORT = 8765


def add_live_page_arguments(p: argparse.ArgumentParser) -> None:
    """``run``'s options for the live page."""
    p.add_argument("--viz", action="store_true", help="show the run in the browser: a live page on --port")
    p.add_argument(
        "--port",
        type=int,
        default=DEFAULT_PORT,
        metavar="N",
        help="the live page's port (default: %(default)s; 0 picks a free one)",
    )
    p.add_argument(
        "--viz-bind",
        default="127.0.0.1",
        metavar="HOST",
        help="the live page's address (default: %(default)s, this machine only; 0.0.0.0 for every interface)",
    )


def _check_port(command: str, port: int) -> None:
    if not 0 <= port <= 65535:
        raise CommandError(f"dream-bt {command}: --port must be 0 to 65535, not {port}")


def start_live_page(args: argparse.Namespace, run_dir: Path, tree: BuiltTree) -> LivePage | None:
    """With ``--viz``: serve the live page now (with ``tree``), print its address, and return its view.

    Raises:
        CommandError: the port is out of range, in use, or the address cannot be bound (bad input).
    """
    if not getattr(args, "viz", False):
        return None
    from dream_bt.eventlog import tree_record
    from dream_bt.livepage.page import LivePage
    from dream_bt.livepage.server import LiveServer, ServerError
    from dream_bt.livepage.state import LiveState

    _check_port("run", args.port)
    state = LiveState(viz_dir=run_dir / "viz")
    state.title = str(getattr(args, "instruction", ""))
    state.set_tree(tree_record(tree))  # the page shows the tree while the simulator starts
    server = LiveServer(state, args.viz_bind, args.port)
    try:
        url = server.start()
    except ServerError as exc:
        raise CommandError(f"dream-bt run --viz: {exc}") from None
    print(f"dream-bt: live page at {url}", file=sys.stderr, flush=True)
    return LivePage(state, server, viz_dir=run_dir / "viz")


def attach_session(page: LivePage | None, session: Any, query: str) -> None:
    """Give the live page the simulator's map and camera (no session: the page shows the tree only)."""
    if page is None or session is None:
        return
    from dream_bt.app.live_sources import SessionSource

    page.source = SessionSource(session, query)


def close_live_page(page: LivePage | None) -> None:
    """Stop serving (a run that never started, or a page that raised: the runner then leaves it); idempotent."""
    if page is not None and page.server is not None:
        page.server.close()


def add_view_parser(sub: Any, func: Any) -> None:
    """``dream-bt view LOG_DIR``."""
    p = sub.add_parser("view", help="show a finished run in the browser: its tree, timeline and maps, to scrub")
    p.add_argument("log_dir", type=Path, metavar="LOG_DIR", help="the run's log folder (runs/<time>-<object>)")
    p.add_argument("--port", type=int, default=DEFAULT_PORT, metavar="N", help="the port (default: %(default)s)")
    p.add_argument("--bind", default="127.0.0.1", metavar="HOST", help="the address (default: %(default)s)")
    p.set_defaults(func=func)


def cmd_view(args: argparse.Namespace) -> int:
    """Serve a finished run's page until Ctrl-C (or SIGTERM); the exit status is 0 then.

    Raises:
        CommandError: a missing or unreadable log folder, or a port that cannot be bound (bad input).
    """
    from dream_bt.livepage.replay import ReplayError, load_replay
    from dream_bt.livepage.server import LiveServer, ServerError

    _check_port("view", args.port)
    try:
        state = load_replay(args.log_dir)
    except ReplayError as exc:
        raise CommandError(f"dream-bt view: {exc}") from None
    server = LiveServer(state, args.bind, args.port)
    try:
        url = server.start()
    except ServerError as exc:
        raise CommandError(f"dream-bt view: {exc}") from None
    print(f"dream-bt: {args.log_dir} at {url} (Ctrl-C to stop)", file=sys.stderr, flush=True)
    stop = threading.Event()

    def on_signal(signum: int, frame: FrameType | None) -> None:
        stop.set()

    previous = {s: signal.signal(s, on_signal) for s in (signal.SIGINT, signal.SIGTERM)}
    try:
        while not stop.wait(0.2):
            pass
    finally:
        for signum, handler in previous.items():
            signal.signal(signum, handler)
        server.close()
    return ExitStatus.SUCCESS
