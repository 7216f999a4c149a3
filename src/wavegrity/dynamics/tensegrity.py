"""Equations of motion of the tensegrity harvester (thesis §3.4, eqs. 3-34 to 3-55).

Generalized coordinates q = (xm, zm, θ) (3-36): point p of the platform and
its pitch θ, with φ = θ + π the mechanism's platform angle (§3.2.1). Frame
(docs/conventions.md): origin at the left base joint, x along the base to
(L0, 0), z up; the base lies hm below still water, so at rest p = (L0/2, hm)
and θ = 0.

    M q̈ + F(q̇) + G(q) = Q(t) + Q_pto(q, q̇)                       (3-55)

- M = diag(m + a_wx, m + a_wz, I_y + A_w)                              (3-40)
- F = (b_vx ẋ, (b_rz + b_vz) ż, b_rθ θ̇)                                 (3-52)
  (optionally plus the quadratic drag (b̂_vx ẋ|ẋ|, b̂_vz ż|ż|, 0) of 2-52 with N = 1)
- G = ∂E_P/∂q, E_P = ½ρgA_wp (zm − hm)² + ½Cθ² + ½k_A⟨L_A − L_A0⟩² + ½k_B⟨L_B − L_B0⟩²
  (3-42 to 3-47, with the heave term on zm − hm and ⟨x⟩ = max(x, 0): a tie
  pulls only in tension, so a slack tie stores and transmits nothing)
- Q = (0, F_zo cos ωt, M_θo sin ωt)·r(t), r an optional start-up ramp  (3-54)
- Q_pto = −Σ_g [c_g (j_g·q̇) + k_g (s_g − s_g0)] j_g, j_g = ∂s_g/∂q the
  generator rows of the Jacobian: linear dampers (and optional springs,
  relaxed at the rest-pose lengths s_g0) on the prismatic joints 1S2 and
  4S5, by virtual work; zero in the thesis, which has no PTO in its equations.

The per-configuration functions below are compiled with numba and written
on plain floats, so the same code runs in the batched integrator and, via
``.py_func``, as the plain-Python right-hand side of the benchmark's
reference. Every length in m, angle in rad, force in N, moment in N·m.
"""

from __future__ import annotations

import math

import numba
import numpy as np

__all__ = [
    "rhs_forced",
    "PARAMS",
    "N_PARAMS",
    "N_STATE",
    "generalized_forces",
    "rhs",
    "stored_energy",
    "potential_energy",
    "gravity_vector",
]

#: Layout of one configuration's parameter vector.
PARAMS = (
    "m_surge", "m_heave", "m_pitch",          # M, diagonal (3-40)        [kg, kg, kg·m²]
    "b_surge", "b_heave", "b_pitch",          # F, diagonal (3-52)        [N·s/m, N·s/m, N·m·s/rad]
    "k_heave", "base_depth", "k_pitch",       # ρgA_wp [N/m], hm [m], C [N·m/rad]
    "platform_length", "base_length", "point_offset",  # L, L0, Lpxz [m]
    "k_a", "k_b", "free_length_a", "free_length_b",    # ties [N/m, m]
    "force_heave", "moment_pitch", "omega",   # F_zo [N], M_θo [N·m], ω [rad/s]
    "pto_2", "pto_5",                         # generator damping [N·s/m]
    "ramp",                                   # ramp duration [s] (0: none)
    "drag_surge", "drag_heave",               # quadratic viscous damping [N·s²/m²] (0: linearised model)
    "pto_stiffness_2", "pto_stiffness_5",     # generator springs [N/m]
    "neutral_2", "neutral_5",                 # generator lengths where the springs are relaxed [m]
)
N_PARAMS = len(PARAMS)
_I = {name: i for i, name in enumerate(PARAMS)}
# State: q (3), q̇ (3), then three running integrals [J]: work of the wave forces,
# energy dissipated by the hydrodynamic damping F, energy absorbed by the PTO.
N_STATE = 9

(M1, M2, M3, B1, B2, B3, KZ, HM, KT, PL, BL, LP, KA, KB, LA0, LB0, FZ, MT, OM, C2, C5, RAMP, DX, DZ, K2, K5, S20, S50) = range(N_PARAMS)


