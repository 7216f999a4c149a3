"""Velocity analysis of the X-frame by screw theory (thesis §3.3, eqs. 3-24 to 3-32).

The loop closure in screw form (3-24),

    0ω1 0$1 + 1v2 1$2 + 2ω3 2$3 + 3ω4 3$4 + 4v5 4$5 + 5ω6 5$6 = 0,

has three independent (planar) rows. Forward (3-26 to 3-28): given the
actuated rates (1v2, 4v5, 0ω1), solve for (2ω3, 3ω4, 5ω6) and sum the
platform's velocity state 0$3 = 0ω1 0$1 + 1v2 1$2 + 2ω3 2$3. Reverse
(3-29 to 3-32): from the platform's (ẋm, żm, φ̇) form its velocity state and
solve both halves of the loop for the joint rates.

Rates: v [m/s], ω [rad/s]; revolute rates are about −y, so positive is
counter-clockwise in the x-z view, the sense of φ: φ̇ = 0ω1 + 2ω3.
Vectorised over any leading shape. Singular configurations (a 3×3 system
with condition number above ``max_condition``) raise
:class:`~wavegrity.errors.SingularConfigurationError`.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .._validation import as_finite
from ..errors import SingularConfigurationError
from .position import JointState, forward_position, reverse_position
from .screws import PLANAR, joint_screws
from .xframe import XFrame

__all__ = [
    "PlatformVelocity",
    "JointRates",
    "forward_velocity",
    "reverse_velocity",
    "jacobian",
    "MAX_CONDITION",
]

#: Condition number above which a configuration is reported singular.
MAX_CONDITION = 1e8


@dataclass(frozen=True)
class PlatformVelocity:
    """Platform motion: ẋm, żm of point p [m/s], φ̇ [rad/s]; ω, v_O the velocity state 0$3 (3-27)."""

    xdot: np.ndarray
    zdot: np.ndarray
    phidot: np.ndarray
    velocity_state: np.ndarray  # (..., 6): (ω; v_O), 0$3 of (3-27)


@dataclass(frozen=True)
class JointRates:
    """Joint rates: v2 = 1v2, v5 = 4v5 [m/s]; omega1 = 0ω1, omega3 = 2ω3, omega4 = 3ω4, omega6 = 5ω6 [rad/s]."""

    v2: np.ndarray
    v5: np.ndarray
    omega1: np.ndarray
    omega3: np.ndarray
    omega4: np.ndarray
    omega6: np.ndarray


def _planar(screws: np.ndarray, which: list[int]) -> np.ndarray:
    """(..., 3, len(which)) planar block of the chosen screws."""
    return screws[..., list(PLANAR), :][..., which]


def _inverse3(a: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Closed-form inverse (adjugate / determinant) of a stack of 3×3 matrices, and the determinant."""
    c0 = np.cross(a[..., 1, :], a[..., 2, :])
    c1 = np.cross(a[..., 2, :], a[..., 0, :])
    c2 = np.cross(a[..., 0, :], a[..., 1, :])
    det = np.einsum("...i,...i->...", a[..., 0, :], c0)
    adj = np.stack([c0, c1, c2], axis=-1)  # columns of the adjugate
    with np.errstate(divide="ignore", invalid="ignore"):
        inv = adj / det[..., None, None]
    return inv, det


def _solve(a: np.ndarray, b: np.ndarray, what: str, state: JointState) -> np.ndarray:
    """Solve a stack of 3×3 systems; raise where the Frobenius condition number exceeds MAX_CONDITION.

    κ_F = ‖A‖_F ‖A⁻¹‖_F bounds the 2-norm condition number from above (κ₂ ≤ κ_F ≤ 3 κ₂).
    """
    inv, det = _inverse3(a)
    with np.errstate(invalid="ignore", over="ignore"):
        cond = np.sqrt(np.einsum("...ij,...ij->...", a, a) * np.einsum("...ij,...ij->...", inv, inv))
    bad = ~(cond < MAX_CONDITION)  # also catches det = 0 (inf) and NaN
    if np.any(bad):
        i = np.flatnonzero(bad.ravel())[0]
        raise SingularConfigurationError(
            f"singular configuration in the {what} (condition number {cond.ravel()[i]:.3g} > {MAX_CONDITION:.0e}) at "
            f"1S2 = {np.ravel(state.s2)[i]:.6g} m, 4S5 = {np.ravel(state.s5)[i]:.6g} m, 0theta1 = {np.degrees(np.ravel(state.theta1)[i]):.6g} deg"
        )
    return np.einsum("...ij,...j->...i", inv, b)


def _point(state: JointState, frame: XFrame) -> np.ndarray:
    """Point p (..., 2) from the joint state: p = P1 + (Lpxz/L)(P2 − P1) (3-9)."""
    p1, p2 = np.asarray(state.p1), np.asarray(state.p2)
    return p1 + frame.point_offset / frame.platform_length * (p2 - p1)


def _squeeze(a):
    a = np.asarray(a)
    return float(a) if a.ndim == 0 else a


