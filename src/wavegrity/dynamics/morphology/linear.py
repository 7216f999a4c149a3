"""The linearised morphology in waves: small-motion modes, RAOs and absorbed power.

About an equilibrium q_e, for a regular wave of amplitude A and frequency ω (every quantity
Re(X e^{−iωt}), Capytaine's convention), the coordinates' complex amplitudes ξ solve

    [−ω² (M + A(ω)) − iω (B(ω) + B_v + B_m) + K] ξ = A X(ω)                        (L1)

with M the bodies' mass, A(ω), B(ω) their added mass and radiation damping, B_v their linear
viscous damping, B_m = Σ_m c_m ∂l_mᵀ/∂q ∂l_m/∂q the members' dampers (the generators' PTO and
any damped string or strut that is taut at q_e), K the tangent stiffness (S2) and X the wave
excitation. The generators absorb on average

    P = ½ ω² Σ_g c_g |∂l_g/∂q · ξ|²                                               (L2)

and the undamped modes solve K φ = ω_n² (M + A(ω_n)) φ, iterated to ω_n where A depends on ω.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ...errors import InputError, SolutionError
from ...hydro.body_loads import BodyMatrices, body_matrices
from ...mechanism.morphology.description import Morphology
from ...mechanism.morphology.kinematics import coordinate_names, member_geometry
from ...mechanism.morphology.statics import linearisation_at
from ...waves.dispersion import wavenumber

__all__ = [
    "WaterSystem",
    "water_system",
    "Modes",
    "natural_modes",
    "LinearResponse",
    "linear_response",
    "member_damping",
    "impedance",
]


@dataclass(frozen=True)
class WaterSystem:
    """The bodies' matrices assembled over the coordinates (block-diagonal per body), SI:
    ``mass``, ``added_mass``, ``radiation_damping``, ``viscous_damping``, ``stiffness`` (n, n),
    ``static_force`` (n,) and ``excitation`` (n,) complex per metre of wave amplitude, at
    ``omega`` [rad/s] (None: still water, no added mass or damping from a float's model)."""

    omega: float | None
    mass: np.ndarray
    added_mass: np.ndarray
    radiation_damping: np.ndarray
    viscous_damping: np.ndarray
    stiffness: np.ndarray
    static_force: np.ndarray
    excitation: np.ndarray
    missing: tuple


def water_system(morph: Morphology, omega: float | None, heading: float = 0.0, matrices: dict | None = None):
    """Assemble :class:`WaterSystem` at ``omega`` [rad/s] from :func:`wavegrity.hydro.body_loads.body_matrices`,
    or from ``matrices`` (body name → :class:`BodyMatrices`) for bodies whose loads are given.

    Each body's excitation is given with the incident wave's phase at its own reference point;
    here it is moved to the world origin, X e^{ik(x cos β + y sin β)} with (x, y) the body's
    position, so that the bodies are excited with their relative phases (the incident wave is
    Re(A e^{i(k(x cos β + y sin β) − ωt)}), Capytaine's convention)."""
    n = morph.n_coordinates
    out = {k: np.zeros((n, n)) for k in ("mass", "added_mass", "radiation_damping", "viscous_damping", "stiffness")}
    static = np.zeros(n)
    exc = np.zeros(n, complex)
    missing = []
    i = 0
    probe = 1.0 if omega is None else float(omega)
    if not probe > 0:
        raise InputError(f"omega must be > 0 rad/s, got {omega!r}")
    k = float(wavenumber(probe, morph.water.depth, morph.water.g))
    for b in morph.moving_bodies:
        bm: BodyMatrices = (matrices or {}).get(b.name) or body_matrices(b, morph.water, probe, heading)
        d = list(b.dofs)
        sl = slice(i, i + len(d))
        sub = np.ix_(d, d)
        out["mass"][sl, sl] = bm.mass[sub]
        out["stiffness"][sl, sl] = bm.stiffness[sub]
        out["viscous_damping"][sl, sl] = bm.viscous_damping[sub]
        out["added_mass"][sl, sl] = bm.added_mass[sub]
        out["radiation_damping"][sl, sl] = bm.radiation_damping[sub]
        static[sl] = bm.static_force[d]
        exc[sl] = bm.excitation[d] * np.exp(
            1j * k * (b.position[0] * np.cos(heading) + b.position[1] * np.sin(heading))
        )
        missing += [f"{b.name}: {m}" for m in bm.missing]
        i += len(d)
    if omega is None:
        out["radiation_damping"][:] = 0.0
        exc[:] = 0.0
    return WaterSystem(omega, static_force=static, excitation=exc, missing=tuple(missing), **out)


@dataclass(frozen=True)
class Modes:
    """Undamped small-motion modes about an equilibrium: ``omega`` [rad/s], ``period`` [s],
    ``shape`` (n, modes) normalised to unit largest component, ``dominant`` coordinate names."""

    omega: np.ndarray
    period: np.ndarray
    shape: np.ndarray
    dominant: tuple
    coordinates: tuple


def natural_modes(morph: Morphology, equilibrium, *, heading: float = 0.0, matrices=None, iterations: int = 30):
    """The undamped modes K φ = ω² (M + A(ω)) φ about ``equilibrium`` (an :class:`.statics.Equilibrium`).

    Each mode's frequency is iterated with the added mass at that frequency until it changes by
    less than 1e-10 relative (one pass for frequency-independent added mass).
    """
    from scipy.linalg import eigh  # scipy.linalg: imported where used (the CLI's start-up)

    k = 0.5 * (equilibrium.stiffness + equilibrium.stiffness.T)
    n = k.shape[0]
    guess = None
    omegas = np.zeros(n)
    shapes = np.zeros((n, n))
    for j in range(n):
        w = 1.0 if guess is None else guess
        for _ in range(iterations):
            ws = water_system(morph, w, heading, matrices)
            m = ws.mass + 0.5 * (ws.added_mass + ws.added_mass.T)
            ev, vec = eigh(k, m)
            if ev[j] <= 0:
                raise SolutionError(f"mode {j + 1} of morphology {morph.name!r} has no restoring stiffness")
            new = float(np.sqrt(ev[j]))
            done = abs(new - w) <= 1e-10 * new
            w = new
            if done:
                break
        omegas[j] = w
        v = vec[:, j]
        shapes[:, j] = v / v[np.argmax(np.abs(v))]
    order = np.argsort(omegas)
    names = coordinate_names(morph)
    shapes = shapes[:, order]
    return Modes(
        omegas[order],
        2 * np.pi / omegas[order],
        shapes,
        tuple(names[int(np.argmax(np.abs(shapes[:, j])))] for j in range(n)),
        tuple(names),
    )


@dataclass(frozen=True)
class LinearResponse:
    """Solutions of (L1) over ``omega`` [rad/s]: ``rao`` (ω, n) per metre of wave amplitude [m/m,
    rad/m], ``member_rao`` (ω, members) length amplitudes [m/m], ``absorbed_power`` (L2) and
    ``excitation_power`` [W] at ``amplitude`` [m]."""

    omega: np.ndarray
    rao: np.ndarray
    member_rao: np.ndarray
    absorbed_power: np.ndarray
    excitation_power: np.ndarray
    amplitude: float
    coordinates: tuple
    members: tuple
    missing: tuple


def member_damping(morph: Morphology, q, slack=(), *, generators: bool = True) -> np.ndarray:
    """B_m of (L1): Σ_m c_m ∂l_mᵀ/∂q ∂l_m/∂q over the generators (unless ``generators`` is False:
    then only the strings and struts, for a search over the generators' dampers) and the taut
    damped strings and struts (``slack``: the names of the slack ones)."""
    geo = member_geometry(morph, q)
    c = np.array(
        [0.0 if m.name in slack or (m.kind == "generator" and not generators) else m.damping for m in morph.members]
    )
    return geo.jacobian.T @ (c[:, None] * geo.jacobian)


def impedance(ws: WaterSystem, omega: float, stiffness, b_members) -> np.ndarray:
    """Z(ω) = −ω² (M + A(ω)) − iω (B(ω) + B_v + B_m) + K of (L1), with ``ws`` at ω [rad/s],
    ``stiffness`` K and ``b_members`` B_m over the coordinates (SI)."""
    return (
        -(omega**2) * (ws.mass + ws.added_mass)
        - 1j * omega * (ws.radiation_damping + ws.viscous_damping + b_members)
        + stiffness
    )


def linear_response(morph: Morphology, equilibrium, omega, amplitude: float, *, heading: float = 0.0, matrices=None):
    """RAOs and powers of the morphology linearised at ``equilibrium`` (L1, L2): an
    :class:`.statics.Equilibrium`, or a pose q (then linearised there, equilibrium or not)."""
    om = np.atleast_1d(np.asarray(omega, float))
    if om.ndim != 1 or not np.all(om > 0):
        raise InputError(f"omega must be positive frequencies [rad/s], got {omega!r}")
    if not (np.isfinite(amplitude) and amplitude > 0):
        raise InputError(f"amplitude must be > 0 m, got {amplitude!r}")
    if isinstance(equilibrium, (np.ndarray, list, tuple)):  # a pose: linearise there
        loads = water_system(morph, None, matrices=matrices)
        equilibrium = linearisation_at(morph, np.asarray(equilibrium, float), loads=loads)
    q = equilibrium.q
    geo = member_geometry(morph, q)
    k = equilibrium.stiffness
    bm = member_damping(morph, q, equilibrium.slack)
    gens = list(morph.of_kind("generator"))
    c_g = np.array([morph.members[i].damping for i in gens])
    j_g = geo.jacobian[gens]
    n = morph.n_coordinates
    rao = np.zeros((om.size, n), complex)
    p_abs = np.zeros(om.size)
    p_exc = np.zeros(om.size)
    missing = ()
    for i, w in enumerate(om):
        ws = water_system(morph, float(w), heading, matrices)
        missing = ws.missing
        z = impedance(ws, w, k, bm)
        try:
            xi = np.linalg.solve(z, ws.excitation)
        except np.linalg.LinAlgError:
            raise SolutionError(
                f"(L1) is singular at omega = {w:.6g} rad/s (an undamped, unexcited resonance)"
            ) from None
        rao[i] = xi
        motion = amplitude * xi
        p_abs[i] = 0.5 * w**2 * float(np.sum(c_g * np.abs(j_g @ motion) ** 2))  # (L2)
        p_exc[i] = 0.5 * float(np.real(np.vdot(amplitude * ws.excitation, -1j * w * motion)))
    return LinearResponse(
        om,
        rao,
        rao @ geo.jacobian.T,
        p_abs,
        p_exc,
        float(amplitude),
        tuple(coordinate_names(morph)),
        morph.member_names,
        missing,
    )
