"""The equations of motion of every system, in one form (thesis 2-53, 3-55; Cummins 1962).

Generalized coordinates q = (x, z, θ) [m, m, rad] in the thesis's frame
(docs/conventions.md; θ positive lifts the +x end). For the tensegrity,
(x, z) is the platform point p with the base joint O at the origin; for the
heaving float and the free float, q is the displacement from rest.
Locked dofs (surge and pitch of the heaving float) have zero rows and
columns in the inverse mass matrix, so they stay at rest.

    (M + A) q̈ + B q̇ + b̂ q̇|q̇| + μ(t) + C (q − q_r) = F(t) + Q_mech(q, q̇)        (1)

- M + A: rigid-body plus added mass, A = A∞ with radiation memory
  (Cummins), else A(ω) at the wave frequency (the thesis's constant
  coefficients, 3-40, 2-56, 2-57);
- B: constant linear damping: linearised viscous (2-61), plus radiation
  damping B(ω) when there is no memory (2-58, 3-53);
- b̂: quadratic drag per dof (2-52 with N = 1);
- μ_i(t) = Σ_j ∫₀ᵗ K_ij(t − τ) q̇_j(τ) dτ, the radiation memory, carried as
  complex modal states z_k with ż_k = λ_k z_k + q̇_j, μ_i = Σ_k Re(r_k z_k)
  (:mod:`wavegrity.hydro.radiation`);
- C: hydrostatic stiffness (plus mooring lines for the heaving float), about
  the rest pose q_r;
- F(t) = r(t) Σ_k [a_ik cos ω_k t + b_ik sin ω_k t]: the excitation of the
  regular wave (one component) or of every component of an irregular sea,
  r(t) a start-up ramp;
- Q_mech: the heaving float's PTO damper and spring (and its heave end
  stops); the tensegrity's ties, generators and generator end stops through
  the Jacobian (:func:`.tensegrity.generalized_forces`); nothing for the
  free float.

Large motions (``[hydro] hydrostatics``/``froude_krylov`` = "nonlinear",
docs/large-motions.md; :mod:`wavegrity.hydro.nonlinear`). The pressure force
on the float is split as

    F_p(q, t) = F⁰(q) + F_W(q, t)

- F⁰(q): the still-water hydrostatics. Linear: −C (q − q_r), the weight
  cancelled against the buoyancy at rest. Body-exact (``hydrostatics``):
  the buoyancy and moment of the box clipped at the still-water plane
  (F⁰ = −∂E⁰/∂q) and the weight −m g at the centre of gravity, explicit.
- F_W(q, t): what the incident wave adds. Linear: the Froude–Krylov part of
  F(t), at the mean position. Body-exact (``froude_krylov``): the total
  incident pressure −ρgZ + p_dyn integrated over the instantaneous wetted
  surface under η, minus F⁰(q); F(t) then holds only the diffraction force.

    (M + A) q̈ + B q̇ + b̂ q̇|q̇| + μ(t) = F_D(t) + F_W(q, t) + F⁰(q) − m g ∇Z_G + Q_mech     (2)

F⁰ and the weight are conservative (E⁰ + m g Z_G in the stored energy);
F_D + F_W is the work of the wave. With both models body-exact, F⁰ cancels
from the motion (F_W + F⁰ = F_hs + F_FK): :func:`rhs` does not compute it,
its wave-work integral takes the power of F_D + F_W + F⁰ − F⁰(q_r), and the
kernel adds the exact difference of the two works to what it reports
(:func:`wave_work_offset`).

State y = (q, q̇, Re z_1, Im z_1, …, five energy integrals [J]): work of the
wave forces, energy dissipated by B and b̂, energy radiated (∫ q̇·μ dt),
energy absorbed by the PTO, energy lost in end stops (the damping of the
stops; their spring energy is stored). Their balance, W = D + R + P + S + ΔE,
is checked by the tests and reported by every run.

All functions are compiled by numba with ``cache=True`` and are module-level
(no closures), so the on-disk cache hits in every new process.
"""

from __future__ import annotations

import math

import numba
import numpy as np

from ..hydro import nonlinear
from . import tensegrity

