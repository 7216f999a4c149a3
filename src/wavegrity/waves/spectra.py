"""Wave spectra, spectral moments and the energy flux of irregular seas.

Forms after IEC TS 62600-2:2019 (and IEC TS 62600-101), in terms of the
significant wave height H_m0 [m] and the peak period T_p [s], frequency f [Hz],
density S(f) [m²/Hz]:

- Pierson–Moskowitz (Bretschneider form):
  S_PM(f) = (5/16) H_m0² f_p⁴ f⁻⁵ exp(−(5/4)(f_p/f)⁴), f_p = 1/T_p;
- JONSWAP: S_J(f) = C(γ) S_PM(f) γ^r, r = exp(−(f − f_p)²/(2σ² f_p²)),
  σ = 0.07 for f ≤ f_p and 0.09 above, with C(γ) the normalisation computed
  by quadrature so that ∫₀^∞ S_J df = H_m0²/16 exactly (to 1e-10) for every
  admissible γ. Goda's approximation C(γ) ≈ 1 − 0.287 ln γ, used before
  2026-12-14, returns H_m0 within 0.13 % for 1 ≤ γ ≤ 5 but 0.47 m for 0.6 m
  at γ = 20 and negative densities past γ = e^(1/0.287) ≈ 32.6; it is
  available as :func:`goda_normalisation` for comparison only.
  Admissible range: 1 ≤ γ ≤ 20 (:data:`GAMMA_MAX`; DNV-RP-C205 §3.5.5 gives
  γ between 1 and 7 for measured seas; 20 bounds the swell-like spectra of
  the literature). Outside it :class:`~wavegrity.errors.InputError`.

From H_m0 and the energy period T_e instead of T_p: T_p = T_e / α(γ), with
α(γ) = T_e/T_p of the spectral shape computed by quadrature (α = 0.8571 for
Pierson–Moskowitz), not a fitted constant.

Moments m_n = ∫ fⁿ S(f) df; H_m0 = 4√m0; T_e = m_{−1}/m0; T_p = 1/f at
the maximum of S. Energy flux J = ρ g ∫ S(f) c_g(f, h) df [W/m] at finite
depth; in deep water J = ρ g² H_m0² T_e / (64π).
"""

from __future__ import annotations

import csv
import io
from pathlib import Path

import numpy as np
import xarray as xr

from .._validation import positive
from ..constants import GRAVITY, RHO_SEAWATER
from ..errors import InputError
from ..memo import CACHE
from .dispersion import group_velocity

__all__ = [
    "pierson_moskowitz",
    "jonswap",
    "energy_to_peak_ratio",
    "peak_period_from_energy_period",
    "read_spectrum_csv",
    "spectral_moment",
    "significant_height",
    "energy_period",
    "peak_period",
    "energy_flux",
    "energy_flux_deep",
    "spectrum_dataarray",
    "SIGMA_A",
    "SIGMA_B",
    "GAMMA_MAX",
    "check_gamma",
    "goda_normalisation",
]

SIGMA_A = 0.07
SIGMA_B = 0.09
#: Largest admissible JONSWAP peak enhancement factor γ [-].
GAMMA_MAX = 20.0


def check_gamma(gamma, name: str = "gamma") -> float:
    """γ as a float, or InputError unless 1 ≤ γ ≤ :data:`GAMMA_MAX`."""
    gamma = positive(name, gamma)
    if not 1.0 <= gamma <= GAMMA_MAX:
        raise InputError(
            f"{name} must be between 1 and {GAMMA_MAX:g} (the JONSWAP peak enhancement; DNV-RP-C205), got {gamma:g}"
        )
    return float(gamma)


def goda_normalisation(gamma: float) -> float:
    """Goda's approximate JONSWAP normalisation C(γ) ≈ 1 − 0.287 ln γ (for comparison; not used)."""
    return 1.0 - 0.287 * np.log(gamma)


