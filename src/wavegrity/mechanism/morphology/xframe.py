"""The thesis's X-frame (§3.1, Figure 3-2) in the general form of bodies, nodes and members.

Bodies: the ``seabed`` (ground) and the ``float`` (the platform a3, planar: surge, heave, pitch).
Nodes: O and R on the seabed, hm below still water and L0 apart; P1 and P2 on the platform, at
Lpxz and −(L − Lpxz) along it from the platform point p (the float's reference point). The world
origin is on still water above the base's midpoint, where p rests: the thesis's excitation is
given there.
Members: the generators 1S2 (O–P1) and 4S5 (P2–R), the ties A (O–P2) and B (R–P1).

Coordinates: the general form's q = (surge, heave, pitch) is the displacement of p from
(L0/2, hm) in the thesis's frame, pitch about +y, so the thesis's (xm, zm, θ) (3-36) is
(L0/2 + surge, hm + heave, −pitch): :func:`thesis_coordinates` and :func:`general_coordinates`
convert.
"""

from __future__ import annotations

import numpy as np

from .description import Body, Hull, Member, Morphology, Node, Water

__all__ = ["xframe_morphology", "thesis_coordinates", "general_coordinates", "THESIS_SIGN"]

#: From the general form's (surge, heave, pitch) to the thesis's (xm, zm, θ): θ = −pitch.
THESIS_SIGN = np.array([1.0, 1.0, -1.0])
_SIGN = THESIS_SIGN


def xframe_morphology(
    *,
    platform_length: float,
    base_length: float,
    point_offset: float,
    base_depth: float,
    hull: Hull,
    tie_stiffness=(200.0, 200.0),
    tie_free_length=(4.32, 4.32),
    tie_breaking_load=(np.inf, np.inf),
    generator_damping=(0.0, 0.0),
    generator_stiffness=(0.0, 0.0),
    generator_neutral_length=(None, None),
    generator_stroke=((-np.inf, np.inf), (-np.inf, np.inf)),
    end_stop_stiffness: float = 0.0,
    end_stop_damping: float = 0.0,
    water: Water = Water(),
    mass: float | None = None,
    inertia=None,
) -> Morphology:
    """The X-frame of Table 3-1 as a :class:`Morphology` (lengths m, stiffness N/m, damping N·s/m)."""
    L, L0, lp, hm = float(platform_length), float(base_length), float(point_offset), float(base_depth)
    m = water.rho * hull.volume if mass is None else float(mass)
    iy = m * (hull.length**2 + hull.height**2) / 12.0  # (3-37)
    inertia = (
        np.array([m * (hull.beam**2 + hull.height**2) / 12, iy, m * (hull.length**2 + hull.beam**2) / 12])
        if inertia is None
        else np.asarray(inertia, float)
    )
    bodies = {
        "seabed": Body("seabed", "ground", (), np.zeros(3)),
        "float": Body("float", "float", (0, 2, 4), np.zeros(3), m, inertia, hull.volume, hull=hull),
    }
    nodes = {
        "O": Node("O", "seabed", np.array([-0.5 * L0, 0.0, -hm])),
        "R": Node("R", "seabed", np.array([0.5 * L0, 0.0, -hm])),
        "P1": Node("P1", "float", np.array([lp, 0.0, 0.0])),
        "P2": Node("P2", "float", np.array([-(L - lp), 0.0, 0.0])),
    }

    def gen(name, ends, i):
        return Member(
            name,
            "generator",
            ends,
            stiffness=float(generator_stiffness[i]),
            damping=float(generator_damping[i]),
            rest_length=None if generator_neutral_length[i] is None else float(generator_neutral_length[i]),
            stroke=tuple(float(v) for v in generator_stroke[i]),
            end_stop_stiffness=float(end_stop_stiffness),
            end_stop_damping=float(end_stop_damping),
        )

    def tie(name, ends, i):
        return Member(
            name,
            "string",
            ends,
            stiffness=float(tie_stiffness[i]),
            rest_length=float(tie_free_length[i]),
            breaking_load=float(tie_breaking_load[i]),
        )

    members = (
        gen("1S2", ("O", "P1"), 0),
        gen("4S5", ("P2", "R"), 1),
        tie("A", ("O", "P2"), 0),
        tie("B", ("R", "P1"), 1),
    )
    return Morphology(
        "xframe",
        bodies,
        nodes,
        members,
        water,
        "Snelson's X-frame of the thesis: a float on two crossed generators and two elastic ties",
        "thesis §3.1, Figure 3-2, Table 3-1; §4.4, Table 4-2",
    )


def thesis_coordinates(q, rest_pose) -> np.ndarray:
    """(xm, zm, θ) of the thesis (3-36) from the general form's (surge, heave, pitch)."""
    return np.asarray(rest_pose, float) + _SIGN * np.asarray(q, float)


def general_coordinates(q_thesis, rest_pose) -> np.ndarray:
    """The general form's (surge, heave, pitch) from the thesis's (xm, zm, θ)."""
    return _SIGN * (np.asarray(q_thesis, float) - np.asarray(rest_pose, float))