__all__ = [
    "SYSTEMS",
    "PARAMS",
    "N_PARAMS",
    "N_ENERGY",
    "n_state",
    "rhs",
    "forcing",
    "stored_energy",
    "conservative_forces",
    "series",
    "SERIES",
]

#: System codes of the compiled kernel.
SYSTEMS = {"heave": 0, "float": 1, "tensegrity": 2}
HEAVE, FREE, TENSEGRITY = 0, 1, 2

#: The large-motion block: model switches (0/1), the box in body coordinates (ξ along the platform
#: from the reference point, ζ normal to it), its centre of gravity, the body mass for the weight
#: (only with nonlinear hydrostatics), ρ, g, the faces' sub-segments, the heave end stops.
# fmt: off
HYDRO_PARAMS = (
    "hydrostatics_nonlinear", "froude_krylov_nonlinear",   # 0: linear, 1: body-exact
    "box_length", "box_beam", "box_height", "box_draft",  # L, B, Z, d [m]
    "box_center_x",                                        # ξ of the box's centre [m] (tensegrity: Lpxz − L/2)
    "cog_x", "cog_z",                                      # (ξ_G, ζ_G) of the centre of gravity [m]
    "body_mass", "rho", "g",                               # m [kg], ρ [kg/m³], g [m/s²]
    "subdivisions_length", "subdivisions_height",         # sub-segments of the bottom/top and of the ends
    "stroke_min_heave", "stroke_max_heave",                # heaving float's end stops, z − z_r [m] (used when end_stop_stiffness > 0)
    "rest_buoyancy_x", "rest_buoyancy_z", "rest_buoyancy_theta",  # F⁰(q_r) [N, N, N·m] (wave_work_offset)
)
# fmt: on


def _MAT(name):
    return tuple(f"{name}_{i}{j}" for i in range(3) for j in range(3))


#: The parameter vector of one configuration (SI). Matrices row-major, [equation, coordinate].
PARAMS = (
    _MAT("inverse_mass")  # (M + A)⁻¹, zero rows/columns for locked dofs [1/kg, 1/(kg·m), 1/(kg·m²)]
    + _MAT("mass")  # M + A [kg, kg·m, kg·m²], for the kinetic energy
    + _MAT("damping")  # B [N·s/m, N·s, N·m·s]
    + _MAT("stiffness")  # C [N/m, N, N·m]
    + ("rest_x", "rest_z", "rest_theta")  # q_r [m, m, rad]
    + ("drag_x", "drag_z", "drag_theta")  # b̂ [N·s²/m², N·s²/m², N·m·s²]
    + ("ramp",)  # start-up ramp duration [s] (0: none)
    + ("pto_heave", "pto_stiffness_heave")  # heaving float PTO [N·s/m, N/m]
    + tensegrity.MECH_PARAMS  # X-frame, ties and generators
    + HYDRO_PARAMS  # large motions (docs/large-motions.md)
)
N_PARAMS = len(PARAMS)
IDX = {name: i for i, name in enumerate(PARAMS)}
MINV, MASS, DAMP, STIFF = 0, 9, 18, 27
QR = 36
DRAG = 39
RAMP = 42
HPTO, HPTOK = 43, 44
MECH = 45
assert PARAMS[MECH] == tensegrity.MECH_PARAMS[0]
HYD = MECH + len(tensegrity.MECH_PARAMS)
(HSNL, FKNL, BOXL, BOXB, BOXH, BOXD, BOXC, COGX, COGZ, BMASS, RHO, GRAV, NSUBL, NSUBH, HSLO, HSHI, FREST) = range(
    HYD, HYD + len(HYDRO_PARAMS) - 2
)
assert PARAMS[HYD] == HYDRO_PARAMS[0] and N_PARAMS == FREST + 3
#: Energy integrals at the end of the state: work, dissipated, radiated, absorbed, end stops.
N_ENERGY = 5
#: Length of the scratch array the right-hand side fills (see :func:`tensegrity.generalized_forces`);
#: [20:32] and [46:82] the large-motion quantities (W_* below), [44:46] cos θ, sin θ (tensegrity).
#: A longer array gives the irregular-sea geometry its scratch.
N_WORK = 82
W_STILL = 20  # still water: F⁰_x, F⁰_z, M⁰, E⁰ [J], V⁰ [m³]
W_GRAV = 25  # m g Z_G [J]
W_WAVE = 26  # the large-motion part of the wave forces (3): F_W = F_hs + F_FK − F⁰
W_CONS = 29  # the large-motion conservative forces (3): F⁰ + weight
W_BOX = 46  # wavegrity.hydro.nonlinear.box_forces's block (12, and 24 of scratch): F⁰ (3), F_hs under η (3), F_FK (3), V⁰, V, crossings; rhs fills it on the general path only (large_motion)
W_HS, W_FK = W_BOX + 3, W_BOX + 6
W_VOL = (
    W_BOX + 10
)  # the submerged volume of the model's buoyancy [m³]: under η (Froude–Krylov body-exact), else in still water
assert tensegrity.W_COS == 44 and W_BOX + 36 == N_WORK
#: Columns of a forcing component: ω, (a, b) for x, z, θ, (a, b) of the elevation η at the float,
#: the wavenumber k [rad/m] and e^{−2kh} (depth h).
N_HARM = 11
#: Leading entries of the forcing vector (F_x, F_z, M_θ, η); then 4 per component (Re E, Im E, k, e^{−2kh}).
N_FORCE = 4


