"""Energy and power of a regular Airy wave (thesis §2.4).

Energies are the total energy in one wavelength over a crest width ``b``
[J] (per metre of crest for b = 1 m, the default); powers are the mean
energy flux through a vertical plane of width ``b`` [W] (per metre of crest
for b = 1 m). H [m], T [s], h [m], λ [m], ρ [kg/m³], g [m/s²].
"""

from __future__ import annotations

import numpy as np

from .._validation import positive
from ..constants import GRAVITY, RHO_SEAWATER
from . import dispersion
from .kinematics import particle_velocity
from .regular import RegularWave

__all__ = [
    "wave_energy",
    "wave_energy_deep",
    "wave_energy_shallow",
    "wave_power",
    "wave_power_deep",
    "wave_power_shallow",
    "potential_energy",
    "kinetic_energy",
]


def potential_energy(height, wavelength, rho=RHO_SEAWATER, g=GRAVITY, crest_width=1.0):
    """Potential energy in one wavelength, E_p = ρ g H² λ b / 16 [J] (thesis eq. 2-39)."""
    height = positive("height", height, "m")
    wavelength = positive("wavelength", wavelength, "m")
    return rho * g * height**2 * wavelength * crest_width / 16.0  # (2-39)


def kinetic_energy(height, period, depth, rho=RHO_SEAWATER, g=GRAVITY, crest_width=1.0, n_z: int = 2001):
    """Kinetic energy in one wavelength by quadrature of (2-40), E_k [J] (thesis eq. 2-41).

    Integrates ½ρ(u² + w²) over one wavelength and the depth numerically from the
    particle velocities (2-31, 2-32), independently of the closed form (2-41):
    the test of equipartition E_k = E_p rests on it. Scalar inputs.
    """
    from scipy.integrate import simpson  # heavy optional dependency: scipy.integrate, only for this check

    wave = RegularWave(float(height), float(period), float(depth), rho, g, allow_breaking=True)
    # Over a wavelength, <cos²> = <sin²> = ½ exactly, so the x-integral is λ/2·amp².
    z = np.linspace(-wave.depth, 0.0, n_z)
    u_amp, _ = particle_velocity(wave, 0.0, z, 0.0)  # cos(0) = 1: amplitude of u
    _, w_amp = particle_velocity(wave, 0.25 * wave.wavelength, z, 0.0)  # sin(π/2) = 1
    integrand = 0.5 * rho * (u_amp**2 + w_amp**2) * 0.5 * wave.wavelength * crest_width
    return float(simpson(integrand, x=z))  # (2-40), (2-41)


def wave_energy(height, wavelength, rho=RHO_SEAWATER, g=GRAVITY, crest_width=1.0):
    """Total energy in one wavelength, E = ρ g H² λ b / 8 [J] (thesis eq. 2-42).

    ``wavelength`` λ [m] from the exact dispersion relation gives the exact energy.
    """
    height = positive("height", height, "m")
    wavelength = positive("wavelength", wavelength, "m")
    return rho * g * height**2 * wavelength * crest_width / 8.0  # (2-42)


def wave_energy_deep(height, period, rho=RHO_SEAWATER, g=GRAVITY, crest_width=1.0):
    """Deep-water energy in one wavelength, E₀ = ρ g² H² T² b / (16π) [J] (thesis eq. 2-43)."""
    height = positive("height", height, "m")
    period = positive("period", period, "s")
    return rho * g**2 * height**2 * period**2 * crest_width / (16.0 * np.pi)  # (2-43)


def wave_energy_shallow(height, period, depth, rho=RHO_SEAWATER, g=GRAVITY, crest_width=1.0):
    """Shallow-water energy in one wavelength, E = ρ g^{3/2} H² h^{1/2} T b / 8 [J] (thesis eq. 2-44)."""
    height = positive("height", height, "m")
    period = positive("period", period, "s")
    depth = positive("depth", depth, "m")
    return rho * g**1.5 * height**2 * np.sqrt(depth) * period * crest_width / 8.0  # (2-44)


def wave_power(height, period, depth, rho=RHO_SEAWATER, g=GRAVITY, crest_width=1.0):
    """Mean wave power (energy flux), any depth [W] (thesis eq. 2-47).

    P = ρ g H² c b / 16 · [2kh / sinh(2kh) + 1] = (E/λ)·c_g.
    ``depth`` may be ``numpy.inf`` (then P equals the deep-water value 2-48).
    """
    height = positive("height", height, "m")
    period = positive("period", period, "s")
    k = dispersion.wavenumber_from_period(period, depth, g)
    c = 2.0 * np.pi / (k * period)
    kh = k * np.asarray(depth, float)
    bracket = 2.0 * dispersion.group_velocity_factor(kh)  # 2kh/sinh(2kh) + 1
    return rho * g * height**2 * c * crest_width / 16.0 * bracket  # (2-47)


def wave_power_deep(height, period, rho=RHO_SEAWATER, g=GRAVITY, crest_width=1.0):
    """Deep-water wave power P₀ = ρ g² H² T b / (32π) [W] (thesis eq. 2-48)."""
    height = positive("height", height, "m")
    period = positive("period", period, "s")
    return rho * g**2 * height**2 * period * crest_width / (32.0 * np.pi)  # (2-48)


def wave_power_shallow(height, depth, rho=RHO_SEAWATER, g=GRAVITY, crest_width=1.0):
    """Shallow-water wave power P = ρ g^{3/2} H² h^{1/2} b / 8 [W] (thesis eq. 2-49)."""
    height = positive("height", height, "m")
    depth = positive("depth", depth, "m")
    return rho * g**1.5 * height**2 * np.sqrt(depth) * crest_width / 8.0  # (2-49)
