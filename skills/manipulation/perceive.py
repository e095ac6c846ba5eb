# ruff: noqa: N803 - math names (T_base_camera, R) follow the robotics convention
"""Find and segment an object in the wrist camera's newest images: detect and verify it (the localizer), mask it
(the localizer's segmenter, SAM-style, prompted by the box), and back-project the masked depth into the robot base
frame (DREAM Sec. III-C, "Grounding DINO and Segment Anything-2 segment the queried object, and the masked RGB-D
pixels are back-projected into a 3D point cloud in the robot base frame").

The images are the memory's (perception stores every frame SLAM processes); the camera's pose in the base frame is
the arm's forward kinematics at the time, since the arm stood still while they were taken.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np
from numpy.typing import NDArray

from skills.manipulation.object_cloud import ObjectCloud, backproject_mask, box_mask, drop_stray_points, support_height

FloatArray = NDArray[np.float64]


def segment_object(
    localizer: Any,
    query: str,
    image_ids: Sequence[int],
    T_base_camera: FloatArray,
    min_points: int = 20,
    max_depth: float = 2.0,
    stray_radius: float = 0.15,
) -> ObjectCloud | str:
    """The object's base-frame points in the first of `image_ids` that shows it, or why none does.

    Args:
        localizer: the hybrid localizer (`memory.localizer.pipeline.HybridLocalizer`); its optional `segmenter`
            masks the object, otherwise the box's nearest depths are taken (`box_mask`).
        query: what to find ("green bowl").
        image_ids: stored images taken from where the camera stands now, newest first.
        T_base_camera: the camera optical frame in the robot base frame when they were taken.
        min_points: fewer valid masked depths than this and the object is not segmented.
        max_depth: masked depths beyond this are not used (m).
        stray_radius: points farther than this from the cloud's median on the floor plan are dropped (m).
    """
    outcome = localizer.localize_in_images(query, list(image_ids))
    if not getattr(outcome, "found", False):
        return f"the camera does not show {query} here ({outcome.reason})"
    view = localizer.image_view(int(outcome.image_id))
    if view is None or view.depth is None:
        return f"image {outcome.image_id} that shows {query} has no depth any more"
    b = [float(v) for v in outcome.box]
    box = (b[0], b[1], b[2], b[3])
    segmenter = getattr(localizer, "segmenter", None)
    mask = np.asarray(segmenter.segment(view, box), bool) if segmenter is not None else box_mask(view.depth, box)
    points = backproject_mask(view.depth, mask, view.intrinsics, T_base_camera, max_depth=max_depth)
    points = drop_stray_points(points, stray_radius)
    if len(points) < min_points:
        return f"the mask of {query} in image {outcome.image_id} holds {len(points)} depth points; {min_points} needed"
    support = support_height(view.depth, mask, view.intrinsics, T_base_camera, points)
    return ObjectCloud(points, int(outcome.image_id), box, int(mask.sum()), segmenter is not None, support, mask)


__all__ = ["segment_object"]
