"""The morphology drawn in a pose: bodies, nodes and members, strings coloured by tension.

Planar morphologies are drawn in the x-z plane, spatial ones in 3-D (matplotlib's mplot3d).
Generators are thick blue lines, struts black, strings coloured by tension [N] on one scale
(slack strings dashed grey, strings past their breaking load red); generators outside their
stroke are marked with a red ring; floats are drawn as their hull boxes, the still-water
surface as z = 0 and the seabed at the water depth.
"""

from __future__ import annotations

import math

import numpy as np

from .description import Morphology
from .kinematics import body_poses, member_geometry, rotation
from .members import member_forces, rest_lengths

__all__ = ["draw_morphology"]


def _box_edges(body, pose):
    h = body.hull
    x0, x1 = -0.5 * h.length, 0.5 * h.length
    y0, y1 = -0.5 * h.beam, 0.5 * h.beam
    z0, z1 = -h.draft, h.height - h.draft
    corners = np.array([[x, y, z] for x in (x0, x1) for y in (y0, y1) for z in (z0, z1)])
    r = rotation(pose[3:])[0]
    world = body.position + pose[:3] + corners @ r.T
    edges = []
    for i in range(8):
        for j in range(i + 1, 8):
            if np.sum(np.abs(corners[i] - corners[j]) > 1e-12) == 1:
                edges.append((world[i], world[j]))
    return edges


def draw_morphology(morph: Morphology, q=None, *, ax=None, title: str | None = None, three_d: bool | None = None):
    """Draw ``morph`` at coordinates ``q`` (default: the drawn pose) on ``ax`` (created if None).

    Returns the matplotlib Axes. ``three_d`` forces a 3-D (True) or x-z (False) view.
    """
    from matplotlib import cm, colors  # matplotlib: heavy, only for figures
    from matplotlib.figure import Figure

    q = np.zeros(morph.n_coordinates) if q is None else np.asarray(q, float)
    spatial = (not morph.planar) if three_d is None else bool(three_d)
    if ax is None:
        if spatial:
            import mpl_toolkits.mplot3d  # noqa: F401  (registers the 3-D projection)
        fig = Figure(figsize=(7, 6) if spatial else (8, 5))
        ax = fig.add_subplot(111, projection="3d") if spatial else fig.add_subplot(111)

    def pt(p):
        return (p[0], p[1], p[2]) if spatial else (p[0], p[2])

    def line(a, b, **kw):
        if spatial:
            ax.plot([a[0], b[0]], [a[1], b[1]], [a[2], b[2]], **kw)
        else:
            ax.plot([a[0], b[0]], [a[2], b[2]], **kw)

    geo = member_geometry(morph, q)
    rest = rest_lengths(morph)
    forces = member_forces(morph, geo, np.zeros_like(q), rest)
    poses = body_poses(morph, q)
    pos = geo.positions
    strings = [i for i, m in enumerate(morph.members) if m.kind == "string"]
    tmax = max([forces.tension[i] for i in strings] + [1.0])
    norm = colors.Normalize(0.0, tmax)
    cmap = cm.viridis
    for i, m in enumerate(morph.members):
        a, b = pos[m.nodes[0]], pos[m.nodes[1]]
        if m.kind == "generator":
            line(a, b, color="tab:blue", lw=4, solid_capstyle="round", zorder=3)
            if forces.end_stop[i]:
                mid = 0.5 * (a + b)
                ax.scatter(*pt(mid), s=160, facecolors="none", edgecolors="red", linewidths=2, zorder=5)
        elif m.kind == "strut":
            line(a, b, color="black", lw=3, zorder=3)
        elif forces.slack[i]:
            line(a, b, color="0.6", lw=1.2, ls="--", zorder=2)
        else:
            color = "red" if forces.broken[i] else cmap(norm(forces.tension[i]))
            line(a, b, color=color, lw=2, zorder=2)
        mid = 0.5 * (a + b)
        label = m.name if m.kind != "string" else f"{m.name}\n{forces.tension[i]:.3g} N"
        if spatial:
            ax.text(mid[0], mid[1], mid[2], label, fontsize=7)
        else:
            ax.annotate(label, (mid[0], mid[2]), fontsize=7, ha="center")
    for name, body in morph.bodies.items():
        if body.hull is not None:
            for a, b in _box_edges(body, poses[name]):
                line(a, b, color="tab:orange", lw=1.2)
    for n in morph.nodes.values():
        ax.scatter(*pt(pos[n.name]), s=14, color="k", zorder=4)
    allp = np.array(list(pos.values()))
    lo, hi = allp.min(axis=0), allp.max(axis=0)
    span = max(float(np.max(hi - lo)), 1.0)
    xs = np.array([lo[0] - 0.1 * span, hi[0] + 0.1 * span])
    depth = morph.water.depth if math.isfinite(morph.water.depth) else None
    if spatial:
        ys = np.array([lo[1] - 0.1 * span, hi[1] + 0.1 * span])
        xx, yy = np.meshgrid(xs, ys)
        ax.plot_surface(xx, yy, 0 * xx, alpha=0.15, color="tab:cyan")
        if depth is not None:
            ax.plot_surface(xx, yy, 0 * xx - depth, alpha=0.12, color="tan")
        ax.set_xlabel("x [m]")
        ax.set_ylabel("y [m]")
        ax.set_zlabel("z [m]")
        c = 0.5 * (lo + hi)
        half = 0.55 * span
        ax.set_xlim(c[0] - half, c[0] + half)
        ax.set_ylim(c[1] - half, c[1] + half)
        ax.set_zlim(c[2] - half, c[2] + half)
    else:
        ax.axhline(0.0, color="tab:cyan", lw=1, label="still water")
        if depth is not None and depth < 3 * span:
            ax.axhline(-depth, color="tan", lw=2, label="seabed")
        ax.set_xlabel("x [m]")
        ax.set_ylabel("z [m]")
        ax.set_aspect("equal")
        ax.legend(loc="lower right", fontsize=7)
    if strings:
        sm = cm.ScalarMappable(norm=norm, cmap=cmap)
        ax.figure.colorbar(sm, ax=ax, shrink=0.6, label="string tension [N]")
    ax.set_title(title or f"{morph.name}: {morph.description}", fontsize=9)
    return ax
