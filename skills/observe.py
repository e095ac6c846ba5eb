"""What the robot's latest camera frames say about a target: seen there, seen elsewhere, or absent where it
should have been seen.

The leaves look through the memory's newest stored images (the frames SLAM processed, which perception adds
beside the tree; the last `w_rt` of them keep their colour), never through the simulator. A cached target is
*expected in view* when its point projects inside an image, in front of the camera, within the depth range, and
the depth there does not show something nearer in front of it; a verified detection then confirms it, and no
detection in such images means it is no longer there.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np

from skills.target import Target


@dataclass(frozen=True)
class Sighting:
    """What the latest images say about a target.

    Attributes:
        images: the image ids looked at, newest first.
        found: the verified target in them (None: not found).
        expected: how many of the images should have shown the cached target (it projects into them unoccluded).
    """

    images: list[int]
    found: Target | None
    expected: int


def recent_image_ids(memory: Any, since: float | None = None, count: int | None = 3, after_id: int = -1) -> list[int]:
    """The newest stored observations that still have their colour, newest first.

    Args:
        memory: the spatial memory.
        since: only images taken at or after this robot time.
        count: at most this many (None: all).
        after_id: only images with a larger id (stored after that one).
    """
    out: list[int] = []
    for obs in reversed(list(memory.observations)):
        if (since is not None and obs.timestamp < since) or int(obs.obs_id) <= after_id:
            break
        if obs.color_jpeg is not None:
            out.append(int(obs.obs_id))
            if count is not None and len(out) >= count:
                break
    return out


def project(point: np.ndarray, pose: np.ndarray, intrinsics: np.ndarray) -> tuple[float, float, float] | None:
    """Pixel (u, v) (pixel-edge coordinates) and z-depth of a map point in a camera, or None behind it."""
    cam = np.linalg.inv(np.asarray(pose, np.float64)) @ np.append(np.asarray(point, np.float64), 1.0)
    z = float(cam[2])
    if z <= 1e-6:
        return None
    k = np.asarray(intrinsics, np.float64)
    u = k[0, 0] * cam[0] / z + k[0, 2] + 0.5
    v = k[1, 1] * cam[1] / z + k[1, 2] + 0.5
    return float(u), float(v), z


def expected_in_view(
    memory: Any,
    image_id: int,
    point: np.ndarray,
    *,
    margin_px: float = 10.0,
    max_depth: float = 3.0,
    occlusion_tolerance: float = 0.15,
) -> bool:
    """Whether a stored image should show `point`: inside the image by `margin_px`, in front of the camera within
    `max_depth`, and no valid depth more than `occlusion_tolerance` nearer at its pixel (nothing in front)."""
    try:
        image = memory.get_image(image_id)
    except KeyError:
        return False
    depth = image.depth
    if depth is None:
        return False
    projected = project(point, image.pose, image.intrinsics)
    if projected is None:
        return False
    u, v, z = projected
    h, w = depth.shape
    if not (margin_px <= u < w - margin_px and margin_px <= v < h - margin_px) or z > max_depth:
        return False
    row, col = int(v), int(u)
    patch = depth[max(0, row - 2) : row + 3, max(0, col - 2) : col + 3]
    valid = patch[patch > 0]
    if valid.size == 0:
        return True  # no return there (a specular hole): nothing says it is hidden
    return bool(np.median(valid) >= z - occlusion_tolerance)


BOX_SLACK = 0.1
"""A detector's box is off by a few per cent of its size (the simulated one by 5 % a side, one sigma): a box counts
as inside the image only this share of its size off the border. With 2 pixels alone, S3 #2 of the navigation
benchmark took a bottle whose box ended 3 pixels above the image's lower edge for fully visible; the bottle itself
reached the edge."""


def box_fully_visible(
    box: tuple[float, float, float, float], width: int, height: int, margin_px: float = 2.0, slack: float = BOX_SLACK
) -> bool:
    """Whether a detection box lies inside the image, off its borders by `margin_px` plus `slack` times its size
    along that axis (the object is not cut by the frame, though its box is a little off)."""
    x0, y0, x1, y1 = box
    mx = margin_px + slack * max(x1 - x0, 0.0)
    my = margin_px + slack * max(y1 - y0, 0.0)
    return x0 >= mx and y0 >= my and x1 <= width - mx and y1 <= height - my


def look_for(
    memory: Any, localizer: Any, query: str, cached: Target | None, *, since: float | None = None, count: int = 3
) -> Sighting:
    """Detect and verify `query` in the newest stored images, and count those that should have shown `cached`.

    Args:
        memory: the spatial memory.
        localizer: the hybrid localizer (`localize_in_images`).
        query: what to look for.
        cached: the cached target (None: only look).
        since: only images taken at or after this robot time (e.g. after the base turned to face the target).
        count: how many of the newest images to look at.
    """
    images = recent_image_ids(memory, since, count)
    if not images:
        return Sighting([], None, 0)
    rejected = cached.rejected if cached is not None else ()
    outcome = localizer.localize_in_images(query, images, exclude=rejected)
    found = None
    if outcome.found:
        seen_at = float(memory.get_image(outcome.image_id).timestamp)
        found = Target.from_localization(outcome, seen_at)
        if cached is not None:
            found = Target(
                query=cached.query or found.query,
                position=found.position,
                image_id=found.image_id,
                retrieval_score=cached.retrieval_score,
                detector_score=found.detector_score,
                caption=found.caption or cached.caption,
                seen_at=found.seen_at,
                box=found.box,
                rejected=cached.rejected,
            )
    expected = 0
    if cached is not None:
        point = np.asarray(cached.position, np.float64)
        expected = sum(expected_in_view(memory, i, point) for i in images)
    return Sighting(images, found, expected)


@dataclass
class NewFrameLooks:
    """`look_for` once per new stored frame: a leaf that verifies a target as the frames arrive asks every tick, and
    a frame it has looked at gives no second vote (`SightingVote`).

    Args:
        memory: the spatial memory.
        localizer: the hybrid localizer.
    """

    memory: Any
    localizer: Any
    checked: int = -1
    """The newest image looked at so far."""

    def sighting(
        self, query: str, cached: Target | None, *, since: float | None = None, count: int = 1
    ) -> Sighting | None:
        """What the newest frames since `since` say of `query` (`look_for`), or None when no frame came since the
        last call."""
        newest = recent_image_ids(self.memory, since=since, count=1)
        if not newest or newest[0] == self.checked:
            return None
        self.checked = newest[0]
        return look_for(self.memory, self.localizer, query, cached, since=since, count=count)


ELSEWHERE_SHARE = 2 / 3
"""The share of the verified sightings since a reset that must agree for `SightingVote.seen_elsewhere`."""


def _largest_group(found: list[Target], spread: float, least: int) -> Target | None:
    """The newest sighting moved to the mean of the largest group of sightings within `spread` of one of them
    (among equals, the group of the newest), or None when no group has `least` members."""
    if len(found) < least:
        return None
    xy = np.array([t.position[:2] for t in found])
    near = np.linalg.norm(xy[:, None, :] - xy[None, :, :], axis=2) <= spread
    sizes = near.sum(axis=1)
    best = int(np.flatnonzero(sizes == sizes.max())[-1])
    if sizes[best] < least:
        return None
    close = [found[k] for k in np.flatnonzero(near[best])]
    mean = np.mean(np.array([t.position for t in close]), axis=0)
    return close[-1].moved_to(mean)


@dataclass
class SightingVote:
    """A vote over the last frames about a cached target: confirmed, gone, or not decided yet.

    One verification is one draw: the verifier sometimes accepts a look-alike standing next to the target (and
    sometimes rejects the target), and a robot that looks at the same place for many frames would sooner or later
    take the look-alike for the target. So a target is *confirmed* only when at least `confirm` of the last
    `window` frames verified it at one place (within `spread` m of one of them), and *gone* only when at least
    `gone` of them should have shown it well inside the image and at most one verified it.

    Args:
        window: frames the vote looks back on.
        confirm: verified frames needed to confirm.
        gone: expected-but-not-seen frames needed to call it gone.
        spread: metres within which verified positions count as one object: less than the 0.15 m between two
            look-alikes side by side (the peppers on a counter), so that false accepts of each do not add up to one
            confirmed target; near the target its sightings agree within a few centimetres.
        elsewhere: verified sightings since the last reset that must agree for `seen_elsewhere`.
        history_size: how many verified sightings `seen_elsewhere` looks back on.
    """

    window: int = 5
    confirm: int = 4
    gone: int = 3
    spread: float = 0.1
    elsewhere: int = 3
    history_size: int = 20
    entries: list[tuple[Target | None, bool]] = field(default_factory=list)
    history: list[Target] = field(default_factory=list)

    def add(self, found: Target | None, expected: bool) -> None:
        """One new frame: what it verified (None: nothing), and whether it should have shown the cached target."""
        self.entries = [*self.entries, (found, expected)][-self.window :]
        if found is not None:
            self.history = [*self.history, found][-self.history_size :]

    def reset(self) -> None:
        """Forget the frames so far (the camera moved on, the target was replaced)."""
        self.entries = []
        self.history = []

    def seen_elsewhere(self) -> Target | None:
        """Where the verified sightings since the last reset agree, when at least `elsewhere` of them do (within
        `spread` of one of them), or None.

        The window is short: a robot that drives past the object sees it for a few frames, and then, turned
        towards the cached place, sees that place empty. When the cache was off (a target localized from afar
        with a bad depth: S1's orange 0.44 m from where it stood), the vote says *gone* while the frames just
        before showed the object, three times at one place: that place is the target, not a place to reject.
        """
        group = _largest_group(self.history, self.spread, self.elsewhere)
        if group is None:
            return None
        members = sum(1 for t in self.history if t.distance_xy(group.xy) <= self.spread)
        # Sightings split between look-alikes side by side (a verifier that takes either pepper for the red one)
        # are no place: the group must hold most of what was verified.
        return group if members >= ELSEWHERE_SHARE * len(self.history) else None

    def confirmed(self) -> Target | None:
        """The target at the mean of the largest group of verified sightings within `spread` of one of them, or
        None when no group has `confirm` (a median of sightings that alternate between two look-alikes lies
        between them, close to both: each sighting is a group's centre instead)."""
        return _largest_group([t for t, _ in self.entries if t is not None], self.spread, self.confirm)

    def is_gone(self) -> bool:
        """Whether the frames say the target is not where it was cached."""
        missed = sum(1 for t, expected in self.entries if t is None and expected)
        verified = sum(1 for t, _ in self.entries if t is not None)
        return missed >= self.gone and verified <= 1


class FrameWatch:
    """Look for a query in every frame the memory stores while a search drives and turns, and say when the frames
    show it.

    Localize after a search sees only what outlives it: retrieval needs the object's voxels to carry its feature
    (a small object seen from afar gives none), and only keyframes and the last `w_rt` frames keep their colour, so
    a look around leaves a handful of frames that show a given table. A searching robot looks at each frame as it
    arrives instead, and stops once the frames show the target (our addition to the paper's exploration, which
    localizes after each exploration step). One verification is one vote (`SightingVote`): looking at every frame
    gives a look-alike next to the target many draws at a false accept, so a sighting counts once `confirm` of the
    last `window` frames verified the query at one place.

    Args:
        memory: the spatial memory (its newest stored observations).
        localizer: the hybrid localizer (`localize_in_images`: detection and verification in given images).
        query: what to look for.
        rejected: floor-plan places where the object is known to be gone (a look-alike there is not it).
        rejected_radius: metres around each rejected place.
        margin_fraction: a verified frame counts only when its box lies this fraction of the image's width inside
            the border: at the image's edge an object is often cut, its box and depth off, and its position with
            them (the next frames of a turn or a drive bring it further in).
        window, confirm, spread: the vote (`SightingVote`).
    """

    def __init__(
        self,
        memory: Any,
        localizer: Any,
        query: str,
        rejected: tuple[tuple[float, float], ...] = (),
        rejected_radius: float = 0.5,
        margin_fraction: float = 0.1,
        window: int = 5,
        confirm: int = 2,
        spread: float = 0.2,
    ) -> None:
        self.memory = memory
        self.localizer = localizer
        self.query = query
        self.rejected = rejected
        self.rejected_radius = rejected_radius
        self.margin_fraction = margin_fraction
        self.vote = SightingVote(window=window, confirm=confirm, gone=window + 1, spread=spread)
        newest = recent_image_ids(memory, count=1)
        self.last_id = newest[0] if newest else -1
        self.frames_checked = 0

    def _verified_in(self, image_id: int) -> Target | None:
        outcome = self.localizer.localize_in_images(
            self.query, [image_id], exclude=self.rejected, exclude_radius=self.rejected_radius
        )
        if not outcome.found:
            return None
        image = self.memory.get_image(outcome.image_id)
        if image.depth is not None:
            height, width = image.depth.shape
            if not box_fully_visible(outcome.box, width, height, self.margin_fraction * width, slack=0.0):
                return None
        return Target.from_localization(outcome, float(image.timestamp)).rejecting(*self.rejected)

    def check(self) -> Target | None:
        """The target once the frames stored so far confirm it (at the mean of the agreeing sightings), or None."""
        for image_id in reversed(recent_image_ids(self.memory, count=None, after_id=self.last_id)):
            self.last_id = image_id
            self.frames_checked += 1
            self.vote.add(self._verified_in(image_id), False)
            confirmed = self.vote.confirmed()
            if confirmed is not None:
                return confirmed
        return None


__all__ = [
    "BOX_SLACK",
    "FrameWatch",
    "NewFrameLooks",
    "Sighting",
    "SightingVote",
    "box_fully_visible",
    "expected_in_view",
    "look_for",
    "project",
    "recent_image_ids",
]