def _shape(f, fp, gamma):
    """S_PM/H_m0² · γ^r for H_m0 = 1 (unnormalised), vectorised over f [Hz] > 0."""
    f = np.asarray(f, float)
    out = np.zeros_like(f)
    pos = f > 0
    x = f[pos]
    with np.errstate(over="ignore", under="ignore", divide="ignore", invalid="ignore"):
        u = fp / x
        # fp⁴ f⁻⁵ = u⁴/f with u = fp/f; below f = fp/30 the density is exp(−1.25·30⁴) = 0 in floating point
        pm = np.where(u > 30.0, 0.0, 5.0 / 16.0 * u**4 / x * np.exp(-1.25 * np.minimum(u, 30.0) ** 4))
        if gamma != 1.0:
            sigma = np.where(x <= fp, SIGMA_A, SIGMA_B)
            r = np.exp(-((x / fp - 1.0) ** 2) / (2 * sigma**2))
            pm = pm * gamma**r
    out[pos] = pm
    return out


def _integral(fun) -> float:
    """∫_0^∞ of a spectral shape with f_p = 1, split at the peak, to ~1e-12 relative."""
    # heavy: scipy.integrate adds ~0.3 s to every command's start; only the normalisation (cached) needs it
    from scipy.integrate import quad

    kw = dict(limit=400, epsabs=0.0, epsrel=1e-12)
    return quad(fun, 0.05, 1.0, **kw)[0] + quad(fun, 1.0, 10.0, **kw)[0] + quad(fun, 10.0, np.inf, **kw)[0]


def _shape_m0(gamma: float) -> float:
    """∫ of the unit spectral shape of peak enhancement γ (peak at 1 Hz), by quadrature, kept in the
    process's cache."""
    fp = 1.0

    def f(x):
        return float(_shape(np.array([x]), fp, gamma)[0])

    return CACHE.get("spectral_shape", ("m0", float(gamma)), lambda: _integral(f))


def pierson_moskowitz(frequency, hm0, tp):
    """Pierson–Moskowitz spectral density S(f) [m²/Hz] (IEC TS 62600-2); f [Hz], H_m0 [m], T_p [s]."""
    hm0 = positive("hm0", hm0, "m")
    tp = positive("tp", tp, "s")
    with np.errstate(over="ignore"):
        factor = np.float64(hm0) ** 2
    return _scaled(factor, _shape(frequency, 1.0 / tp, 1.0), "hm0", hm0)


def jonswap(frequency, hm0, tp, gamma: float = 3.3, normalize: bool = False):
    """JONSWAP spectral density S(f) [m²/Hz] (IEC TS 62600-2), σa = 0.07, σb = 0.09.

    ``gamma`` peak enhancement 1 ≤ γ ≤ 20; the density is normalised by quadrature so that
    ∫₀^∞ S df = H_m0²/16 exactly for every γ (``normalize`` is kept for compatibility: it is
    always so). Never negative.
    """
    hm0 = positive("hm0", hm0, "m")
    tp = positive("tp", tp, "s")
    gamma = check_gamma(gamma)
    with np.errstate(over="ignore"):
        factor = np.float64(hm0) ** 2 / (16.0 * _shape_m0(gamma))  # m0 = H²/16 exactly
    s = _scaled(factor, _shape(frequency, 1.0 / tp, gamma), "hm0", hm0)
    return s


def _scaled(factor, shape, name, value):
    """factor · shape, refusing an overflow (InputError naming the parameter)."""
    with np.errstate(over="ignore", invalid="ignore"):
        s = np.float64(factor) * shape
    if not (np.isfinite(factor) and np.all(np.isfinite(s))):
        raise InputError(f"{name} = {value:g} is out of range: the spectral density overflows")
    return s


def energy_to_peak_ratio(gamma: float = 1.0) -> float:
    """α(γ) = T_e / T_p of the spectral shape, by quadrature (0.8571 for Pierson–Moskowitz), kept in
    the process's cache."""
    fp = 1.0

    def f(x):
        return float(_shape(np.array([x]), fp, gamma)[0])

    return CACHE.get(
        "spectral_shape", ("te/tp", float(gamma)), lambda: _integral(lambda x: f(x) / x) / _integral(f) * fp
    )


def peak_period_from_energy_period(te, gamma: float = 1.0):
    """T_p [s] of the spectrum with energy period ``te`` [s] and peak enhancement γ (1: Pierson–Moskowitz)."""
    return positive("te", te, "s") / energy_to_peak_ratio(check_gamma(gamma))


