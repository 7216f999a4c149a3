"""Statics of any morphology: equilibrium, prestress, tangent stiffness and stability.

Under external loads that are linear about the drawn pose, a constant force F⁰ and a stiffness C
(in water: buoyancy minus weight and the hydrostatics, :func:`wavegrity.dynamics.morphology.water_system`;
``loads=None``: none), the generalized force on the coordinates q is

    G(q) = F⁰ − C q − Σ_m f_m(l_m) ∂l_m/∂q                                     (S1)

(f_m the members' elastic tensions). An equilibrium is a root of (S1); it is stable when the tangent stiffness

    K = −∂G/∂q = C + Σ_m [ k_m ∂l_mᵀ/∂q ∂l_m/∂q + f_m ∂²l_m/∂q² ]                (S2)

(material plus geometric stiffness; k_m = df_m/dl, zero for a slack string) is positive definite.

Prestress (the force-density problem of tensegrity form-finding): at a chosen pose q*, find the
member tensions f with

    (∂l/∂q)ᵀ f = F⁰ − C q*                                                     (S3)

given target tensions for some members, by least squares over the others; the rest lengths
follow as l₀ = l − f/k. A string that would need compression is reported, and a pose that no
tensions can hold is refused.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from ...errors import InputError, SolutionError
from .description import Morphology
from .kinematics import coordinate_names, member_geometry
from .members import member_forces, rest_lengths

__all__ = [
    "ExternalLoads",
    "static_force",
    "tangent_stiffness",
    "Equilibrium",
    "equilibrium",
    "linearisation_at",
    "Prestress",
    "solve_prestress",
    "apply_prestress",
]


@dataclass(frozen=True)
class ExternalLoads:
    """Loads linear about the drawn pose: ``static_force`` F⁰ (n,) [N, N·m] and ``stiffness`` C
    (n, n) [N/m, N, N·m/rad] over the coordinates (any object with these two attributes will do)."""

    static_force: np.ndarray
    stiffness: np.ndarray


def _loads(morph: Morphology, loads) -> ExternalLoads:
    if loads is not None:
        return loads
    n = morph.n_coordinates
    return ExternalLoads(np.zeros(n), np.zeros((n, n)))


def static_force(morph: Morphology, q, *, loads=None, rest=None) -> np.ndarray:
    """G(q) of (S1) [N, N·m] per coordinate, under ``loads`` (:class:`ExternalLoads`; None: none)."""
    w = _loads(morph, loads)
    rest = rest_lengths(morph) if rest is None else rest
    q = np.asarray(q, float)
    geo = member_geometry(morph, q)
    f = member_forces(morph, geo, np.zeros_like(q), rest)
    return w.static_force - w.stiffness @ q - f.elastic @ geo.jacobian


def _axial_stiffness(morph: Morphology, lengths, rest) -> np.ndarray:
    k = np.zeros(len(morph.members))
    for i, m in enumerate(morph.members):
        e = lengths[i] - rest[i]
        if m.kind == "string":
            k[i] = m.stiffness if e > 0 else 0.0
        else:
            k[i] = m.stiffness
            if m.kind == "generator" and m.end_stop_stiffness > 0:
                lo, hi = m.stroke
                if lengths[i] < lo or lengths[i] > hi:
                    k[i] += m.end_stop_stiffness
    return k


def tangent_stiffness(morph: Morphology, q, *, loads=None, rest=None) -> np.ndarray:
    """K of (S2) [N/m, N, N·m/rad] at ``q``: the loads', material and geometric stiffness."""
    w = _loads(morph, loads)
    rest = rest_lengths(morph) if rest is None else rest
    geo = member_geometry(morph, q, second=True)
    f = member_forces(morph, geo, np.zeros(morph.n_coordinates), rest)
    k = _axial_stiffness(morph, geo.length, rest)
    kt = w.stiffness + geo.jacobian.T @ (k[:, None] * geo.jacobian) + np.einsum("m,mij->ij", f.elastic, geo.hessian)
    return kt


