"""Rectangular float coefficients (thesis §2.6, §3.4, Tables 4-1 and 4-2)."""

import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from wavegrity.errors import InputError
from wavegrity.hydro import (
    RectangularFloat,
    float_coefficients,
    heave_added_mass,
    heave_added_mass_coefficient,
    heave_excitation_amplitude,
    linearised_viscous_damping,
    pitch_added_inertia,
    pitch_added_inertia_coefficient,
    pitch_excitation_amplitude,
    radiated_wave_amplitude_ratio,
    radiation_damping_heave,
)
from wavegrity.studies.examples import KI_TABLE_4_2, KM_TABLE_4_1, THESIS_FLOAT
from wavegrity.waves import RegularWave

WAVE = RegularWave(0.6, 6.0, 30.0)


@pytest.fixture(scope="module")
def coeffs():
    return float_coefficients(THESIS_FLOAT, WAVE, km=KM_TABLE_4_1, ki=KI_TABLE_4_2)


def test_table_4_1_and_4_2_coefficients(coeffs):
    # Published values (Tables 4-1, 4-2) with tolerances of their printed rounding.
    assert coeffs.mass == pytest.approx(515, abs=0.5)  # (2-54)
    assert coeffs.waterplane_area == pytest.approx(2, abs=0.5)  # (2-55)
    assert coeffs.added_mass_heave == pytest.approx(1.09e3, abs=5)  # (2-56), Km set from the table
    assert coeffs.added_inertia_pitch == pytest.approx(240.45, abs=0.005)  # (2-57), KI set from the table
    assert coeffs.added_mass_surge == pytest.approx(50.56, abs=0.005)  # (3-37)
    assert coeffs.pitch_inertia == pytest.approx(182.4, abs=0.05)  # (3-37)
    assert coeffs.restoring_pitch == pytest.approx(7.15e3, abs=5)  # (3-44)
    assert coeffs.radiation_damping_heave == pytest.approx(2.04e3, abs=5)  # (2-58)
    assert coeffs.radiation_damping_pitch == pytest.approx(679.24, abs=0.005)  # (3-53)
    assert coeffs.heave_force_amplitude == pytest.approx(1.19e4, abs=50)  # (2-63)
    # (2-65): published M = 445 N·m. Computed with the exact lambda = 56.016 m: 446.07 N·m.
    # M is a near-cancellation ~ (pi L / lambda)^2, so the thesis's lambda = 56.1081 m gives 444.8 N·m.
    assert coeffs.pitch_moment_amplitude == pytest.approx(446.07, abs=0.01)
    assert pitch_excitation_amplitude(0.6, 56.1081, 2.0, 1.0, 0.25) == pytest.approx(445, abs=0.5)


def test_tabulated_km_ki_near_the_values_the_thesis_implies():
    # Thesis Tables 4-1/4-2 imply Km(B/d=4) = 0.6737 and KI(L/d=8) = 0.0743; the shipped table
    # (DNV-RP-C205 rectangle, double-body) gives 0.680 and 0.0750: both within 1 %.
    assert heave_added_mass_coefficient(4.0) == pytest.approx(KM_TABLE_4_1, rel=0.01)
    assert pitch_added_inertia_coefficient(8.0) == pytest.approx(KI_TABLE_4_2, rel=0.01)
    assert THESIS_FLOAT.km() == pytest.approx(0.68)


def test_added_mass_coefficients_limits_and_monotonic():
    # Flat-plate limits: Km -> 1/2, KI -> 1/16 as d -> 0; Km decreases with B/d (Figure 2-8A).
    assert heave_added_mass_coefficient(1e9) == pytest.approx(0.5, rel=1e-6)
    assert pitch_added_inertia_coefficient(1e9) == pytest.approx(0.0625, rel=1e-6)
    r = np.logspace(np.log10(0.2), 3, 200)
    km = heave_added_mass_coefficient(r)
    assert np.all(np.diff(km) <= 0)
    assert km.max() <= 1.12 and km.min() >= 0.5
    with pytest.raises(InputError, match="beam_to_draft"):
        heave_added_mass_coefficient(0.1)
    with pytest.raises(InputError, match="length_to_draft"):
        pitch_added_inertia_coefficient(1.0)


def test_radiation_damping_formula():
    # (2-58), (2-59) by hand for the thesis float at omega = pi/3.
    omega = math.pi / 3
    nu = omega**2 / 9.8
    rz = 2 * math.exp(-nu * 0.25) * math.sin(nu * 0.5)
    assert radiated_wave_amplitude_ratio(omega, 1.0, 0.25) == pytest.approx(rz, rel=1e-15)
    assert radiation_damping_heave(omega, 2.0, 1.0, 0.25) == pytest.approx(
        1030 * 9.8**2 / omega**3 * rz**2 * 2.0, rel=1e-14
    )