@numba.njit(cache=True)
def ramp_factor(t: float, ramp: float) -> float:
    """r(t) = ½(1 − cos(π t / T_r)) for t < T_r, else 1 (no ramp when T_r = 0)."""
    if ramp <= 0.0 or t >= ramp:
        return 1.0
    return 0.5 * (1.0 - math.cos(math.pi * t / ramp))


@numba.njit(cache=True)
def generalized_forces(q0, q1, q2, v0, v1, v2, p, out, full=True):
    """Tie and PTO generalized forces, and the energies and lengths they depend on.

    Writes into ``out`` (length 16): [0:3] the conservative generalized force
    of the ties (= −∂E_Pk/∂q, 3-48 to 3-50) and of any generator springs,
    [3:6] the generator dampers' Q_pto, [6] their elastic energy [J],
    [7] PTO power c2ṡ2² + c5ṡ5² [W], [8] L_A, [9] L_B, [10] 1S2, [11] 4S5 [m],
    [12] ṡ2, [13] ṡ5 [m/s], [14] tension A, [15] tension B [N].
    With ``full=False`` and no PTO the generator quantities [10:14] are
    skipped (the integrator's fast path).
    """
    c = math.cos(q2)
    s = math.sin(q2)
    L = p[PL]
    lp = p[LP]
    # Platform joints: P1 = p + Lpxz (cos θ, sin θ) (φ = θ + π), P2 = p − (L − Lpxz)(cos θ, sin θ).
    p1x = q0 + lp * c
    p1z = q1 + lp * s
    p2x = q0 - (L - lp) * c
    p2z = q1 - (L - lp) * s
    # d(P1)/dθ and d(P2)/dθ
    d1x = -lp * s
    d1z = lp * c
    d2x = (L - lp) * s
    d2z = -(L - lp) * c
    # Tie A: O -> P2 (3-10); tie B: R -> P1 (3-11).
    la = math.sqrt(p2x * p2x + p2z * p2z)
    bx = p1x - p[BL]
    lb = math.sqrt(bx * bx + p1z * p1z)
    ta = p[KA] * (la - p[LA0])
    if ta < 0.0:
        ta = 0.0
    tb = p[KB] * (lb - p[LB0])
    if tb < 0.0:
        tb = 0.0
    eax = p2x / la
    eaz = p2z / la
    ebx = bx / lb
    ebz = p1z / lb
    # −∂E_Pk/∂q = −T_A ∂L_A/∂q − T_B ∂L_B/∂q  (3-48 to 3-50)
    out[0] = -ta * eax - tb * ebx
    out[1] = -ta * eaz - tb * ebz
    out[2] = -ta * (eax * d2x + eaz * d2z) - tb * (ebx * d1x + ebz * d1z)
    ea = la - p[LA0]
    eb = lb - p[LB0]
    out[6] = 0.5 * (p[KA] * (ea * ea if ea > 0.0 else 0.0) + p[KB] * (eb * eb if eb > 0.0 else 0.0))  # (3-45)
    out[8] = la
    out[9] = lb
    out[14] = ta
    out[15] = tb
    if p[C2] == 0.0 and p[C5] == 0.0 and p[K2] == 0.0 and p[K5] == 0.0 and not full:
        out[3] = 0.0
        out[4] = 0.0
        out[5] = 0.0
        out[7] = 0.0
        return
    # Generators: 1S2 = |P1| along u2, 4S5 = |R − P2| along u5; rows j = ∂s/∂q.
    s2 = math.sqrt(p1x * p1x + p1z * p1z)
    u2x = p1x / s2
    u2z = p1z / s2
    j20 = u2x
    j21 = u2z
    j22 = u2x * d1x + u2z * d1z
    rx = p[BL] - p2x
    rz = -p2z
    s5 = math.sqrt(rx * rx + rz * rz)
    u5x = rx / s5
    u5z = rz / s5
    j50 = -u5x
    j51 = -u5z
    j52 = -(u5x * d2x + u5z * d2z)
    s2dot = j20 * v0 + j21 * v1 + j22 * v2
    s5dot = j50 * v0 + j51 * v1 + j52 * v2
    f2 = -p[C2] * s2dot  # generator damper force along its joint (virtual work: Q = j f)
    f5 = -p[C5] * s5dot
    out[3] = j20 * f2 + j50 * f5
    out[4] = j21 * f2 + j51 * f5
    out[5] = j22 * f2 + j52 * f5
    out[7] = p[C2] * s2dot * s2dot + p[C5] * s5dot * s5dot
    # Generator springs (conservative): force −k (s − s0) along the joint, energy ½k(s − s0)².
    e2 = s2 - p[S20]
    e5 = s5 - p[S50]
    g2 = -p[K2] * e2
    g5 = -p[K5] * e5
    out[0] += j20 * g2 + j50 * g5
    out[1] += j21 * g2 + j51 * g5
    out[2] += j22 * g2 + j52 * g5
    out[6] += 0.5 * (p[K2] * e2 * e2 + p[K5] * e5 * e5)
    out[10] = s2
    out[11] = s5
    out[12] = s2dot
    out[13] = s5dot