@dataclass(frozen=True)
class Equilibrium:
    """A still-water equilibrium: pose ``q`` [m, rad], member ``tension`` [N] and ``length`` [m],
    ``slack`` and ``broken`` member names, the tangent ``stiffness`` K (S2), its eigenvalues
    ``stiffness_eigenvalues`` [SI] and eigenvectors, ``stable`` (K positive definite),
    ``residual`` max |G(q)| [N]."""

    q: np.ndarray
    coordinates: tuple
    tension: dict
    length: dict
    slack: tuple
    broken: tuple
    stiffness: np.ndarray
    stiffness_eigenvalues: np.ndarray
    stiffness_modes: np.ndarray
    stable: bool
    residual: float

    def as_dict(self) -> dict:
        """Plain numbers for JSON output (SI)."""
        return {
            "pose": dict(zip(self.coordinates, self.q.tolist())),
            "member_tension_N": self.tension,
            "member_length_m": self.length,
            "slack": list(self.slack),
            "broken": list(self.broken),
            "stable": self.stable,
            "stiffness_eigenvalues": self.stiffness_eigenvalues.tolist(),
            "residual_N": self.residual,
        }


def _describe(morph: Morphology, q, loads, rest, residual) -> Equilibrium:
    geo = member_geometry(morph, q)
    f = member_forces(morph, geo, np.zeros_like(q), rest)
    k = tangent_stiffness(morph, q, loads=loads, rest=rest)
    ks = 0.5 * (k + k.T)
    ev, vec = np.linalg.eigh(ks)
    scale = max(1.0, float(np.max(np.abs(ev))))
    names = morph.member_names
    return Equilibrium(
        q,
        tuple(coordinate_names(morph)),
        dict(zip(names, f.tension.tolist())),
        dict(zip(names, geo.length.tolist())),
        tuple(n for n, s in zip(names, f.slack) if s and morph.member(n).kind == "string"),
        tuple(n for n, b in zip(names, f.broken) if b),
        k,
        ev,
        vec,
        bool(ev[0] > 1e-9 * scale),
        residual,
    )


def linearisation_at(morph: Morphology, q, *, loads=None) -> Equilibrium:
    """The :class:`Equilibrium` record of any pose ``q`` (its ``residual`` says how far from
    equilibrium it is): tensions, tangent stiffness and stability there."""
    w = _loads(morph, loads)
    rest = rest_lengths(morph)
    residual = float(np.max(np.abs(static_force(morph, q, loads=w, rest=rest))))
    return _describe(morph, np.asarray(q, float), w, rest, residual)


def equilibrium(morph: Morphology, q0=None, *, loads=None, require_stable: bool = True):
    """The still-water equilibrium nearest ``q0`` (default: the drawn pose): a root of (S1) by
    scipy's ``root`` (hybrid Powell) with the analytic Jacobian −K.

    Raises :class:`SolutionError` (one line, naming the softest coordinate) when no equilibrium
    is found, or, with ``require_stable``, when the one found is not stable.
    """
    from scipy.optimize import root  # scipy.optimize: 0.2 s of import, only where used

    w = _loads(morph, loads)
    rest = rest_lengths(morph)
    q0 = np.zeros(morph.n_coordinates) if q0 is None else np.asarray(q0, float)
    scale = max(1.0, float(np.max(np.abs(w.static_force))), float(np.max(np.abs(np.diag(w.stiffness)), initial=0)))

    def fun(x):
        return static_force(morph, x, loads=w, rest=rest)

    def jac(x):
        return -tangent_stiffness(morph, x, loads=w, rest=rest)

    names = coordinate_names(morph)
    try:
        sol = root(fun, q0, jac=jac, method="hybr", options={"xtol": 1e-14})
    except SolutionError as exc:
        raise SolutionError(f"morphology {morph.name!r} has no static equilibrium near the drawn pose: {exc}") from None
    residual = float(np.max(np.abs(fun(sol.x))))
    if not (np.all(np.isfinite(sol.x)) and residual <= 1e-8 * scale):
        worst = names[int(np.argmax(np.abs(fun(sol.x))))] if np.all(np.isfinite(sol.x)) else "?"
        raise SolutionError(
            f"morphology {morph.name!r} has no static equilibrium near the drawn pose "
            f"(residual {residual:.3g} N on {worst}: nothing holds it there)"
        )
    eq = _describe(morph, sol.x, w, rest, residual)
    if require_stable and not eq.stable:
        mode = eq.stiffness_modes[:, 0]
        dominant = names[int(np.argmax(np.abs(mode)))]
        raise SolutionError(
            f"morphology {morph.name!r} has no stable equilibrium: the tangent stiffness has the eigenvalue "
            f"{eq.stiffness_eigenvalues[0]:.4g} along {dominant} (a mechanism or a buckling mode)"
        )
    return eq


