"""The thesis's worked examples, recomputed and set beside the published numbers.

§2.5 (wave mechanics example), §4.2.1 (the Isla Fuerte sea state) and
Table 4-1 (the direct-drive heaving float). Each function returns a list of
comparison rows (:mod:`.comparison`). Orchestration only: all physics is in
:mod:`wavegrity.waves`, :mod:`wavegrity.hydro`, :mod:`wavegrity.dynamics`.
"""

from __future__ import annotations

import math

from ..dynamics import heave_steady_state
from ..hydro import RectangularFloat, float_coefficients
from ..waves import RegularWave, deep_water_wavelength, wave_energy_deep, wave_power_deep
from .comparison import compare
from .mechanism_examples import table_3_2

__all__ = [
    "section_2_5",
    "section_4_2_1",
    "table_4_1",
    "THESIS_FLOAT",
    "THESIS_SEA_STATE",
    "KM_TABLE_4_1",
    "KI_TABLE_4_2",
    "all_examples",
]

#: The float of §4.3 and §4.4: L = 2 m, B = 1 m, Z = 0.5 m, d = 0.25 m.
THESIS_FLOAT = RectangularFloat(length=2.0, beam=1.0, height=0.5, draft=0.25)
#: The sea state of §4.2.1: H = 0.6 m, T = 6 s, h = 30 m.
THESIS_SEA_STATE = dict(height=0.6, period=6.0, depth=30.0)
#: Km implied by a_wz = 1.09e3 kg in Table 4-1 through (2-56), B/d = 4.
KM_TABLE_4_1 = 1.09e3 / (math.pi * 1030.0 * 2.0 * 1.0**2 / 4.0)
#: KI implied by A_w = 240.45 kg·m² in Table 4-2 through (2-57), L/d = 8.
KI_TABLE_4_2 = 240.45 / (math.pi * 1030.0 * 2.0**4 * 1.0 / 16.0)


def section_2_5() -> list[dict]:
    """§2.5: h = 10 m, T = 3 s, H = 2 m."""
    w = RegularWave(height=2.0, period=3.0, depth=10.0)
    lam0 = deep_water_wavelength(3.0)
    deep_note = (
        f"the exact root of (2-25) at h = 10 m is {w.wavelength:.4f} m and the deep-water value (2-26) is {lam0:.4f} m; "
        "the published 14.0367 m lies between them and is neither to its four decimals (an iteration of (2-25) stopped early is the likely cause); "
        "its k, c and h/λ are consistent with 14.0367"
    )
    follows = "follows from λ: the thesis's k, c and h/λ are consistent with its own λ (see wavelength)"
    return [
        compare("wavelength", "λ", "m", "14.0367", w.wavelength, deep_note),
        compare("wavenumber", "k", "rad/m", "0.4476", w.wavenumber, follows),
        compare("celerity", "c", "m/s", "4.6789", w.celerity, follows),
        compare("angular frequency", "ω", "rad/s", "2.0944", w.angular_frequency),
        compare("depth to wavelength", "h/λ", "-", "0.7124", w.depth / w.wavelength, follows),
        compare("wave energy per metre of crest (2-43)", "E", "kJ/m", "70.8471", wave_energy_deep(2.0, 3.0) / 1e3),
        compare("wave power per metre of crest (2-48)", "P", "kW/m", "11.8078", wave_power_deep(2.0, 3.0) / 1e3),
    ]


def section_4_2_1() -> list[dict]:
    """§4.2.1: h = 30 m, T = 6 s, H = 0.6 m."""
    w = RegularWave(**THESIS_SEA_STATE)
    lam0 = deep_water_wavelength(6.0)
    note = (
        f"the exact root of (2-25) at h = 30 m is {w.wavelength:.4f} m; the deep-water value is {lam0:.4f} m; "
        "the published 56.1081 m lies between the two and is reproduced by neither (an unconverged iteration of (2-25) is the likely cause; "
        "its own h/λ = 0.5347 is consistent with 56.1081)"
    )
    return [
        compare("wavelength", "λ", "m", "56.1081", w.wavelength, note),
        compare("wavenumber", "k", "rad/m", "0.1120", w.wavenumber, "follows from λ (see wavelength)"),
        compare("celerity", "c", "m/s", "9.3514", w.celerity, "follows from λ (see wavelength)"),
        compare("angular frequency", "ω", "rad/s", "1.0472", w.angular_frequency),
        compare("depth to wavelength", "h/λ", "-", "0.5347", w.depth / w.wavelength, "follows from λ (see wavelength)"),
        compare("wave power per metre of crest (2-48)", "P", "kW/m", "2.125", wave_power_deep(0.6, 6.0) / 1e3),
    ]


