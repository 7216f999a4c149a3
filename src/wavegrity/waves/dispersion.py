"""The linear (Airy) dispersion relation and the quantities it fixes.

Thesis ch. 2, §2.2: ω² = g k tanh(k h) (2-24), λ = 2π/k (2-20, 2-25),
c = λ/T (2-22), deep-water (2-26) and shallow-water (2-28) limits, and the
three depth regimes by h/λ (boundaries 1/20 and 1/2, §2.2).

All functions are vectorised over numpy arrays and work in SI units:
angular frequency ω [rad/s], period T [s], depth h [m], wavenumber k [rad/m].
"""

from __future__ import annotations

import numpy as np

from .._validation import positive
from ..constants import GRAVITY
from ..errors import InputError, SolutionError

__all__ = [
    "wavenumber",
    "wavenumber_from_period",
    "angular_frequency",
    "angular_frequency_from_period",
    "wavelength",
    "deep_water_wavelength",
    "shallow_water_wavelength",
    "celerity",
    "group_velocity",
    "group_velocity_factor",
    "depth_regime",
    "SHALLOW_LIMIT",
    "DEEP_LIMIT",
]

#: h/λ at or below which water is shallow (thesis §2.2).
SHALLOW_LIMIT = 1.0 / 20.0
#: h/λ at or above which water is deep (thesis §2.2).
DEEP_LIMIT = 1.0 / 2.0

# Newton's method stops when the step is below this many ulps of kh; it is a
# convergence criterion, not an iteration count. _MAX_NEWTON only guards
# against a bug: from the Guo (2002) start Newton needs 2-4 steps everywhere.
_STEP_TOL = 4.0 * np.finfo(float).eps
_MAX_NEWTON = 60


def _solve_kh(y: np.ndarray) -> np.ndarray:
    """Solve x·tanh(x) = y for x = kh > 0, given y = ω²h/g > 0.

    Start: the explicit approximation of Guo (2002), Coastal Engineering
    45, 141-144, x₀ = y·(1 − exp(−y^(5/4)))^(−2/5), within 0.75 % for all y,
    exact in both limits (√y shallow, y deep). Then Newton's method on
    f(x) = x·tanh(x) − y, iterated until the step is at the level of the
    floating-point resolution of x. f is increasing on x > 0, so the root is
    unique.
    """
    y = np.asarray(y, dtype=float)
    # -expm1(-u) = 1 - exp(-u) without cancellation for small u; where y^(5/4) would
    # underflow (y < 1e-200) the shallow limit √y and where tanh(x) = 1 in floating point
    # (y > 20) the deep limit y are the start (and already the root to rounding).
    with np.errstate(divide="ignore", invalid="ignore", over="ignore", under="ignore"):
        guo = y / np.power(-np.expm1(-np.power(y, 1.25)), 0.4)
    x = np.where(y < 1e-200, np.sqrt(y), np.where(y > 20.0, y, guo))
    for _ in range(_MAX_NEWTON):
        t = np.tanh(x)
        f = x * t - y
        fprime = t + x * (1.0 - t * t)  # d/dx [x tanh x]; sech² = 1 - tanh²
        step = f / fprime
        x = x - step
        if np.all(np.abs(step) <= _STEP_TOL * x):
            return x
    raise SolutionError(  # pragma: no cover - unreachable from the Guo start
        "dispersion relation (2-24) did not converge; please report the inputs"
    )


def wavenumber(omega, depth, g: float = GRAVITY):
    """Wavenumber from the dispersion relation, any depth.

    Solves ω² = g k tanh(k h) (thesis eq. 2-24) to machine precision.

    Parameters
    ----------
    omega : float or array_like
        Angular frequency ω [rad/s], > 0.
    depth : float or array_like
        Water depth h [m], > 0. ``numpy.inf`` is accepted for deep water.
    g : float
        Gravitational acceleration [m/s²].

    Returns
    -------
    k : float or ndarray
        Wavenumber [rad/m], broadcast over ``omega`` and ``depth``.
    """
    omega = positive("omega", omega, "rad/s")
    g = positive("g", g, "m/s^2")
    depth_arr = np.asarray(depth, dtype=float)
    if np.any(np.isnan(depth_arr)) or np.any(depth_arr <= 0):
        positive("depth", np.where(np.isinf(depth_arr), 1.0, depth_arr), "m")
    omega, depth_arr = np.broadcast_arrays(np.asarray(omega, float), depth_arr)
    with np.errstate(over="ignore", under="ignore"):
        k_deep = np.array(omega**2 / g, dtype=float)  # (2-26): tanh(kh) -> 1
    finite = np.isfinite(depth_arr)
    k = k_deep.copy()
    if not np.all(np.isfinite(k_deep) & (k_deep > 0)):
        bad = float(np.asarray(omega)[~(np.isfinite(k_deep) & (k_deep > 0))].flat[0])
        raise InputError(
            f"omega = {bad:.6g} rad/s is out of range: ω²/g is not a finite positive number (overflow or underflow)"
        )
    if np.any(finite):
        with np.errstate(over="ignore", under="ignore"):
            y = k_deep[finite] * depth_arr[finite]  # ω²h/g
        if not np.all(np.isfinite(y) & (y > 0)):
            i = ~(np.isfinite(y) & (y > 0))
            raise InputError(
                f"depth = {float(depth_arr[finite][i].flat[0]):.6g} m with omega = {float(omega[finite][i].flat[0]):.6g} rad/s is out of range: ω²h/g is not a finite positive number (overflow or underflow)"
            )
        k[finite] = _solve_kh(y) / depth_arr[finite]  # (2-24)
    return float(k) if k.ndim == 0 else k


