"""Drawing the X-frame in a pose (Figures 3-4, 3-5A), for any study to call."""

from __future__ import annotations

import numpy as np

from .position import reverse_position
from .xframe import XFrame

__all__ = ["draw_xframe", "tie_polyline"]


def tie_polyline(start, end, n_coils: int = 8, amplitude: float = 0.08):
    """Zig-zag polyline (x, z) [m] between two points, to draw an elastic tie as a spring."""
    start, end = np.asarray(start, float), np.asarray(end, float)
    d = end - start
    length = float(np.hypot(*d))
    if length == 0:
        return np.array([start[0]]), np.array([start[1]])
    u = d / length
    n = np.array([-u[1], u[0]])
    s = np.linspace(0.0, 1.0, 2 * n_coils + 3)
    offs = np.zeros_like(s)
    offs[1:-1] = amplitude * np.where(np.arange(1, len(s) - 1) % 2 == 0, 1.0, -1.0)
    offs[1] = offs[-2] = 0.0
    pts = start[None, :] + s[:, None] * d[None, :] + offs[:, None] * n[None, :]
    return pts[:, 0], pts[:, 1]


def draw_xframe(
    ax,
    frame: XFrame,
    x: float,
    z: float,
    phi: float,
    labels: bool = True,
    alpha: float = 1.0,
    water_level: float | None = None,
):
    """Draw the mechanism at pose (x, z, φ) on a matplotlib ``ax``.

    Parameters
    ----------
    ax : matplotlib.axes.Axes
    frame : XFrame
    x, z : float
        Platform point p [m].
    phi : float
        Platform orientation φ [rad].
    labels : bool
        Name the members (platform, base, generators 1S2 and 4S5, ties LA and LB).
    alpha : float
        Opacity, for ghost poses along a path.
    water_level : float, optional
        z of the still-water level [m], drawn as a line if given.

    Returns
    -------
    JointState of the drawn pose.
    """
    st = reverse_position(frame, x, z, phi)
    o = np.array([0.0, 0.0])
    r = np.array([frame.base_length, 0.0])
    p1, p2 = np.asarray(st.p1), np.asarray(st.p2)
    ax.plot(
        [o[0], r[0]],
        [o[1], r[1]],
        color="0.25",
        lw=4,
        solid_capstyle="round",
        alpha=alpha,
        label="base $a_6$" if labels else None,
    )
    ax.plot(
        [p1[0], p2[0]],
        [p1[1], p2[1]],
        color="tab:blue",
        lw=5,
        solid_capstyle="round",
        alpha=alpha,
        label="platform $a_3$" if labels else None,
    )
    ax.plot(
        [o[0], p1[0]],
        [o[1], p1[1]],
        color="tab:red",
        lw=2.5,
        alpha=alpha,
        label="generator $^1S_2$" if labels else None,
    )
    ax.plot(
        [p2[0], r[0]],
        [p2[1], r[1]],
        color="tab:orange",
        lw=2.5,
        alpha=alpha,
        label="generator $^4S_5$" if labels else None,
    )
    amp = 0.03 * frame.platform_length
    ax.plot(
        *tie_polyline(o, p2, amplitude=amp),
        color="tab:green",
        lw=1.2,
        alpha=alpha,
        label="tie $L_A$" if labels else None,
    )
    ax.plot(
        *tie_polyline(r, p1, amplitude=amp),
        color="tab:purple",
        lw=1.2,
        alpha=alpha,
        label="tie $L_B$" if labels else None,
    )
    ax.plot([o[0], r[0], p1[0], p2[0]], [o[1], r[1], p1[1], p2[1]], "ko", ms=4, alpha=alpha)
    ax.plot([x], [z], "k*", ms=9, alpha=alpha, label="point p" if labels else None)
    if water_level is not None:
        ax.axhline(water_level, color="tab:cyan", lw=1, ls="--", label="still water level" if labels else None)
    ax.set_aspect("equal", adjustable="box")
    ax.set_xlabel("Position in x (m)")
    ax.set_ylabel("Position in z (m)")
    return st