def n_state(n_modes: int) -> int:
    """Length of the state vector with ``n_modes`` radiation modes."""
    return 6 + 2 * n_modes + N_ENERGY


@numba.njit(cache=True, error_model="numpy")
def ramp_factor(t: float, ramp: float) -> float:
    """r(t) = ½(1 − cos(π t / T_r)) for t < T_r, else 1 (no ramp when T_r = 0)."""
    if ramp <= 0.0 or t >= ramp:
        return 1.0
    return 0.5 * (1.0 - math.cos(math.pi * t / ramp))


@numba.njit(cache=True, error_model="numpy")
def forcing(t, p, harm, out, wave=False):
    """out[0:3] = F(t) [N, N, N·m], out[3] = η(t) at the float [m]; ``harm`` (n_comp, N_HARM).

    With ``wave`` (the large-motion models need the incident wave itself), out[4 + 4j : 8 + 4j] =
    (Re E_j, Im E_j, k_j, e^{−2 k_j h}) of each component, E_j = r(t) (a_j + i b_j) e^{−iω_j t} [m]
    the ramped complex elevation at the phase origin (:mod:`wavegrity.hydro.nonlinear`, (1));
    ``out`` then needs N_FORCE + 4 n_comp entries.
    """
    f0 = 0.0
    f1 = 0.0
    f2 = 0.0
    eta = 0.0
    r = ramp_factor(t, p[RAMP])
    for k in range(harm.shape[0]):
        w = harm[k, 0]
        c = math.cos(w * t)
        s = math.sin(w * t)
        f0 += harm[k, 1] * c + harm[k, 2] * s
        f1 += harm[k, 3] * c + harm[k, 4] * s
        f2 += harm[k, 5] * c + harm[k, 6] * s
        eta += harm[k, 7] * c + harm[k, 8] * s
        if wave:
            a = harm[k, 7]
            b = harm[k, 8]
            o = N_FORCE + 4 * k
            out[o] = r * (a * c + b * s)
            out[o + 1] = r * (b * c - a * s)
            out[o + 2] = harm[k, 9]
            out[o + 3] = harm[k, 10]
    out[0] = r * f0
    out[1] = r * f1
    out[2] = r * f2
    out[3] = eta


@numba.njit(cache=True, error_model="numpy")
def mechanism_forces(system, y, p, work, full=True):
    """Q_mech into work[0:3] (conservative) and work[3:6] (PTO dampers), PTO power work[7] [W],
    mechanism potential energy work[6] [J], end-stop force work[3:6] share and power work[16].
    ``full=False``: the tensegrity may skip the generator quantities when they transmit nothing."""
    if system == TENSEGRITY:
        tensegrity.generalized_forces(y[0], y[1], y[2], y[3], y[4], y[5], p, work, full)
    else:
        for i in range(N_WORK):
            work[i] = 0.0
        if system == HEAVE:
            dz = y[1] - p[QR + 1]
            work[1] = -p[HPTOK] * dz
            work[4] = -p[HPTO] * y[4]
            work[6] = 0.5 * p[HPTOK] * dz * dz
            work[7] = p[HPTO] * y[4] * y[4]
            work[10] = y[1]  # the PTO's stroke coordinate
            work[12] = y[4]
            if p[tensegrity.KSTOP] > 0.0:  # end stops on the heave stroke z − z_r
                e, loss = tensegrity._end_stop(dz, y[4], p[HSLO], p[HSHI], p[tensegrity.KSTOP], p[tensegrity.CSTOP])
                work[4] += e
                work[16] = loss
                work[17] = e
                work[6] += tensegrity._end_stop_energy(dz, p[HSLO], p[HSHI], p[tensegrity.KSTOP])