def table_4_1() -> list[dict]:
    """Table 4-1: the direct-drive heaving float (§4.3), Km implied by the table."""
    w = RegularWave(**THESIS_SEA_STATE)
    c = float_coefficients(THESIS_FLOAT, w, km=KM_TABLE_4_1, ki=KI_TABLE_4_2)
    s = heave_steady_state(c, w.height, w.depth, THESIS_FLOAT.beam)
    audit = heave_steady_state(c, w.height, w.depth, THESIS_FLOAT.beam, viscous_damping=695.09)
    zo_note = (
        f"(2-67) solved together with (2-61) gives {s.amplitude:.4f} m; even with the published b_vz = 695.09 N·s/m imposed, "
        f"(2-67) gives {audit.amplitude:.4f} m, so the published Z_o does not solve (2-67) with the table's own coefficients"
    )
    bvz_note = f"(2-61) at the self-consistent Z_o = {s.amplitude:.4f} m; 695.09 N·s/m is (2-61) evaluated at the published Z_o = 0.6327 m"
    eps_note = (
        f"(2-70) with the table's coefficients gives {s.phase:.4f} rad ({audit.phase:.4f} rad with b_vz = 695.09); "
        "0.2090 rad would need a total damping near 3.7e3 N·s/m, not b_rz + b_vz ≈ 2.7e3"
    )
    return [
        compare("mass (2-54)", "m", "kg", "515", c.mass),
        compare(
            "heave added mass (2-56)",
            "a_wz",
            "kg",
            "1.09e3",
            c.added_mass_heave,
            "Km = 0.6737 is set to reproduce this value (an input, not a check)",
        ),
        compare("radiation damping (2-58)", "b_rz", "N·s/m", "2.04e3", c.radiation_damping_heave),
        compare("linear viscous damping (2-61)", "b_vz", "N·s/m", "695.09", s.viscous_damping, bvz_note),
        compare("waterplane area (2-55)", "A_wp", "m²", "2", c.waterplane_area),
        compare("heave force amplitude (2-63)", "F_zo", "N", "1.19e4", c.heave_force_amplitude),
        compare("natural frequency (2-68)", "ω_nz", "rad/s", "3.55", s.natural_frequency),
        compare("critical damping (2-69)", "b_cz", "N·s/m", "1.14e4", s.critical_damping),
        compare("phase (2-70)", "ε_z", "rad", "0.2090", s.phase, eps_note),
        compare("heave amplitude (2-67, 2-61)", "Z_o", "m", "0.6327", s.amplitude, zo_note),
        compare(
            "mean power dissipated, steady state (4-2)",
            "P_ave",
            "kW",
            None,
            s.power_dissipated / 1e3,
            "frequency-domain steady state; the thesis's 0.82 kW is compared in the reproduction report",
        ),
        compare(
            "maximum PTO damping (4-4)",
            "b_pz,max",
            "N·s/m",
            None,
            s.max_pto_damping,
            "from P_pz = 2.125 kW − P_rz − P_vz (4-3)",
        ),
    ]


def all_examples() -> dict[str, list[dict]]:
    """Every worked example available, by title."""
    tables = {
        "§2.5 wave mechanics example (h = 10 m, T = 3 s, H = 2 m)": section_2_5(),
        "§4.2.1 Isla Fuerte sea state (h = 30 m, T = 6 s, H = 0.6 m)": section_4_2_1(),
        "Table 4-1 direct-drive heaving float": table_4_1(),
    }
    tables["Table 3-2 X-frame position analysis"] = table_3_2()
    return tables
