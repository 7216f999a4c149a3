"""Infinite-frequency added mass of a 2-D rectangle by a source-panel method (independent check of Km, KI).

A float at the free surface in the high-frequency (rigid-lid) limit has half
the added mass of its double body in an unbounded fluid. For the double
body, a rectangle of width a (across the motion) and height b, the
potential φ of a distribution of constant-strength line sources on N flat
panels satisfies ∂φ/∂n = v·n on the surface (Hess & Smith 1967). The added
mass per unit length is m_a = ρ ∮ φ (v·n) ds for unit motion.

This is a reference computation for the tests (it checks the tabulated
coefficients of :mod:`.added_mass_coefficients`), not used by the models.
Accuracy: about 0.5 % at 400 panels (corner singularities limit the
convergence; measured against the flat-plate and square limits in the tests).
"""

from __future__ import annotations

import numpy as np

__all__ = ["rectangle_panels", "added_mass_translation", "added_inertia_rotation"]


def rectangle_panels(width: float, height: float, n_per_unit: int = 100):
    """Panel end points (counter-clockwise) of a rectangle centred at the origin; cosine-spaced toward corners."""

    def side(p0, p1, n):
        s = 0.5 * (1 - np.cos(np.linspace(0, np.pi, n + 1)))
        return p0[None, :] + s[:, None] * (p1 - p0)[None, :]

    w, h = 0.5 * width, 0.5 * height
    corners = [np.array(c, float) for c in ((-w, -h), (w, -h), (w, h), (-w, h), (-w, -h))]
    pts = []
    for p0, p1 in zip(corners[:-1], corners[1:]):
        n = max(8, int(round(n_per_unit * np.hypot(*(p1 - p0)) / max(width, height))))
        seg = side(p0, p1, n)
        pts.append(seg[:-1])
    pts = np.vstack(pts + [corners[0][None, :]])
    return pts[:-1], pts[1:]


def _influence(a, b):
    """Normal-velocity influence matrix of unit-strength constant source panels (2-D), and potential matrix."""
    mid = 0.5 * (a + b)
    t = b - a
    length = np.hypot(t[:, 0], t[:, 1])
    t = t / length[:, None]
    n = np.stack([t[:, 1], -t[:, 0]], axis=1)  # outward normal for counter-clockwise panels
    # Field points i (panel midpoints) in each source panel j's local frame.
    dx = mid[:, None, 0] - a[None, :, 0]
    dz = mid[:, None, 1] - a[None, :, 1]
    xl = dx * t[None, :, 0] + dz * t[None, :, 1]
    zl = dx * n[None, :, 0] + dz * n[None, :, 1]
    L = length[None, :]
    r1sq = xl**2 + zl**2
    r2sq = (xl - L) ** 2 + zl**2
    theta = np.arctan2(zl, xl - L) - np.arctan2(zl, xl)
    diag = np.eye(len(a), dtype=bool)
    theta[diag] = np.pi
    # Velocity induced in the panel frame by a source of unit strength per length (φ = ln r / 2π).
    u_loc = -np.log(np.sqrt(r2sq / r1sq)) / (2 * np.pi)
    w_loc = theta / (2 * np.pi)
    ux = u_loc * t[None, :, 0] + w_loc * n[None, :, 0]
    uz = u_loc * t[None, :, 1] + w_loc * n[None, :, 1]
    normal = ux * n[:, None, 0] + uz * n[:, None, 1]
    # Potential at midpoints: ∫ ln r ds / 2π over the panel, closed form.
    x1, x2 = xl, xl - L
    with np.errstate(divide="ignore", invalid="ignore"):
        pot = (
            x1 * np.log(np.maximum(r1sq, 1e-300)) / 2 - x2 * np.log(np.maximum(r2sq, 1e-300)) / 2 - L + zl * theta
        ) / (2 * np.pi)
    return normal, pot, n, length, mid


def _solve(width, height, normal_velocity, n_per_unit):
    a, b = rectangle_panels(width, height, n_per_unit)
    A, P, n, length, mid = _influence(a, b)
    vn = normal_velocity(mid, n)
    sigma = np.linalg.solve(A, vn)
    phi = P @ sigma
    return float(np.sum(phi * vn * length))


def added_mass_translation(width: float, height: float, rho: float = 1.0, n_per_unit: int = 100) -> float:
    """Added mass per unit length of a rectangle (width across the motion, height along it) moving at unit speed [kg/m].

    m_a = −ρ ∮ φ ∂φ/∂n ds for ∂φ/∂n = n_z.
    """
    return -rho * _solve(width, height, lambda mid, n: n[:, 1], n_per_unit)


def added_inertia_rotation(width: float, height: float, rho: float = 1.0, n_per_unit: int = 100) -> float:
    """Added moment of inertia per unit length of a rectangle rotating about its centre [kg·m²/m]."""
    return -rho * _solve(width, height, lambda mid, n: mid[:, 0] * n[:, 1] - mid[:, 1] * n[:, 0], n_per_unit)