@numba.njit(cache=True, error_model="numpy", inline="always")
def _box_of(p):
    """The box of ``p`` as :mod:`wavegrity.hydro.nonlinear` takes it: ξ_a, ξ_b, ζ_b = −d,
    ζ_t = Z − d, the beam B [m], ρ [kg/m³] and g [m/s²]."""
    half = 0.5 * p[BOXL]
    return p[BOXC] - half, p[BOXC] + half, -p[BOXD], p[BOXH] - p[BOXD], p[BOXB], p[RHO], p[GRAV]


@numba.njit(cache=True, error_model="numpy", inline="always")
def _still_water(xw, zw, c, s, p, out, o):
    """:func:`~wavegrity.hydro.nonlinear.still_water` of the box of ``p`` at the pose (xw, zw) [m],
    c, s = cos θ, sin θ, into out[o : o + 5]."""
    xa, xb, zb, zt, beam, rho, g = _box_of(p)
    nonlinear.still_water(xw, zw, c, s, xa, xb, zb, zt, beam, rho, g, out, o)


@numba.njit(cache=True, error_model="numpy", inline="always")
def _regular_path(p, f):
    """Whether the box of ``p`` under the forcing ``f`` takes :mod:`~wavegrity.hydro.nonlinear`'s
    regular-wave path: one wave component and one segment a face."""
    return p[NSUBL] == 1.0 and p[NSUBH] == 1.0 and f.shape[0] == N_FORCE + 4


@numba.njit(cache=True, error_model="numpy", inline="always")
def _box_regular_of(xw, zw, c, s, p, f, dynamic, volume, vertical, still):
    """:func:`~wavegrity.hydro.nonlinear._box_regular` of the box of ``p`` under the forcing ``f``
    (the regular path, :func:`_regular_path`): its tuple of the block's N_OUT entries."""
    xa, xb, zb, zt, beam, rho, g = _box_of(p)
    er, ei, k, qd = f[N_FORCE], f[N_FORCE + 1], f[N_FORCE + 2], f[N_FORCE + 3]
    return nonlinear._box_regular(
        xw, zw, c, s, xa, xb, zb, zt, beam, rho, g, er, ei, k, qd, dynamic, volume, vertical, still
    )


@numba.njit(cache=True, error_model="numpy", inline="always")
def _box_forces(xw, zw, c, s, p, f, dynamic, volume, vertical, out, oo, still=True):
    """:func:`~wavegrity.hydro.nonlinear.box_forces` of the box of ``p`` at the pose into
    out[oo : oo + N_OUT] (``still`` False: the regular path may skip F⁰ and V⁰, the general path
    computes them anyway; a caller then must not read them): every entry of the block, for
    :func:`series` (the kernel's :func:`large_motion` calls the two paths itself). One regular
    component and one segment a face take the regular path, called without an array."""
    if _regular_path(p, f):
        r = _box_regular_of(xw, zw, c, s, p, f, dynamic, volume, vertical, still)
        for i in range(nonlinear.N_OUT):
            out[oo + i] = r[i]
    else:
        _box_general(xw, zw, c, s, p, f, dynamic, volume, vertical, out, oo)


@numba.njit(cache=True, error_model="numpy")
def _box_general(xw, zw, c, s, p, f, dynamic, volume, vertical, out, oo):
    """:func:`_box_forces` by the general path (several components or sub-segments), its scratch
    the tail of ``out`` beyond N_WORK when the kernel sized it so (else a new array)."""
    n_comp = (f.shape[0] - N_FORCE) // 4
    if out.shape[0] >= N_WORK + nonlinear.scratch_size(n_comp):
        sc = out
        so = N_WORK
    else:
        sc = np.empty(nonlinear.scratch_size(n_comp))
        so = 0
    xa, xb, zb, zt, beam, rho, g = _box_of(p)
    n_len, n_hgt = int(p[NSUBL]), int(p[NSUBH])
    nonlinear.box_forces(xw, zw, c, s, xa, xb, zb, zt, beam, rho, g, f, n_len, n_hgt, dynamic, volume, sc, so, vertical)
    for i in range(nonlinear.N_OUT):
        out[oo + i] = sc[so + i]


