"""The base's rectangular footprint on the planning grid, and the headings a path is driven with.

A* plans for the base's centre on a grid inflated by its half width, the inscribed circle of the 0.74 x 0.50 m
footprint: any path it finds fits the base *if the base holds the right heading*. Between the inscribed
(0.25 m) and the circumscribed (0.44 m) radius only some headings fit, and a base that turns along the direction
of travel swings its corners into the furniture at a door or a table's corner. The Ranger Mini is
omnidirectional, so the heading is free: this module picks it, as Nav2's footprint critics and Smac's SE2
collision checker do, against the obstacle cells the memory knows.

`fit_table` says which of `HEADING_BINS` headings fit at every cell: the obstacle grid dilated (OpenCV) by the
rectangle, grown by `padding`, turned to each heading (half of them: the rectangle is symmetric under a half
turn). A cell where no heading fits is lethal for A* (`build_costmap`), so a path never cuts a corner that the
base cannot take at any heading. `heading_profile` then finds, by dynamic programming over (waypoint, heading),
the heading sequence that fits at every waypoint, turns at most `MAX_TURN_BINS` bins from one waypoint to the
next (the base turns while it drives; `skills.base_motion` slows down while its heading lags), turns in place
only at the start, through headings that fit there, and keeps closest to the direction of travel (the wrist
camera looks ahead) and, at the end, to a requested final heading. Where the headings cannot be joined up (a
passage that needs a turn the base has no room for), the profile says from which waypoint.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Protocol

import cv2
import numpy as np

from drivers.robot.model import FOOTPRINT_M
from memory.maps2d import GridMaps


class HeadingGrid(Protocol):
    """What the heading functions read of a planning grid: `skills.navigation.costmap.Costmap` is one (a protocol,
    so that the costmap, which builds its table with `fit_table`, and this module do not import each other)."""

    @property
    def headings_fit(self) -> np.ndarray | None:
        """(bins / 2, ni, nj) bool: the footprint fits at each half-turn heading (or None: a round base)."""

    @property
    def grids(self) -> GridMaps:
        """The 2D maps the grid is built on."""

    @property
    def shape(self) -> tuple[int, int]:
        """(ni, nj)."""


HEADING_BINS = 32
"""Headings considered over the full circle (11.25 degrees apart)."""

TRAVEL_WEIGHT = 1.0
"""Cost per radian of heading away from the direction of travel, per waypoint."""

TURN_WEIGHT = 2.0
"""Cost per radian of turning between waypoints (a smooth heading is preferred to one that follows every kink)."""

MAX_TURN_BINS = 2
"""Bins the heading may change from one waypoint to the next (22.5 degrees over a 5 cm cell)."""

IN_PLACE_WEIGHT = 6.0
"""Cost per radian of turning in place (the base stops translating while it does)."""

FINAL_WEIGHT = 20.0
"""Cost per radian of the final heading away from the requested one."""


@dataclass(frozen=True)
class Footprint:
    """The base's rectangle, centred on the base pose, its length along the heading.

    Attributes:
        length, width: the rectangle (m).
        padding: grown by this on every side (m), for the pose estimate's and the map's error.
    """

    length: float = FOOTPRINT_M[0]
    width: float = FOOTPRINT_M[1]
    padding: float = 0.03


def bin_headings(bins: int = HEADING_BINS) -> np.ndarray:
    """(bins,) headings in [-pi, pi), one per bin."""
    return -math.pi + 2 * math.pi * np.arange(bins) / bins


def heading_bin(theta: float | np.ndarray, bins: int = HEADING_BINS) -> np.ndarray:
    """The index of the `bin_headings` bin nearest to each heading (rad)."""
    step = 2 * math.pi / bins
    return np.rint((np.asarray(theta, np.float64) + math.pi) / step).astype(np.int64) % bins


def fit_table(
    obstacle: np.ndarray, cell_size: float, footprint: Footprint | None = None, bins: int = HEADING_BINS
) -> np.ndarray:
    """(bins // 2, ni, nj) bool: whether the footprint centred on each cell, with heading `bin_headings(bins)[h]`
    (and its half turn, bin h + bins // 2), touches no obstacle cell (cell centres inside the padded rectangle,
    the same convention as the inflation's centre-to-centre distance).

    Raises:
        ValueError: `bins` is odd or below 2.
    """
    if bins < 2 or bins % 2:
        raise ValueError(f"heading bins must be an even number >= 2, got {bins}")
    fp = footprint or Footprint()
    hx, hy = fp.length / 2 + fp.padding, fp.width / 2 + fp.padding
    k = math.ceil(math.hypot(hx, hy) / cell_size)
    di, dj = np.mgrid[-k : k + 1, -k : k + 1] * cell_size
    grid = np.asarray(obstacle, np.uint8)
    out = np.empty((bins // 2, *grid.shape), bool)
    if not grid.any():
        out[:] = True
        return out
    for h, theta in enumerate(bin_headings(bins)[: bins // 2]):
        c, s = math.cos(theta), math.sin(theta)
        along, across = c * di + s * dj, -s * di + c * dj
        kernel = ((np.abs(along) <= hx + 1e-9) & (np.abs(across) <= hy + 1e-9)).astype(np.uint8)
        # The kernel is point-symmetric, so the dilation marks every cell whose rectangle covers an obstacle.
        out[h] = cv2.dilate(grid, kernel, borderType=cv2.BORDER_CONSTANT, borderValue=0) == 0
    return out


def heading_table(costmap: HeadingGrid, points: np.ndarray, bins: int = HEADING_BINS) -> np.ndarray:
    """(n, bins) bool: whether the footprint at each (n, 2) point fits with each heading of `bin_headings`
    (looked up in the costmap's `headings_fit`; a point off the grid fits every heading).

    Raises:
        ValueError: the costmap was built without a footprint, or with another number of bins.
    """
    table = costmap.headings_fit
    if table is None or 2 * table.shape[0] != bins:
        raise ValueError(f"the costmap has no footprint table of {bins} headings (build_costmap(footprint=...))")
    pts = np.asarray(points, np.float64).reshape(-1, 2)
    ij = costmap.grids.to_cell(np.column_stack([pts, np.full(len(pts), costmap.grids.floor_height)]))
    ni, nj = costmap.shape
    inside = (ij[:, 0] >= 0) & (ij[:, 0] < ni) & (ij[:, 1] >= 0) & (ij[:, 1] < nj)
    half = np.ones((len(pts), table.shape[0]), bool)
    half[inside] = table[:, ij[inside, 0], ij[inside, 1]].T
    return np.concatenate([half, half], axis=1)


def fits_headings(costmap: HeadingGrid, points: np.ndarray, thetas: np.ndarray) -> np.ndarray:
    """(n,) bool: whether the footprint at each (n, 2) point with its heading (rad, nearest bin) touches no
    obstacle cell.

    Raises:
        ValueError: the costmap was built without a footprint.
    """
    table = costmap.headings_fit
    if table is None:
        raise ValueError("the costmap has no footprint table (build_costmap(footprint=...))")
    bins = 2 * table.shape[0]
    pts = np.asarray(points, np.float64).reshape(-1, 2)
    rows = heading_table(costmap, pts, bins)
    return np.asarray(rows[np.arange(len(pts)), heading_bin(np.asarray(thetas).reshape(-1), bins)])


def fits(costmap: HeadingGrid, x: float, y: float, theta: float) -> bool:
    """Whether the footprint at (x, y) with heading `theta` (its nearest bin) touches no obstacle cell."""
    return bool(fits_headings(costmap, np.array([[x, y]]), np.array([theta]))[0])


@dataclass(frozen=True)
class HeadingProfile:
    """The headings to drive a path with.

    Attributes:
        headings: (n,) heading (rad) at each waypoint.
        blocked_at: the first waypoint where no heading fits (or none can be reached by turning), or None when
            the whole path fits; the headings from there on are NaN (unknown: `skills.base_motion` then turns along
            the travel where there is room, as without a profile).
    """

    headings: np.ndarray
    blocked_at: int | None


def _angle_between(a: np.ndarray, b: np.ndarray | float) -> np.ndarray:
    return np.abs((np.asarray(a) - b + math.pi) % (2 * math.pi) - math.pi)


def _turn_in_place(cost: np.ndarray, free: np.ndarray, step: float) -> np.ndarray:
    """Costs after turning in place through free headings only (a circular relaxation, both ways round)."""
    out = [float(c) for c in cost]
    ok = [bool(f) for f in free]
    bins = len(out)
    for direction in (1, -1):
        for _ in range(2):  # twice round the circle reaches every bin of a free arc from any other
            for k in range(bins) if direction == 1 else range(bins - 1, -1, -1):
                prev = (k - direction) % bins
                if ok[k] and ok[prev] and out[prev] + IN_PLACE_WEIGHT * step < out[k]:
                    out[k] = out[prev] + IN_PLACE_WEIGHT * step
    return np.asarray(out)


def travel_directions(start: tuple[float, float], waypoints: np.ndarray) -> np.ndarray:
    """(n,) direction of travel (rad) into each waypoint; the last stretch keeps the one before."""
    pts = np.vstack([np.asarray(start, np.float64).reshape(1, 2), np.asarray(waypoints, np.float64).reshape(-1, 2)])
    d = np.diff(pts, axis=0)
    out = np.arctan2(d[:, 1], d[:, 0])
    small = np.hypot(d[:, 0], d[:, 1]) < 1e-9
    for k in np.flatnonzero(small):
        out[k] = out[k - 1] if k > 0 else 0.0
    return out


def heading_profile(
    costmap: HeadingGrid,
    start: tuple[float, float, float],
    waypoints: np.ndarray,
    final_heading: float | None = None,
    bins: int = HEADING_BINS,
) -> HeadingProfile:
    """The headings that fit the footprint along a path, as close to the direction of travel as they can be.

    Args:
        costmap: the planning grid, built with a footprint (`build_costmap(footprint=...)`).
        start: the base pose (x, y, heading) the path starts from. The base first turns in place there, through
            headings that fit; its own heading counts as fitting (the base is there: where the map disagrees, the
            map or the pose estimate is off).
        waypoints: (n, 2) the path.
        final_heading: the heading wanted at the last waypoint, or None.
        bins: headings considered.

    Raises:
        ValueError: the costmap has no footprint table of `bins` headings.
    """
    pts = np.asarray(waypoints, np.float64).reshape(-1, 2)
    n = len(pts)
    travel = travel_directions(start[:2], pts)
    if n == 0:
        return HeadingProfile(np.zeros(0), None)
    theta = bin_headings(bins)
    step = 2 * math.pi / bins
    free = heading_table(costmap, np.vstack([np.asarray(start[:2], np.float64), pts]), bins)
    start_bin = int(heading_bin(start[2], bins))
    free[0, start_bin] = True
    cost = np.full(bins, np.inf)
    cost[start_bin] = 0.0
    cost = _turn_in_place(cost, free[0], step)
    back = np.zeros((n, bins), np.int64)
    index = np.arange(bins)
    blocked_at: int | None = None
    for k in range(n):
        best = np.full(bins, np.inf)
        arg = np.zeros(bins, np.int64)
        for shift in range(-MAX_TURN_BINS, MAX_TURN_BINS + 1):
            cand = np.roll(cost, shift) + TURN_WEIGHT * step * abs(shift)  # from bin b - shift to bin b
            better = cand < best
            best = np.where(better, cand, best)
            arg = np.where(better, (index - shift) % bins, arg)
        best = np.where(free[k + 1], best + TRAVEL_WEIGHT * _angle_between(theta, travel[k]), np.inf)
        if not np.isfinite(best).any():
            blocked_at = k
            break
        back[k] = arg
        cost = best
    last = n if blocked_at is None else blocked_at
    headings = np.full(n, np.nan)
    if last == 0:
        return HeadingProfile(headings, blocked_at)
    if final_heading is not None and blocked_at is None:
        cost = cost + FINAL_WEIGHT * _angle_between(theta, final_heading)
    b = int(np.argmin(cost))
    for k in range(last - 1, -1, -1):
        headings[k] = theta[b]
        b = int(back[k, b])
    return HeadingProfile(headings, blocked_at)


__all__ = [
    "HEADING_BINS",
    "Footprint",
    "HeadingGrid",
    "HeadingProfile",
    "bin_headings",
    "fit_table",
    "fits",
    "fits_headings",
    "heading_bin",
    "heading_profile",
    "heading_table",
    "travel_directions",
]
