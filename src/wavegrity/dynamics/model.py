"""From a case to the parameters of the equations of motion (no integration here).

:func:`system_parameters` computes every coefficient from geometry and sea
state with the core functions (:mod:`wavegrity.hydro`), applies the case's
explicit ``[coefficients]`` overrides, and packs the result as the parameter
vector of :mod:`.heave` or :mod:`.tensegrity`. :func:`initial_state` gives
the rest pose (or the static equilibrium) of the system.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import lru_cache

import numpy as np
from scipy.optimize import fsolve

from ..cases import Case
from ..errors import InputError, SolutionError
from ..hydro import RectangularFloat, float_coefficients
from ..hydro.rectangular_float import drag_damping_coefficient, linearised_viscous_damping
from ..mechanism import XFrame, reverse_position
from ..waves import RegularWave
from . import heave, tensegrity
from .heave_steady_state import heave_steady_state

__all__ = ["ModelParameters", "IrregularSea", "sea_state", "system_parameters", "initial_state", "static_equilibrium", "DOFS"]

#: Names of the degrees of freedom of each system.
DOFS = {"heave": ("heave",), "tensegrity": ("surge", "heave", "pitch")}


@dataclass(frozen=True)
class ModelParameters:
    """The packed parameter vector of one configuration and what it was computed from.

    ``vector`` follows :data:`heave.PARAMS` or :data:`tensegrity.PARAMS`;
    ``coefficients`` names every hydrodynamic coefficient used (SI) and
    ``overridden`` lists those the case set explicitly.
    """

    system: str
    vector: np.ndarray
    wave: RegularWave
    coefficients: dict
    overridden: tuple
    sea: object = None  # IrregularSea, for irregular waves

    def named(self) -> dict:
        names = heave.PARAMS if self.system == "heave" else tensegrity.PARAMS
        return dict(zip(names, map(float, self.vector)))


def _hydro(case: Case):
    """Hydrodynamic coefficients of the case, memoised on the sections they depend on.

    A sweep over mechanism, tie or solver keys reuses one computation.
    """
    pto_damping = case["pto"]["damping"] if case.system == "heave" else 0.0
    key = tuple(tuple(sorted(case[s].items())) for s in ("wave", "float", "coefficients", "mooring")) + (pto_damping,)
    cached = _HYDRO_CACHE.get(key)
    if cached is None:
        if len(_HYDRO_CACHE) > 4096:
            _HYDRO_CACHE.clear()
        cached = _HYDRO_CACHE[key] = _compute_hydro(case, pto_damping)
    wave, body, coeffs, over, sea = cached
    return wave, body, dict(coeffs), over, sea


_HYDRO_CACHE: dict = {}


@dataclass(frozen=True)
class IrregularSea:
    """An irregular sea: its spectrum, its discrete components and their wave force/moment amplitudes."""

    frequency: np.ndarray  # [Hz]
    density: np.ndarray  # [m²/Hz]
    components: object  # WaveComponents
    force_heave: np.ndarray  # F_zo of each component [N] (2-63)
    moment_pitch: np.ndarray  # M_θo of each component [N·m] (2-65)
    hm0: float
    tp: float
    te: float
    energy_flux: float  # J at the depth [W/m]

    def forcing(self, times: np.ndarray, ramp: float) -> np.ndarray:
        """(F_z, M_θ) at ``times`` [s]: Σ F_i cos(ω_i t + φ_i), Σ M_i sin(ω_i t + φ_i), times the ramp."""
        t = np.asarray(times, float)
        r = np.where((ramp > 0) & (t < ramp), 0.5 * (1 - np.cos(np.pi * t / max(ramp, 1e-300))), 1.0)
        out = np.zeros((t.size, 2))
        c = self.components
        for fz, mt, w, ph in zip(self.force_heave, self.moment_pitch, c.omega, c.phase):
            arg = w * t + ph
            out[:, 0] += fz * np.cos(arg)
            out[:, 1] += mt * np.sin(arg)
        out *= r[:, None]
        return out


def sea_state(case: Case):
    """(wave, sea): the regular wave of the case, or for an irregular sea the equivalent regular wave
    (T = T_p, H = H_m0/√2, the regular wave of the same energy) at which the frequency-dependent
    coefficients are evaluated, and the :class:`IrregularSea`."""
    from ..waves import spectra
    from ..waves.irregular import components_from_spectrum

    w = case["wave"]
    if w["type"] == "regular":
        return RegularWave(w["height"], w["period"], w["depth"], w["rho"], w["g"], allow_breaking=w["allow_breaking"]), None
    if w["type"] == "spectrum_file":
        f, dens = spectra.read_spectrum_csv(w["spectrum_file"])
        tp = spectra.peak_period(f, dens)
        if w["fmin"] is not None or w["fmax"] is not None or f.size > 1:
            lo = w["fmin"] if w["fmin"] is not None else f[0]
            hi = w["fmax"] if w["fmax"] is not None else f[-1]
            if f.size > 1 and not np.allclose(np.diff(f), np.diff(f).mean(), rtol=1e-9):
                grid = np.linspace(lo, hi, w["n_frequencies"])
                dens = np.interp(grid, f, dens, left=0.0, right=0.0)
                f = grid
        df = None if f.size > 1 else (w["fmax"] - w["fmin"] if (w["fmin"] and w["fmax"]) else None)
        if f.size == 1 and df is None:
            raise InputError("a one-line spectrum file needs wave.fmin and wave.fmax around its line (the bin edges)")
    else:
        gamma = w["gamma"] if w["type"] == "jonswap" else 1.0
        tp = w["tp"] if w["tp"] is not None else float(spectra.peak_period_from_energy_period(w["te"], gamma))
        lo = w["fmin"] if w["fmin"] is not None else 0.5 / tp
        hi = w["fmax"] if w["fmax"] is not None else 3.0 / tp
        # Whole multiples of Δf, so that the synthesised series repeats exactly after 1/Δf.
        df_grid = (hi - lo) / max(w["n_frequencies"] - 1, 1)
        f = (round(lo / df_grid) + np.arange(w["n_frequencies"])) * df_grid
        dens = spectra.jonswap(f, w["hm0"], tp, gamma) if w["type"] == "jonswap" else spectra.pierson_moskowitz(f, w["hm0"], tp)
        df = None
    comps = components_from_spectrum(f, dens, w["seed"], df=df)
    m0 = float(np.sum(dens) * comps.df)
    hm0 = 4 * math.sqrt(m0)
    te = float(np.sum(dens / f) * comps.df) / m0 if m0 > 0 else float("nan")
    if not m0 > 0:
        raise InputError("the spectrum has no energy (all densities zero)")
    wave = RegularWave(hm0 / math.sqrt(2.0), tp, w["depth"], w["rho"], w["g"], allow_breaking=True)
    fl = case["float"]
    keep = comps.amplitude > 0
    from ..hydro.rectangular_float import heave_excitation_amplitude, pitch_excitation_amplitude
    from ..waves.dispersion import group_velocity, wavenumber

    lam = 2 * np.pi / wavenumber(comps.omega[keep], w["depth"], w["g"])
    fz = np.zeros(comps.frequency.size)
    mt = np.zeros(comps.frequency.size)
    fz[keep] = heave_excitation_amplitude(2 * comps.amplitude[keep], lam, fl["length"], fl["beam"], fl["draft"], w["rho"], w["g"])  # (2-63) per component
    mt[keep] = pitch_excitation_amplitude(2 * comps.amplitude[keep], lam, fl["length"], fl["beam"], fl["draft"], w["rho"], w["g"])  # (2-65) per component
    flux = float(w["rho"] * w["g"] * np.sum(dens * group_velocity(comps.omega, w["depth"], w["g"])) * comps.df)  # J = ρ g Σ S c_g Δf
    return wave, IrregularSea(f, dens, comps, fz, mt, hm0, tp, te, flux)


def _compute_hydro(case: Case, pto_damping: float):
    w, f = case["wave"], case["float"]
    wave, sea = sea_state(case)
    body = RectangularFloat(f["length"], f["beam"], f["height"], f["draft"])
    fc = float_coefficients(body, wave, km=f["km"], ki=f["ki"], cd=f["cd"])
    coeffs = fc.as_dict()
    over = {k: v for k, v in case["coefficients"].items() if v is not None}
    coeffs.update(over)
    quadratic = f["viscous"] == "quadratic"
    coeffs.setdefault("drag_heave", fc.drag_coefficient_heave if quadratic else 0.0)  # (2-60)
    coeffs.setdefault("drag_surge", drag_damping_coefficient(f["beam"] * f["draft"], f["cd_surge"], w["rho"]) if quadratic else 0.0)
    if quadratic:
        # The drag is in the equations themselves (2-52, N = 1): no linearised term on top.
        coeffs.setdefault("viscous_damping_heave", 0.0)
        coeffs.setdefault("viscous_damping_surge", 0.0)
    if "viscous_damping_heave" not in coeffs:
        # (2-61) needs the heave amplitude: take the frequency-domain steady state of the float
        # in heave alone (2-67 with 2-61), with the coefficients as overridden.
        fc2 = type(fc)(**{k: coeffs[k] for k in fc.as_dict()})
        steady = heave_steady_state(fc2, wave.height, wave.depth, body.beam, pto_damping=pto_damping, n_lines=case["mooring"]["lines"], mooring_stiffness=case["mooring"]["stiffness"], rho=wave.rho, g=wave.g)
        coeffs["viscous_damping_heave"] = float(linearised_viscous_damping(fc.drag_coefficient_heave, wave.angular_frequency, steady.amplitude))
    if "viscous_damping_surge" not in coeffs:
        coeffs["viscous_damping_surge"] = coeffs["viscous_damping_heave"]  # as Table 4-2 sets b_vx = b_vz
    return wave, body, coeffs, tuple(sorted(over)), sea


def system_parameters(case: Case) -> ModelParameters:
    """Parameters of the equations of motion for ``case`` (heave: 2-53; tensegrity: 3-55)."""
    wave, body, c, overridden, sea = _hydro(case)
    ramp = case["wave"]["ramp"]
    if case.system == "heave":
        m = case["mooring"]
        vec = np.array([
            c["mass"] + c["added_mass_heave"],
            c["radiation_damping_heave"] + c["viscous_damping_heave"],
            case["pto"]["damping"],
            c["restoring_heave"] + m["lines"] * m["stiffness"] + case["pto"]["stiffness"],  # (2-53), plus a PTO spring
            c["heave_force_amplitude"],
            wave.angular_frequency,
            ramp,
            c["drag_heave"],
        ])
        return ModelParameters("heave", vec, wave, c, overridden, sea)
    mech, ties, pto = case["mechanism"], case["ties"], case["pto"]
    lp = mech["point_offset"] if mech["point_offset"] is not None else 0.5 * body.length
    neutral_2, neutral_5 = _rest_generator_lengths(body.length, mech["base_length"], lp, mech["base_depth"])
    ka = ties["stiffness_a"] if ties["stiffness_a"] is not None else ties["stiffness"]
    kb = ties["stiffness_b"] if ties["stiffness_b"] is not None else ties["stiffness"]
    c2 = pto["damping_2"] if pto["damping_2"] is not None else pto["damping"]
    c5 = pto["damping_5"] if pto["damping_5"] is not None else pto["damping"]
    k2 = pto["stiffness_2"] if pto["stiffness_2"] is not None else pto["stiffness"]
    k5 = pto["stiffness_5"] if pto["stiffness_5"] is not None else pto["stiffness"]
    values = {
        "m_surge": c["mass"] + c["added_mass_surge"],  # (3-40)
        "m_heave": c["mass"] + c["added_mass_heave"],
        "m_pitch": c["pitch_inertia"] + c["added_inertia_pitch"],
        "b_surge": c["viscous_damping_surge"],  # (3-52)
        "b_heave": c["radiation_damping_heave"] + c["viscous_damping_heave"],
        "b_pitch": c["radiation_damping_pitch"],
        "k_heave": c["restoring_heave"],  # (3-42)
        "base_depth": mech["base_depth"],
        "k_pitch": c["restoring_pitch"],  # (3-43, 3-44)
        "platform_length": body.length,
        "base_length": mech["base_length"],
        "point_offset": lp,
        "k_a": ka,
        "k_b": kb,
        "free_length_a": ties["free_length_a"],
        "free_length_b": ties["free_length_b"],
        "force_heave": c["heave_force_amplitude"],  # (3-54)
        "moment_pitch": c["pitch_moment_amplitude"],
        "omega": wave.angular_frequency,
        "pto_2": c2,
        "pto_5": c5,
        "ramp": ramp,
        "drag_surge": c["drag_surge"],
        "drag_heave": c["drag_heave"],
        "pto_stiffness_2": k2,
        "pto_stiffness_5": k5,
        "neutral_2": neutral_2,
        "neutral_5": neutral_5,
    }
    vec = np.array([values[name] for name in tensegrity.PARAMS])
    return ModelParameters("tensegrity", vec, wave, c, overridden, sea)


@lru_cache(maxsize=4096)
def _rest_generator_lengths(length: float, base_length: float, point_offset: float, base_depth: float) -> tuple[float, float]:
    """(1S2, 4S5) [m] at the rest pose p = (L0/2, hm), θ = 0, which validates the mechanism and its assembly there.

    Memoised: a sweep over ties, PTO or sea reuses it.
    """
    frame = XFrame(length, base_length, point_offset)
    try:
        rest = reverse_position(frame, 0.5 * base_length, base_depth, math.pi)  # φ = θ + π
    except InputError as exc:
        raise InputError(f"the mechanism cannot be assembled at the rest pose: {exc}") from None
    return float(rest.s2), float(rest.s5)


def rest_pose(params: ModelParameters) -> np.ndarray:
    """q at rest: heave z = 0; tensegrity p = (L0/2, hm), θ = 0 (docs/conventions.md)."""
    if params.system == "heave":
        return np.zeros(1)
    n = params.named()
    return np.array([0.5 * n["base_length"], n["base_depth"], 0.0])


def static_equilibrium(params: ModelParameters) -> np.ndarray:
    """q where G(q) = 0 without waves, found with scipy's ``fsolve`` from the rest pose."""
    q0 = rest_pose(params)
    if params.system == "heave":
        return q0
    sol, info, ier, msg = fsolve(lambda q: tensegrity.gravity_vector(q, params.vector), q0, full_output=True, xtol=1e-13)
    if ier != 1:
        raise SolutionError(f"no static equilibrium found near the rest pose: {msg}")
    return sol


def initial_state(params: ModelParameters, start: str = "rest") -> np.ndarray:
    """y0 = (q, q̇ = 0, zeroed energy integrals), at the rest pose or the static equilibrium."""
    q = rest_pose(params) if start == "rest" else static_equilibrium(params)
    if params.system == "tensegrity" and start != "rest":  # the rest pose was checked by system_parameters
        n = params.named()
        frame = XFrame(n["platform_length"], n["base_length"], n["point_offset"])
        try:
            reverse_position(frame, q[0], q[1], q[2] + math.pi)
        except InputError as exc:
            raise InputError(f"the mechanism cannot be assembled at the {start} pose: {exc}") from None
    y0 = np.zeros((heave.N_STATE if params.system == "heave" else tensegrity.N_STATE))
    y0[: q.size] = q
    return y0
