"""Figures of thesis ch. 3: 3-4 (position example), 3-5 and 3-6 (velocity example).

Each figure draws the data its caller passes in (the study computes them:
:mod:`wavegrity.studies.mechanism_examples`); nothing here computes a path.
"""

from __future__ import annotations

import numpy as np
from matplotlib.figure import Figure

from ..mechanism import XFrame, draw_xframe

__all__ = ["figure_3_4", "figure_3_5", "figure_3_6"]


def _mechanism_axes(ax):
    ax.set_xlim(-1, 6)
    ax.set_ylim(-0.5, 6)
    ax.grid(True, lw=0.3)


def figure_3_4(ds, frame: XFrame) -> Figure:
    """Figure 3-4: the mechanism in its final pose with the straight path (Table 3-2).

    Parameters
    ----------
    ds : xarray.Dataset
        The position analysis along the path, over ``point``: ``x_desired``, ``z_desired`` [m]
        (the path), ``x``, ``z`` [m] and ``phi`` [deg] (the forward analysis), as
        :func:`wavegrity.studies.mechanism_examples.table_3_2_data` returns it.
    frame : XFrame
        The mechanism the path was computed for (lengths [m]); drawn in the last pose.

    Returns
    -------
    matplotlib.figure.Figure
    """
    fig = Figure(figsize=(6, 5))
    ax = fig.add_subplot()
    draw_xframe(ax, frame, float(ds.x[-1]), float(ds.z[-1]), np.radians(float(ds.phi[-1])))
    ax.plot(ds.x_desired, ds.z_desired, "k--", lw=1, label="desired path")
    ax.plot(ds.x, ds.z, "o", mfc="none", color="tab:red", label="forward kinematics")
    _mechanism_axes(ax)
    ax.legend(fontsize=7, loc="upper right")
    ax.set_title("Figure 3-4. Position analysis numerical example")
    return fig


def figure_3_5(ds, frame: XFrame) -> Figure:
    """Figure 3-5: (A) the mechanism and the circular path; (B) position and velocity of p.

    Parameters
    ----------
    ds : xarray.Dataset
        The path over ``time`` [s]: ``x``, ``z`` [m], ``xdot``, ``zdot`` [m/s], and the attribute
        ``phi_deg`` (the fixed orientation [deg]), as
        :func:`wavegrity.studies.mechanism_examples.circle_example` returns it.
    frame : XFrame
        The mechanism the path was computed for (lengths [m]); drawn at the first point.

    Returns
    -------
    matplotlib.figure.Figure
    """
    fig = Figure(figsize=(11, 4.5))
    ax = fig.add_subplot(1, 2, 1)
    draw_xframe(ax, frame, float(ds.x[0]), float(ds.z[0]), np.radians(ds.attrs["phi_deg"]))
    ax.plot(ds.x, ds.z, "k--", lw=1, label="path of p")
    _mechanism_axes(ax)
    ax.legend(fontsize=9, loc="upper right")
    ax.set_title("A  Mechanism and Cartesian path")
    t = ds.time.values
    a1 = fig.add_subplot(2, 2, 2)
    a1.plot(t, ds.x, label="x")
    a1.plot(t, ds.z, label="z")
    a1.set_ylabel("Position (m)")
    a1.set_ylim(0, 4)
    a1.legend(fontsize=9)
    a1.set_title("B  Position and velocity of point p")
    a2 = fig.add_subplot(2, 2, 4)
    a2.plot(t, ds.xdot, label="x")
    a2.plot(t, ds.zdot, label="z")
    a2.set_ylabel("Velocity (m/s)")
    a2.set_xlabel("Time (s)")
    a2.set_ylim(-1, 1)
    a2.legend(fontsize=9)
    for a in (a1, a2):
        a.grid(True, lw=0.3)
    fig.suptitle("Figure 3-5. Velocity analysis numerical example")
    return fig


def figure_3_6(ds) -> Figure:
    """Figure 3-6: joint variables and rates along the circle: (A) 1S2, 4S5; (B) 0θ1.

    Parameters
    ----------
    ds : xarray.Dataset
        The joint variables over ``time`` [s]: ``s2``, ``s5`` [m], ``v2``, ``v5`` [m/s],
        ``theta1`` [deg], ``omega1`` [rad/s], as
        :func:`wavegrity.studies.mechanism_examples.circle_example` returns it.

    Returns
    -------
    matplotlib.figure.Figure
    """
    t = ds.time.values
    fig = Figure(figsize=(11, 5))
    axes = fig.subplots(2, 2, sharex=True)
    axes[0, 0].plot(t, ds.s2, label="$^1S_2$")
    axes[0, 0].plot(t, ds.s5, label="$^4S_5$")
    axes[0, 0].set_ylabel("Position (m)")
    axes[0, 0].set_title("A  Position and velocity for $^1S_2$, $^4S_5$")
    axes[1, 0].plot(t, ds.v2, label="$^1v_2$")
    axes[1, 0].plot(t, ds.v5, label="$^4v_5$")
    axes[1, 0].set_ylabel("Velocity (m/s)")
    axes[0, 1].plot(t, ds.theta1)
    axes[0, 1].set_ylabel(r"$^0\theta_1$ (deg)")
    axes[0, 1].set_title(r"B  Position and velocity for $^0\theta_1$")
    axes[1, 1].plot(t, ds.omega1)
    axes[1, 1].set_ylabel(r"$^0\omega_1$ (rad/s)")
    for a in axes.flat:
        a.grid(True, lw=0.3)
        if a.get_legend_handles_labels()[0]:
            a.legend(fontsize=9)
    for a in axes[1]:
        a.set_xlabel("Time (s)")
    fig.suptitle("Figure 3-6. Velocity analysis numerical example results")
    return fig