@dataclass(frozen=True)
class Prestress:
    """A solution of (S3): member ``tension`` [N] at ``q``, the ``rest_length`` [m] that gives it
    for each solved member, ``self_stress`` the number of independent states of self-stress
    (tensions that need no load), and the largest equilibrium ``residual`` [N]."""

    q: np.ndarray
    tension: dict
    rest_length: dict
    self_stress: int
    residual: float


def solve_prestress(morph: Morphology, targets: dict | None = None, q=None, *, loads=None):
    """Tensions and rest lengths that hold the pose ``q`` (default: the drawn pose) (S3).

    ``targets`` (default: the morphology's ``prestress`` table) maps member names to a tension
    [N], held fixed, or to ``"solve"``: those tensions are solved by least squares (the
    minimum-norm solution when the problem has states of self-stress). Members not named keep
    their given rest lengths. Raises :class:`SolutionError` when the pose cannot be held or a
    string would need to push.
    """
    w = _loads(morph, loads)
    q = np.zeros(morph.n_coordinates) if q is None else np.asarray(q, float)
    targets = dict(morph.prestress if targets is None else targets)
    for key in targets:
        morph.member(key)
    geo = member_geometry(morph, q)
    load = w.static_force - w.stiffness @ q
    names = morph.member_names
    fixed = [i for i, n in enumerate(names) if n in targets and targets[n] != "solve"]
    free = [i for i, n in enumerate(names) if targets.get(n) == "solve"]
    rest = rest_lengths(morph)
    # members neither targeted nor solved keep their elastic tension at q
    base = member_forces(morph, geo, np.zeros_like(q), rest).elastic
    f = base.copy()
    for i in fixed:
        f[i] = float(targets[names[i]])
    other = [i for i in range(len(names)) if i not in fixed and i not in free]
    rhs = load - geo.jacobian[fixed].T @ f[fixed] - geo.jacobian[other].T @ f[other]
    a = geo.jacobian[free].T
    self_stress = 0
    if free:
        sol, _, rank, sv = np.linalg.lstsq(a, rhs, rcond=None)
        f[free] = sol
        self_stress = len(free) - int(rank)
    residual_vec = load - geo.jacobian.T @ f
    residual = float(np.max(np.abs(residual_vec))) if residual_vec.size else 0.0
    scale = max(1.0, float(np.max(np.abs(load))), float(np.max(np.abs(f))) if f.size else 1.0)
    if residual > 1e-9 * scale:
        worst = coordinate_names(morph)[int(np.argmax(np.abs(residual_vec)))]
        raise SolutionError(
            f"prestress: no member tensions hold morphology {morph.name!r} at this pose "
            f"(out of balance by {residual:.4g} on {worst})"
        )
    for i in range(len(names)):
        m = morph.members[i]
        if m.kind == "string" and f[i] < -1e-9 * scale:
            raise SolutionError(
                f"prestress: string {m.name} would have to push ({f[i]:.4g} N) to hold morphology {morph.name!r}: "
                "it would go slack"
            )
    rest_out = {}
    for i in list(free) + fixed:
        m = morph.members[i]
        if m.stiffness <= 0:
            raise InputError(f"prestress.{m.name}: a member without stiffness cannot be prestressed")
        r = geo.length[i] - f[i] / m.stiffness
        if not r > 0:
            raise SolutionError(
                f"prestress: member {m.name} needs a rest length of {r:.4g} m for {f[i]:.4g} N at stiffness "
                f"{m.stiffness:g} N/m; stiffen it"
            )
        rest_out[m.name] = float(r)
    return Prestress(q, dict(zip(names, f.tolist())), rest_out, self_stress, residual)


def apply_prestress(morph: Morphology, targets: dict | None = None, q=None, *, loads=None) -> Morphology:
    """The morphology with the rest lengths of :func:`solve_prestress` written into its members
    (strings and struts: ``rest_length``; generators: the spring's neutral length)."""
    p = solve_prestress(morph, targets, q, loads=loads)
    changes = {
        name: replace(morph.member(name), rest_length=length, pretension=None) for name, length in p.rest_length.items()
    }
    return replace(morph.with_members(**changes), prestress={})
