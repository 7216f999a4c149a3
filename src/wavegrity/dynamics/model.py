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

__all__ = ["ModelParameters", "system_parameters", "initial_state", "static_equilibrium", "DOFS"]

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
    wave, body, coeffs, over = cached
    return wave, body, dict(coeffs), over


_HYDRO_CACHE: dict = {}


def _compute_hydro(case: Case, pto_damping: float):
    w, f = case["wave"], case["float"]
    wave = RegularWave(w["height"], w["period"], w["depth"], w["rho"], w["g"], allow_breaking=w["allow_breaking"])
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
    return wave, body, coeffs, tuple(sorted(over))


def system_parameters(case: Case) -> ModelParameters:
    """Parameters of the equations of motion for ``case`` (heave: 2-53; tensegrity: 3-55)."""
    wave, body, c, overridden = _hydro(case)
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
        return ModelParameters("heave", vec, wave, c, overridden)
    mech, ties, pto = case["mechanism"], case["ties"], case["pto"]
    lp = mech["point_offset"] if mech["point_offset"] is not None else 0.5 * body.length
    frame = XFrame(body.length, mech["base_length"], lp)  # validates the mechanism
    rest = reverse_position(frame, 0.5 * mech["base_length"], mech["base_depth"], math.pi)  # p = (L0/2, hm), θ = 0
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
        "neutral_2": float(rest.s2),
        "neutral_5": float(rest.s5),
    }
    vec = np.array([values[name] for name in tensegrity.PARAMS])
    return ModelParameters("tensegrity", vec, wave, c, overridden)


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
    if params.system == "tensegrity":
        n = params.named()
        frame = XFrame(n["platform_length"], n["base_length"], n["point_offset"])
        try:
            reverse_position(frame, q[0], q[1], q[2] + math.pi)
        except InputError as exc:
            raise InputError(f"the mechanism cannot be assembled at the {start} pose: {exc}") from None
    y0 = np.zeros((heave.N_STATE if params.system == "heave" else tensegrity.N_STATE))
    y0[: q.size] = q
    return y0