@numba.njit(cache=True)
def rhs_forced(y, p, fz, mt, dydt, work):
    """dy/dt of (3-55) for given wave force F_z [N] and moment M_θ [N·m], with the energy integrals.

    ``y`` = (xm, zm, θ, ẋm, żm, θ̇, W_wave, D_hydro, D_pto); ``work`` is a
    scratch array of length 16 (see :func:`generalized_forces`).
    """
    q0 = y[0]
    q1 = y[1]
    q2 = y[2]
    v0 = y[3]
    v1 = y[4]
    v2 = y[5]
    generalized_forces(q0, q1, q2, v0, v1, v2, p, work, False)
    dx = p[DX] * v0 * abs(v0)  # quadratic drag (2-52 with N = 1), zero in the linearised model
    dz = p[DZ] * v1 * abs(v1)
    dydt[0] = v0
    dydt[1] = v1
    dydt[2] = v2
    dydt[3] = (work[0] + work[3] - p[B1] * v0 - dx) / p[M1]
    dydt[4] = (fz + work[1] + work[4] - p[B2] * v1 - dz - p[KZ] * (q1 - p[HM])) / p[M2]
    dydt[5] = (mt + work[2] + work[5] - p[B3] * v2 - p[KT] * q2) / p[M3]
    dydt[6] = fz * v1 + mt * v2  # power of the wave forces (4-1)
    dydt[7] = p[B1] * v0 * v0 + p[B2] * v1 * v1 + p[B3] * v2 * v2 + dx * v0 + dz * v1  # dissipated by F (3-52)
    dydt[8] = work[7]  # absorbed by the PTO


@numba.njit(cache=True)
def rhs(t, y, p, dydt, work):
    """dy/dt of (3-55) in the regular wave Q = (0, F_zo cos ωt, M_θo sin ωt)·r(t) (3-54)."""
    r = ramp_factor(t, p[RAMP])
    rhs_forced(y, p, p[FZ] * math.cos(p[OM] * t) * r, p[MT] * math.sin(p[OM] * t) * r, dydt, work)


@numba.njit(cache=True)
def stored_energy(y, p, work) -> float:
    """Kinetic (3-37) plus potential energy (3-47, heave term on zm − hm) [J]."""
    generalized_forces(y[0], y[1], y[2], 0.0, 0.0, 0.0, p, work)
    dz = y[1] - p[HM]
    ek = 0.5 * (p[M1] * y[3] * y[3] + p[M2] * y[4] * y[4] + p[M3] * y[5] * y[5])
    return ek + 0.5 * p[KZ] * dz * dz + 0.5 * p[KT] * y[2] * y[2] + work[6]


def potential_energy(q, p) -> float:
    """E_P(q) [J] (3-47 with the hm offset and tension-only ties); ``q`` = (xm, zm, θ)."""
    y = np.zeros(N_STATE)
    y[:3] = q
    return stored_energy(y, np.asarray(p, float), np.zeros(16))


def gravity_vector(q, p) -> np.ndarray:
    """G(q) = ∂E_P/∂q in closed form (3-48 to 3-51): (N, N, N·m)."""
    p = np.asarray(p, float)
    work = np.zeros(16)
    generalized_forces(q[0], q[1], q[2], 0.0, 0.0, 0.0, p, work)
    return np.array([-work[0], p[KZ] * (q[1] - p[HM]) - work[1], p[KT] * q[2] - work[2]])
