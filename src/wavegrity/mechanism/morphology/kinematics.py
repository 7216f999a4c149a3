"""Kinematics of any morphology: node positions, member lengths and their Jacobian (docs/morphologies.md).

Generalized coordinates q: the active dofs of every moving body, in the order of
:attr:`.Morphology.coordinates`, each the displacement from the drawn pose: translation
(x, y, z) [m] of the body's reference point and the angles (roll, pitch, yaw) [rad] of
R = R_z(yaw) R_y(pitch) R_x(roll). A node ``at`` a (body frame) is at

    r = r_0 + t + R a                                                         (K1)

and a member between nodes i and j has length l = |r_j − r_i| and unit vector u = (r_j − r_i)/l,

    ∂l/∂q = uᵀ (∂r_j/∂q − ∂r_i/∂q)                                             (K2)
    ∂²l/∂q² = (1/l) Dᵀ (I − u uᵀ) D + Σ_k u_k ∂²(r_j − r_i)_k/∂q²,  D = ∂(r_j − r_i)/∂q   (K3)

(K2) is the Jacobian of member lengths: its rows for the generators are the X-frame's
screw-theory Jacobian of thesis §3.3 in the general form (a test checks the two agree).
Forward kinematics (member lengths → pose) is solved numerically by scipy's least squares and
checked against the X-frame's closed forms (3-1 to 3-9).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ...errors import InputError, SolutionError
from .description import DOF_NAMES, Morphology

__all__ = [
    "rotation",
    "body_poses",
    "node_positions",
    "member_lengths",
    "length_jacobian",
    "length_hessians",
    "MemberGeometry",
    "member_geometry",
    "inverse_kinematics",
    "forward_kinematics",
    "Workspace",
    "workspace",
]


def _rx(a):
    c, s = np.cos(a), np.sin(a)
    return np.array([[1, 0, 0], [0, c, -s], [0, s, c]]), np.array([[0, 0, 0], [0, -s, -c], [0, c, -s]])


def _ry(b):
    c, s = np.cos(b), np.sin(b)
    return np.array([[c, 0, s], [0, 1, 0], [-s, 0, c]]), np.array([[-s, 0, c], [0, 0, 0], [-c, 0, -s]])


def _rz(g):
    c, s = np.cos(g), np.sin(g)
    return np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]]), np.array([[-s, -c, 0], [c, -s, 0], [0, 0, 0]])


def rotation(angles) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """R = R_z(γ) R_y(β) R_x(α) for angles (α, β, γ) = (roll, pitch, yaw) [rad], its first
    derivatives dR[k] = ∂R/∂angle_k (3, 3, 3) and second derivatives d2R[j, k] (3, 3, 3, 3)."""
    a, b, g = (float(x) for x in angles)
    (x, dx), (y, dy), (z, dz) = _rx(a), _ry(b), _rz(g)
    # second derivative of each elementary rotation: d²R/dθ² = −(R − axis part) = −R + e eᵀ
    ddx = -x + np.diag([1.0, 0, 0])
    ddy = -y + np.diag([0, 1.0, 0])
    ddz = -z + np.diag([0, 0, 1.0])
    r = z @ y @ x
    d = np.stack([z @ y @ dx, z @ dy @ x, dz @ y @ x])
    f = [(x, dx, ddx), (y, dy, ddy), (z, dz, ddz)]  # per angle: value, first, second
    d2 = np.empty((3, 3, 3, 3))
    for j in range(3):
        for k in range(3):
            parts = []
            for axis in (2, 1, 0):  # R = Rz Ry Rx
                order = (j == axis) + (k == axis)
                parts.append(f[axis][order])
            d2[j, k] = parts[0] @ parts[1] @ parts[2]
    return r, d, d2


def rotation_first(angles) -> tuple[np.ndarray, np.ndarray]:
    """R and ∂R/∂angle_k (3, 3, 3) of :func:`rotation`, without the second derivatives (the time
    domain's fast path; a test keeps the two equal)."""
    a, b, g = (float(x) for x in angles)
    ca, sa, cb, sb, cg, sg = math.cos(a), math.sin(a), math.cos(b), math.sin(b), math.cos(g), math.sin(g)
    # R = Rz(g) Ry(b) Rx(a), written out
    r = np.array(
        [
            [cg * cb, cg * sb * sa - sg * ca, cg * sb * ca + sg * sa],
            [sg * cb, sg * sb * sa + cg * ca, sg * sb * ca - cg * sa],
            [-sb, cb * sa, cb * ca],
        ]
    )
    da = np.array(
        [
            [0.0, cg * sb * ca + sg * sa, -cg * sb * sa + sg * ca],
            [0.0, sg * sb * ca - cg * sa, -sg * sb * sa - cg * ca],
            [0.0, cb * ca, -cb * sa],
        ]
    )
    db = np.array(
        [[-cg * sb, cg * cb * sa, cg * cb * ca], [-sg * sb, sg * cb * sa, sg * cb * ca], [-cb, -sb * sa, -sb * ca]]
    )
    dg = np.array(
        [
            [-sg * cb, -sg * sb * sa - cg * ca, -sg * sb * ca + cg * sa],
            [cg * cb, cg * sb * sa - sg * ca, cg * sb * ca + sg * sa],
            [0.0, 0.0, 0.0],
        ]
    )
    return r, np.stack([da, db, dg])


def body_poses(morph: Morphology, q) -> dict:
    """Each body's 6-vector pose (x, y, z, roll, pitch, yaw) for the coordinates ``q`` [m, rad]."""
    q = np.asarray(q, float)
    if q.shape != (morph.n_coordinates,):
        raise InputError(
            f"q must have {morph.n_coordinates} coordinates ({_coordinate_names(morph)}), got shape {q.shape}"
        )
    if not np.all(np.isfinite(q)):
        raise InputError(f"q must be finite, got {q.tolist()}")
    poses = {}
    i = 0
    for b in morph.bodies.values():
        pose = np.zeros(6)
        for d in b.dofs:
            pose[d] = q[i]
            i += 1
        poses[b.name] = pose
    return poses


def _coordinate_names(morph: Morphology) -> str:
    return ", ".join(f"{b}.{d}" for b, d in morph.coordinates)


def _offsets(morph: Morphology) -> dict:
    """body name → index of its first coordinate in q."""
    out, i = {}, 0
    for b in morph.bodies.values():
        out[b.name] = i
        i += len(b.dofs)
    return out


def node_positions(morph: Morphology, q) -> dict:
    """World position (3,) [m] of every node at coordinates ``q`` (K1)."""
    poses = body_poses(morph, q)
    rot = {n: rotation(p[3:])[0] for n, p in poses.items()}
    out = {}
    for node in morph.nodes.values():
        b = morph.bodies[node.body]
        p = poses[b.name]
        out[node.name] = b.position + p[:3] + rot[b.name] @ node.at
    return out


def _node_derivatives(morph: Morphology, q, second: bool):
    """Per node: position (3,), ∂r/∂q (3, n), and (with ``second``) ∂²r/∂q² (3, n, n)."""
    n = morph.n_coordinates
    poses = body_poses(morph, q)
    start = _offsets(morph)
    rots = {name: rotation(p[3:]) for name, p in poses.items()}
    out = {}
    for node in morph.nodes.values():
        b = morph.bodies[node.body]
        r, dr, d2r = rots[b.name]
        pos = b.position + poses[b.name][:3] + r @ node.at
        jac = np.zeros((3, n))
        hess = np.zeros((3, n, n)) if second else None
        col = {d: start[b.name] + k for k, d in enumerate(b.dofs)}
        for d, c in col.items():
            if d < 3:
                jac[d, c] = 1.0
            else:
                jac[:, c] = dr[d - 3] @ node.at
        if second:
            for d1, c1 in col.items():
                for d2, c2 in col.items():
                    if d1 >= 3 and d2 >= 3:
                        hess[:, c1, c2] = d2r[d1 - 3, d2 - 3] @ node.at
        out[node.name] = (pos, jac, hess)
    return out


@dataclass(frozen=True)
class MemberGeometry:
    """Member lengths ``length`` (m,) [m], unit vectors ``direction`` (m, 3) from the first node to
    the second, the Jacobian ``jacobian`` (m, n) = ∂l/∂q (K2) and, when asked, the Hessians
    ``hessian`` (m, n, n) (K3); node ``positions`` by name [m]."""

    length: np.ndarray
    direction: np.ndarray
    jacobian: np.ndarray
    hessian: np.ndarray | None
    positions: dict


class _Structure:
    """The morphology's topology as index arrays, for the vectorised (K1), (K2) of the time domain."""

    def __init__(self, morph: Morphology):
        names = list(morph.nodes)
        self.node_index = {n: i for i, n in enumerate(names)}
        self.n = morph.n_coordinates
        start = _offsets(morph)
        self.at = np.array([morph.nodes[n].at for n in names])
        self.base = np.array([morph.bodies[morph.nodes[n].body].position for n in names])
        self.bodies = []  # (node indices, coordinate columns per dof (−1: locked))
        for b in morph.bodies.values():
            idx = np.array([i for i, n in enumerate(names) if morph.nodes[n].body == b.name], int)
            cols = np.full(6, -1)
            for k, d in enumerate(b.dofs):
                cols[d] = start[b.name] + k
            self.bodies.append((idx, cols, bool(b.dofs)))
        self.a = np.array([self.node_index[m.nodes[0]] for m in morph.members], int)
        self.b = np.array([self.node_index[m.nodes[1]] for m in morph.members], int)

    def geometry(self, q):
        q = np.asarray(q, float)
        pos = self.base.copy()
        jac = np.zeros((pos.shape[0], 3, self.n))
        for idx, cols, moves in self.bodies:
            if not moves or idx.size == 0:
                continue
            pose = np.where(cols >= 0, q[np.maximum(cols, 0)], 0.0)
            r, dr = rotation_first(pose[3:])
            a = self.at[idx]
            pos[idx] += pose[:3] + a @ r.T
            for d in range(3):
                if cols[d] >= 0:
                    jac[idx, d, cols[d]] = 1.0
            for k in range(3):
                if cols[3 + k] >= 0:
                    jac[idx, :, cols[3 + k]] = a @ dr[k].T
        for idx, _, moves in self.bodies:
            if not moves:
                pos[idx] += self.at[idx]
        d = pos[self.b] - pos[self.a]
        length = np.sqrt(np.einsum("ij,ij->i", d, d))
        if np.any(~(length > 0)):
            raise SolutionError("a member has zero length (its nodes coincide)")
        u = d / length[:, None]
        j = np.einsum("mi,min->mn", u, jac[self.b] - jac[self.a])
        return length, u, j, pos


def structure(morph: Morphology) -> _Structure:
    """The index arrays of ``morph`` (built once per morphology)."""
    return morph.derived("structure", _Structure)


def member_geometry(morph: Morphology, q, second: bool = False) -> MemberGeometry:
    """Lengths, directions, the length Jacobian (K2) and optionally the Hessians (K3) at ``q``."""
    if not second:
        q = np.asarray(q, float)
        if q.shape != (morph.n_coordinates,) or not np.all(np.isfinite(q)):
            body_poses(morph, q)  # raises the one-line error
        length, u, j, pos = structure(morph).geometry(q)
        idx = structure(morph).node_index
        return MemberGeometry(length, u, j, None, {n: pos[i] for n, i in idx.items()})
    nodes = _node_derivatives(morph, q, second)
    n = morph.n_coordinates
    m = len(morph.members)
    length = np.empty(m)
    direction = np.empty((m, 3))
    jac = np.empty((m, n))
    hess = np.empty((m, n, n)) if second else None
    for k, mem in enumerate(morph.members):
        (pa, ja, ha), (pb, jb, hb) = nodes[mem.nodes[0]], nodes[mem.nodes[1]]
        d = pb - pa
        ln = float(np.linalg.norm(d))
        if not ln > 0:
            raise SolutionError(
                f"members.{mem.name}: zero length (nodes {mem.nodes[0]!r} and {mem.nodes[1]!r} coincide)"
            )
        u = d / ln
        dd = jb - ja
        length[k] = ln
        direction[k] = u
        jac[k] = u @ dd  # (K2)
        if second:
            proj = np.eye(3) - np.outer(u, u)
            hess[k] = dd.T @ proj @ dd / ln + np.einsum("k,kij->ij", u, hb - ha)  # (K3)
    return MemberGeometry(length, direction, jac, hess, {k: v[0] for k, v in nodes.items()})


def member_lengths(morph: Morphology, q) -> np.ndarray:
    """Length of every member [m] at ``q`` (inverse kinematics: pose → lengths)."""
    pos = node_positions(morph, q)
    return np.array([np.linalg.norm(pos[m.nodes[1]] - pos[m.nodes[0]]) for m in morph.members])


def length_jacobian(morph: Morphology, q) -> np.ndarray:
    """∂l/∂q (members × coordinates) at ``q`` (K2)."""
    return member_geometry(morph, q).jacobian


def length_hessians(morph: Morphology, q) -> np.ndarray:
    """∂²l/∂q² (members × coordinates × coordinates) at ``q`` (K3)."""
    return member_geometry(morph, q, second=True).hessian


def inverse_kinematics(morph: Morphology, q) -> dict:
    """Member name → length [m] at the pose ``q`` (the inverse problem is explicit: K1, then |r_j − r_i|)."""
    return dict(zip(morph.member_names, member_lengths(morph, q).tolist()))


def forward_kinematics(morph: Morphology, lengths: dict, q0=None, *, fixed: dict | None = None, tol: float = 1e-12):
    """The pose q whose members have the given ``lengths`` (member name → length [m]).

    ``fixed`` maps coordinate names ``"body.dof"`` to values held fixed (e.g. the X-frame's
    base angle); the named lengths and the free coordinates must match in number (a square
    problem). Solved by scipy's ``least_squares`` from ``q0`` (default: the drawn pose); the
    branch found is the one nearest ``q0``. Raises :class:`SolutionError` where the lengths
    cannot be met (residual above ``tol`` m).
    """
    from scipy.optimize import least_squares  # scipy.optimize: 0.2 s of import, only where used

    names = list(lengths)
    idx = [morph.member_names.index(morph.member(k).name) for k in names]
    target = np.array([float(lengths[k]) for k in names])
    coords = [f"{b}.{d}" for b, d in morph.coordinates]
    fixed = dict(fixed or {})
    for k in fixed:
        if k not in coords:
            raise InputError(f"fixed: unknown coordinate {k!r} (coordinates: {', '.join(coords)})")
    free = [i for i, c in enumerate(coords) if c not in fixed]
    if len(free) != len(names):
        raise InputError(
            f"forward kinematics needs as many lengths as free coordinates: {len(names)} lengths for "
            f"{len(free)} coordinates ({', '.join(coords[i] for i in free)})"
        )
    q = np.zeros(morph.n_coordinates) if q0 is None else np.array(q0, float)
    for k, v in fixed.items():
        q[coords.index(k)] = float(v)

    def full(x):
        out = q.copy()
        out[free] = x
        return out

    def residual(x):
        return member_lengths(morph, full(x))[idx] - target

    def jac(x):
        return length_jacobian(morph, full(x))[idx][:, free]

    sol = least_squares(residual, q[free], jac=jac, xtol=1e-15, ftol=1e-15, gtol=1e-15, method="lm")
    worst = float(np.max(np.abs(sol.fun)))
    if not worst <= tol * max(1.0, float(np.max(np.abs(target)))):
        raise SolutionError(f"forward kinematics: the lengths cannot be met (worst member off by {worst:.3g} m)")
    return full(sol.x)


@dataclass(frozen=True)
class Workspace:
    """Over a pose grid: the rank and 2-norm condition number of the generators' length Jacobian;
    ``singular`` where the rank is short or the condition above ``max_condition``."""

    grid: dict
    rank: np.ndarray
    condition: np.ndarray
    singular: np.ndarray
    max_condition: float


def workspace(morph: Morphology, grid: dict, members=None, max_condition: float = 1e8) -> Workspace:
    """Rank and condition of ∂l/∂q of ``members`` (default: the generators) over a grid.

    ``grid`` maps coordinate names ``"body.dof"`` to 1-D arrays of values [m or rad]; the other
    coordinates stay at the drawn pose. Poses where the loop cannot be drawn (a member of zero
    length) count as singular.
    """
    coords = [f"{b}.{d}" for b, d in morph.coordinates]
    for k in grid:
        if k not in coords:
            raise InputError(f"grid: unknown coordinate {k!r} (coordinates: {', '.join(coords)})")
    names = list(members) if members is not None else [morph.members[i].name for i in morph.of_kind("generator")]
    if not names:
        raise InputError("workspace: the morphology has no generator; name the members to analyse")
    idx = [morph.member_names.index(morph.member(k).name) for k in names]
    axes = [np.asarray(v, float) for v in grid.values()]
    shape = tuple(a.size for a in axes)
    rank = np.zeros(shape, int)
    cond = np.full(shape, np.inf)
    for pos in np.ndindex(*shape):
        q = np.zeros(morph.n_coordinates)
        for (k, _), a, i in zip(grid.items(), axes, pos):
            q[coords.index(k)] = a[i]
        try:
            j = length_jacobian(morph, q)[idx]
        except SolutionError:
            continue
        s = np.linalg.svd(j, compute_uv=False)
        rank[pos] = int(np.sum(s > s[0] * 1e-12)) if s.size and s[0] > 0 else 0
        cond[pos] = s[0] / s[-1] if s.size and s[-1] > 0 else np.inf
    full = min(len(idx), morph.n_coordinates)
    return Workspace(dict(grid), rank, cond, (rank < full) | (cond > max_condition), max_condition)


def coordinate_names(morph: Morphology) -> list:
    """``"body.dof"`` names of the generalized coordinates, in order."""
    return [f"{b}.{d}" for b, d in morph.coordinates]


def coordinate_units(morph: Morphology) -> list:
    """Unit of each coordinate: m for translations, rad for rotations."""
    return ["m" if DOF_NAMES.index(d) < 3 else "rad" for _, d in morph.coordinates]
