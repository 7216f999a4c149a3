"""Kinematics, energy and power of the Airy wave (thesis §2.3-2.5, §4.2.1)."""

import math
import warnings

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from wavegrity.errors import BreakingWaveWarning, InputError
from wavegrity.waves import (
    RegularWave,
    kinetic_energy,
    particle_displacement,
    particle_paths,
    particle_velocity,
    potential_energy,
    power_map,
    surface_elevation,
    velocity_potential,
    wave_energy,
    wave_energy_deep,
    wave_energy_shallow,
    wave_power,
    wave_power_deep,
    wave_power_shallow,
)


def test_section_2_5_energy_and_power():
    # Thesis §2.5.3 with (2-43), (2-48): E = 70.8471 kJ, P = 11.8078 kW per metre of crest.
    assert wave_energy_deep(2.0, 3.0) / 1e3 == pytest.approx(70.8471, abs=5e-5)
    assert wave_power_deep(2.0, 3.0) / 1e3 == pytest.approx(11.8078, abs=5e-5)


def test_section_4_2_1_power():
    # Thesis §4.2.1 with (2-48): P = 2.125 kW/m at H = 0.6 m, T = 6 s.
    assert wave_power_deep(0.6, 6.0) / 1e3 == pytest.approx(2.125, abs=5e-4)


def test_figure_4_2_power_map_maximum():
    # Figure 4-2: H in [0.4, 0.6] m, T in [4, 6] s; maximum 2.125 kW/m at H = 0.6 m, T = 6 s.
    pm = power_map(np.linspace(0.4, 0.6, 5), np.linspace(4, 6, 5), depth=30.0)
    assert pm.dims == ("wave_height", "period")
    assert pm.attrs["units"] == "W/m"
    idx = np.unravel_index(int(np.argmax(pm.values)), pm.shape)
    assert (float(pm.wave_height[idx[0]]), float(pm.period[idx[1]])) == (0.6, 6.0)
    assert float(pm.max()) / 1e3 == pytest.approx(2.125, abs=5e-4)
    exact = power_map([0.6], [6.0], 30.0, method="exact")
    assert float(exact.values.item()) == pytest.approx(wave_power(0.6, 6.0, 30.0))
    with pytest.raises(InputError, match="method"):
        power_map([0.6], [6.0], 30.0, method="bogus")


@given(
    depth=st.floats(min_value=0.5, max_value=2000.0),
    period=st.floats(min_value=1.0, max_value=25.0),
)
def test_power_is_energy_density_times_group_velocity(depth, period):
    w = RegularWave(0.1, period, depth, allow_breaking=True)
    e_density = wave_energy(0.1, w.wavelength) / w.wavelength
    assert wave_power(0.1, period, depth) == pytest.approx(e_density * w.group_velocity, rel=1e-12)


def test_power_and_energy_limits():
    # Deep: (2-47) -> (2-48), (2-42) -> (2-43). Shallow: -> (2-49), (2-44).
    assert wave_power(1.0, 5.0, 1e4) == pytest.approx(wave_power_deep(1.0, 5.0), rel=1e-12)
    assert wave_power(1.0, 5.0, math.inf) == pytest.approx(wave_power_deep(1.0, 5.0), rel=1e-14)
    w = RegularWave(1.0, 5.0, 1e4)
    assert wave_energy(1.0, w.wavelength) == pytest.approx(wave_energy_deep(1.0, 5.0), rel=1e-12)
    T, h = 300.0, 1.0
    assert wave_power(0.1, T, h) == pytest.approx(wave_power_shallow(0.1, h), rel=1e-4)
    ws = RegularWave(0.1, T, h)
    assert wave_energy(0.1, ws.wavelength) == pytest.approx(wave_energy_shallow(0.1, T, h), rel=1e-4)


@pytest.mark.parametrize("depth,period", [(10.0, 3.0), (30.0, 6.0), (5.0, 12.0), (2.0, 20.0)])
def test_equipartition(depth, period):
    # (2-39) = (2-41): potential and kinetic energy are equal; E_k by quadrature of (2-40).
    w = RegularWave(0.5, period, depth)
    assert kinetic_energy(0.5, period, depth) == pytest.approx(potential_energy(0.5, w.wavelength), rel=1e-9)


