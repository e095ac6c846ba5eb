# ruff: noqa: N803, N806 - math names (T_base_camera, R) follow the robotics convention
"""Learned grasp proposals from a grasp server (AnyGrasp in the DREAM paper), filtered to the target's mask.

DREAM, like DynaMem, runs AnyGrasp as a separate service on a GPU machine: the robot sends the wrist camera's
RGB-D image and gets back 6-DoF grasp candidates. dream-bt's side is this client; the server is the user's (an
AnyGrasp wrapper, or any network that answers the same request). Proposals are off by default
(`ManipulationConfig.grasp_server` empty): the heuristic grasp (`skills.manipulation.grasp`) is used alone.

Protocol (HTTP, JSON, one POST per look):

* request ``{"rgb": PNG base64, "depth_mm": 16-bit PNG base64, "intrinsics": 3x3 K, "mask": PNG base64 (0/255),
  "query": str}``;
* answer ``{"grasps": [{"translation": [x, y, z], "rotation": 3x3, "width": m, "score": s}, ...]}`` in the
  camera's optical frame, with AnyGrasp's (graspnetAPI's) axes: the rotation's first column is the approach
  direction and its second the direction the fingers close along; the translation is the point between the
  fingertips.

As the paper does, only the proposals whose contacts lie on the target are kept (:func:`on_mask`): the grasp
centre and both contact points must project into the mask, so that a grasp on a neighbouring distractor is never
executed; the rest are turned into base-frame `Grasp`s (:func:`to_grasp`).
"""

from __future__ import annotations

import base64
from dataclasses import dataclass
from typing import Any

import cv2
import numpy as np
from numpy.typing import NDArray

from skills.manipulation.grasp import Grasp

FloatArray = NDArray[np.float64]


class GraspServerError(RuntimeError):
    """The grasp server could not be used (unreachable, timing out, an HTTP error, or an answer of another shape)."""


@dataclass(frozen=True)
class GraspProposal:
    """One proposal, in the camera's optical frame.

    Attributes:
        translation: the point between the fingertips (m).
        rotation: 3x3, columns: approach, closing, their cross product (graspnetAPI's convention).
        width: the opening the grasp needs (m).
        score: the server's confidence.
    """

    translation: FloatArray
    rotation: FloatArray
    width: float
    score: float


def _png_base64(image: NDArray[Any]) -> str:
    ok, buf = cv2.imencode(".png", image)
    if not ok:
        raise ValueError(f"an image of shape {image.shape} and type {image.dtype} could not be PNG-encoded")
    return base64.b64encode(buf.tobytes()).decode("ascii")


def encode_request(
    rgb: NDArray[np.uint8],
    depth: NDArray[np.floating[Any]],
    intrinsics: FloatArray,
    mask: NDArray[np.bool_],
    query: str,
) -> dict[str, Any]:
    """The JSON body of a proposal request (see the module's protocol)."""
    mm = np.rint(np.nan_to_num(np.asarray(depth, np.float64), nan=0.0, posinf=0.0, neginf=0.0) * 1000.0)
    mm = np.clip(mm, 0, 65535).astype(np.uint16)
    return {
        "rgb": _png_base64(cv2.cvtColor(np.ascontiguousarray(rgb), cv2.COLOR_RGB2BGR)),
        "depth_mm": _png_base64(mm),
        "intrinsics": np.asarray(intrinsics, np.float64).tolist(),
        "mask": _png_base64(np.where(mask, 255, 0).astype(np.uint8)),
        "query": query,
    }


