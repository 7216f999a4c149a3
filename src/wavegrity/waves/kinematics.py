"""Water-particle kinematics of a progressive Airy wave (thesis §2.1-2.3).

Right-travelling wave of height H [m], angular frequency ω [rad/s] and
wavenumber k [rad/m] in depth h [m]; x [m] along the wave, z [m] up from the
still-water level (z = 0 at SWL, z = −h at the sea floor), t [s].

Note on eq. (2-32): the thesis prints ``cosh[k(z+h)]`` in the vertical
velocity w. Differentiating the potential (2-23) in z gives ``sinh[k(z+h)]``,
which is also what its own displacement (2-34) integrates; we implement the
derivative (and test it: w at z = 0 equals ∂η/∂t, w = 0 at the sea floor).
"""

from __future__ import annotations

import numpy as np

from .regular import RegularWave

__all__ = [
    "surface_elevation",
    "velocity_potential",
    "particle_velocity",
    "particle_displacement",
    "particle_paths",
]


def _phase(wave: RegularWave, x, t):
    return wave.wavenumber * np.asarray(x, float) - wave.angular_frequency * np.asarray(t, float)


def surface_elevation(wave: RegularWave, x, t):
    """Free-surface elevation η(x, t) = (H/2) cos(kx − ωt) [m] (thesis eq. 2-18)."""
    return 0.5 * wave.height * np.cos(_phase(wave, x, t))  # (2-18)


def velocity_potential(wave: RegularWave, x, z, t):
    """Velocity potential φ(x, z, t) [m²/s] (thesis eq. 2-23).

    φ = (H/2)(g/ω) cosh[k(z+h)]/cosh(kh) · sin(kx − ωt).
    """
    k, h = wave.wavenumber, wave.depth
    z = np.asarray(z, float)
    # cosh[k(z+h)]/cosh(kh) = exp(kz)·(1+e^{-2k(z+h)})/(1+e^{-2kh}), overflow-free.
    depth_factor = np.exp(k * z) * (1 + np.exp(-2 * k * (z + h))) / (1 + np.exp(-2 * k * h))
    return 0.5 * wave.height * wave.g / wave.angular_frequency * depth_factor * np.sin(_phase(wave, x, t))  # (2-23)


def _cosh_sinh_ratios(wave: RegularWave, z):
    """cosh[k(z+h)]/sinh(kh) and sinh[k(z+h)]/sinh(kh), overflow-free for large kh."""
    k, h = wave.wavenumber, wave.depth
    z = np.asarray(z, float)
    e_zh = np.exp(-2 * k * (z + h))
    den = -np.expm1(-2 * k * h)  # 1 - e^{-2kh}
    base = np.exp(k * z) / den
    return base * (1 + e_zh), base * (-np.expm1(-2 * k * (z + h)))


def particle_velocity(wave: RegularWave, x, z, t):
    """Particle velocity (u, w) [m/s] (thesis eqs. 2-31, 2-32).

    u = Hω cosh[k(z+h)]/(2 sinh kh) cos(kx − ωt)   (2-31)
    w = Hω sinh[k(z+h)]/(2 sinh kh) sin(kx − ωt)   (2-32, corrected: see module note)
    """
    ch, sh = _cosh_sinh_ratios(wave, z)
    amp = 0.5 * wave.height * wave.angular_frequency
    th = _phase(wave, x, t)
    return amp * ch * np.cos(th), amp * sh * np.sin(th)  # (2-31), (2-32)


def particle_displacement(wave: RegularWave, x0, z0, t):
    """Displacement (ξ, ζ) [m] of a particle about its mean position (x0, z0).

    ξ = −H cosh[k(z0+h)]/(2 sinh kh) sin(kx0 − ωt)   (2-33)
    ζ =  H sinh[k(z0+h)]/(2 sinh kh) cos(kx0 − ωt)   (2-34)
    """
    ch, sh = _cosh_sinh_ratios(wave, z0)
    th = _phase(wave, x0, t)
    return -0.5 * wave.height * ch * np.sin(th), 0.5 * wave.height * sh * np.cos(th)  # (2-33), (2-34)


def particle_paths(wave: RegularWave, x0, z0, n_points: int = 73):
    """Closed orbits of particles about mean points (x0, z0) over one period (2-35, 2-36).

    Parameters
    ----------
    wave : RegularWave
    x0, z0 : array_like
        Mean positions [m] (broadcast together), z0 in [−h, 0].
    n_points : int
        Samples over one period.

    Returns
    -------
    x, z : ndarray
        Particle positions [m], shape ``broadcast(x0, z0).shape + (n_points,)``.
    """
    x0, z0 = np.broadcast_arrays(np.asarray(x0, float), np.asarray(z0, float))
    t = np.linspace(0.0, wave.period, n_points)
    xi, zeta = particle_displacement(wave, x0[..., None], z0[..., None], t)
    return x0[..., None] + xi, z0[..., None] + zeta  # r = ξ i + ζ k  (2-35, 2-36)