def test_excitation_long_wave_limits():
    # Long waves (lambda >> L, d): (2-63) as printed tends to rho g H A_wp. That is TWICE the
    # Froude-Krylov (hydrostatic) limit rho g (H/2) A_wp of a wave of amplitude H/2: the factor
    # (e^{-2 pi d/lambda} + 1) -> 2, where the pressure integral over the bottom gives e^{-2 pi d/lambda}.
    # We implement (2-63) as printed (it reproduces F_zo = 1.19e4 N of Table 4-1); see docs/thesis-audit.md.
    lam = 1e5
    F = heave_excitation_amplitude(1.0, lam, 2.0, 1.0, 0.25)
    assert F == pytest.approx(1030 * 9.8 * 1.0 * 2.0, rel=1e-4)
    # Leading order of (2-65): the bracket is L (pi L / lambda)^2 / 3.
    M = pitch_excitation_amplitude(1.0, lam, 2.0, 1.0, 0.25)
    expected = 1030 * 9.8 * 1.0 * 1.0 * lam / (4 * math.pi) * 2 * 2.0 * (math.pi * 2.0 / lam) ** 2 / 3
    assert M == pytest.approx(expected, rel=1e-4)
    # The series branch (x = pi L / lambda < 1e-3) and the direct branch agree where they meet.
    assert pitch_excitation_amplitude(1.0, 2.0 * np.pi / 1e-3 * (1 - 1e-9), 2.0, 1.0, 0.25) == pytest.approx(
        pitch_excitation_amplitude(1.0, 2.0 * np.pi / 1e-3 * (1 + 1e-9), 2.0, 1.0, 0.25), rel=1e-6
    )


def test_heave_force_vanishes_when_length_is_a_wavelength():
    # (2-50): no heave force when L = N lambda.
    assert heave_excitation_amplitude(1.0, 2.0, 2.0, 1.0, 0.25) == pytest.approx(0.0, abs=1e-9)
    assert heave_excitation_amplitude(1.0, 1.0, 2.0, 1.0, 0.25) == pytest.approx(0.0, abs=1e-9)


def test_linearised_viscous_damping_equal_dissipation():
    # (2-61) is Lorentz linearisation: the mean power of b ż|ż| over a cycle equals that of b_lin ż.
    b_nl, omega, z0 = 1236.0, 1.1, 0.7
    t = np.linspace(0, 2 * math.pi / omega, 20001)
    zdot = z0 * omega * np.sin(omega * t)
    p_nl = np.trapezoid(b_nl * np.abs(zdot) ** 3, t) / t[-1]
    p_lin = np.trapezoid(linearised_viscous_damping(b_nl, omega, z0) * zdot**2, t) / t[-1]
    assert p_lin == pytest.approx(p_nl, rel=1e-6)


def test_added_mass_formulas():
    assert heave_added_mass(2.0, 1.0, 1.0) == pytest.approx(math.pi * 1030 * 2 / 4)
    assert pitch_added_inertia(2.0, 1.0, 1.0) == pytest.approx(math.pi * 1030 * 16 / 16)


@given(L=st.floats(0.1, 50), B=st.floats(0.1, 50), d=st.floats(0.05, 5), T=st.floats(2, 20))
def test_coefficients_finite_and_positive(L, B, d, T):
    body = RectangularFloat(L, B, d * 2, d)
    w = RegularWave(0.1, T, 50.0, allow_breaking=True)
    c = float_coefficients(body, w, km=0.7, ki=0.08)
    vals = np.array(list(c.as_dict().values()))
    assert np.all(np.isfinite(vals))
    assert c.radiation_damping_heave >= 0 and c.mass > 0 and c.added_mass_heave > 0


@pytest.mark.parametrize(
    "args,name",
    [
        ((2, 1, 0.5, 0.6), "draft must be <= height"),
        ((-2, 1, 0.5, 0.25), "length"),
        ((2, 0, 0.5, 0.25), "beam"),
        ((2, 1, float("nan"), 0.25), "height"),
    ],
)
def test_bad_float(args, name):
    with pytest.raises(InputError, match=name):
        RectangularFloat(*args)


def test_added_mass_table_against_panel_method():
    # Independent method (tier 4): a source-panel solution of the double body in an unbounded fluid.
    from wavegrity.hydro import added_mass_coefficients as amc
    from wavegrity.hydro.panel2d import added_inertia_rotation, added_mass_translation

    # Known limits first: a flat plate (C_A = 1) and a square (C_A = 1.51, Wendel).
    assert added_mass_translation(1.0, 1e-3, n_per_unit=200) / (math.pi / 4) == pytest.approx(1.0, rel=1e-2)
    for ratio, ca in zip(amc._CA_RATIO, amc._CA_VALUE):
        panel = added_mass_translation(1.0, 1.0 / ratio, n_per_unit=150) / (math.pi / 4)
        assert panel == pytest.approx(ca, rel=1.5e-2), ratio
    for ratio, beta in zip(amc._BETA_RATIO, amc._BETA_VALUE):
        panel = added_inertia_rotation(1.0, 1.0 / ratio, n_per_unit=150) / (math.pi / 16)
        assert panel == pytest.approx(beta, rel=3e-2), ratio
    # Km at the thesis's B/d = 4 from the panel method: within 1 % of the 0.6737 that Table 4-1 implies.
    km_panel = 0.5 * added_mass_translation(1.0, 0.5, n_per_unit=150) / (math.pi / 4)
    assert km_panel == pytest.approx(KM_TABLE_4_1, rel=1.5e-2)