def test_surface_and_potential_consistency():
    # (2-8): eta = -(1/g) d phi/dt at z = 0, and (2-6): w(z=0) = d eta / dt.
    w = RegularWave(1.0, 7.0, 15.0)
    x = np.linspace(0, 100, 17)
    t, dt = 1.3, 1e-5
    dphi_dt = (velocity_potential(w, x, 0.0, t + dt) - velocity_potential(w, x, 0.0, t - dt)) / (2 * dt)
    assert np.allclose(surface_elevation(w, x, t), -dphi_dt / w.g, atol=1e-8)
    deta_dt = (surface_elevation(w, x, t + dt) - surface_elevation(w, x, t - dt)) / (2 * dt)
    _, vertical = particle_velocity(w, x, 0.0, t)
    assert np.allclose(vertical, deta_dt, atol=1e-8)


def test_velocity_is_gradient_of_potential():
    # (2-29), (2-30): u = dphi/dx, w = dphi/dz (checks the sinh in 2-32, printed as cosh).
    w = RegularWave(1.0, 5.0, 8.0)
    x, z, t, d = 3.0, -2.5, 0.7, 1e-6
    u, vert = particle_velocity(w, x, z, t)
    assert u == pytest.approx(
        (velocity_potential(w, x + d, z, t) - velocity_potential(w, x - d, z, t)) / (2 * d), rel=1e-7
    )
    assert vert == pytest.approx(
        (velocity_potential(w, x, z + d, t) - velocity_potential(w, x, z - d, t)) / (2 * d), rel=1e-7
    )
    _, at_floor = particle_velocity(w, x, -8.0, t)
    assert at_floor == pytest.approx(0.0, abs=1e-15)  # (2-7) sea-floor condition


def test_particle_paths_are_ellipses():
    # (2-36): semi-axes H cosh/(2 sinh kh) and H sinh/(2 sinh kh); circles in deep water.
    w = RegularWave(2.0, 3.0, 10.0)  # the §2.5 wave, deep water (Figure 2-4)
    x, z = particle_paths(w, [5.0], [0.0], n_points=400)
    assert x.shape == (1, 400)
    k, h = w.wavenumber, w.depth
    a = w.height * math.cosh(k * h) / (2 * math.sinh(k * h))
    b = w.height / 2
    assert np.ptp(x) / 2 == pytest.approx(a, rel=1e-4)
    assert np.ptp(z) / 2 == pytest.approx(b, rel=1e-4)
    assert a == pytest.approx(b, rel=1e-3)  # nearly circular, as Figure 2-4 shows
    xi, zeta = particle_displacement(w, 5.0, -3.0, np.linspace(0, 3, 50))
    assert np.allclose(
        (xi / (w.height * math.cosh(k * 7) / (2 * math.sinh(k * h)))) ** 2
        + (zeta / (w.height * math.sinh(k * 7) / (2 * math.sinh(k * h)))) ** 2,
        1.0,
    )


def test_kinematics_deep_water_no_overflow():
    w = RegularWave(0.1, 1.0, 5000.0)  # kh ~ 2e4
    u, vert = particle_velocity(w, 0.0, np.array([0.0, -1.0, -5000.0]), 0.0)
    assert np.all(np.isfinite(u)) and np.all(np.isfinite(vert))
    assert u[0] == pytest.approx(0.5 * 0.1 * w.angular_frequency, rel=1e-12)


def test_breaking_limits():
    with pytest.raises(InputError, match="steepness"):
        RegularWave(3.0, 3.0, 100.0)
    with pytest.raises(InputError, match="0.78"):
        RegularWave(0.9, 20.0, 1.0)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        w = RegularWave(3.0, 3.0, 100.0, allow_breaking=True)
    assert any(issubclass(c.category, BreakingWaveWarning) for c in caught)
    assert w.steepness > 1 / 7


@pytest.mark.parametrize(
    "kwargs,name",
    [
        (dict(height=-1.0, period=5.0, depth=10.0), "height"),
        (dict(height=1.0, period=0.0, depth=10.0), "period"),
        (dict(height=1.0, period=5.0, depth=float("nan")), "depth"),
        (dict(height=float("inf"), period=5.0, depth=10.0), "height"),
    ],
)
def test_bad_wave_input(kwargs, name):
    with pytest.raises(InputError, match=name):
        RegularWave(**kwargs)