@numba.njit(cache=True, error_model="numpy", inline="always")
def large_motion(system, y, p, f, work, volume):
    """The large-motion forces of (2) at the state ``y`` and forcing ``f`` into work[W_STILL:W_CONS + 3]
    and work[W_VOL].

    With ``froude_krylov``: the pressure forces of :mod:`wavegrity.hydro.nonlinear` (the still-water
    F⁰, the static and dynamic pressure forces under the incident wave; the general path also
    leaves its whole block in work[W_BOX:+12]), and F_W = F_hs + F_FK − F⁰ into work[W_WAVE:+3].
    With ``hydrostatics``: F⁰ plus the weight −m g at the centre of gravity (ξ_G, ζ_G) into
    work[W_CONS:+3], m g Z_G into work[W_GRAV], and (without ``froude_krylov``) F⁰, E⁰, V⁰ from
    :func:`~wavegrity.hydro.nonlinear.still_water`.
    ``volume``: the submerged volume under the wave into work[W_VOL], for every model. The heaving
    float (surge and pitch locked) gets only the vertical components and the volume right: the
    box's ends carry no vertical force and bound no volume at θ = 0, and are skipped (the surge
    force and the moment :func:`series` reports come from a full call of its own).
    """
    xw = y[0] - p[QR]
    zw = y[1] - p[QR + 1]
    th = y[2]
    if th == 0.0:
        c = 1.0
        s = 0.0
    elif system == TENSEGRITY:
        c = work[tensegrity.W_COS]  # from the mechanism, at the same θ
        s = work[tensegrity.W_COS + 1]
    else:
        c = math.cos(th)
        s = math.sin(th)
    hs = p[HSNL] != 0.0
    fk = p[FKNL] != 0.0
    for i in range(3):
        work[W_WAVE + i] = 0.0
        work[W_CONS + i] = 0.0
    work[W_GRAV] = 0.0
    # F_W = F_hs + F_FK − F⁰; with both models body-exact, F_W + F⁰ − F⁰(q_r) instead (F⁰ cancels
    # from the motion and is not computed; the kernel adds the difference's work back,
    # :func:`wave_work_offset`). The heaving float's surge and pitch are locked: the vertical
    # force is all its dynamics use.
    if (fk or volume) and _regular_path(p, f):
        # one component, one segment a face: the regular path's tuple read where it is used, not
        # copied whole into ``work`` and read back from there (1–2 % of a body-exact tensegrity
        # run's kernel time, measured 2026-12-15: docs/performance.md)
        r = _box_regular_of(xw, zw, c, s, p, f, fk, volume, system == HEAVE, not (hs and fk))
        work[W_VOL] = r[10]
        if fk and hs:
            work[W_WAVE] = r[3] + r[6] - p[FREST]
            work[W_WAVE + 1] = r[4] + r[7] - p[FREST + 1]
            work[W_WAVE + 2] = r[5] + r[8] - p[FREST + 2]
        elif fk:
            work[W_WAVE] = r[3] + r[6] - r[0]
            work[W_WAVE + 1] = r[4] + r[7] - r[1]
            work[W_WAVE + 2] = r[5] + r[8] - r[2]
    elif fk or volume:
        _box_general(xw, zw, c, s, p, f, fk, volume, system == HEAVE, work, W_BOX)
        if fk:
            for i in range(3):
                work[W_WAVE + i] = work[W_HS + i] + work[W_FK + i] - (p[FREST + i] if hs else work[W_BOX + i])
    if hs:
        if fk:
            # F⁰ cancels from the motion: the conservative part is F⁰(q_r), constant, and the weight
            f0x = p[FREST]
            f0z = p[FREST + 1]
            m0 = p[FREST + 2]
        else:
            _still_water(xw, zw, c, s, p, work, W_STILL)
            f0x = work[W_STILL]
            f0z = work[W_STILL + 1]
            m0 = work[W_STILL + 2]
            if not volume:  # the volume of this model's buoyancy (the monitor's)
                work[W_VOL] = work[W_STILL + 4]
        mg = p[BMASS] * p[GRAV]
        work[W_GRAV] = mg * (zw + p[COGX] * s + p[COGZ] * c)
        work[W_CONS] = f0x
        work[W_CONS + 1] = f0z - mg
        work[W_CONS + 2] = m0 - mg * (p[COGX] * c - p[COGZ] * s)


