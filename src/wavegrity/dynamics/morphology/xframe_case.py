"""The thesis's X-frame of a tensegrity case in the general form, with the case's own loads.

The bridge between the two descriptions of one harvester: a ``system = "tensegrity"`` case (the
compiled kernel's) and the morphology :func:`wavegrity.mechanism.morphology.xframe_morphology`
builds, with the float's matrices taken from the case's hydro model (overrides included), so
that tests can hold the general path to the kernel's physics.
"""

from __future__ import annotations

import numpy as np

from ...errors import InputError
from ...hydro.body_loads import BodyMatrices
from ...mechanism.morphology.description import Hull, Water
from ...mechanism.morphology.xframe import THESIS_SIGN, xframe_morphology
from ..model import system_parameters

__all__ = ["xframe_from_case"]


def xframe_from_case(case):
    """A tensegrity case's harvester in the general form, and the float's loads from the case.

    Returns ``(morphology, matrices, params)``: ``matrices`` maps ``"float"`` to the
    :class:`BodyMatrices` of the case's hydro model at its wave frequency (the same M, A, B, C and
    X the compiled kernel uses, :func:`wavegrity.dynamics.model.system_parameters`), ``params``
    those kernel parameters. Only cases without radiation memory or body-exact forces: those are
    the compiled kernel's alone so far.
    """
    if case.system != "tensegrity":
        raise InputError(f"system must be 'tensegrity' for the X-frame, got {case.system!r}")
    params = system_parameters(case)
    if params.memory:
        raise InputError(
            "the general form takes the X-frame's frequency-domain coefficients; this case uses radiation memory"
        )
    pv = params.kernel
    fl, w = case["float"], case["wave"]
    hull = Hull(fl["length"], fl["beam"], fl["height"], fl["draft"])
    stroke = np.asarray(pv.generator_stroke_limits, float)
    morph = xframe_morphology(
        platform_length=pv.platform_length,
        base_length=pv.base_length,
        point_offset=pv.point_offset,
        base_depth=case["mechanism"]["base_depth"],
        hull=hull,
        tie_stiffness=tuple(pv.tie_stiffness),
        tie_free_length=tuple(pv.tie_free_length),
        tie_breaking_load=tuple(pv.tie_breaking_tension),
        generator_damping=tuple(pv.generator_damping),
        generator_stiffness=tuple(pv.generator_stiffness),
        generator_neutral_length=tuple(pv.generator_neutral_length),
        generator_stroke=(tuple(stroke[0]), tuple(stroke[1])),
        end_stop_stiffness=float(pv.end_stop_stiffness),
        end_stop_damping=float(pv.end_stop_damping),
        water=Water(w["depth"], w["rho"], w["g"]),
        mass=float(params.matrices.mass[1, 1]),
    )
    t = np.outer(THESIS_SIGN, THESIS_SIGN)
    mm = params.matrices
    c = params.coefficients
    d = [0, 2, 4]

    def six(a3):
        out = np.zeros((6, 6), a3.dtype)
        out[np.ix_(d, d)] = a3
        return out

    a = 0.5 * (mm.added_mass + mm.added_mass.T)
    k = np.asarray(pv.stiffness, float)  # hydrostatics and mooring about the rest pose, as the kernel
    x = np.zeros(6, complex)
    x[d] = THESIS_SIGN * mm.excitation
    visc = np.diag([c["viscous_damping_surge"], c["viscous_damping_heave"], 0.0])
    matrices = {
        "float": BodyMatrices(
            six(mm.mass * t),
            six(a * t),
            six(mm.damping * t),
            six(visc),
            six(k * t),
            np.zeros(6),
            x,
        )
    }
    return morph, matrices, params
