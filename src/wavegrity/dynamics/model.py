"""From a case to the kernel's parameters of one configuration (no integration here).

:func:`system_parameters` takes the case's hydrodynamics at its wave
(:func:`.hydrodynamics.case_hydrodynamics`: the thesis's formulas, a Capytaine BEM run or a
Capytaine file, by one route), forms the matrices of :mod:`.equations` in the thesis's
coordinates (x, z, θ), and packs them with the system's own parameters
(:meth:`.systems.SystemModel.pack`) into the parameter vector of
:data:`.kernel_interface.PARAMETERS`, together with the excitation components and, with radiation
memory (Cummins), the fitted radiation modes. :func:`initial_state` gives the rest pose (or the
static equilibrium).

Two radiation treatments:

- ``memory = "constant"`` (the thesis's, and the only one for the thesis model): A(ω) and B(ω)
  held at the wave frequency (T_p for irregular seas). Exact for the steady state in a regular
  wave.
- ``memory = "cummins"`` (default for BEM models): M + A∞ and the convolution of K(t) with the
  velocity, through a fitted sum of modes (:mod:`wavegrity.hydro.radiation`); right for
  transients and irregular seas.

Large motions (docs/large-motions.md): ``[hydro] hydrostatics = "nonlinear"`` zeroes the
hydrostatic stiffness (mooring lines stay) and sets the box, its centre of gravity and mass for
the body-exact hydrostatics and the weight; ``froude_krylov = "nonlinear"`` leaves only the
diffraction force in the excitation components. Generator (or heave) end stops and tie breaking
loads come from ``[pto]`` and ``[ties]``.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..cases import Case
from ..errors import InputError, SolutionError
from ..hydro.dataset import ModelMatrices
from ..hydro.nonlinear import subdivisions
from ..waves import IrregularSea, RegularWave
from . import equations as eq
from . import kernel_interface as ki
from .hydrodynamics import case_hydrodynamics, excitation_components, radiation_modes, uses_memory
from .systems import SystemModel, system_model

__all__ = ["ModelParameters", "system_parameters", "initial_state", "static_equilibrium", "rest_pose"]


@dataclass(frozen=True)
class ModelParameters:
    """Everything the kernel needs for one configuration, and what it was computed from.

    ``vector`` follows :data:`.kernel_interface.PARAMETERS` (read it through :attr:`kernel`);
    ``harmonics`` (n_comp, :data:`.kernel_interface.HARMONIC`) the excitation components;
    ``modes`` (n_modes, :data:`.kernel_interface.MODE`) the radiation modes (none without
    memory); ``coefficients`` names the hydrodynamic coefficients at the wave frequency (SI) and
    ``overridden`` those the case set explicitly; ``matrices`` the model-coordinate matrices.
    """

    system: str
    vector: np.ndarray
    harmonics: np.ndarray
    modes: np.ndarray
    wave: RegularWave
    coefficients: dict
    overridden: tuple
    sea: IrregularSea | None = None
    hydro_model: str = "thesis"
    memory: bool = False
    matrices: ModelMatrices | None = None
    radiation: dict = field(default_factory=dict)
    draft: float = float("inf")

    @property
    def model(self) -> SystemModel:
        """The system's model class (:mod:`.systems`)."""
        return system_model(self.system)

    @property
    def kernel(self) -> ki.LayoutView:
        """Named, typed access to ``vector`` (:data:`.kernel_interface.PARAMETERS`)."""
        return ki.PARAMETERS.view(self.vector)

    @property
    def n_state(self) -> int:
        """Length of the kernel's state vector."""
        return ki.n_state(self.modes.shape[0])


def _large_motion(case: Case, mm: ModelMatrices, harmonics: np.ndarray, pv: ki.LayoutView) -> None:
    """The large-motion fields of the parameter vector: model switches, the box, its weight,
    ρ and g, the faces' sub-segments, the heave end stops, the still-water force at rest."""
    h, fl, w = case["hydro"], case["float"], case["wave"]
    k_max = float(np.max(ki.HARMONIC.view(harmonics).wavenumber)) if harmonics.size else 0.0
    cx = system_model(case).waterplane_center_x(case)
    pto = case["pto"]
    # F⁰ at the rest pose (θ = 0): the buoyancy of the box's part below Z = 0, d high (0 < d ≤ Z by the
    # case's validation), and its moment about the reference point, at ξ = ξ_c (equations.wave_work_offset)
    rest_z = w["rho"] * w["g"] * fl["beam"] * fl["length"] * fl["draft"]
    pv.hydrostatics_nonlinear = 1.0 if h["hydrostatics"] == "nonlinear" else 0.0
    pv.froude_krylov_nonlinear = 1.0 if h["froude_krylov"] == "nonlinear" else 0.0
    pv.box_length = fl["length"]
    pv.box_beam = fl["beam"]
    pv.box_height = fl["height"]
    pv.box_draft = fl["draft"]
    pv.box_center_x = cx
    pv.center_of_gravity = (cx, h["cog_z"] if h["cog_z"] is not None else 0.5 * fl["height"] - fl["draft"])
    pv.body_mass = float(mm.mass[1, 1])
    pv.water_density = w["rho"]
    pv.gravity = w["g"]
    pv.face_subdivisions = (subdivisions(fl["length"], k_max), subdivisions(fl["height"], k_max))
    pv.heave_stroke_limits = (
        pto["stroke_min"] if pto["stroke_min"] is not None else -np.inf,
        pto["stroke_max"] if pto["stroke_max"] is not None else np.inf,
    )
    pv.rest_buoyancy = (0.0, rest_z, rest_z * cx)
    pv.end_stop_stiffness = pto["end_stop_stiffness"] or 0.0
    pv.end_stop_damping = pto["end_stop_damping"]


