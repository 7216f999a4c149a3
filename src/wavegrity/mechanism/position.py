"""Position analysis of the X-frame (thesis §3.2).

Reverse (3-12 to 3-15): pose (xm, zm, φ) → joint variables (1S2, 4S5, 0θ1),
the other joint angles and the tie lengths LA, LB (3-10, 3-11).
Forward (3-1 to 3-9): joint variables → pose, on either assembly branch.

Both are vectorised: every argument may be an array (broadcast together).
Lengths in m, angles in rad.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .._validation import as_finite, positive
from ..errors import InputError, SolutionError
from .xframe import XFrame

__all__ = ["JointState", "Pose", "reverse_position", "forward_position", "assembly_branch", "THESIS_BRANCH"]

#: The assembly branch the thesis selects: δ3 = +arccos(...) (3-4), "in the first quadrant".
THESIS_BRANCH = 1

# Generators shorter than this fraction of the platform length cannot be assembled.
_MIN_LENGTH_FRACTION = 1e-9


def _wrap(angle):
    """Wrap to (−π, π]."""
    return np.pi - np.mod(np.pi - np.asarray(angle, float), 2 * np.pi)


@dataclass(frozen=True)
class Pose:
    """Pose of the platform: point p = (x, z) [m] and orientation φ [rad] (from +x toward +z)."""

    x: np.ndarray | float
    z: np.ndarray | float
    phi: np.ndarray | float


@dataclass(frozen=True)
class JointState:
    """Everything the reverse position analysis finds (thesis §3.2.2).

    Attributes
    ----------
    s2, s5 : generator lengths 1S2 = |O P1|, 4S5 = |P2 R| [m]
    theta1 : 0θ1, angle of 1S2 from +x [rad]
    theta3 : 2θ3 = φ − 0θ1, platform relative to generator 1S2 [rad]
    theta4 : 3θ4 = θ_S5 − φ, generator 4S5 relative to the platform [rad]
    theta6 : 5θ6 = θ_S5, the direction of S5 from +x, as (3-5) defines it [rad]
    la, lb : tie lengths |O P2|, |R P1| [m] (3-10, 3-11)
    p1, p2 : platform joints, arrays (..., 2) of (x, z) [m]
    branch : assembly branch, +1 (the thesis's) or −1 (sign of δ3 in 3-4-3-5)
    """

    s2: np.ndarray
    s5: np.ndarray
    theta1: np.ndarray
    theta3: np.ndarray
    theta4: np.ndarray
    theta6: np.ndarray
    la: np.ndarray
    lb: np.ndarray
    p1: np.ndarray
    p2: np.ndarray
    branch: np.ndarray


def _scalar_or_array(a):
    a = np.asarray(a)
    return float(a) if a.ndim == 0 else a


def assembly_branch(frame: XFrame, p1, p2):
    """+1 where R→P2 is counter-clockwise from R→P1 (δ3 > 0, the thesis's branch), else −1.

    ``p1``, ``p2`` arrays (..., 2) of platform joint positions [m].
    """
    rx = np.asarray(p1)[..., 0] - frame.base_length
    rz = np.asarray(p1)[..., 1]
    qx = np.asarray(p2)[..., 0] - frame.base_length
    qz = np.asarray(p2)[..., 1]
    cross = rx * qz - rz * qx
    return np.where(cross >= 0, 1, -1)


def reverse_position(frame: XFrame, x, z, phi) -> JointState:
    """Reverse position analysis: pose → joint variables (thesis eqs. 3-12 to 3-15, 3-10, 3-11).

    Parameters
    ----------
    frame : XFrame
    x, z : float or array_like
        Position of the platform point p [m].
    phi : float or array_like
        Platform orientation φ [rad], from +x toward +z.

    Returns
    -------
    JointState

    Raises
    ------
    InputError
        Non-finite input, or a pose that puts a generator at zero length (the
        loop cannot be assembled there).
    """
    x = np.asarray(as_finite("x", x, "m"), float)
    z = np.asarray(as_finite("z", z, "m"), float)
    phi = np.asarray(as_finite("phi", phi, "rad"), float)
    x, z, phi = np.broadcast_arrays(x, z, phi)
    L, L0, lp = frame.platform_length, frame.base_length, frame.point_offset
    ux, uz = np.cos(phi), np.sin(phi)  # a3 / L  (3-12)
    p1x, p1z = x - lp * ux, z - lp * uz  # S2 = p − Lpxz â3  (3-13)
    p2x, p2z = p1x + L * ux, p1z + L * uz  # LA = S2 + a3  (3-14)
    s5x, s5z = L0 - p2x, -p2z  # S5 = a6 − LA  (3-15)
    s2 = np.hypot(p1x, p1z)
    s5 = np.hypot(s5x, s5z)
    tiny = _MIN_LENGTH_FRACTION * L
    bad = (s2 <= tiny) | (s5 <= tiny)
    if np.any(bad):
        i = np.flatnonzero(bad.ravel())[0]
        raise InputError(
            f"pose cannot be assembled: a generator has zero length at x = {x.flat[i]:.6g} m, z = {z.flat[i]:.6g} m, "
            f"phi = {np.degrees(phi.flat[i]):.6g} deg (1S2 = {s2.flat[i]:.3g} m, 4S5 = {s5.flat[i]:.3g} m)"
        )
    theta1 = np.arctan2(p1z, p1x)  # direction of S2 (3-13)
    theta_s5 = np.arctan2(s5z, s5x)  # direction of S5, 5θ6 of (3-5)
    p1 = np.stack([p1x, p1z], axis=-1)
    p2 = np.stack([p2x, p2z], axis=-1)
    return JointState(
        s2=_scalar_or_array(s2),
        s5=_scalar_or_array(s5),
        theta1=_scalar_or_array(theta1),
        theta3=_scalar_or_array(_wrap(phi - theta1)),
        theta4=_scalar_or_array(_wrap(theta_s5 - phi)),
        theta6=_scalar_or_array(theta_s5),
        la=_scalar_or_array(np.hypot(p2x, p2z)),  # (3-10)
        lb=_scalar_or_array(np.hypot(p1x - L0, p1z)),  # (3-11)
        p1=p1,
        p2=p2,
        branch=_scalar_or_array(assembly_branch(frame, p1, p2)),
    )


def forward_position(frame: XFrame, s2, s5, theta1, branch: int | str = THESIS_BRANCH) -> Pose | tuple[Pose, Pose]:
    """Forward position analysis: (1S2, 4S5, 0θ1) → pose (thesis eqs. 3-1 to 3-9).

    Parameters
    ----------
    frame : XFrame
    s2, s5 : float or array_like
        Generator lengths 1S2, 4S5 [m], > 0.
    theta1 : float or array_like
        0θ1, direction of 1S2 from +x [rad].
    branch : {1, -1, 'both'}
        (φ is returned in [0, 2π).)
        Assembly branch: +1 takes δ3 = +arccos(...) as the thesis does (3-4),
        −1 the mirror solution; 'both' returns the two poses (+1 first).

    Raises
    ------
    SolutionError
        Where the loop cannot close: the cosine law (3-4) out of [−1, 1].
    """
    if branch == "both":
        return (forward_position(frame, s2, s5, theta1, 1), forward_position(frame, s2, s5, theta1, -1))
    if branch not in (1, -1):
        raise InputError(f"branch must be 1, -1 or 'both', got {branch!r}")
    s2 = np.asarray(positive("s2", s2, "m"), float)
    s5 = np.asarray(positive("s5", s5, "m"), float)
    theta1 = np.asarray(as_finite("theta1", theta1, "rad"), float)
    s2, s5, theta1 = np.broadcast_arrays(s2, s5, theta1)
    L, L0, lp = frame.platform_length, frame.base_length, frame.point_offset
    p1x, p1z = s2 * np.cos(theta1), s2 * np.sin(theta1)  # S2  (3-1)
    lbx, lbz = p1x - L0, p1z  # LB = S2 − a6  (3-2, 3-3)
    lb = np.hypot(lbx, lbz)
    theta_b = np.arctan2(lbz, lbx)
    with np.errstate(divide="ignore", invalid="ignore"):
        cos_d3 = (lb**2 + s5**2 - L**2) / (2 * lb * s5)  # cosine law (3-4)
    bad = ~(np.abs(cos_d3) <= 1.0 + 1e-12)
    if np.any(bad):
        i = np.flatnonzero(bad.ravel())[0]
        raise SolutionError(
            f"the loop cannot close: cosine law (3-4) gives {cos_d3.flat[i]:.6g}, outside [-1, 1], "
            f"at s2 = {s2.flat[i]:.6g} m, s5 = {s5.flat[i]:.6g} m, theta1 = {np.degrees(theta1.flat[i]):.6g} deg "
            f"(|LB| = {lb.flat[i]:.6g} m, platform {L:g} m)"
        )
    delta3 = branch * np.arccos(np.clip(cos_d3, -1.0, 1.0))  # (3-4)
    theta_s5 = theta_b + delta3 + np.pi  # 5θ6  (3-5)
    s5x, s5z = s5 * np.cos(theta_s5), s5 * np.sin(theta_s5)  # S5  (3-6)
    p2x, p2z = L0 - s5x, -s5z  # LA = a6 − S5  (3-7)
    ax, az = p2x - p1x, p2z - p1z  # a3 = LA − S2  (3-8)
    phi = np.mod(np.arctan2(az, ax), 2 * np.pi)  # reported in [0, 2π)
    x = p1x + lp / L * ax  # p = S2 + (Lpxz/L) a3  (3-9)
    z = p1z + lp / L * az
    return Pose(_scalar_or_array(x), _scalar_or_array(z), _scalar_or_array(phi))
