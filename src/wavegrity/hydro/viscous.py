"""Viscous damping linearised at the float's own heave amplitude (thesis eqs. 2-60, 2-61, 2-67).

The quadratic drag b̂ ż|ż| (2-60) is replaced in the linear models by the damping of equal
dissipation over a cycle of harmonic motion of amplitude Z_o (Lorentz),

    b_v = (8/3π) ω Z_o b̂                                                           (2-61)

(:func:`~wavegrity.hydro.rectangular_float.linearised_viscous_damping`). Z_o depends on b_v:
the heaving float's amplitude (2-67) with b_v inside solves

    Z_o² [(K − ω² M)² + ω² (b_0 + c Z_o)²] = F_zo²,   c = (8/3π) ω b̂,                (1)

whose left side increases strictly with Z_o ≥ 0, so the root is unique when it exists;
:func:`heave_amplitude` brackets it and finds it with :func:`scipy.optimize.brentq` to a few
units of the last place. :func:`self_consistent_viscous_damping` gives the b_v of that root:
the one route by which every hydrodynamic model (the thesis's formulas, a BEM dataset) gets
its linearised viscous damping.

SI units: N, m, s, kg, rad/s.
"""

from __future__ import annotations

import math

import numpy as np

from ..errors import SolutionError
from .rectangular_float import linearised_viscous_damping

__all__ = ["heave_amplitude", "self_consistent_viscous_damping"]


def heave_amplitude(force: float, reactance: float, omega: float, damping: float, drag_rate: float = 0.0) -> float:
    """The heave amplitude Z_o [m] of (1).

    Parameters
    ----------
    force : float
        F_zo, the amplitude of the heave excitation [N].
    reactance : float
        K − ω² M [N/m] (stiffness minus ω² times the inertia with added mass).
    omega : float
        ω [rad/s].
    damping : float
        b_0, the linear damping without the viscous part [N·s/m].
    drag_rate : float
        c = (8/3π) ω b̂ [N·s/m²]: b_v = c Z_o (0: a constant damping only).

    Raises
    ------
    SolutionError
        When no finite amplitude exists (undamped and driven at resonance).
    """
    b0, c = damping, drag_rate

    def residual(z: float) -> float:
        return z * z * (reactance**2 + omega**2 * (b0 + c * z) ** 2) - force**2  # (2-67) squared

    if force == 0.0:
        return 0.0
    bounds = []
    if reactance**2 + (omega * b0) ** 2 > 0:
        bounds.append(abs(force) / math.sqrt(reactance**2 + (omega * b0) ** 2))
    if c > 0:
        bounds.append(math.sqrt(abs(force) / (omega * c)))
    if not bounds:
        raise SolutionError(
            f"heave amplitude has no finite solution: undamped float driven at resonance (omega = {omega:.6g} rad/s)"
        )
    upper = min(bounds)
    from scipy.optimize import brentq  # heavy optional dependency: scipy.optimize (~0.3 s), only for drag

    return (
        upper
        if residual(upper) <= 0
        else brentq(residual, 0.0, upper, xtol=1e-15, rtol=4 * np.finfo(float).eps, maxiter=500)
    )


def self_consistent_viscous_damping(
    drag_coefficient: float, force: float, inertia: float, stiffness: float, omega: float, damping: float
) -> float:
    """b_v (2-61) at the heave amplitude that b_v itself produces, (1) [N·s/m].

    ``drag_coefficient`` b̂ (2-60) [N·s²/m²]; ``force`` F_zo [N]; ``inertia`` m + a_z [kg];
    ``stiffness`` K [N/m] (hydrostatics, mooring and whatever springs the caller's model has in
    heave); ``omega`` ω [rad/s]; ``damping`` b_0 [N·s/m] (radiation and PTO).
    """
    rate = 8.0 / (3.0 * math.pi) * omega * drag_coefficient  # (2-61): b_v = c·Z_o
    z = heave_amplitude(force, stiffness - omega**2 * inertia, omega, damping, rate)
    return float(linearised_viscous_damping(drag_coefficient, omega, z))