@numba.njit(cache=True, error_model="numpy")
def still_energy(system, y, p, work) -> float:
    """E⁰(q) + m g Z_G [J]: the stored energy of the body-exact hydrostatics and the weight (2)."""
    c = math.cos(y[2])
    s = math.sin(y[2])
    zw = y[1] - p[QR + 1]
    _still_water(y[0] - p[QR], zw, c, s, p, work, W_STILL)
    return work[W_STILL + 3] + p[BMASS] * p[GRAV] * (zw + p[COGX] * s + p[COGZ] * c)


@numba.njit(cache=True, error_model="numpy")
def wave_work_offset(y, p, work) -> float:
    """E⁰(q) + F⁰(q_r)·(q − q_r) [J] when both large-motion models are body-exact, else 0: what the
    wave-work integral of :func:`rhs` lacks, up to its value at the start: W = y_W + Δ(this).

    With both models body-exact, F⁰ cancels from the motion in (2) (F_W + F⁰ = F_hs + F_FK), so
    :func:`rhs` skips it (the box's still-water pass, 3–22 ns of an evaluation) and integrates the
    power of F_D + F_W + F⁰ − F⁰(q_r) instead of F_D + F_W. Both F⁰ = −∂E⁰/∂q and the constant F⁰(q_r)
    (the buoyancy at rest, subtracted to keep the integrand as small as F_W; any constant would give
    the same reported work) are conservative, so the difference of the two works is exactly the
    change of this offset; the kernel adds it to what it reports, the work of F_D + F_W as for the
    other models. The integrand also loses F⁰'s kinks (a corner crossing Z = 0), where the step
    control rejected steps."""
    if p[HSNL] == 0.0 or p[FKNL] == 0.0:
        return 0.0
    dx = y[0] - p[QR]
    dz = y[1] - p[QR + 1]
    _still_water(dx, dz, math.cos(y[2]), math.sin(y[2]), p, work, W_STILL)
    return work[W_STILL + 3] + p[FREST] * dx + p[FREST + 1] * dz + p[FREST + 2] * (y[2] - p[QR + 2])


