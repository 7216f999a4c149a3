"""Tables 4-1 and 4-2 of the report: the coefficients of the heaving float and of the tensegrity harvester."""

from __future__ import annotations

import math

from ...dynamics.model import system_parameters
from ...hydro.rectangular_float import pitch_excitation_amplitude
from ..comparison import compare
from ..examples import table_4_1
from .common import Section, thesis_case

__all__ = ["table_4_1_section", "table_4_2_section"]


def _table_4_2_rows() -> list[dict]:

    case = thesis_case("thesis_tensegrity")
    p = system_parameters(case)
    c, k = p.coefficients, p.kernel

    m_thesis_lambda = float(pitch_excitation_amplitude(0.6, 56.1081, 2.0, 1.0, 0.25))
    rest_la = math.hypot(0.5 * k.base_length - 0.5 * k.platform_length, k.rest_pose[1])
    lam_note = f"M_θo is a near-cancellation ∝ (πL/λ)²: with the thesis's λ = 56.1081 m (2-65) gives {m_thesis_lambda:.1f} N·m; with the exact λ = {p.wave.wavelength:.4f} m, {c['pitch_moment_amplitude']:.2f} N·m"
    free_note = (
        f"an input as published. The thesis says 'reverse kinematics', but at the stated rest pose p = (L0/2, hm), θ = 0 the tie length is {rest_la:.3f} m, "
        f"so the ties carry a pretension kA (LA − LA0) = {200 * (rest_la - 4.32):.0f} N each; see docs/conventions.md"
    )
    visc_note = "overridden to the published value; (2-61) at the float's heave amplitude gives about 702 N·s/m (see the consistency audit)"
    return [
        compare("mass (2-54)", "m", "kg", "515", c["mass"]),
        compare("surge added mass (3-37)", "a_wx", "kg", "50.56", c["added_mass_surge"]),
        compare(
            "heave added mass (2-56)",
            "a_wz",
            "kg",
            "1.09e3",
            c["added_mass_heave"],
            "Km = 0.6737 is set to reproduce this value (an input, not a check)",
        ),
        compare(
            "pitch added inertia (2-57)",
            "A_w",
            "kg·m²",
            "240.45",
            c["added_inertia_pitch"],
            "KI = 0.07431 is set to reproduce this value; the thesis prints the unit as kg",
        ),
        compare("pitch inertia (3-37)", "I_y", "kg·m²", "182.4", c["pitch_inertia"]),
        compare("pitch restoring constant (3-44)", "C", "N·m/rad", "7.15e3", c["restoring_pitch"]),
        compare("free length of tie A", "L_A0", "m", "4.32", float(k.tie_free_length[0]), free_note),
        compare("free length of tie B", "L_B0", "m", "4.32", float(k.tie_free_length[1]), free_note),
        compare(
            "stiffness of tie A", "k_A", "N/m", "200", float(k.tie_stiffness[0]), "assumed in the thesis (an input)"
        ),
        compare(
            "stiffness of tie B", "k_B", "N/m", "200", float(k.tie_stiffness[1]), "assumed in the thesis (an input)"
        ),
        compare("heave radiation damping (2-58)", "b_rz", "N·s/m", "2.04e3", c["radiation_damping_heave"]),
        compare("pitch radiation damping (3-53)", "b_rθ", "N·m·s/rad", "679.24", c["radiation_damping_pitch"]),
        compare("surge viscous damping (2-61)", "b_vx", "N·s/m", "6.95", c["viscous_damping_surge"], visc_note),
        compare("heave viscous damping (2-61)", "b_vz", "N·s/m", "6.95", c["viscous_damping_heave"], visc_note),
        compare("waterplane area (2-55)", "A_wp", "m²", "2", c["waterplane_area"]),
        compare("heave force amplitude (2-63)", "F_zo", "N", "1.19e4", c["heave_force_amplitude"]),
        compare("pitch moment amplitude (2-65)", "M_θo", "N·m", "445", c["pitch_moment_amplitude"], lam_note),
    ]


def table_4_1_section() -> Section:
    """The report's section on Table 4-1, the direct-drive heaving float of §4.3.

    Returns
    -------
    Section
        Key ``table_4_1``; its rows from :func:`wavegrity.studies.examples.table_4_1` (SI units per
        row: kg, N·s/m, m², N, rad/s, rad, m, kW).
    """
    return Section(
        "table_4_1",
        "Table 4-1: the direct-drive heaving float",
        "Km = 0.6737 from a_wz = 1.09e3 kg through (2-56); everything else computed.",
        table_4_1(),
    )


def table_4_2_section() -> Section:
    """The report's section on Table 4-2, the tensegrity harvester of §4.4.

    Returns
    -------
    Section
        Key ``table_4_2``; its rows are the coefficients of (3-55) for the shipped case
        ``thesis_tensegrity`` against the published ones (SI units per row: kg, kg·m², N·m/rad,
        m, N/m, N·s/m, N·m·s/rad, m², N, N·m).
    """
    return Section(
        "table_4_2",
        "Table 4-2: the tensegrity harvester",
        "The coefficients of (3-55) for the float of §4.3 on the X-frame (L0 = 6 m, Lpxz = L/2, hm = 6 m).",
        _table_4_2_rows(),
    )
