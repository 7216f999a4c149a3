"""Time-domain equation of motion of the heaving float (thesis eq. 2-53).

    (m + a_wz) z̈ + (b_rz + b_vz + b_pz) ż + b̂_vz ż|ż| + (ρ g A_wp + N k_s) z = F_zo cos(ωt)·r(t)

with the quadratic drag b̂_vz of (2-52, N = 1) zero in the thesis's linearised model.

z [m] is the heave displacement from rest. Compiled with numba on plain
floats (see :mod:`.tensegrity` for why).
"""

from __future__ import annotations

import math

import numba

from .tensegrity import ramp_factor

__all__ = ["PARAMS", "N_PARAMS", "N_STATE", "rhs", "rhs_forced", "stored_energy"]

#: Layout of one configuration's parameter vector.
PARAMS = (
    "inertia",     # m + a_wz [kg]
    "damping",     # b_rz + b_vz [N·s/m] (hydrodynamic)
    "pto",         # b_pz [N·s/m]
    "stiffness",   # ρ g A_wp + N k_s [N/m]
    "force",       # F_zo [N]
    "omega",       # ω [rad/s]
    "ramp",        # ramp duration [s]
    "drag",        # quadratic viscous damping b̂_vz [N·s²/m²] (2-52 with N = 1; 0: linearised model)
)
N_PARAMS = len(PARAMS)
# State: z, ż, work of the wave force, hydrodynamic dissipation, PTO absorption [J].
N_STATE = 5
(IN, DA, PT, ST, FO, OM, RA, DR) = range(N_PARAMS)


@numba.njit(cache=True)
def rhs_forced(y, p, f, unused, dydt, work):
    """dy/dt of (2-53) for a given wave force ``f`` [N], with the energy integrals."""
    v = y[1]
    drag = p[DR] * v * abs(v)  # (2-52), N = 1
    dydt[0] = v
    dydt[1] = (f - (p[DA] + p[PT]) * v - drag - p[ST] * y[0]) / p[IN]  # (2-53)
    dydt[2] = f * v  # (4-1)
    dydt[3] = p[DA] * v * v + drag * v
    dydt[4] = p[PT] * v * v


@numba.njit(cache=True)
def rhs(t, y, p, dydt, work):
    """dy/dt of (2-53) in the regular wave F = F_zo cos(ωt)·r(t) (2-62); ``work`` unused."""
    rhs_forced(y, p, p[FO] * math.cos(p[OM] * t) * ramp_factor(t, p[RA]), 0.0, dydt, work)


@numba.njit(cache=True)
def stored_energy(y, p, work) -> float:
    """½(m + a_wz) ż² + ½ K z² [J]."""
    return 0.5 * p[IN] * y[1] * y[1] + 0.5 * p[ST] * y[0] * y[0]
