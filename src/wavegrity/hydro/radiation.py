"""Radiation memory for the Cummins equation: impulse response, Kramers–Kronig, modal fit.

The time-domain equation of motion (Cummins 1962) is

    (M + A∞) q̈ + μ(t) + C q = F(t),   μ_i(t) = Σ_j ∫₀ᵗ K_ij(t − τ) q̇_j(τ) dτ,

with the radiation impulse response (retardation function)

    K(t) = (2/π) ∫₀^∞ B(ω) cos(ωt) dω                               (1)

and, conversely (Ogilvie 1964),

    A(ω) = A∞ − (1/ω) ∫₀^∞ K(t) sin(ωt) dt,   B(ω) = ∫₀^∞ K(t) cos(ωt) dt.   (2)

So the radiation impedance is the one-sided Fourier transform of K:

    Z(ω) = ∫₀^∞ K(t) e^{−iωt} dt = B(ω) + iω (A(ω) − A∞).              (3)

The convolution is carried by extra states: each kernel K_ij is fitted by a
sum of damped complex exponentials (modes)

    K_ij(t) ≈ Σ_k Re(r_k e^{λ_k t}),   Re λ_k < 0,

so μ_i = Σ_k Re(r_k z_k) with ż_k = λ_k z_k + q̇_j, z_k(0) = 0 (one complex
state, two real states, per mode). The Laplace transform of one mode on the
imaginary axis is ½[r/(iω − λ) + r̄/(iω − λ̄)].

Matrices are indexed ``[influenced i, radiating j]`` (force row, motion
column), frequency or time first: ``damping`` (n_ω, n, n), ``K`` (n_t, n, n).
Note that Capytaine's datasets and :mod:`wavegrity.hydro.dataset` store
``[omega, radiating, influenced]``: transpose the last two axes on the way in.
SI throughout: ω [rad/s], t [s], B [N·s/m, N·s, N·m·s], A [kg, kg·m, kg·m²],
K [N/(m·s), N/s, N·m/s].

Quadrature. Both transforms integrate the piecewise-linear interpolant of the
sampled function *exactly* against the oscillating factor (the trapezoid
rule's model of the integrand, "Filon-trapezoid"), so the result has no
aliasing when ωt or tω spans many periods per grid interval; at t = 0 (ω → 0)
it is the ordinary trapezoid rule. Truncation in (1): B is taken as 0 above
the last frequency ω_max and linear from 0 at ω = 0 to B(ω_min) below the
first one (as given if ``omega[0] == 0``); in (2) K is taken as 0 beyond the
last time. See ``docs/radiation.md`` for the effect of both.

References: W. E. Cummins, "The impulse response function and ship motions",
Schiffstechnik 9 (1962); T. F. Ogilvie, "Recent progress toward the
understanding and prediction of ship motions", 5th Symp. Naval Hydrodynamics
(1964); R. Taghipour, T. Perez, T. Moan, "Hybrid frequency–time domain models
for dynamic response analysis of marine structures", Ocean Eng. 35 (2008);
S.-Y. Kung, "A new identification and model reduction algorithm via singular
value decomposition" (1978), the Hankel-SVD realization used here.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from ..errors import InputError

__all__ = [
    "impulse_response",
    "added_mass_from_impulse",
    "infinite_frequency_added_mass",
    "InfiniteFrequencyAddedMass",
    "RadiationModes",
    "fit_radiation_modes",
    "default_time_grid",
    "convolution_reference",
]

#: Pairs whose kernel peak is below this fraction of the largest diagonal peak are not fitted.
NEGLIGIBLE_PAIR = 1e-6
#: A diagonal B below −NEGATIVE_DAMPING_TOL · max|B_ii| is refused as unphysical (noise allowance).
NEGATIVE_DAMPING_TOL = 1e-3
#: Default time grid: Δt = π / (DT_PER_NYQUIST · ω_max).
DT_PER_NYQUIST = 4
#: Default time grid: t_max is where every kernel stays below DECAY · max|K| (see :func:`default_time_grid`).
DECAY = 1e-3


# ---------------------------------------------------------------- checks


def _omega(omega, name: str = "omega") -> np.ndarray:
    try:
        w = np.asarray(omega, dtype=float)
    except (TypeError, ValueError) as exc:
        raise InputError(f"{name} must be an array of frequencies [rad/s], got {omega!r}") from exc
    if w.ndim != 1 or w.size < 2:
        raise InputError(f"{name} must be a 1-D array of at least 2 frequencies [rad/s], got shape {w.shape}")
    if not np.all(np.isfinite(w)):
        raise InputError(f"{name} must be finite [rad/s], got {w[~np.isfinite(w)][0]}")
    if w[0] < 0:
        raise InputError(f"{name} must be >= 0 rad/s, got {w[0]:.6g}")
    d = np.diff(w)
    if np.any(d <= 0):
        k = int(np.flatnonzero(d <= 0)[0])
        raise InputError(
            f"{name} must be strictly increasing [rad/s], got {w[k]:.6g} then {w[k + 1]:.6g} at index {k + 1}"
        )
    return w


def _time(t, name: str = "t", min_size: int = 2) -> np.ndarray:
    try:
        tt = np.asarray(t, dtype=float)
    except (TypeError, ValueError) as exc:
        raise InputError(f"{name} must be an array of times [s], got {t!r}") from exc
    if tt.ndim != 1 or tt.size < min_size:
        raise InputError(f"{name} must be a 1-D array of at least {min_size} time(s) [s], got shape {tt.shape}")
    if not np.all(np.isfinite(tt)):
        raise InputError(f"{name} must be finite [s], got {tt[~np.isfinite(tt)][0]}")
    if tt[0] < 0:
        raise InputError(f"{name} must start at t >= 0 s, got {tt[0]:.6g}")
    d = np.diff(tt)
    if np.any(d <= 0):
        k = int(np.flatnonzero(d <= 0)[0])
        raise InputError(
            f"{name} must be strictly increasing [s], got {tt[k]:.6g} then {tt[k + 1]:.6g} at index {k + 1}"
        )
    return tt


def _matrices(name: str, value, n_first: int, first: str, unit: str, n: int | None = None) -> np.ndarray:
    """(n_first, n, n) float array from (n_first, n, n) or (n_first,) (one dof)."""
    try:
        a = np.asarray(value, dtype=float)
    except (TypeError, ValueError) as exc:
        raise InputError(f"{name} must be a real array [{unit}], got {type(value).__name__}") from exc
    if a.ndim == 1:
        a = a[:, None, None]
    if a.ndim != 3 or a.shape[1] != a.shape[2]:
        raise InputError(f"{name} must have shape ({first}, n, n) or ({first},) [{unit}], got {np.shape(value)}")
    if a.shape[0] != n_first:
        raise InputError(f"{name} has {a.shape[0]} entries along its first axis but {first} has {n_first}")
    if n is not None and a.shape[1] != n:
        raise InputError(f"{name} is {a.shape[1]}x{a.shape[1]} but the other inputs have n = {n} dofs")
    if not np.all(np.isfinite(a)):
        raise InputError(f"{name} must be finite [{unit}], got {a[~np.isfinite(a)][0]}")
    return a


def _square(name: str, value, n: int, unit: str) -> np.ndarray:
    try:
        a = np.asarray(value, dtype=float)
    except (TypeError, ValueError) as exc:
        raise InputError(f"{name} must be a real array [{unit}], got {type(value).__name__}") from exc
    if a.ndim == 0 and n == 1:
        a = a.reshape(1, 1)
    if a.shape != (n, n):
        raise InputError(f"{name} must have shape ({n}, {n}) [{unit}], got {a.shape}")
    if not np.all(np.isfinite(a)):
        raise InputError(f"{name} must be finite [{unit}], got {a[~np.isfinite(a)][0]}")
    return a


def _check_damping(b: np.ndarray, omega: np.ndarray, name: str = "damping") -> None:
    n = b.shape[1]
    for i in range(n):
        d = b[:, i, i]
        scale = float(np.max(np.abs(d)))
        bad = d < -NEGATIVE_DAMPING_TOL * scale
        if np.any(bad):
            k = int(np.flatnonzero(bad)[0])
            raise InputError(
                f"{name}[:, {i}, {i}] (diagonal radiation damping) must be >= 0 N*s/m beyond noise "
                f"(-{NEGATIVE_DAMPING_TOL:g} of its peak), got {d[k]:.6g} at omega = {omega[k]:.6g} rad/s"
            )


# ---------------------------------------------------------------- quadrature kernels


def _sinc(x: np.ndarray) -> np.ndarray:
    """sin(x)/x."""
    return np.sinc(x / np.pi)


def _g(x: np.ndarray) -> np.ndarray:
    """(sin x − x cos x)/x³, with its series below |x| = 0.05."""
    x = np.asarray(x, float)
    out = np.empty_like(x)
    small = np.abs(x) < 0.05
    xs = x[small]
    x2 = xs * xs
    out[small] = 1.0 / 3.0 - x2 / 30.0 + x2 * x2 / 840.0
    xl = x[~small]
    out[~small] = (np.sin(xl) - xl * np.cos(xl)) / xl**3
    return out


def _filon_weights(nodes: np.ndarray, s: np.ndarray, kind: str) -> np.ndarray:
    """W (n_s, n_nodes) so that W @ f = ∫ f̃(x) cos(s x) dx (kind 'cos') or sin (kind 'sin'),
    f̃ the piecewise-linear interpolant of f on ``nodes``, integral over [nodes[0], nodes[-1]].

    On one segment with midpoint c, half-width h, f̃ = f_m + σ (x − c):
      ∫ cos(sx) = 2h f_m cos(cs) sinc(hs) − 2 σ h³ s sin(cs) g(hs)
      ∫ sin(sx) = 2h f_m sin(cs) sinc(hs) + 2 σ h³ s cos(cs) g(hs)
    """
    c = 0.5 * (nodes[1:] + nodes[:-1])
    h = 0.5 * (nodes[1:] - nodes[:-1])
    cs = s[:, None] * c[None, :]
    hs = s[:, None] * h[None, :]
    sinc = _sinc(hs)
    gg = _g(hs) * s[:, None] * h[None, :] ** 3
    if kind == "cos":
        p = 2 * h[None, :] * np.cos(cs) * sinc
        q = -2 * np.sin(cs) * gg
    else:
        p = 2 * h[None, :] * np.sin(cs) * sinc
        q = 2 * np.cos(cs) * gg
    # f_m = (f_a + f_b)/2, σ = (f_b − f_a)/(2h): distribute to the nodes.
    qa = q / (2 * h[None, :])
    w = np.zeros((s.size, nodes.size))
    w[:, :-1] += 0.5 * p - qa
    w[:, 1:] += 0.5 * p + qa
    return w


# ---------------------------------------------------------------- transforms


def _taper_window(omega: np.ndarray, taper: float | None) -> np.ndarray:
    if taper is None or taper == 0:
        return np.ones_like(omega)
    if not (0 < taper <= 1):
        raise InputError(f"taper must be a fraction of the band in (0, 1], got {taper!r}")
    w_max = omega[-1]
    w0 = w_max * (1 - taper)
    x = np.clip((omega - w0) / (w_max - w0), 0.0, 1.0)
    return 0.5 * (1 + np.cos(np.pi * x))


def impulse_response(omega, damping, t, *, taper: float | None = None) -> np.ndarray:
    """Radiation impulse response K(t) = (2/π) ∫₀^∞ B(ω) cos(ωt) dω [N/(m·s) …].

    ``omega`` (n_ω,) strictly increasing, ≥ 0 [rad/s]; ``damping`` B (n_ω, n, n)
    ``[ω, influenced, radiating]`` [N·s/m, N·s, N·m·s] or (n_ω,) for one dof;
    ``t`` (n_t,) increasing, ≥ 0 [s]. Returns K (n_t, n, n) (always 3-D).

    Quadrature: the piecewise-linear interpolant of B is integrated exactly
    against cos(ωt) (trapezoid rule at t = 0, no aliasing at large t).
    Truncation: B = 0 above ω_max = ``omega[-1]``; below ``omega[0]`` B is
    linear from 0 at ω = 0 (a point (0, 0) is prepended unless ``omega[0] == 0``).
    ``taper`` (fraction f of the band, optional): B is multiplied by the cosine
    window ½(1 + cos(π (ω − ω₀)/(ω_max − ω₀))) on [ω₀, ω_max], ω₀ = (1 − f) ω_max,
    which removes the 1/t ringing at ω_max caused by a B(ω_max) ≠ 0 at the cost
    of altering B near ω_max. Default: no taper.
    """
    w = _omega(omega)
    b = _matrices("damping", damping, w.size, "omega", "N*s/m")
    _check_damping(b, w)
    tt = _time(t, min_size=1)
    b = b * _taper_window(w, taper)[:, None, None]
    if w[0] > 0:
        w = np.concatenate([[0.0], w])
        b = np.concatenate([np.zeros((1,) + b.shape[1:]), b])
    n = b.shape[1]
    wts = _filon_weights(w, tt, "cos")
    k = (2 / np.pi) * (wts @ b.reshape(w.size, n * n))
    return k.reshape(tt.size, n, n)


def _sine_transform(k: np.ndarray, t: np.ndarray, omega: np.ndarray) -> np.ndarray:
    """∫ K(t) sin(ωt) dt over [t[0], t[-1]] (K piecewise linear), shape (n_ω, n, n)."""
    n = k.shape[1]
    wts = _filon_weights(t, omega, "sin")
    return (wts @ k.reshape(t.size, n * n)).reshape(omega.size, n, n)


def _check_k_t(k, t):
    tt = _time(t)
    kk = _matrices("K", k, tt.size, "t", "N/(m*s)")
    if tt[0] != 0:
        raise InputError(f"t must start at 0 s for the transforms of K, got t[0] = {tt[0]:.6g}")
    return kk, tt


def added_mass_from_impulse(K, t, omega, added_mass_inf) -> np.ndarray:
    """A(ω) = A∞ − (1/ω) ∫₀^∞ K(t) sin(ωt) dt (Ogilvie 1964) [kg, kg·m, kg·m²].

    ``K`` (n_t, n, n) or (n_t,) on ``t`` (n_t,) [s] starting at 0; ``omega``
    (n_ω,) > 0 [rad/s]; ``added_mass_inf`` A∞ (n, n) (scalar for one dof).
    Returns A (n_ω, n, n). K is taken as 0 beyond ``t[-1]``; the piecewise-linear
    interpolant of K is integrated exactly against sin(ωt).
    """
    kk, tt = _check_k_t(K, t)
    w = _omega(omega)
    if w[0] <= 0:
        raise InputError(f"omega must be > 0 rad/s for the added mass (1/omega), got {w[0]:.6g}")
    n = kk.shape[1]
    a_inf = _square("added_mass_inf", added_mass_inf, n, "kg")
    return a_inf[None] - _sine_transform(kk, tt, w) / w[:, None, None]


@dataclass(frozen=True)
class InfiniteFrequencyAddedMass:
    """A∞ estimated from A(ω) and K: ``value`` (n, n) [kg …] is the least-squares
    (plain mean over the grid) of A(ω) + (1/ω) ∫ K sin(ωt) dt; ``spread`` (n, n)
    its standard deviation over the grid and ``relative_spread`` (n, n) that divided by
    √(max_ω |A_ii| · max_ω |A_jj|), the measure of how well the Kramers–Kronig
    pair holds on the grid; ``samples`` (n_ω, n, n) the per-frequency estimates."""

    value: np.ndarray
    spread: np.ndarray
    relative_spread: np.ndarray
    samples: np.ndarray = field(repr=False)


def infinite_frequency_added_mass(
    omega, added_mass, damping, t=None, *, taper: float | None = None
) -> InfiniteFrequencyAddedMass:
    """A∞ from A(ω) and B(ω) through K (least squares over the grid, spread reported).

    ``omega`` (n_ω,) > 0 [rad/s]; ``added_mass`` A and ``damping`` B (n_ω, n, n)
    ``[ω, influenced, radiating]`` or (n_ω,); ``t`` (n_t,) from 0 [s] (default
    :func:`default_time_grid`). K = :func:`impulse_response` (B, t, taper) and
    A∞ ≈ mean_ω [A(ω) + (1/ω) ∫₀^{t_max} K sin(ωt) dt]. The B truncation at
    ω_max shifts A(ω) − A∞ by nearly a constant (2/π)∫_{ω_max}^∞ B/ω² dω at
    ω ≪ ω_max, which this estimate absorbs; a large ``spread`` means that
    A and B are not a Kramers–Kronig pair on this grid.
    """
    w = _omega(omega)
    if w[0] <= 0:
        raise InputError(f"omega must be > 0 rad/s for the added mass (1/omega), got {w[0]:.6g}")
    b = _matrices("damping", damping, w.size, "omega", "N*s/m")
    a = _matrices("added_mass", added_mass, w.size, "omega", "kg", n=b.shape[1])
    tt = default_time_grid(w, b, taper=taper) if t is None else _time(t)
    k = impulse_response(w, b, tt, taper=taper)
    samples = a + _sine_transform(k, tt, w) / w[:, None, None]
    value = samples.mean(axis=0)
    spread = samples.std(axis=0)
    d = np.max(np.abs(np.diagonal(a, axis1=1, axis2=2)), axis=0)
    scale = np.sqrt(np.outer(d, d))
    rel = np.divide(spread, scale, out=np.zeros_like(spread), where=scale > 0)
    return InfiniteFrequencyAddedMass(value=value, spread=spread, relative_spread=rel, samples=samples)


def default_time_grid(omega, damping, *, taper: float | None = None, decay: float = DECAY) -> np.ndarray:
    """The default time grid 0, Δt, …, t_max [s] for K.

    Δt = π / (4 ω_max): four samples per Nyquist interval of the band-limited K
    (B = 0 above ω_max), eight per period at ω_max.
    t_max: K is evaluated up to T = π/Δω (Δω the median frequency step: B
    sampled every Δω determines K on [0, π/Δω] only; later, K is dominated by
    the kinks of the piecewise-linear B, an echo that recurs at 2π/Δω), and
    t_max is 1.1 × the last time at which some |K_ij| is still ≥ ``decay``
    (1e-3) of √(max_t |K_ii| · max_t |K_jj|) (each diagonal kernel against its
    own peak), capped at T. If K never decays within T
    (truncated B ringing at ω_max, or a coarse grid), t_max = T.
    """
    w = _omega(omega)
    b = _matrices("damping", damping, w.size, "omega", "N*s/m")
    w_max = w[-1]
    dt = np.pi / (DT_PER_NYQUIST * w_max)
    dw = float(np.median(np.diff(w)))
    t_cap = np.pi / dw
    n_t = int(math.ceil(t_cap / dt)) + 1
    t = np.arange(n_t) * dt
    k = impulse_response(w, b, t, taper=taper)
    peak_diag = np.max(np.abs(np.diagonal(k, axis1=1, axis2=2)), axis=0)
    if not np.any(peak_diag > 0):
        raise InputError("damping is zero on the diagonal everywhere: there is no radiation memory to compute")
    scale = np.sqrt(np.outer(peak_diag, peak_diag))
    rel = np.abs(k) / np.where(scale > 0, scale, np.inf)[None]
    env = np.max(rel.reshape(n_t, -1), axis=1)
    above = np.flatnonzero(env >= decay)
    t_dec = t[above[-1]] if above.size else t[1]
    t_max = min(t_cap, max(1.1 * t_dec, t_dec + 2 * dt))
    return t[: int(np.searchsorted(t, t_max)) + 1]


# ---------------------------------------------------------------- modes


@dataclass
class RadiationModes:
    """Modal approximation of the radiation kernels, K_ij(t) ≈ Σ_{k: (i,j)} Re(r_k e^{λ_k t}).

    ``poles`` λ (m,) complex [1/s], Re λ < 0, Im λ ≥ 0 (one per conjugate pair;
    real poles have Im λ = 0 and real r); ``residues`` r (m,) complex [SI of K];
    ``influenced`` i, ``radiating`` j (m,) int, the pair each mode belongs to;
    ``n_dof`` n; ``order`` (n, n) int, the realization order used per pair (0: not fitted);
    ``fit_error`` (n, n) relative L2 error ‖K_fit − K‖/‖K‖ over the fit's time grid;
    ``impedance_error`` (n, n) relative L2 error over the frequency grid of the
    fitted impedance against B + iω(A − A∞) (or of its real part against B if A
    was not given). For a pair not fitted (negligible K, or left out of
    ``pairs``) both report the size of what was neglected relative to the
    diagonal, ‖X_ij‖/√(‖X_ii‖ ‖X_jj‖), instead of a meaningless 1;
    ``omega``, ``t`` the grids used. State equation per mode: ż = λ z + q̇_j,
    μ_i += Re(r z).
    """

    poles: np.ndarray
    residues: np.ndarray
    influenced: np.ndarray
    radiating: np.ndarray
    n_dof: int
    fit_error: np.ndarray
    impedance_error: np.ndarray
    order: np.ndarray
    omega: np.ndarray = field(repr=False)
    t: np.ndarray = field(repr=False)

    @property
    def n_modes(self) -> int:
        return int(self.poles.size)

    @property
    def n_states(self) -> int:
        """Real states the compiled integrator carries: 2 per mode."""
        return 2 * self.n_modes

    def kernel(self, t) -> np.ndarray:
        """K(t) of the modes, (n_t, n, n) [SI of K]; ``t`` (n_t,) ≥ 0 [s]."""
        tt = np.atleast_1d(np.asarray(t, float))
        out = np.zeros((tt.size, self.n_dof, self.n_dof))
        e = np.real(self.residues[None, :] * np.exp(self.poles[None, :] * tt[:, None]))
        np.add.at(out, (slice(None), self.influenced, self.radiating), e)
        return out

    def impedance(self, omega) -> np.ndarray:
        """Z(ω) = ∫₀^∞ K(t) e^{−iωt} dt of the modes, (n_ω, n, n) complex:
        Σ_k ½[r_k/(iω − λ_k) + r̄_k/(iω − λ̄_k)]; Re Z ≈ B(ω), Im Z ≈ ω(A(ω) − A∞)."""
        w = np.atleast_1d(np.asarray(omega, float))
        s = 1j * w[:, None]
        lam, r = self.poles[None, :], self.residues[None, :]
        z = 0.5 * (r / (s - lam) + np.conj(r) / (s - np.conj(lam)))
        out = np.zeros((w.size, self.n_dof, self.n_dof), complex)
        np.add.at(out, (slice(None), self.influenced, self.radiating), z)
        return out

    def passivity_margin(self, omega) -> float:
        """min over ``omega`` of the smallest eigenvalue of the Hermitian part of Z(ω),
        divided by max_ω of its largest: ≥ 0 if the fitted radiation absorbs energy at
        every frequency of the grid (a passive memory), < 0 if it would feed energy in."""
        z = self.impedance(omega)
        h = 0.5 * (z + np.conj(np.swapaxes(z, 1, 2)))
        ev = np.linalg.eigvalsh(h)
        top = float(np.max(ev))
        return float(np.min(ev)) / top if top > 0 else 0.0

    def as_arrays(self) -> np.ndarray:
        """(m, 6) float: Re λ, Im λ, Re r, Im r, influenced, radiating (for the compiled kernel)."""
        return np.column_stack(
            [
                self.poles.real,
                self.poles.imag,
                self.residues.real,
                self.residues.imag,
                self.influenced.astype(float),
                self.radiating.astype(float),
            ]
        )


def _era_poles(svd, order: int) -> np.ndarray:
    """Discrete poles z of the order-``order`` Hankel-SVD (Kung/ERA) realization."""
    u, s, vt, h1 = svd
    p = min(order, s.size)
    p = max(1, min(p, int(np.sum(s > s[0] * 1e-13))))
    inv = 1 / np.sqrt(s[:p])
    a_d = (inv[:, None] * (u[:, :p].T @ h1 @ vt[:p].T)) * inv[None, :]
    return np.linalg.eigvals(a_d)


def _modes_from_z(z: np.ndarray, dt: float) -> np.ndarray:
    """Discrete poles → continuous λ with Im λ ≥ 0 (one per pair), unstable ones reflected,
    Nyquist artefacts (negative real z) dropped."""
    lam = []
    for zz in z:
        if abs(zz) == 0:
            continue
        if abs(zz.imag) < 1e-12 * abs(zz) and zz.real < 0:
            continue  # a real negative z: (−1)^k, not a continuous mode
        if zz.imag < -1e-12 * abs(zz):
            continue  # the conjugate of a kept one
        ll = np.log(complex(zz)) / dt
        if abs(zz.imag) <= 1e-12 * abs(zz):
            ll = complex(ll.real, 0.0)
        if ll.real >= 0:
            ll = complex(-abs(ll.real) if ll.real != 0 else -1e-3 / dt, ll.imag)  # reflect into the left half-plane
        lam.append(ll)
    return np.array(lam, complex)


def _residues(lam: np.ndarray, t: np.ndarray, k: np.ndarray) -> np.ndarray:
    """Least-squares residues r of K(t) ≈ Σ Re(r e^{λt}) for given poles."""
    cols = []
    for ll in lam:
        e = np.exp(ll * t)
        cols.append(e.real)
        if ll.imag != 0:
            cols.append(-e.imag)
    a = np.column_stack(cols)
    scale = np.linalg.norm(a, axis=0)
    scale[scale == 0] = 1
    x, *_ = np.linalg.lstsq(a / scale, k, rcond=None)
    x = x / scale
    r = []
    i = 0
    for ll in lam:
        if ll.imag != 0:
            r.append(complex(x[i], x[i + 1]))
            i += 2
        else:
            r.append(complex(x[i], 0.0))
            i += 1
    return np.array(r, complex)


def _kernel_of(lam, r, t):
    return np.real(r[None, :] * np.exp(lam[None, :] * t[:, None])).sum(axis=1)


def _fit_pair(t: np.ndarray, k: np.ndarray, tol: float, max_order: int, omega_max: float):
    """Increase the realization order until the relative L2 error of K < tol (or max_order)."""
    dt = t[1] - t[0]
    norm = np.linalg.norm(k)
    # Decimate a long series toward ~400 samples for the Hankel matrix, but keep the
    # decimated Nyquist frequency above 2 ω_max so that no mode aliases; ≤ 200 columns.
    step = max(1, min(int(math.ceil(t.size / 400)), int(np.pi / (2 * omega_max * dt))))
    hs = k[::step]
    dts = dt * step
    nc = max(1, min(hs.size // 2, 200))
    h0 = np.lib.stride_tricks.sliding_window_view(hs[:-1], nc)
    h1 = np.lib.stride_tricks.sliding_window_view(hs[1:], nc)
    u, s, vt = np.linalg.svd(h0, full_matrices=False)
    svd = (u, s, vt, h1)
    best = None
    for p in range(1, max_order + 1):
        z = _era_poles(svd, p)
        lam = _modes_from_z(z, dts)
        if lam.size == 0:
            continue
        r = _residues(lam, t, k)
        err = float(np.linalg.norm(_kernel_of(lam, r, t) - k) / norm)
        if best is None or err < best[0] * (1 - 1e-9):
            best = (err, p, lam, r)
        if err < tol:
            break
    return best


def fit_radiation_modes(
    omega,
    damping,
    added_mass=None,
    added_mass_inf=None,
    t=None,
    tol: float = 0.02,
    max_order: int = 12,
    pairs=None,
    *,
    taper: float | None = None,
) -> RadiationModes:
    """Fit every non-negligible kernel K_ij by damped complex exponentials.

    ``omega`` (n_ω,) [rad/s]; ``damping`` B (n_ω, n, n) ``[ω, influenced, radiating]``
    or (n_ω,); ``added_mass`` A (same shape, optional, for the impedance error);
    ``added_mass_inf`` A∞ (n, n) (optional; estimated by
    :func:`infinite_frequency_added_mass` when A is given without it); ``t`` the
    time grid of K [s], uniform from 0 (default :func:`default_time_grid`);
    ``tol`` the target relative L2 error of K; ``max_order`` the largest
    realization order (real state dimension of the Hankel-SVD realization, so
    at most that many modes) per pair; ``pairs`` an iterable of (i, j) to fit
    (default: all pairs whose max|K_ij| ≥ 1e-6 max_i max|K_ii|); ``taper`` as in
    :func:`impulse_response`.

    Method per pair: K sampled on ``t`` → Hankel matrix → SVD → order-p
    realization (Kung 1978 / ERA) → discrete poles z → λ = ln z / Δt
    (unstable ones reflected to −|Re λ|, negative real z dropped) → residues by
    linear least squares on the full grid; p = 1, 2, … until the error < tol,
    keeping the best order seen.
    """
    w = _omega(omega)
    b = _matrices("damping", damping, w.size, "omega", "N*s/m")
    _check_damping(b, w)
    n = b.shape[1]
    a = None if added_mass is None else _matrices("added_mass", added_mass, w.size, "omega", "kg", n=n)
    if not (isinstance(tol, (int, float)) and 0 < tol < 1):
        raise InputError(f"tol must be a relative error in (0, 1), got {tol!r}")
    if not (isinstance(max_order, (int, np.integer)) and 1 <= max_order <= 200):
        raise InputError(f"max_order must be an integer in [1, 200], got {max_order!r}")
    if t is None:
        tt = default_time_grid(w, b, taper=taper)
    else:
        tt = _time(t)
        if tt[0] != 0:
            raise InputError(f"t must start at 0 s, got t[0] = {tt[0]:.6g}")
        d = np.diff(tt)
        if np.ptp(d) > 1e-9 * d.mean():
            raise InputError("t must be uniformly spaced for the realization fit [s]")
    k = impulse_response(w, b, tt, taper=taper)
    peak = np.max(np.abs(k), axis=0)
    diag_peak = float(np.max(np.diag(peak)))
    if pairs is None:
        todo = [
            (i, j) for i in range(n) for j in range(n) if peak[i, j] >= NEGLIGIBLE_PAIR * diag_peak and peak[i, j] > 0
        ]
    else:
        todo = []
        for pr in pairs:
            try:
                i, j = (int(x) for x in pr)
            except (TypeError, ValueError) as exc:
                raise InputError(f"pairs must be (influenced, radiating) index pairs, got {pr!r}") from exc
            if not (0 <= i < n and 0 <= j < n):
                raise InputError(f"pairs entry {pr!r} is outside 0..{n - 1}")
            todo.append((i, j))
    poles, res, inf_, rad = [], [], [], []
    fit_err = np.zeros((n, n))
    order = np.zeros((n, n), int)
    for i, j in todo:
        if peak[i, j] == 0:
            continue
        best = _fit_pair(tt, k[:, i, j], tol, max_order, float(w[-1]))
        if best is None:
            fit_err[i, j] = 1.0
            continue
        err, p, lam, r = best
        fit_err[i, j] = err
        order[i, j] = p
        poles.append(lam)
        res.append(r)
        inf_.append(np.full(lam.size, i))
        rad.append(np.full(lam.size, j))

    def cat(xs, dt):
        return np.concatenate(xs).astype(dt) if xs else np.zeros(0, dt)

    modes = RadiationModes(
        poles=cat(poles, complex),
        residues=cat(res, complex),
        influenced=cat(inf_, int),
        radiating=cat(rad, int),
        n_dof=n,
        fit_error=fit_err,
        impedance_error=np.zeros((n, n)),
        order=order,
        omega=w,
        t=tt,
    )
    z_fit = modes.impedance(w)
    if a is not None:
        if added_mass_inf is None:
            a_inf = infinite_frequency_added_mass(w, a, b, tt, taper=taper).value
        else:
            a_inf = _square("added_mass_inf", added_mass_inf, n, "kg")
        z_ref = b + 1j * w[:, None, None] * (a - a_inf[None])
    else:
        z_ref = b.astype(complex)
        z_fit = z_fit.real.astype(complex)
    modes.impedance_error = _pair_errors(z_fit, z_ref, order > 0)
    neglected = _pair_errors(np.zeros_like(k), k, order > 0)
    modes.fit_error = np.where(order > 0, fit_err, neglected)
    return modes


def _pair_errors(fit: np.ndarray, ref: np.ndarray, fitted: np.ndarray) -> np.ndarray:
    """Per pair: ‖fit − ref‖/‖ref‖ (L2 over the first axis) where ``fitted``; elsewhere the size
    of what was neglected, ‖ref_ij‖/√(‖ref_ii‖ ‖ref_jj‖)."""
    n = ref.shape[1]
    num = np.linalg.norm(fit - ref, axis=0)
    den = np.linalg.norm(ref, axis=0)
    diag = np.sqrt(np.outer(np.diag(den), np.diag(den)))
    den = np.where(fitted, den, diag)
    return np.divide(num, den, out=np.zeros((n, n)), where=den > 0)


def convolution_reference(K, t, v) -> np.ndarray:
    """μ_i(t_n) = Σ_j ∫₀^{t_n} K_ij(t_n − τ) v_j(τ) dτ by the trapezoid rule on a uniform grid.

    ``K`` (n_t, n, n) or (n_t,) sampled on ``t`` (n_t,) uniform from 0 [s];
    ``v`` (n_t, n) or (n_t,) the velocity on the same grid [m/s, rad/s].
    Returns μ (n_t, n) [N, N·m]. Direct O(n_t²) sum, for tests.
    """
    tt = _time(t)
    kk = _matrices("K", K, tt.size, "t", "N/(m*s)")
    n = kk.shape[1]
    vv = np.asarray(v, float)
    if vv.ndim == 1:
        vv = vv[:, None]
    if vv.shape != (tt.size, n):
        raise InputError(f"v must have shape ({tt.size}, {n}) [m/s], got {np.shape(v)}")
    d = np.diff(tt)
    if np.ptp(d) > 1e-9 * d.mean():
        raise InputError("t must be uniformly spaced for convolution_reference [s]")
    dt = d.mean()
    mu = np.zeros((tt.size, n))
    for m in range(1, tt.size):
        kr = kk[m::-1]  # K(t_m − τ_l), l = 0..m
        prod = np.einsum("lij,lj->li", kr, vv[: m + 1])
        mu[m] = dt * (prod.sum(axis=0) - 0.5 * (prod[0] + prod[-1]))
    return mu
