"""Map and camera frames as small JSON objects for the page: PNG and JPEG data URLs, rounded coordinates.

The encoding runs on the live page's worker thread, not the tick thread. The grids are turned so that the
picture's x runs along the map's x and its y upwards (the grid's rows run along x, its columns along y), and
the page places them with the grid's origin and cell size.
"""

from __future__ import annotations

import base64
import io
from typing import Any

import numpy as np
from PIL import Image

from dream_bt.livepage.sources import OCCUPANCY, CameraFrame, MapFrame

#: Colours (RGBA) of the occupancy classes -1 unknown, 0 navigable, 1 obstacle, 2 frontier.
_OCCUPANCY_RGBA = np.array(
    [[0, 0, 0, 0], [236, 236, 228, 255], [29, 31, 36, 255], [120, 170, 255, 255]],
    np.uint8,
)
#: Colour ramps for the value maps (a few stops of viridis and magma, interpolated).
_RAMPS = {
    "viridis": [(68, 1, 84), (59, 82, 139), (33, 145, 140), (94, 201, 98), (253, 231, 37)],
    "magma": [(0, 0, 4), (81, 18, 124), (183, 55, 121), (252, 137, 97), (252, 253, 191)],
}
_LAYER_RAMP = {"recency": "viridis", "semantic": "magma"}
#: The most points of the base's path sent: a long run's path is thinned to this many.
MAX_PATH_POINTS = 400


def _data_url(image: Image.Image, fmt: str, quality: int = 75) -> str:
    buffer = io.BytesIO()
    if fmt == "JPEG":
        image.convert("RGB").save(buffer, "JPEG", quality=quality)
        mime = "image/jpeg"
    else:
        image.save(buffer, "PNG", optimize=False, compress_level=6)
        mime = "image/png"
    return f"data:{mime};base64,{base64.b64encode(buffer.getvalue()).decode('ascii')}"


def _upright(grid: np.ndarray) -> np.ndarray:
    """A (ni, nj) grid (rows along x, columns along y) as a picture: columns along x, rows downwards in y."""
    return np.ascontiguousarray(np.asarray(grid).T[::-1])


def occupancy_png(occupancy: np.ndarray) -> str:
    """The occupancy grid (-1, 0, 1, 2) as an RGBA PNG data URL (unknown cells transparent)."""
    classes = np.clip(np.asarray(occupancy, np.int16) + 1, 0, len(_OCCUPANCY_RGBA) - 1)
    return _data_url(Image.fromarray(_OCCUPANCY_RGBA[_upright(classes)], "RGBA"), "PNG")


def ramp(values: np.ndarray, name: str = "viridis") -> np.ndarray:
    """Values in 0..1 (NaN: none) as RGBA uint8 on a colour ramp, NaN transparent."""
    stops = np.asarray(_RAMPS[name], np.float64)
    v = np.asarray(values, np.float64)
    known = np.isfinite(v)
    x = np.clip(np.where(known, v, 0.0), 0.0, 1.0) * (len(stops) - 1)
    rgba = np.zeros((*v.shape, 4), np.uint8)
    for channel in range(3):
        rgba[..., channel] = np.interp(x, np.arange(len(stops)), stops[:, channel]).astype(np.uint8)
    rgba[..., 3] = np.where(known, 255, 0)
    return rgba


def value_png(values: np.ndarray, name: str) -> str:
    """A value map (0..1, NaN unseen) as an RGBA PNG data URL, on the layer's colour ramp."""
    return _data_url(Image.fromarray(ramp(_upright(values), _LAYER_RAMP.get(name, "viridis")), "RGBA"), "PNG")


def _points(points: np.ndarray, limit: int | None = None) -> list[list[float]]:
    array = np.asarray(points, np.float64).reshape(-1, 2)
    if limit is not None and len(array) > limit:  # thin evenly, keeping the last point (where the base is)
        keep = np.unique(np.r_[np.linspace(0, len(array) - 1, limit).astype(int), len(array) - 1])
        array = array[keep]
    return np.round(array, 3).tolist()


def _xy(point: tuple[float, ...] | None) -> list[float] | None:
    return None if point is None else [round(float(v), 3) for v in point]


def map_payload(frame: MapFrame) -> dict[str, Any]:
    """A map frame as the page's JSON: layer pictures, the grid's placement, and the marks over it."""
    ni, nj = np.asarray(frame.occupancy).shape
    layers = {OCCUPANCY: occupancy_png(frame.occupancy)}
    for name, values in frame.values.items():
        layers[name] = value_png(values, name)
    return {
        "origin": _xy(frame.origin),
        "resolution": float(frame.resolution),
        "size": [int(ni), int(nj)],
        "layers": layers,
        "pose": _xy(frame.pose),
        "path": _points(frame.path, MAX_PATH_POINTS),
        "plan": _points(frame.plan),
        "target": _xy(frame.target),
        "dock": _xy(frame.dock),
        "label": frame.label,
    }


def _small(image: np.ndarray, width: int) -> Image.Image:
    picture = Image.fromarray(np.ascontiguousarray(image))
    if picture.width > width:
        picture = picture.resize((width, max(1, round(picture.height * width / picture.width))))
    return picture


def depth_rgb(depth: np.ndarray, far_m: float = 5.0) -> np.ndarray:
    """Depth in metres as a picture: near bright, far dark, unknown (0, NaN) black."""
    d = np.asarray(depth, np.float64)
    known = np.isfinite(d) & (d > 0)
    shade = np.where(known, 1.0 - np.clip(d / far_m, 0.0, 1.0), np.nan)
    return ramp(shade, "magma")[..., :3]


def camera_payload(frame: CameraFrame, width: int = 320) -> dict[str, Any]:
    """A camera frame as the page's JSON: JPEG pictures at most ``width`` wide; the box as fractions."""
    payload: dict[str, Any] = {"stamp": round(frame.stamp, 3), "answer": frame.answer, "query": frame.query}
    if frame.rgb is not None:
        payload["rgb"] = _data_url(_small(frame.rgb, width), "JPEG")
    if frame.depth is not None:
        payload["depth"] = _data_url(_small(depth_rgb(frame.depth), width), "JPEG")
    if frame.detection is not None:
        h, w = frame.detection.shape[:2]
        payload["detection"] = _data_url(_small(frame.detection, width), "JPEG")
        if frame.box is not None:
            x0, y0, x1, y1 = frame.box
            payload["box"] = [round(x0 / w, 4), round(y0 / h, 4), round(x1 / w, 4), round(y1 / h, 4)]
    return payload