@numba.njit(cache=True, error_model="numpy")
def rhs(system, y, p, f, modes, n_modes, dydt, work, full=True):
    """dy/dt of (1) for the forcing ``f`` = (F_x, F_z, M_θ) already evaluated at this time.

    ``modes`` (≥ n_modes, 6): (Re λ, Im λ, Re r, Im r, i, j) of each radiation mode.
    ``work`` (N_WORK,) receives the mechanism's quantities (lengths, tensions, strokes; with
    ``full=False`` the generator lengths may be skipped when the generators transmit nothing).
    """
    mechanism_forces(system, y, p, work, full)
    f0 = f[0]
    f1 = f[1]
    f2 = f[2]
    h0 = 0.0
    h1 = 0.0
    h2 = 0.0
    if p[HSNL] != 0.0 or p[FKNL] != 0.0:
        large_motion(system, y, p, f, work, full and p[FKNL] != 0.0)
        f0 += work[W_WAVE]
        f1 += work[W_WAVE + 1]
        f2 += work[W_WAVE + 2]
        h0 = work[W_CONS]
        h1 = work[W_CONS + 1]
        h2 = work[W_CONS + 2]
    ne = 6 + 2 * n_modes
    mu0 = 0.0
    mu1 = 0.0
    mu2 = 0.0
    for k in range(n_modes):
        zr = y[6 + 2 * k]
        zi = y[7 + 2 * k]
        lr = modes[k, 0]
        li = modes[k, 1]
        rr = modes[k, 2]
        ri = modes[k, 3]
        i = int(modes[k, 4])
        j = int(modes[k, 5])
        m = rr * zr - ri * zi  # Re(r z)
        if i == 0:
            mu0 += m
        elif i == 1:
            mu1 += m
        else:
            mu2 += m
        u = y[3 + j]
        dydt[6 + 2 * k] = lr * zr - li * zi + u  # ż = λ z + q̇_j
        dydt[7 + 2 * k] = lr * zi + li * zr
    v0 = y[3]
    v1 = y[4]
    v2 = y[5]
    d0 = y[0] - p[QR]
    d1 = y[1] - p[QR + 1]
    d2 = y[2] - p[QR + 2]
    g0 = p[DRAG] * v0 * abs(v0)
    g1 = p[DRAG + 1] * v1 * abs(v1)
    g2 = p[DRAG + 2] * v2 * abs(v2)
    b = DAMP
    c = STIFF
    bv0 = p[b] * v0 + p[b + 1] * v1 + p[b + 2] * v2
    bv1 = p[b + 3] * v0 + p[b + 4] * v1 + p[b + 5] * v2
    bv2 = p[b + 6] * v0 + p[b + 7] * v1 + p[b + 8] * v2
    r0 = f0 + work[0] + work[3] + h0 - bv0 - g0 - mu0 - (p[c] * d0 + p[c + 1] * d1 + p[c + 2] * d2)
    r1 = f1 + work[1] + work[4] + h1 - bv1 - g1 - mu1 - (p[c + 3] * d0 + p[c + 4] * d1 + p[c + 5] * d2)
    r2 = f2 + work[2] + work[5] + h2 - bv2 - g2 - mu2 - (p[c + 6] * d0 + p[c + 7] * d1 + p[c + 8] * d2)
    dydt[0] = v0
    dydt[1] = v1
    dydt[2] = v2
    dydt[3] = p[MINV] * r0 + p[MINV + 1] * r1 + p[MINV + 2] * r2
    dydt[4] = p[MINV + 3] * r0 + p[MINV + 4] * r1 + p[MINV + 5] * r2
    dydt[5] = p[MINV + 6] * r0 + p[MINV + 7] * r1 + p[MINV + 8] * r2
    dydt[ne] = f0 * v0 + f1 * v1 + f2 * v2  # power of the wave forces (4-1)
    dydt[ne + 1] = bv0 * v0 + bv1 * v1 + bv2 * v2 + g0 * v0 + g1 * v1 + g2 * v2  # dissipated by B, b̂
    dydt[ne + 2] = mu0 * v0 + mu1 * v1 + mu2 * v2  # radiated through the memory
    dydt[ne + 3] = work[7]  # absorbed by the PTO
    dydt[ne + 4] = work[16]  # lost in end stops


@numba.njit(cache=True, error_model="numpy")
def stored_energy(system, y, p, work) -> float:
    """½ q̇ᵀ(M + A)q̇ + ½ Δqᵀ C Δq + the mechanism's elastic energy [J] (3-37, 3-47), plus with
    nonlinear hydrostatics the still-water potential E⁰(q) and the weight's m g Z_G (2)."""
    v = y[3:6]
    mechanism_forces(system, y, p, work)
    extra = 0.0
    if p[HSNL] != 0.0:
        extra = still_energy(system, y, p, work)
    ek = 0.0
    ep = 0.0
    for i in range(3):
        di = y[i] - p[QR + i]
        for j in range(3):
            dj = y[j] - p[QR + j]
            ek += v[i] * p[MASS + 3 * i + j] * v[j]
            ep += di * p[STIFF + 3 * i + j] * dj
    return 0.5 * ek + 0.5 * ep + work[6] + extra


def conservative_forces(system: int, q, p) -> np.ndarray:
    """−∂E_P/∂q: hydrostatic, tie and spring forces at rest (q̇ = 0) [N, N, N·m]."""
    p = np.asarray(p, float)
    y = np.zeros(6)
    y[:3] = q
    work = np.zeros(N_WORK)
    mechanism_forces(system, y, p, work)
    c = p[STIFF : STIFF + 9].reshape(3, 3)
    out = work[0:3] - c @ (np.asarray(q, float) - p[QR : QR + 3])
    if p[HSNL] != 0.0:  # F⁰ + weight, as large_motion forms them
        th = float(q[2])
        cs, sn = math.cos(th), math.sin(th)
        st = np.zeros(5)
        _still_water(float(q[0] - p[QR]), float(q[1] - p[QR + 1]), cs, sn, p, st, 0)
        mg = p[BMASS] * p[GRAV]
        out = out + np.array([st[0], st[1] - mg, st[2] - mg * (p[COGX] * cs - p[COGZ] * sn)])
    return out