def system_parameters(case: Case) -> ModelParameters:
    """Parameters of the equations of motion (:mod:`.equations`) for ``case``."""
    model = system_model(case)
    hydro = case_hydrodynamics(case)
    c, mm, wave = hydro.coefficients, hydro.matrices, hydro.wave
    memory = uses_memory(case)
    # Potential-flow added mass is symmetric; a BEM's is so to discretisation error. The kinetic
    # energy ½ q̇ᵀ(M + A)q̇ needs the symmetric part (else the energy balance drifts).
    a = mm.added_mass_inf if memory else mm.added_mass
    a = 0.5 * (a + a.T)
    b = np.zeros((3, 3)) if memory else mm.damping.copy()
    b[0, 0] += c["viscous_damping_surge"]
    b[1, 1] += c["viscous_damping_heave"]
    k = mm.stiffness.copy()
    if case["hydro"]["hydrostatics"] == "nonlinear":
        k[:] = 0.0  # replaced by the body-exact hydrostatics and the weight (equations, (2))
    k[1, 1] += model.mooring_stiffness(case)  # (2-53)
    mass = mm.mass + a
    lock = np.zeros((3, 3))
    idx = np.array(model.active)
    lock[np.ix_(idx, idx)] = 1.0
    mass = mass * lock
    minv = np.zeros((3, 3))
    try:
        minv[np.ix_(idx, idx)] = np.linalg.inv(mass[np.ix_(idx, idx)])
    except np.linalg.LinAlgError:
        raise InputError(
            "the mass matrix M + A is singular; check [coefficients] mass, added masses and pitch_inertia"
        ) from None
    if model.scalar_heave:  # the thesis's heave equation (2-53) divides by m + a_wz: keep it exact
        minv[1, 1] = 1.0 / mass[1, 1]
    pv = ki.PARAMETERS.new()
    pv.inverse_mass = minv
    pv.mass = mass
    pv.damping = b
    pv.stiffness = k
    pv.quadratic_drag = (c["drag_surge"], c["drag_heave"], 0.0)
    pv.ramp_duration = case["wave"]["ramp"]
    pv.rest_pose = model.rest_pose(case)
    harmonics = excitation_components(case, hydro)
    _large_motion(case, mm, harmonics, pv)
    model.pack(case, pv)
    modes = np.zeros((0, ki.N_MODE_COLUMNS))
    info = {}
    if memory:
        modes, info = radiation_modes(case, hydro.dataset, model.active)
    return ModelParameters(
        case.system,
        pv.array,
        harmonics,
        modes,
        wave,
        c,
        hydro.overridden,
        hydro.sea,
        case["hydro"]["model"],
        memory,
        mm,
        info,
        case["float"]["draft"],
    )


def rest_pose(params: ModelParameters) -> np.ndarray:
    """q at rest: heave and free float at the origin; tensegrity p = (L0/2, hm), θ = 0 (docs/conventions.md)."""
    return np.array(params.kernel.rest_pose, float)


def static_equilibrium(params: ModelParameters) -> np.ndarray:
    """q where the conservative forces vanish without waves, by scipy's ``fsolve`` from the rest pose."""
    q0 = rest_pose(params)
    model = params.model
    if not model.needs_equilibrium(params.kernel):
        return q0  # the linear hydrostatics are about the rest pose, which is their equilibrium
    idx = list(model.active)

    def residual(qa):
        q = q0.copy()
        q[idx] = qa
        return -eq.conservative_forces(model.code, q, params.vector)[idx]

    from scipy.optimize import fsolve  # 0.2 s of every command's start: imported where used

    sol, info, ier, msg = fsolve(residual, q0[idx], full_output=True, xtol=1e-13)
    if ier != 1:
        raise SolutionError(f"no static equilibrium found near the rest pose: {msg}")
    q = q0.copy()
    q[idx] = sol
    return q


def initial_state(params: ModelParameters, start: str = "rest") -> np.ndarray:
    """y0 = (q, q̇ = 0, radiation states 0, zeroed energy integrals), at the rest pose or the static equilibrium."""
    q = rest_pose(params) if start == "rest" else static_equilibrium(params)
    if start != "rest":  # the rest pose was checked by system_parameters
        params.model.check_pose(params.kernel, q, start)
    y0 = np.zeros(params.n_state)
    y0[ki.STATE_POSITION : ki.STATE_POSITION + ki.N_COORDINATES] = q
    return y0
