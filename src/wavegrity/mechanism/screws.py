"""Plücker coordinates of the X-frame's joint axes (thesis eqs. 3-16 to 3-23).

A line through point r with unit direction s has coordinates {s; r × s}
(3-16); the line at infinity of a prismatic joint along s, {0; s} (3-17).
A screw is stored as a 6-vector (s_x, s_y, s_z, s_OLx, s_OLy, s_OLz); the
chain's six screws stack on axis −1 in the order 0$1, 1$2, 2$3, 3$4, 4$5,
5$6 (3-18 to 3-23). The mechanism is planar (x-z), so only the components
(ω_y, v_x, v_z) = indices (1, 3, 5) of each screw are non-zero.
"""

from __future__ import annotations

import numpy as np

from .position import JointState
from .xframe import XFrame

__all__ = ["REVOLUTE_AXIS", "PLANAR", "revolute_screw", "prismatic_screw", "joint_screws"]

#: Direction of every revolute axis, s1 = s3 = s4 = s6 = [0, −1, 0] (§3.3).
REVOLUTE_AXIS = np.array([0.0, -1.0, 0.0])
#: Indices of the planar components (ω_y, v_x, v_z) of a 6-vector screw.
PLANAR = (1, 3, 5)


def revolute_screw(point_x, point_z):
    """{s; r × s} of a revolute joint along −y through (x, 0, z) (3-16). Shape (..., 6)."""
    point_x, point_z = np.broadcast_arrays(np.asarray(point_x, float), np.asarray(point_z, float))
    r = np.stack([point_x, np.zeros_like(point_x), point_z], axis=-1)
    s = np.broadcast_to(REVOLUTE_AXIS, r.shape)
    return np.concatenate([s, np.cross(r, s)], axis=-1)  # (3-16)


def prismatic_screw(direction_x, direction_z):
    """{0; s} of a prismatic joint along the unit vector (x, 0, z) (3-17). Shape (..., 6)."""
    direction_x, direction_z = np.broadcast_arrays(np.asarray(direction_x, float), np.asarray(direction_z, float))
    zero = np.zeros_like(direction_x)
    return np.stack([zero, zero, zero, direction_x, zero, direction_z], axis=-1)  # (3-17)


def joint_screws(frame: XFrame, state: JointState) -> np.ndarray:
    """The six joint screws of the chain at a configuration (3-18 to 3-23). Shape (..., 6, 6), screw on the last axis."""
    p1, p2 = np.asarray(state.p1), np.asarray(state.p2)
    s2 = np.asarray(state.s2)[..., None]
    s5 = np.asarray(state.s5)[..., None]
    u2 = p1 / s2  # s2 = S2 / |S2|
    u5 = (np.array([frame.base_length, 0.0]) - p2) / s5  # s5 = S5 / |S5|
    zeros = np.zeros(p1.shape[:-1])
    screws = [
        revolute_screw(zeros, zeros),  # 0$1 = {s1; 0 × s1}  (3-18)
        prismatic_screw(u2[..., 0], u2[..., 1]),  # 1$2 = {0; s2}  (3-19)
        revolute_screw(p1[..., 0], p1[..., 1]),  # 2$3 = {s3; S2 × s3}  (3-20)
        revolute_screw(p2[..., 0], p2[..., 1]),  # 3$4 = {s4; LA × s4}  (3-21)
        prismatic_screw(u5[..., 0], u5[..., 1]),  # 4$5 = {0; s5}  (3-22)
        revolute_screw(zeros + frame.base_length, zeros),  # 5$6 = {s6; a6 × s6}  (3-23)
    ]
    return np.stack(screws, axis=-1)  # (..., 6 components, 6 screws)
