# ruff: noqa: N806 - math names (T, T_base_camera) follow the robotics convention
"""The grasp-proposal client against a server of our own on 127.0.0.1, as a user's AnyGrasp service would answer.

The client sends the image, the depth, the intrinsics and the mask, and gets grasps in the camera frame; only the
proposals whose centre and both contacts land on the target's mask are kept, and they become base-frame grasps.
A server that is not there, or answers something else, is a clear error the leaf falls back from.
"""

from __future__ import annotations

import base64
import json
import threading
from collections.abc import Iterator
from http.server import BaseHTTPRequestHandler, HTTPServer
from typing import Any

import cv2
import numpy as np
import pytest

from skills.manipulation.grasp_proposals import (
    GraspProposal,
    GraspServerClient,
    GraspServerError,
    on_mask,
    parse_answer,
    to_grasp,
)

K = np.array([[100.0, 0.0, 32.0], [0.0, 100.0, 24.0], [0.0, 0.0, 1.0]])
# Approach along the camera's z (looking at the object), closing along its x.
DOWN = [[0.0, 1.0, 0.0], [0.0, 0.0, 1.0], [1.0, 0.0, 0.0]]


class _Handler(BaseHTTPRequestHandler):
    answer: Any = None
    requests: list[dict[str, Any]] = []

    def do_POST(self) -> None:
        body = json.loads(self.rfile.read(int(self.headers["Content-Length"])))
        type(self).requests.append(body)
        data = json.dumps(type(self).answer).encode()
        self.send_response(200)
        self.send_header("Content-Type", "application/json")
        self.send_header("Content-Length", str(len(data)))
        self.end_headers()
        self.wfile.write(data)

    def log_message(self, *args: Any) -> None:
        pass


@pytest.fixture
def server() -> Iterator[str]:
    httpd = HTTPServer(("127.0.0.1", 0), _Handler)
    thread = threading.Thread(target=httpd.serve_forever, daemon=True)
    thread.start()
    _Handler.requests = []
    try:
        yield f"http://127.0.0.1:{httpd.server_address[1]}/grasps"
    finally:
        httpd.shutdown()
        httpd.server_close()


def image() -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    rgb = np.zeros((48, 64, 3), np.uint8)
    depth = np.full((48, 64), 0.5, np.float32)
    mask = np.zeros((48, 64), bool)
    mask[20:29, 28:37] = True  # the object: 9 x 9 pixels around the image centre
    return rgb, depth, mask


def test_the_client_sends_the_image_and_keeps_the_proposals_on_the_mask(server: str) -> None:
    _Handler.answer = {
        "grasps": [
            {"translation": [0.0, 0.0, 0.5], "rotation": DOWN, "width": 0.03, "score": 0.6},  # on the object
            {"translation": [0.1, 0.0, 0.5], "rotation": DOWN, "width": 0.03, "score": 0.9},  # on a neighbour
        ]
    }
    rgb, depth, mask = image()
    proposals = GraspServerClient(server, timeout_s=5).propose(rgb, depth, K, mask, "orange")
    assert [p.score for p in proposals] == [0.9, 0.6]  # best first
    sent = _Handler.requests[0]
    assert sent["query"] == "orange" and np.allclose(sent["intrinsics"], K)
    sent_mask = cv2.imdecode(np.frombuffer(base64.b64decode(sent["mask"]), np.uint8), cv2.IMREAD_UNCHANGED)
    assert (sent_mask > 0).sum() == mask.sum()
    sent_depth = cv2.imdecode(np.frombuffer(base64.b64decode(sent["depth_mm"]), np.uint8), cv2.IMREAD_UNCHANGED)
    assert sent_depth.dtype == np.uint16 and int(sent_depth[0, 0]) == 500
    kept = [p for p in proposals if on_mask(p, mask, K)]
    assert [p.score for p in kept] == [0.6]


def test_a_proposal_becomes_a_base_frame_grasp_with_the_approach_and_closing_axes() -> None:
    proposal = GraspProposal(np.array([0.0, 0.0, 0.5]), np.array(DOWN), 0.04, 0.7)
    T_base_camera = np.eye(4)
    T_base_camera[:3, :3] = np.diag([1.0, -1.0, -1.0])  # looking straight down
    T_base_camera[:3, 3] = [0.5, 0.0, 1.3]
    grasp = to_grasp(proposal, T_base_camera)
    assert np.allclose(grasp.position, [0.5, 0.0, 0.8])
    assert np.allclose(grasp.approach, [0.0, 0.0, -1.0])
    assert grasp.source == "proposal" and grasp.score == 0.7 and grasp.width == 0.04


def test_an_unreachable_or_malformed_server_is_a_clear_error(server: str) -> None:
    rgb, depth, mask = image()
    with pytest.raises(GraspServerError, match="could not be reached"):
        GraspServerClient("http://127.0.0.1:9/grasps", timeout_s=1).propose(rgb, depth, K, mask, "orange")
    _Handler.answer = {"candidates": []}
    with pytest.raises(GraspServerError, match='without a "grasps" list'):
        GraspServerClient(server, timeout_s=5).propose(rgb, depth, K, mask, "orange")
    with pytest.raises(GraspServerError, match="grasp 0 of the server's answer is malformed"):
        parse_answer({"grasps": [{"translation": [0, 0], "rotation": DOWN, "width": 0.03, "score": 1}]})
    with pytest.raises(ValueError, match="not an http"):
        GraspServerClient("tcp://127.0.0.1:5555")