def read_spectrum_csv(path: str | Path) -> tuple[np.ndarray, np.ndarray]:
    """Read a user spectrum: CSV with columns frequency [Hz], density [m²/Hz] (header optional).

    Frequencies must be positive and strictly increasing, densities finite and ≥ 0.
    """
    from ..io import read_text  # heavy optional dependency: wavegrity.io (xarray), only to read a file

    path = Path(path)
    text = read_text(path, "spectrum file")
    rows = []
    for i, row in enumerate(csv.reader(io.StringIO(text, newline=""))):
        if not row or row[0].strip().startswith("#"):
            continue
        try:
            rows.append((float(row[0]), float(row[1])))
        except (ValueError, IndexError):
            if i == 0:
                continue  # header
            raise InputError(f"spectrum file {path}: line {i + 1} is not 'frequency, density': {row!r}") from None
    if len(rows) < 1:
        raise InputError(f"spectrum file {path} holds no data")
    f, s = np.array(rows).T
    if not np.all(np.isfinite(f)) or np.any(f <= 0) or np.any(np.diff(f) <= 0):
        raise InputError(f"spectrum file {path}: frequencies must be finite, > 0 Hz and strictly increasing")
    if np.any(~np.isfinite(s)) or np.any(s < 0):
        raise InputError(f"spectrum file {path}: densities must be finite and >= 0 m²/Hz")
    return f, s


def _bin_widths(frequency):
    f = np.asarray(frequency, float)
    if f.size == 1:
        raise InputError(
            "a one-line spectrum needs its bin width: use a uniform grid of at least two frequencies, or pass df"
        )
    edges = np.concatenate([[f[0] - 0.5 * (f[1] - f[0])], 0.5 * (f[1:] + f[:-1]), [f[-1] + 0.5 * (f[-1] - f[-2])]])
    return np.diff(edges)


def spectral_moment(frequency, density, n: int):
    """m_n = Σ fⁿ S(f) Δf over the (uniform or not) frequency grid [m²·Hzⁿ] (midpoint bins)."""
    f = np.asarray(frequency, float)
    return float(np.sum(f**n * np.asarray(density, float) * _bin_widths(f)))


def significant_height(frequency, density):
    """H_m0 = 4 √m0 [m]."""
    return 4.0 * np.sqrt(spectral_moment(frequency, density, 0))


def energy_period(frequency, density):
    """T_e = m_{−1} / m0 [s]; InputError for a spectrum that is zero on its whole grid."""
    m0 = spectral_moment(frequency, density, 0)
    if not m0 > 0:
        f = np.asarray(frequency, float)
        raise InputError(
            f"the spectrum is zero on its whole frequency grid ({f.min():.4g} to {f.max():.4g} Hz): its peak lies outside the grid or H_m0 underflows"
        )
    return spectral_moment(frequency, density, -1) / m0


def peak_period(frequency, density):
    """T_p = 1 / f at the largest density [s]."""
    return 1.0 / float(np.asarray(frequency)[int(np.argmax(density))])


def energy_flux(frequency, density, depth, rho=RHO_SEAWATER, g=GRAVITY):
    """J = ρ g Σ S(f) c_g(f, h) Δf [W/m] at depth h [m] (inf for deep water)."""
    rho = positive("rho", rho, "kg/m^3")
    g = positive("g", g, "m/s^2")
    f = np.asarray(frequency, float)
    cg = group_velocity(2 * np.pi * f, depth, g)
    with np.errstate(over="ignore", invalid="ignore"):
        j = float(rho * g * np.sum(np.asarray(density, float) * cg * _bin_widths(f)))
    if not np.isfinite(j):
        raise InputError(
            f"the energy flux overflows (rho = {rho:g} kg/m^3, g = {g:g} m/s^2, H_m0 = {4 * np.sqrt(max(spectral_moment(f, density, 0), 0)):.4g} m)"
        )
    return j


def energy_flux_deep(hm0, te, rho=RHO_SEAWATER, g=GRAVITY):
    """Deep-water energy flux J = ρ g² H_m0² T_e / (64π) [W/m]."""
    return rho * g**2 * positive("hm0", hm0, "m") ** 2 * positive("te", te, "s") / (64 * np.pi)


def spectrum_dataarray(frequency, density, **attrs) -> xr.DataArray:
    """The spectrum as a DataArray over ``frequency`` [Hz] with units."""
    return xr.DataArray(
        np.asarray(density, float),
        dims=("frequency",),
        coords={"frequency": ("frequency", np.asarray(frequency, float), {"units": "Hz", "long_name": "frequency"})},
        name="density",
        attrs={"units": "m^2/Hz", "long_name": "wave spectral density S(f)", **attrs},
    )
