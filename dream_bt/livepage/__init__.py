"""The live page: a running (or finished) tree, its map and its camera in a web browser.

``dream-bt run --viz`` serves it while the tree runs (:class:`~dream_bt.livepage.page.LivePage`, a
:class:`~dream_bt.runner.RunView`); ``dream-bt view LOG_DIR`` serves the same page for a finished run, rebuilt
from its ``events.jsonl`` and the map snapshots in ``viz/`` (:mod:`dream_bt.livepage.replay`). The page is ours
(``static/``: HTML, JavaScript and CSS, nothing fetched from the internet); the server is starlette on uvicorn,
on a background thread, pushing updates as server-sent events. The map and the camera come from a
:class:`~dream_bt.livepage.sources.SceneSource` that the application hands in, so that the engine knows
nothing of the memory or the simulator.
"""

from __future__ import annotations

from dream_bt.livepage.page import LivePage
from dream_bt.livepage.server import LiveServer
from dream_bt.livepage.sources import CameraFrame, MapFrame, SceneSource
from dream_bt.livepage.state import LiveState

__all__ = ["CameraFrame", "LivePage", "LiveServer", "LiveState", "MapFrame", "SceneSource"]