def angular_frequency_from_period(period):
    """ω = 2π/T [rad/s] (thesis eq. 2-21); ``period`` T [s] > 0."""
    period = positive("period", period, "s")
    return 2.0 * np.pi / period  # (2-21)


def wavenumber_from_period(period, depth, g: float = GRAVITY):
    """Wavenumber k [rad/m] for a wave of period T [s] in depth h [m] (2-21, 2-24)."""
    return wavenumber(angular_frequency_from_period(period), depth, g)


def angular_frequency(k, depth, g: float = GRAVITY):
    """Angular frequency ω = √(g k tanh(k h)) [rad/s] (thesis eq. 2-24).

    ``k`` wavenumber [rad/m] > 0, ``depth`` h [m] > 0 (inf for deep water).
    """
    k = positive("wavenumber", k, "rad/m")
    depth = np.asarray(depth, dtype=float)
    return np.sqrt(g * k * np.tanh(k * depth))  # (2-24)


def wavelength(period, depth, g: float = GRAVITY):
    """Wavelength λ = 2π/k [m] from the exact dispersion relation (2-20, 2-25).

    ``period`` T [s] > 0, ``depth`` h [m] > 0.
    """
    return 2.0 * np.pi / wavenumber_from_period(period, depth, g)  # (2-20)


def deep_water_wavelength(period, g: float = GRAVITY):
    """Deep-water wavelength λ₀ = g T²/(2π) [m] (thesis eq. 2-26); T [s]."""
    period = positive("period", period, "s")
    return g * period**2 / (2.0 * np.pi)  # (2-26)


def shallow_water_wavelength(period, depth, g: float = GRAVITY):
    """Shallow-water wavelength λ = √(g h) T [m] (thesis eq. 2-28); T [s], h [m]."""
    period = positive("period", period, "s")
    depth = positive("depth", depth, "m")
    return np.sqrt(g * depth) * period  # (2-28)


def celerity(period, depth, g: float = GRAVITY):
    """Phase velocity c = λ/T [m/s] (thesis eq. 2-22); T [s], h [m]."""
    return wavelength(period, depth, g) / np.asarray(period, float)  # (2-22)


def group_velocity_factor(kh):
    """n = ½ (1 + 2kh / sinh 2kh), the ratio c_g/c [-].

    Evaluated without overflow for large kh (n → ½) and without loss for small
    kh (n → 1). This is the bracket of the wave power (thesis eq. 2-47).
    """
    kh = np.asarray(kh, dtype=float)
    two = 2.0 * kh
    small = two < 1e-8  # 2x/sinh 2x = 1 - (2x)²/6 + ...: 1 to machine precision
    # Beyond 2kh = 700 the ratio is below 1e-300: clip so sinh cannot overflow.
    safe = np.where(small, 1.0, np.minimum(two, 700.0))
    ratio = np.where(small, 1.0, safe / np.sinh(safe))
    return 0.5 * (1.0 + ratio)


def group_velocity(omega, depth, g: float = GRAVITY):
    """Group velocity c_g = n·c [m/s], n = ½(1 + 2kh/sinh 2kh).

    The speed at which wave energy travels; with the energy density E/λ of
    (2-42) it gives the power (2-47): P = (E/λ)·c_g.

    ``omega`` ω [rad/s], ``depth`` h [m] (inf for deep water, c_g = c/2).
    """
    k = wavenumber(omega, depth, g)
    kh = k * np.asarray(depth, dtype=float)
    c = np.asarray(omega, float) / k
    return group_velocity_factor(kh) * c


def depth_regime(depth, wavelength_):
    """Relative-depth regime by h/λ (thesis §2.2): 'shallow', 'intermediate', 'deep'.

    h/λ ≤ 1/20 is shallow, h/λ ≥ 1/2 is deep, anything between intermediate.
    ``depth`` h [m], ``wavelength_`` λ [m]. Returns a str or an array of str.
    """
    ratio = np.asarray(depth, float) / np.asarray(wavelength_, float)
    out = np.where(ratio <= SHALLOW_LIMIT, "shallow", np.where(ratio >= DEEP_LIMIT, "deep", "intermediate"))
    return str(out) if out.ndim == 0 else out
