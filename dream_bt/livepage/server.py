"""The live page's web server: starlette on uvicorn, on a background thread, bound to 127.0.0.1 by default.

Routes:

* ``/`` and ``/static/...``: the page (``dream_bt/livepage/static``, nothing from the internet);
* ``/api/hello``: everything the page needs when it opens (:meth:`LiveState.hello`);
* ``/api/stream``: server-sent events with what changed, at most :attr:`LiveServer.push_hz` times a second;
  only while a page holds this stream does the tick thread gather statuses, maps and images;
* ``/api/viz/{i}``: map snapshot ``i`` of the run folder's ``viz/`` (for the timeline's scrubbing).

The socket is bound before the server thread starts, so a port in use is an error of :meth:`LiveServer.start`
(not a log line on another thread), and port 0 gives a free port that :attr:`LiveServer.port` names.
"""

from __future__ import annotations

import asyncio
import errno
import json
import socket
import threading
import time
from collections.abc import AsyncIterator
from pathlib import Path
from typing import Any

import uvicorn
from starlette.applications import Starlette
from starlette.requests import Request
from starlette.responses import FileResponse, JSONResponse, Response, StreamingResponse
from starlette.routing import Mount, Route
from starlette.staticfiles import StaticFiles

from dream_bt.livepage.state import Delta, LiveState

STATIC_DIR = Path(__file__).parent / "static"
DEFAULT_HOST = "127.0.0.1"
DEFAULT_PORT = 8765


class ServerError(RuntimeError):
    """The server cannot serve: the address is in use or cannot be bound, or it did not start."""


def _sse(kind: str, data: Any) -> str:
    """One server-sent event (one ``data:`` line: JSON has no newlines)."""
    return f"event: {kind}\ndata: {json.dumps(data, separators=(',', ':'), default=str)}\n\n"


def _delta_events(delta: Delta) -> list[str]:
    parts = []
    if delta.tree is not None:
        parts.append(_sse("tree", delta.tree))
    if delta.events:
        parts.append(_sse("events", delta.events))
    if delta.state is not None:
        parts.append(_sse("state", delta.state))
    if delta.map is not None:
        parts.append(_sse("map", delta.map))
    if delta.camera is not None:
        parts.append(_sse("camera", delta.camera))
    if delta.viz:
        parts.append(_sse("viz", delta.viz))
    if delta.result is not None:
        parts.append(_sse("result", delta.result))
    return parts


class LiveServer:
    """Serve a :class:`LiveState` to browsers.

    Args:
        state: what to show.
        host: the address to bind (127.0.0.1: only this machine; ``0.0.0.0`` for every interface).
        port: the port; 0 picks a free one.
        push_hz: the most updates a second sent to one page.
    """

    def __init__(
        self, state: LiveState, host: str = DEFAULT_HOST, port: int = DEFAULT_PORT, push_hz: float = 4.0
    ) -> None:
        self.state = state
        self.host = host
        self.port = port
        self.push_hz = push_hz
        self.address: tuple[str, int] | None = None
        self._server: uvicorn.Server | None = None
        self._thread: threading.Thread | None = None
        self.app = Starlette(
            routes=[
                Route("/", self._index),
                Route("/api/hello", self._hello),
                Route("/api/stream", self._stream),
                Route("/api/viz/{index:int}", self._viz),
                Mount("/static", StaticFiles(directory=STATIC_DIR), name="static"),
            ]
        )

    @property
    def url(self) -> str:
        """The page's address, with the port actually bound."""
        host = f"[{self.host}]" if ":" in self.host else self.host
        return f"http://{'127.0.0.1' if self.host in ('0.0.0.0', '') else host}:{self.port}/"

    # ------------------------------------------------------------------ routes
    async def _index(self, request: Request) -> Response:
        return FileResponse(STATIC_DIR / "index.html", headers={"Cache-Control": "no-store"})

    async def _hello(self, request: Request) -> Response:
        return JSONResponse(self.state.hello())

    async def _viz(self, request: Request) -> Response:
        entry = self.state.viz_entry(int(request.path_params["index"]))
        if entry is None or self.state.viz_dir is None:
            return JSONResponse({"error": "no such snapshot"}, status_code=404)
        path = self.state.viz_dir / str(entry["file"])
        if not path.is_file():
            return JSONResponse({"error": "the snapshot is not written yet"}, status_code=404)
        return Response(path.read_bytes(), media_type="application/json")

    async def _stream(self, request: Request) -> Response:
        # The page fetched /api/hello first; the stream starts from what the state holds now (a change made
        # between the two is at worst sent twice: events carry their index, the page ignores repeats).
        cursor = self.state.cursor_now()
        period = 1.0 / self.push_hz
        known = request.query_params.get("events", "")
        if known.isdigit():  # how many events the page has: the stream goes on from there
            cursor.events = int(known)

        async def events() -> AsyncIterator[str]:
            self.state.connect()
            try:
                yield ": hello\n\n"
                while not self.state.closed.is_set():
                    for part in _delta_events(self.state.delta(cursor)):
                        yield part
                    if await request.is_disconnected():
                        break
                    await asyncio.sleep(period)
                for part in _delta_events(self.state.delta(cursor)):  # the last word: the final result
                    yield part
            finally:
                self.state.disconnect()

        headers = {"Cache-Control": "no-store", "X-Accel-Buffering": "no"}
        return StreamingResponse(events(), media_type="text/event-stream", headers=headers)

    # ------------------------------------------------------------------ lifetime
    def _bind(self) -> socket.socket:
        family = socket.AF_INET6 if ":" in self.host else socket.AF_INET
        sock = socket.socket(family, socket.SOCK_STREAM)
        sock.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
        try:
            sock.bind((self.host, self.port))
        except OSError as exc:
            sock.close()
            why = "is in use" if exc.errno == errno.EADDRINUSE else f"cannot be bound ({exc.strerror or exc})"
            raise ServerError(
                f"the live page's address {self.host}:{self.port} {why}; choose another with --port N "
                "(0 picks a free one)"
            ) from None
        sock.listen(64)
        sock.set_inheritable(True)
        return sock

    def start(self, timeout: float = 10.0) -> str:
        """Bind and serve on a background thread; return the page's URL once it answers.

        Raises:
            ServerError: the address cannot be bound, or the server did not start within ``timeout``.
        """
        sock = self._bind()
        host, port = sock.getsockname()[:2]
        self.address = (str(host), int(port))
        self.port = int(port)
        config = uvicorn.Config(
            self.app, log_level="warning", access_log=False, lifespan="off", timeout_graceful_shutdown=2
        )
        server = uvicorn.Server(config)
        self._server = server
        self._thread = threading.Thread(
            target=server.run, kwargs={"sockets": [sock]}, name="dream-bt-livepage", daemon=True
        )
        self._thread.start()
        deadline = time.monotonic() + timeout
        while not server.started and self._thread.is_alive() and time.monotonic() < deadline:
            time.sleep(0.01)
        if not server.started:
            self.close()
            sock.close()
            raise ServerError(f"the live page's server did not start on {self.host}:{self.port}")
        # From here the socket is the server's: asyncio serves on it and closes it when the server stops.
        return self.url

    def close(self, timeout: float = 5.0) -> None:
        """End every stream, stop serving and release the port (waits at most ``timeout`` seconds)."""
        self.state.closed.set()
        if self._server is not None:
            self._server.should_exit = True
        if self._thread is not None:
            self._thread.join(timeout)
            if self._thread.is_alive() and self._server is not None:
                self._server.force_exit = True
                self._thread.join(timeout)
        self._thread = None
        self._server = None
