"""Steady state of the heaving float (thesis §2.6.4, §4.3, Table 4-1)."""

import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from wavegrity.dynamics import heave_steady_state
from wavegrity.errors import InputError, SolutionError
from wavegrity.hydro import FloatCoefficients, float_coefficients
from wavegrity.studies.examples import KI_TABLE_4_2, KM_TABLE_4_1, THESIS_FLOAT
from wavegrity.waves import RegularWave

WAVE = RegularWave(0.6, 6.0, 30.0)


@pytest.fixture(scope="module")
def coeffs():
    return float_coefficients(THESIS_FLOAT, WAVE, km=KM_TABLE_4_1, ki=KI_TABLE_4_2)


def test_table_4_1_steady_state(coeffs):
    s = heave_steady_state(coeffs, 0.6, 30.0, 1.0)
    assert s.natural_frequency == pytest.approx(3.55, abs=0.005)  # (2-68), published 3.55 rad/s
    assert s.critical_damping == pytest.approx(1.14e4, abs=50)  # (2-69), published 1.14e4
    # Published Z_o = 0.6327 m, eps = 0.2090 rad, b_vz = 695.09 N·s/m. Solving (2-67) and (2-61)
    # together gives 0.6392 m, 0.1545 rad, 702.2 N·s/m: the published triple is not a solution of
    # (2-67) with the table's own coefficients (imposing b_vz = 695.09 still gives Z_o = 0.6395 m).
    assert s.amplitude == pytest.approx(0.63916, abs=5e-5)
    assert s.phase == pytest.approx(0.15446, abs=5e-5)
    assert s.viscous_damping == pytest.approx(702.22, abs=0.01)
    imposed = heave_steady_state(coeffs, 0.6, 30.0, 1.0, viscous_damping=695.09)
    assert imposed.amplitude == pytest.approx(0.6395, abs=5e-4)


def test_solution_satisfies_the_equation_of_motion(coeffs):
    # Substitute z = Z e^{i(wt - eps)} into (2-53): the complex residual vanishes, and (2-61) holds.
    s = heave_steady_state(coeffs, 0.6, 30.0, 1.0, pto_damping=3000.0, n_lines=2, mooring_stiffness=500.0)
    w = coeffs.omega
    M = coeffs.mass + coeffs.added_mass_heave
    K = coeffs.restoring_heave + 2 * 500.0
    b = coeffs.radiation_damping_heave + s.viscous_damping + 3000.0
    z = s.amplitude * np.exp(-1j * s.phase)
    assert abs((-(w**2) * M + 1j * w * b + K) * z - coeffs.heave_force_amplitude) <= 1e-9 * coeffs.heave_force_amplitude
    assert s.viscous_damping == pytest.approx(
        8 / (3 * math.pi) * w * s.amplitude * coeffs.drag_coefficient_heave, rel=1e-13
    )


def test_power_balance(coeffs):
    # Mean power of the wave force = radiated + viscous + PTO.
    s = heave_steady_state(coeffs, 0.6, 30.0, 1.0, pto_damping=2500.0)
    assert s.power_input == pytest.approx(s.power_radiated + s.power_viscous + s.power_pto, rel=1e-12)
    assert s.power_dissipated == pytest.approx(s.power_radiated + s.power_viscous)
    assert s.power_pto == pytest.approx(0.5 * coeffs.omega**2 * 2500.0 * s.amplitude**2)  # (4-3)
    assert s.max_pto_damping == pytest.approx(2 * s.available_power / (coeffs.omega**2 * s.amplitude**2))  # (4-4)


def test_independent_fixed_point_iteration(coeffs):
    # Independent method: iterate Z -> (2-67)(b_vz(Z)) to convergence (it contracts here).
    w = coeffs.omega
    M = coeffs.mass + coeffs.added_mass_heave
    K = coeffs.restoring_heave
    z = 0.1
    for _ in range(200):
        b = coeffs.radiation_damping_heave + 8 / (3 * math.pi) * w * z * coeffs.drag_coefficient_heave
        z = coeffs.heave_force_amplitude / math.hypot(K - w**2 * M, w * b)
    assert heave_steady_state(coeffs, 0.6, 30.0, 1.0).amplitude == pytest.approx(z, rel=1e-12)


def _toy(**over):
    base = dict(
        mass=100.0,
        waterplane_area=1.0,
        km=0.7,
        ki=0.08,
        added_mass_heave=50.0,
        added_mass_surge=1.0,
        added_inertia_pitch=1.0,
        pitch_inertia=1.0,
        restoring_heave=600.0,
        restoring_pitch=1.0,
        radiation_damping_heave=0.0,
        radiation_damping_pitch=0.0,
        drag_coefficient_heave=0.0,
        heave_force_amplitude=100.0,
        pitch_moment_amplitude=0.0,
        omega=2.0,
        wavelength=10.0,
    )
    base.update(over)
    return FloatCoefficients(**base)


def test_undamped_resonance_has_no_solution():
    with pytest.raises(SolutionError, match="resonance"):
        heave_steady_state(_toy(), 0.1, 30.0, 1.0)


def test_drag_alone_bounds_resonance():
    # At resonance with only quadratic drag: F = w c Z^2 exactly.
    s = heave_steady_state(_toy(drag_coefficient_heave=40.0), 0.1, 30.0, 1.0)
    c = 8 / (3 * math.pi) * 2.0 * 40.0
    assert s.amplitude == pytest.approx(math.sqrt(100.0 / (2.0 * c)), rel=1e-12)
    assert s.phase == pytest.approx(math.pi / 2)


def test_phase_above_resonance_is_quadrant_correct():
    s = heave_steady_state(_toy(omega=10.0, radiation_damping_heave=10.0), 0.1, 30.0, 1.0)
    assert math.pi / 2 < s.phase < math.pi


@given(b=st.floats(0, 1e4), c=st.floats(0, 1e4), w=st.floats(0.2, 10.0))
def test_amplitude_property(b, c, w):
    co = _toy(radiation_damping_heave=b, drag_coefficient_heave=c, omega=w)
    if b == 0 and c == 0 and abs(600.0 - w**2 * 150.0) < 1e-6:
        return
    s = heave_steady_state(co, 0.1, 30.0, 1.0)
    assert math.isfinite(s.amplitude) and s.amplitude > 0
    bt = b + s.viscous_damping
    assert s.amplitude * math.hypot(600.0 - w**2 * 150.0, w * bt) == pytest.approx(100.0, rel=1e-9)


def test_bad_pto_damping(coeffs):
    with pytest.raises(InputError, match="pto_damping"):
        heave_steady_state(coeffs, 0.6, 30.0, 1.0, pto_damping=-1.0)