def parse_answer(answer: Any) -> list[GraspProposal]:
    """The proposals of a server's JSON answer, best first.

    Raises:
        GraspServerError: the answer is not ``{"grasps": [...]}`` with the documented fields.
    """
    if not isinstance(answer, dict) or not isinstance(answer.get("grasps"), list):
        raise GraspServerError('the grasp server answered without a "grasps" list; expected {"grasps": [...]}')
    out = []
    for i, g in enumerate(answer["grasps"]):
        try:
            t = np.asarray(g["translation"], np.float64).reshape(3)
            r = np.asarray(g["rotation"], np.float64).reshape(3, 3)
            width, score = float(g["width"]), float(g["score"])
        except (KeyError, TypeError, ValueError) as exc:
            raise GraspServerError(
                f"grasp {i} of the server's answer is malformed ({exc}); expected translation [3], rotation [3x3], "
                "width and score"
            ) from None
        if not (np.all(np.isfinite(t)) and np.all(np.isfinite(r)) and width > 0):
            raise GraspServerError(f"grasp {i} of the server's answer has a non-finite pose or a width <= 0")
        out.append(GraspProposal(t, r, width, score))
    return sorted(out, key=lambda p: -p.score)


class GraspServerClient:
    """The HTTP client of a grasp server.

    Args:
        endpoint: the server's URL (``http://127.0.0.1:8601/grasps``).
        timeout_s: the request's timeout.
    """

    def __init__(self, endpoint: str, timeout_s: float = 10.0) -> None:
        if not endpoint.startswith(("http://", "https://")):
            raise ValueError(f"grasp_server '{endpoint}' is not an http(s) URL (e.g. http://127.0.0.1:8601/grasps)")
        self.endpoint = endpoint
        self.timeout_s = timeout_s

    def propose(
        self,
        rgb: NDArray[np.uint8],
        depth: NDArray[np.floating[Any]],
        intrinsics: FloatArray,
        mask: NDArray[np.bool_],
        query: str,
    ) -> list[GraspProposal]:
        """The server's proposals for one image, best first.

        Raises:
            GraspServerError: the server is unreachable, times out, answers an HTTP error or a malformed body.
        """
        import requests

        try:
            response = requests.post(
                self.endpoint, json=encode_request(rgb, depth, intrinsics, mask, query), timeout=self.timeout_s
            )
        except requests.RequestException as exc:
            raise GraspServerError(f"the grasp server {self.endpoint} could not be reached: {exc}") from None
        if response.status_code != 200:
            raise GraspServerError(f"the grasp server {self.endpoint} answered HTTP {response.status_code}")
        try:
            body = response.json()
        except ValueError:
            raise GraspServerError(f"the grasp server {self.endpoint} answered something that is not JSON") from None
        return parse_answer(body)


def _pixel(point: FloatArray, intrinsics: FloatArray) -> tuple[int, int] | None:
    if point[2] <= 1e-6:
        return None
    k = intrinsics
    return round(k[1, 1] * point[1] / point[2] + k[1, 2]), round(k[0, 0] * point[0] / point[2] + k[0, 2])


def on_mask(proposal: GraspProposal, mask: NDArray[np.bool_], intrinsics: FloatArray, tolerance_px: int = 3) -> bool:
    """Whether the grasp's centre and both contact points project into the mask (grown by `tolerance_px`)."""
    grown = cv2.dilate(mask.astype(np.uint8), np.ones((2 * tolerance_px + 1,) * 2, np.uint8)) > 0
    closing = proposal.rotation[:, 1]
    h, w = mask.shape
    k = np.asarray(intrinsics, np.float64)
    for point in (proposal.translation, *(proposal.translation + s * proposal.width / 2 * closing for s in (-1, 1))):
        px = _pixel(point, k)
        if px is None or not (0 <= px[0] < h and 0 <= px[1] < w) or not grown[px]:
            return False
    return True


def to_grasp(proposal: GraspProposal, T_base_camera: FloatArray) -> Grasp:
    """The proposal as a base-frame `Grasp` (the TCP at the point between the fingertips)."""
    R = np.asarray(T_base_camera, np.float64)[:3, :3]
    t = np.asarray(T_base_camera, np.float64)[:3, 3]
    return Grasp(
        R @ proposal.translation + t,
        R @ proposal.rotation[:, 0],
        R @ proposal.rotation[:, 1],
        proposal.width,
        score=proposal.score,
        source="proposal",
    )


__all__ = [
    "GraspProposal",
    "GraspServerClient",
    "GraspServerError",
    "encode_request",
    "on_mask",
    "parse_answer",
    "to_grasp",
]