def gravity_vector(system: int, q, p) -> np.ndarray:
    """G(q) = ∂E_P/∂q (3-48 to 3-51, with the hydrostatics about the rest pose) [N, N, N·m]."""
    return -conservative_forces(system, q, p)


def potential_energy(system: int, q, p) -> float:
    """E_P(q) [J] (3-47 with the hm offset and tension-only ties)."""
    y = np.zeros(6)
    y[:3] = q
    return float(stored_energy(system, y, np.asarray(p, float), np.zeros(N_WORK)))


#: Columns of :func:`series`.
SERIES = (
    "wave_force_x",
    "wave_force_z",
    "wave_moment",
    "submerged_volume",
    "stored_energy",
    "tension_a",
    "tension_b",
    "end_stop_force_1",
    "end_stop_force_2",
    "hydro_restoring_x",
    "hydro_restoring_z",
    "hydro_restoring_theta",
)


def series(system: int, times, traj, p, harm) -> np.ndarray:
    """Sampled quantities of a stored trajectory, one row per sample (columns :data:`SERIES`).

    The wave forces as the energy integral counts them [N, N, N·m]; the volume under the
    incident wave [m³] (for every model, by the body-exact geometry); the stored energy [J];
    tie tensions [N]; end-stop forces along the joints (heave: along z) [N]; the restoring
    force of the hydrostatics and weight (linear: −C Δq; nonlinear: F⁰ + weight) [N, N, N·m].
    Rows with a non-finite state are NaN. A Python loop over the compiled functions the kernel
    uses (rhs, forcing, the geometry): one more compiled entry point holding the geometry would
    cost more compile time than this loop costs run time.
    """
    p = np.ascontiguousarray(p, float)
    harm = np.ascontiguousarray(harm, float)
    n_comp = harm.shape[0]
    out = np.full((len(times), len(SERIES)), np.nan)
    f = np.zeros(N_FORCE + 4 * n_comp)
    work = np.zeros(N_WORK + nonlinear.scratch_size(n_comp))
    sc = np.zeros(nonlinear.scratch_size(n_comp))
    fk = bool(p[FKNL] != 0.0)
    both = bool(p[HSNL] != 0.0 and fk)
    code = np.int64(system)
    stiff = p[STIFF : STIFF + 9].reshape(3, 3)
    modes = np.zeros((0, 6))
    for i, t in enumerate(times):
        y = np.ascontiguousarray(traj[i])
        if not np.all(np.isfinite(y)):
            continue
        dydt = np.empty(y.size)
        forcing(float(t), p, harm, f, True)
        rhs(code, y, p, f, modes, np.int64(0), dydt, work, True)
        # every component of the box's forces (rhs's call skips the heaving float's surge and pitch)
        _box_forces(y[0] - p[QR], y[1] - p[QR + 1], math.cos(y[2]), math.sin(y[2]), p, f, fk, True, False, sc, 0)
        # both body-exact: rhs's conservative forces hold F⁰(q_r) (wave_work_offset), not F⁰
        f_extra = sc[0:3] - p[FREST : FREST + 3] if both else 0.0
        out[i, 0:3] = f[0:3] + (sc[3:6] + sc[6:9] - sc[0:3] if fk else 0.0)  # F_D + F_W, F_W = F_hs + F_FK − F⁰
        if system == TENSEGRITY:
            out[i, 5] = work[14]
            out[i, 6] = work[15]
            out[i, 8] = work[18]
        else:
            out[i, 8] = 0.0
        out[i, 7] = work[17]
        out[i, 9:12] = -stiff @ (y[0:3] - p[QR : QR + 3]) + (
            work[W_CONS : W_CONS + 3] + f_extra if p[HSNL] != 0.0 else 0.0
        )
        out[i, 3] = sc[10]
        out[i, 4] = stored_energy(code, y, p, work)
    return out
