"""Where to let go of the object over a container: DREAM Sec. III-C, Eq. (12).

The container's segmented points (robot base frame) give its centre as the median (x, y); the placement height is
a safety margin above the highest point within a small window around that centre:

    z_max = margin + max{ z : |x - x_m| < window, |y - y_m| < window }

with the paper's margin 0.1 m and window 0.1 m (`ManipulationConfig.place_margin`, `place_window`). The object is
released top-down at (x_m, y_m, z_max).
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

FloatArray = NDArray[np.float64]


def placement_point(points: FloatArray, margin: float = 0.1, window: float = 0.1) -> FloatArray:
    """(x_m, y_m, z_max) over the container's points (Eq. 12).

    Args:
        points: (N, 3) container points in the robot base frame (m), N >= 1.
        margin: height above the highest point near the centre (m).
        window: half size of the square window around the median (x, y) (m).

    Raises:
        ValueError: no points.
    """
    pts = np.asarray(points, np.float64)
    if pts.ndim != 2 or pts.shape[0] == 0 or pts.shape[1] != 3:
        raise ValueError(f"placement needs (N, 3) container points with N >= 1, got shape {pts.shape}")
    xm, ym = np.median(pts[:, 0]), np.median(pts[:, 1])
    near = (np.abs(pts[:, 0] - xm) < window) & (np.abs(pts[:, 1] - ym) < window)
    # A ring-shaped cloud (a bowl seen only by its rim, wider than the window) has no point near its median:
    # then the highest point of all is the one to clear.
    top = float(pts[near, 2].max()) if near.any() else float(pts[:, 2].max())
    return np.array([xm, ym, top + margin])


__all__ = ["placement_point"]
