"""Dispersion relation (thesis §2.2): published numbers, limits, properties."""

import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st
from scipy.optimize import brentq

from wavegrity.errors import InputError
from wavegrity.waves import (
    RegularWave,
    angular_frequency,
    deep_water_wavelength,
    depth_regime,
    group_velocity,
    shallow_water_wavelength,
    wavelength,
    wavenumber,
    wavenumber_from_period,
)

G = 9.8


def test_section_2_5_published_numbers():
    # Thesis §2.5, h = 10 m, T = 3 s: lambda = 14.0367 m, k = 0.4476, c = 4.6789, omega = 2.0944.
    w = RegularWave(2.0, 3.0, 10.0)
    assert w.angular_frequency == pytest.approx(2.0944, abs=5e-5)
    # The published lambda = 14.0367 m lies between the exact root of (2-25), 14.0338 m, and the
    # deep-water value (2-26), 14.0375 m, and is neither to its four decimals; we assert the exact root.
    assert deep_water_wavelength(3.0) == pytest.approx(14.03747, abs=5e-5)
    assert w.wavelength == pytest.approx(14.03384, abs=5e-5)
    assert w.wavenumber == pytest.approx(0.44772, abs=5e-5)  # published 0.4476 = 2 pi / 14.0367
    assert w.celerity == pytest.approx(4.67795, abs=5e-5)  # published 4.6789 = 14.0367 / 3
    assert w.regime == "deep"  # h/lambda = 0.7126 >= 1/2, as the thesis concludes


def test_section_4_2_1_published_numbers():
    # Thesis §4.2.1, h = 30 m, T = 6 s: lambda = 56.1081 m, k = 0.1120, c = 9.3514, omega = 1.0472.
    w = RegularWave(0.6, 6.0, 30.0)
    assert w.angular_frequency == pytest.approx(1.0472, abs=5e-5)
    # The published 56.1081 m is neither the exact root nor the deep-water value (56.1498 m):
    # we assert the exact root. The difference (0.16 %) is beyond the thesis's rounding.
    assert w.wavelength == pytest.approx(56.01589, abs=5e-5)
    assert deep_water_wavelength(6.0) == pytest.approx(56.1498, abs=5e-4)
    assert w.wavenumber == pytest.approx(0.11217, abs=5e-5)  # published 0.1120
    assert w.regime == "deep"  # h/lambda = 0.5356 >= 1/2, as the thesis concludes


def _reference_k(omega, depth):
    """Independent method: bracketed root of (2-24) with scipy's brentq."""

    def f(k):
        return omega**2 - G * k * math.tanh(k * depth)

    k_deep = omega**2 / G
    return brentq(f, k_deep * 0.5, max(k_deep, omega / math.sqrt(G * depth)) * 2, xtol=1e-300, rtol=1e-15, maxiter=500)


@pytest.mark.parametrize("kh", [1e-4, 1e-3, 0.01, 0.1, 0.5, 1.0, 2.0, 5.0, 10.0, 30.0, 100.0, 1e3])
def test_dispersion_machine_precision_over_kh(kh):
    depth = 7.0
    k_true = kh / depth
    omega = math.sqrt(G * k_true * math.tanh(kh))
    k = wavenumber(omega, depth)
    assert k == pytest.approx(k_true, rel=1e-14)
    assert k == pytest.approx(_reference_k(omega, depth), rel=1e-13)


@given(
    depth=st.floats(min_value=0.1, max_value=5000.0),
    period=st.floats(min_value=0.5, max_value=30.0),
)
def test_dispersion_residual_property(depth, period):
    omega = 2 * math.pi / period
    k = wavenumber(omega, depth)
    assert np.isfinite(k) and k > 0
    # Residual of (2-24) at machine precision, relative to omega^2.
    assert abs(G * k * math.tanh(k * depth) - omega**2) <= 1e-13 * omega**2
    # Bounds: tanh x <= min(1, x) gives k >= max(deep-water k, shallow-water k).
    k_deep, k_shallow = omega**2 / G, omega / math.sqrt(G * depth)
    assert k >= max(k_deep, k_shallow) * (1 - 1e-14)
    assert k <= (k_deep + k_shallow) * (1 + 1e-14)


def test_vectorised_and_broadcast():
    periods = np.linspace(1, 20, 50)
    depths = np.array([[1.0], [10.0], [100.0]])
    k = wavenumber_from_period(periods, depths)
    assert k.shape == (3, 50)
    for i, h in enumerate(depths[:, 0]):
        assert k[i, 7] == pytest.approx(wavenumber_from_period(periods[7], h), rel=1e-15)


def test_angular_frequency_inverts_wavenumber():
    k = np.logspace(-4, 2, 30)
    for h in (0.5, 20.0, 4000.0):
        assert np.allclose(wavenumber(angular_frequency(k, h), h), k, rtol=1e-13)


def test_deep_water_limit():
    # (2-26): for h/lambda >= 1/2 tanh(kh) differs from 1 by < 0.4 %, so lambda -> lambda0.
    T = 5.0
    lam0 = deep_water_wavelength(T)
    assert wavelength(T, 10 * lam0) == pytest.approx(lam0, rel=1e-12)
    assert wavelength(T, 0.5 * lam0) == pytest.approx(lam0, rel=4e-3)
    assert wavenumber(2 * math.pi / T, math.inf) == pytest.approx(2 * math.pi / lam0, rel=1e-15)


def test_shallow_water_limit():
    # (2-28): lambda -> sqrt(g h) T as kh -> 0; at h/lambda = 1/20 within ~3 %.
    T, h = 100.0, 1.0
    assert wavelength(T, h) == pytest.approx(shallow_water_wavelength(T, h), rel=1e-4)
    lam = shallow_water_wavelength(10.0, 2.0)
    assert wavelength(10.0, 2.0) == pytest.approx(lam, rel=0.035)


def test_group_velocity_limits():
    # c_g -> c/2 in deep water, -> c in shallow water.
    omega = 2.0
    k = wavenumber(omega, 1e4)
    assert group_velocity(omega, 1e4) == pytest.approx(0.5 * omega / k, rel=1e-12)
    h = 1e-3
    assert group_velocity(0.01, h) == pytest.approx(math.sqrt(G * h), rel=1e-6)
    assert np.isfinite(group_velocity(omega, math.inf))


def test_group_velocity_is_domega_dk():
    # Independent check: c_g = d omega / d k by central differences of (2-24).
    h, k = 12.0, 0.3
    dk = 1e-6
    num = (angular_frequency(k + dk, h) - angular_frequency(k - dk, h)) / (2 * dk)
    assert group_velocity(angular_frequency(k, h), h) == pytest.approx(num, rel=1e-8)


def test_regimes():
    assert depth_regime(1.0, 25.0) == "shallow"
    assert depth_regime(1.0, 20.0) == "shallow"  # boundary 1/20 is shallow
    assert depth_regime(1.0, 10.0) == "intermediate"
    assert depth_regime(1.0, 2.0) == "deep"
    assert list(depth_regime(np.array([1.0, 5.0, 30.0]), 50.0)) == ["shallow", "intermediate", "deep"]


@pytest.mark.parametrize("bad", [0.0, -1.0, float("nan"), float("inf")])
def test_bad_period_names_parameter(bad):
    with pytest.raises(InputError, match="period"):
        wavenumber_from_period(bad, 10.0)


@pytest.mark.parametrize("bad", [0.0, -3.0, float("nan")])
def test_bad_depth_names_parameter(bad):
    with pytest.raises(InputError, match="depth must be"):
        wavenumber(1.0, bad)