def forward_velocity(frame: XFrame, state: JointState, v2, v5, omega1) -> tuple[PlatformVelocity, JointRates]:
    """Forward velocity analysis: (1v2, 4v5, 0ω1) → platform motion (thesis eqs. 3-25 to 3-28).

    Parameters
    ----------
    frame : XFrame
    state : JointState
        The configuration, from :func:`reverse_position` (or the joint
        variables via :func:`joint_state_from_joints`).
    v2, v5 : float or array_like
        Generator extension rates [m/s].
    omega1 : float or array_like
        0ω1 [rad/s].

    Returns
    -------
    (PlatformVelocity, JointRates)
    """
    v2 = np.asarray(as_finite("v2", v2, "m/s"), float)
    v5 = np.asarray(as_finite("v5", v5, "m/s"), float)
    omega1 = np.asarray(as_finite("omega1", omega1, "rad/s"), float)
    screws = joint_screws(frame, state)
    shape = np.broadcast_shapes(screws.shape[:-2], v2.shape, v5.shape, omega1.shape)
    screws = np.broadcast_to(screws, shape + (6, 6))
    v2, v5, omega1 = (np.broadcast_to(a, shape) for a in (v2, v5, omega1))
    a = _planar(screws, [2, 3, 5])  # 2$3, 3$4, 5$6  (3-26)
    known = omega1[..., None] * screws[..., 0] + v2[..., None] * screws[..., 1] + v5[..., None] * screws[..., 4]
    rhs = -known[..., list(PLANAR)]
    w3, w4, w6 = np.moveaxis(_solve(a, rhs, "forward velocity analysis (3-26)", state), -1, 0)
    vstate = (
        omega1[..., None] * screws[..., 0] + v2[..., None] * screws[..., 1] + w3[..., None] * screws[..., 2]
    )  # (3-27)
    phidot = -vstate[..., 1]  # ω = φ̇ (−y)
    p = _point(state, frame)
    xdot = vstate[..., 3] - phidot * p[..., 1]  # v_p = v_O + ω × r_O→p  (3-28)
    zdot = vstate[..., 5] + phidot * p[..., 0]
    return (
        PlatformVelocity(_squeeze(xdot), _squeeze(zdot), _squeeze(phidot), vstate),
        JointRates(_squeeze(v2), _squeeze(v5), _squeeze(omega1), _squeeze(w3), _squeeze(w4), _squeeze(w6)),
    )


def reverse_velocity(frame: XFrame, state: JointState, xdot, zdot, phidot) -> JointRates:
    """Reverse velocity analysis: platform (ẋm, żm, φ̇) → joint rates (thesis eqs. 3-29 to 3-32).

    Parameters
    ----------
    frame : XFrame
    state : JointState
        The configuration, from :func:`reverse_position`.
    xdot, zdot : float or array_like
        Velocity of point p [m/s].
    phidot : float or array_like
        φ̇ [rad/s].
    """
    xdot = np.asarray(as_finite("xdot", xdot, "m/s"), float)
    zdot = np.asarray(as_finite("zdot", zdot, "m/s"), float)
    phidot = np.asarray(as_finite("phidot", phidot, "rad/s"), float)
    screws = joint_screws(frame, state)
    shape = np.broadcast_shapes(screws.shape[:-2], xdot.shape, zdot.shape, phidot.shape)
    screws = np.broadcast_to(screws, shape + (6, 6))
    p = np.broadcast_to(_point(state, frame), shape + (2,))
    xdot, zdot, phidot = (np.broadcast_to(a, shape) for a in (xdot, zdot, phidot))
    # v_O = v_p − ω × r_O→p  (3-29); planar velocity state (ω_y, v_Ox, v_Oz)
    vstate = np.stack([-phidot, xdot + phidot * p[..., 1], zdot - phidot * p[..., 0]], axis=-1)
    w1, v2, w3 = np.moveaxis(
        _solve(_planar(screws, [0, 1, 2]), vstate, "reverse velocity analysis (3-31)", state), -1, 0
    )  # (3-31)
    w4, v5, w6 = np.moveaxis(
        _solve(_planar(screws, [3, 4, 5]), -vstate, "reverse velocity analysis (3-32)", state), -1, 0
    )  # (3-32)
    return JointRates(_squeeze(v2), _squeeze(v5), _squeeze(w1), _squeeze(w3), _squeeze(w4), _squeeze(w6))


def jacobian(frame: XFrame, state: JointState) -> np.ndarray:
    """Jacobian J (..., 3, 3) with (1v2, 4v5, 0ω1) = J · (ẋm, żm, φ̇), by the reverse screw analysis.

    Its inverse maps joint rates to platform rates (the forward analysis).
    By virtual work, generator forces f = (f2, f5) along the joints act on the
    platform as the generalized force Q = J[:2]ᵀ f (used by the PTO layer).
    """
    eye = np.eye(3)
    cols = [reverse_velocity(frame, state, *eye[i]) for i in range(3)]
    return np.stack(
        [np.stack([np.asarray(c.v2), np.asarray(c.v5), np.asarray(c.omega1)], axis=-1) for c in cols], axis=-1
    )


def joint_state_from_joints(frame: XFrame, s2, s5, theta1, branch: int = 1) -> JointState:
    """JointState for given joint variables (1S2, 4S5, 0θ1): forward, then reverse, position analysis."""
    pose = forward_position(frame, s2, s5, theta1, branch)
    return reverse_position(frame, pose.x, pose.z, pose.phi)


__all__.append("joint_state_from_joints")
