"""Time-domain simulation of a case, one configuration or a sweep (thesis §4.3, §4.4).

:func:`simulate` runs one case and returns an :class:`xarray.Dataset` with
the motion, the wave forces, the instantaneous power (4-1), the mean power
per wave period (4-2), the energy integrals and, for the tensegrity, the
joint-space motion (generators 1S2, 4S5, their rates, tie lengths LA, LB;
Figure 4-8). :func:`sweep` runs every combination of varied case keys in one
batch on the same compiled integrator.

Large motions (docs/large-motions.md): every run also reports the submerged
volume under the incident wave (time series, and its extremes with the
first times of full emergence and submersion when the hydrostatics or the
Froude–Krylov force are body-exact), the tie tensions (time series, maxima,
breaking time and tension against ``[ties] breaking_tension``), the end-stop
forces (time series, peak, time in contact, impacts) and the energy lost in
the end stops, apart from the absorbed power.

A run that diverges raises :class:`SimulationError`; the part of the result
already computed is in its ``partial`` attribute (the CLI writes it to
``--out``).
"""

from __future__ import annotations

import functools
import itertools
import math
import warnings
from typing import NamedTuple

import numpy as np
import xarray as xr

from ..cases import SCHEMA, Case, vary_values
from ..errors import InputError, SolutionError
from ..mechanism import XFrame, reverse_position, reverse_velocity
from ..resources import check_case
from ..waves import wave_power
from . import equations as eq
from . import tensegrity
from .integrators import (
    FAIL_LIMITS,
    FAIL_STEP,
    MAX_SUBSTEPS,
    MIN_STEP_FRACTION,
    PEAKS,
    STEP_STATS,
    integrate_batch,
    reference_solution,
)
from .model import ACTIVE, DOFS, ModelParameters, initial_state, system_parameters

__all__ = [
    "SimulationError",
    "NotSettledWarning",
    "simulate",
    "sweep",
    "time_grid",
    "check_stability",
    "stable_time_step",
    "parse_vary",
]

#: RK4 is stable for ω·dt up to about 2.8 on the imaginary axis; we keep a margin.
MAX_OMEGA_DT = 2.0


class SimulationError(SolutionError):
    """A run diverged; ``partial`` holds the result up to the failure."""

    def __init__(self, message: str, partial: xr.Dataset | None = None):
        super().__init__(message)
        self.partial = partial


class NotSettledWarning(UserWarning):
    """The per-period mean power has not settled by the end of the run."""


def stable_time_step(case: Case) -> float:
    """The case's time step, shortened if needed so that RK4 is stable (ω·dt ≤ 2) at the rest pose."""
    params = system_parameters(case)
    y0 = initial_state(params, case["simulation"]["start"])
    rate = check_stability(params, y0, 0.0)
    return min(case["simulation"]["time_step"], 0.95 * MAX_OMEGA_DT / rate)


def time_grid(period: float, time_step: float, duration: float) -> tuple[float, int, int]:
    """(dt, steps per period, total steps): dt ≤ the requested step, dividing the wave period.

    The run is extended to a whole number of steps covering ``duration``.
    """
    spp = max(1, math.ceil(period / time_step - 1e-9))
    dt = period / spp
    return dt, spp, max(1, math.ceil(duration / dt - 1e-9))


def linear_rates(params: ModelParameters, y0: np.ndarray, vector: np.ndarray | None = None) -> np.ndarray:
    """Eigenvalues [1/s] of the equations of motion linearised at ``y0`` without waves
    (numerical Jacobian of the compiled right-hand side; radiation modes included);
    ``vector`` replaces the parameter vector (default ``params.vector``)."""
    code = np.int64(eq.SYSTEMS[params.system])
    p = params.vector if vector is None else np.asarray(vector, float)
    n = params.n_state - eq.N_ENERGY
    active = list(ACTIVE[params.system])
    idx = active + [3 + i for i in active] + list(range(6, n))
    f0 = np.zeros(eq.N_FORCE)
    work = np.zeros(eq.N_WORK)
    modes = np.ascontiguousarray(params.modes, float).reshape(-1, 6)
    nm = np.int64(modes.shape[0])
    jac = np.empty((len(idx), len(idx)))
    scale = np.maximum(np.abs(y0[:n]), 1.0)
    for c, j in enumerate(idx):
        h = 1e-6 * scale[j]
        yp = y0.copy()
        ym = y0.copy()
        yp[j] += h
        ym[j] -= h
        dp = np.empty(y0.size)
        dm = np.empty(y0.size)
        eq.rhs(code, yp, p, f0, modes, nm, dp, work, True)
        eq.rhs(code, ym, p, f0, modes, nm, dm, work, True)
        jac[:, c] = (dp[idx] - dm[idx]) / (2 * h)
    return np.linalg.eigvals(jac)


def _engaged_end_stops(params: ModelParameters) -> np.ndarray | None:
    """The parameter vector with the end stops' stiffness and damping added to the PTO springs and
    dampers (both stops engaged), for the step-size check; None without end stops."""
    v = params.vector.copy()
    k, c = v[tensegrity.KSTOP], v[tensegrity.CSTOP]
    if not k > 0:
        return None
    if params.system == "heave":
        v[eq.HPTOK] += k
        v[eq.HPTO] += c
    elif params.system == "tensegrity":
        for name in ("pto_stiffness_2", "pto_stiffness_5"):
            v[eq.IDX[name]] += k
        for name in ("pto_2", "pto_5"):
            v[eq.IDX[name]] += c
    return v


def check_stability(params: ModelParameters, y0: np.ndarray, dt: float) -> float:
    """Raise InputError when dt is too large for RK4; return the highest rate ω_max [rad/s].

    The rate is the largest |eigenvalue| of the linearised equations at ``y0`` (stiffness,
    damping, PTO through the Jacobian, radiation modes, and the end stops as if engaged),
    or the highest excitation frequency.
    """
    lam = linear_rates(params, np.asarray(y0, float))
    rate = max(float(np.abs(lam).max()) if lam.size else 0.0, float(params.harmonics[:, 0].max()))
    why = ""
    engaged = _engaged_end_stops(params)
    if engaged is not None:
        lam_s = linear_rates(params, np.asarray(y0, float), engaged)
        rate_s = float(np.abs(lam_s).max()) if lam_s.size else 0.0
        if rate_s > rate:
            rate = rate_s
            why = f" (the end stops, pto.end_stop_stiffness = {params.vector[tensegrity.KSTOP]:g} N/m, when engaged)"
    if rate * dt > MAX_OMEGA_DT:
        raise InputError(
            f"simulation.time_step too large for stability: dt = {dt:.4g} s with a highest rate of {rate:.4g} rad/s{why} "
            f"needs dt <= {MAX_OMEGA_DT / rate:.4g} s"
        )
    return rate


def _settled(per_period: np.ndarray, ranges: np.ndarray, n: int, tol: float) -> bool:
    """Settled: over the last ``n`` periods the mean power spreads by ≤ ``tol`` (relative) and
    every coordinate's peak-to-peak excursion changes by ≤ ``tol`` (relative to the largest)."""
    ok = np.isfinite(per_period)
    per_period, ranges = per_period[ok], ranges[ok]
    if per_period.size < n:
        return False
    tail = per_period[-n:]
    scale = max(abs(float(np.mean(tail))), 1e-12)
    if (tail.max() - tail.min()) / scale > tol:
        return False
    r = ranges[-n:]
    spread = r.max(axis=0) - r.min(axis=0)
    return bool(np.all(spread <= tol * np.maximum(r.max(axis=0), 1e-12)))


#: Appended to a divergence of a run with body-exact hydrostatics and a linear Froude–Krylov force.
MIXED_LARGE_MOTION_HINT = (
    "; with hydro.hydrostatics = 'nonlinear' and a linear Froude–Krylov force the linear wave force keeps "
    "pushing a float that has left the water (docs/large-motions.md): set hydro.froude_krylov = 'nonlinear' too"
)


def _fail_message(
    code: int, t: float, system: str, tol: float | None = None, params: ModelParameters | None = None
) -> str:
    """The reason a run stopped at ``t`` [s]; ``params`` (optional) adds the hint of the model combination."""
    if code == FAIL_STEP:
        return (
            f"refused: the step control could not meet simulation.tolerance = {tol:g} at t = {t:.4g} s (the step fell below "
            f"{MIN_STEP_FRACTION:g} of simulation.time_step, or one output step needed more than {MAX_SUBSTEPS} substeps): the equations are too stiff there"
        )
    what = (
        "a non-finite state (NaN or Inf)"
        if code != FAIL_LIMITS
        else (
            "motion beyond physical limits (|heave| > 1 km)"
            if system == "heave"
            else "motion beyond physical limits (|pitch| > 90°, platform at or below the base, or surge beyond 10 base lengths)"
        )
    )
    mixed = params is not None and params.vector[eq.HSNL] != 0.0 and params.vector[eq.FKNL] == 0.0
    return f"the run diverged: {what} at t = {t:.4g} s" + (MIXED_LARGE_MOTION_HINT if mixed else "")


def _prepare(case: Case):
    """A :class:`Prepared` configuration of one case: parameters, initial state, time grid, tolerances.

    The first substep is the output step ``dt``; from there the step control adapts it along
    the trajectory (docs/integrators.md): an RK4 step beyond the stability limit has a large
    error estimate and is retaken shorter, so a stiff case runs with shorter substeps instead
    of being refused.
    """
    params = system_parameters(case)
    sim = case["simulation"]
    dt, spp, n_steps = time_grid(params.wave.period, sim["time_step"], sim["duration"])
    if n_steps < spp:
        raise InputError(
            f"simulation.duration = {sim['duration']:g} s is shorter than one wave period ({params.wave.period:g} s): no mean power to compute (4-2)"
        )
    y0 = initial_state(params, sim["start"])
    h0 = dt  # an unstable first step has a large error estimate: the step control shortens it
    length = max(case["float"]["length"], case["float"]["beam"])
    return Prepared(
        params,
        y0,
        dt,
        spp,
        n_steps,
        h0,
        _tolerance(case),
        length,
        float(sim["energy_tolerance"]),
        energy_floor(case),
        float(sim["power_tolerance"]),
    )


class Prepared(NamedTuple):
    """One configuration ready for the kernel (:func:`_prepare`)."""

    params: ModelParameters
    y0: np.ndarray
    dt: float  # output step [s]
    steps_per_period: int
    n_steps: int
    first_step: float  # [s]
    tolerance: float  # simulation.tolerance
    length: float  # the float's largest side [m], for the error scales
    energy_tolerance: float  # simulation.energy_tolerance
    energy_floor: float  # [J], see energy_floor()
    power_tolerance: float  # simulation.power_tolerance


#: When a run's energy balance misses simulation.energy_tolerance, or its estimated global error
#: simulation.power_tolerance, it is run again with the tolerance divided by REFINEMENT_FACTOR, at
#: most REFINEMENTS times, before it is refused (:func:`run_prepared`).
REFINEMENTS = 2
REFINEMENT_FACTOR = 10.0
#: A run whose step control rejected more than this fraction of its steps gets the global check.
RISK_FRACTION = 0.005


def _tolerance(case: Case) -> float:
    tol = case["simulation"]["tolerance"]
    if not 1e-12 <= tol <= 1e-2:
        raise InputError(f"simulation.tolerance must be within [1e-12, 0.01], got {tol:g}")
    return float(tol)


def error_scales(
    params: ModelParameters, n_modes: int, tol: float, length: float, dt: float
) -> tuple[np.ndarray, np.ndarray]:
    """(atol, rtol) of every state component for the step control, from the tolerance ``tol``.

    The absolute parts put ``tol`` on the scales of the motion the wave drives: positions
    [m] on the wave amplitude a = H/2, pitch [rad] on 2a/L (an end of the float moving by
    a), velocities on ω times those; a radiation mode driven by q̇_j on ω a_j / |λ|; the energy
    integrals [J] on the wave power per metre times the float's largest side over an output
    step, J max(L, B) dt, so that their error summed over a run stays near ``tol`` J max(L, B)
    times its duration. The relative part (``tol`` |y|) applies to the modes only.
    Padding modes beyond those of ``params`` get the scale 1.
    """
    n = eq.n_state(n_modes)
    atol = np.full(n, tol)
    rtol = np.zeros(n)
    a = max(0.5 * params.wave.height, 1e-3)
    omega = 2.0 * math.pi / params.wave.period
    q = np.array([a, a, 2.0 * a / length])
    atol[0:3] = tol * q
    atol[3:6] = tol * omega * q
    for k, m in enumerate(params.modes):
        lam = max(math.hypot(m[0], m[1]), 1e-12)
        atol[6 + 2 * k : 8 + 2 * k] = tol * omega * q[int(m[5])] / lam
    rtol[6 : n - eq.N_ENERGY] = tol
    w = params.wave
    flux = params.sea.energy_flux if params.sea is not None else _wave_power(w.height, w.period, w.depth, w.rho, w.g)
    atol[n - eq.N_ENERGY :] = tol * max(flux, 1e-9) * length * dt
    rtol[n - eq.N_ENERGY :] = 0.0  # an integral that only grows: a relative tolerance would let its error grow with it
    return atol, rtol


@functools.lru_cache(maxsize=4096)
def _wave_power(height: float, period: float, depth: float, rho: float, g: float) -> float:
    """J [W/m] of a regular wave, memoised: a sweep over design keys meets the same wave in every configuration."""
    return float(wave_power(height, period, depth, rho, g))


def _pad(arrays: list[np.ndarray], width: int, fill_row=None) -> np.ndarray:
    """Stack (n_i, k) arrays into (batch, width, k), padding with ``fill_row``."""
    k = arrays[0].shape[1]
    out = np.zeros((len(arrays), max(width, 0), k))
    if fill_row is not None:
        out[:] = fill_row
    for b, a in enumerate(arrays):
        out[b, : a.shape[0]] = a
    return out


def _run_kernel(prepared: list, store: bool = False, stride: int = 1) -> dict:
    """One call of the compiled kernel over prepared configurations (from :func:`_prepare`), padded to
    common sizes: more harmonics with zero amplitude, more radiation modes with zero residue."""
    system = prepared[0][0].system
    n_comp = max(p[0].harmonics.shape[0] for p in prepared)
    n_modes = max(p[0].modes.shape[0] for p in prepared)
    harm = _pad([p[0].harmonics for p in prepared], n_comp)
    modes = _pad([p[0].modes for p in prepared], n_modes, np.array([-1.0, 0.0, 0.0, 0.0, 0.0, 0.0]))
    y0 = np.zeros((len(prepared), eq.n_state(n_modes)))
    for b, p in enumerate(prepared):
        m = p[0].modes.shape[0]
        y0[b, : 6 + 2 * m] = p[1][: 6 + 2 * m]
        y0[b, -eq.N_ENERGY :] = p[1][-eq.N_ENERGY :]
    params = np.stack([p[0].vector for p in prepared])
    dts = np.array([p[2] for p in prepared])
    spps = np.array([p[3] for p in prepared])
    steps = np.array([p[4] for p in prepared])
    drafts = np.array([p[0].draft for p in prepared])
    h0 = np.array([p[5] for p in prepared])
    scales = [error_scales(p[0], n_modes, p[6], p[7], p[2]) for p in prepared]
    atol = np.stack([a for a, _ in scales])
    rtol = np.stack([r for _, r in scales])
    out = integrate_batch(
        system,
        y0,
        params,
        harm,
        modes,
        dts,
        steps,
        stride,
        spps,
        store=store,
        draft=drafts,
        atol=atol,
        rtol=rtol,
        first_step=h0,
    )
    out["n_modes"] = n_modes
    out["tolerance"] = np.array([p[6] for p in prepared])
    return out


def run_prepared(prepared: list, store: bool = False, stride: int = 1) -> dict:
    """One call of the compiled kernel over prepared configurations (from :func:`_prepare`), padded to
    common sizes (more harmonics with zero amplitude, more radiation modes with zero residue), then
    the checks of docs/integrators.md, "Accuracy under control":

    - the energy balance: a configuration whose residual exceeds its ``energy_tolerance`` runs
      again with the tolerance divided by :data:`REFINEMENT_FACTOR`;
    - the global error of a configuration at risk (the step control rejected more than
      :data:`RISK_FRACTION` of its steps: impacts, slack ties, end stops, drag): it also runs at
      a tolerance :data:`REFINEMENT_FACTOR` times looser, and since the global error scales with
      the tolerance, the change of its mean powers divided by (factor − 1) estimates the error
      of the result; above ``power_tolerance`` the configuration runs again tighter;

    at most :data:`REFINEMENTS` times, after which it is refused. ``out`` adds ``tolerance`` (the
    tolerance each configuration finally ran with), ``refinements``, ``power_error`` (the relative
    estimate; NaN where the step control gave no reason to check) and ``refusal`` (the reason a
    configuration is refused; '' for none).
    """
    n = len(prepared)
    out = _run_kernel(prepared, store, stride)
    out["refinements"] = np.zeros(n, np.int64)
    out["power_error"] = np.full(n, np.nan)
    refusal = [""] * n
    current = list(prepared)
    irregular = [p.params.sea is not None for p in prepared]
    floors = [p.energy_floor / p.params.wave.period for p in prepared]

    def at_risk(i):
        st = out["step_stats"][i]
        return out["fail_step"][i] < 0 and st[1] > RISK_FRACTION * st[0]

    looser = {}  # configuration -> its mean powers at a tolerance REFINEMENT_FACTOR times looser
    risky = [i for i in range(n) if at_risk(i)]
    if risky:
        comp = _run_kernel(
            [current[i]._replace(tolerance=min(current[i].tolerance * REFINEMENT_FACTOR, 1e-2)) for i in risky],
            False,
            1,
        )
        for k, i in enumerate(risky):
            if comp["fail_step"][k] < 0:
                looser[i] = _window_powers(comp["boundaries"][k], prepared[i].params.wave.period, irregular[i])
    for attempt in range(REFINEMENTS + 1):
        redo = []
        for i, p in enumerate(current):
            if out["fail_step"][i] >= 0:
                continue
            why = energy_refusal(out["step_stats"][i], p.energy_tolerance, p.tolerance, p.energy_floor)
            now = _window_powers(out["boundaries"][i], p.params.wave.period, irregular[i]) if i in looser else None
            if now is not None and not (np.all(np.isfinite(now)) and np.all(np.isfinite(looser[i]))):
                now = None  # no full wave period (a run shorter than T): no mean power to check
            if not why and now is not None:
                scale = max(abs(now[0]), abs(now[1]), floors[i])
                est = float(np.max(np.abs(np.subtract(now, looser[i])))) / (REFINEMENT_FACTOR - 1.0) / scale
                out["power_error"][i] = est
                if not est <= p.power_tolerance:
                    why = (
                        f"refused: the mean power changes by {est * (REFINEMENT_FACTOR - 1):.2g} of itself between simulation.tolerance "
                        f"{p.tolerance * REFINEMENT_FACTOR:g} and {p.tolerance:g}, an estimated error of {est:.2g} above simulation.power_tolerance = "
                        f"{p.power_tolerance:g}: the motion is sensitive to the integration error here (stiff ties, end stops or impacts); "
                        "lower simulation.tolerance, or raise simulation.power_tolerance to accept the result"
                    )
                    looser[i] = now
            refusal[i] = why
            if why and attempt < REFINEMENTS and p.tolerance / REFINEMENT_FACTOR >= 1e-12:
                redo.append(i)
        if not redo:
            break
        for i in redo:
            current[i] = current[i]._replace(tolerance=current[i].tolerance / REFINEMENT_FACTOR)
        sub = _run_kernel([current[i] for i in redo], store, stride)
        rows = np.array(redo)
        for key, arr in out.items():
            if isinstance(arr, np.ndarray) and arr.shape[:1] == (n,) and key in sub:
                piece = sub[key]
                if arr.ndim >= 2 and piece.shape[1] != arr.shape[1]:  # fewer periods or samples in the subset
                    arr[rows] = np.nan
                    arr[rows, : piece.shape[1]] = piece
                else:
                    arr[rows] = piece
        out["refinements"][rows] += 1
    out["refusal"] = refusal
    return out


def reference_powers(case: Case, first_period: bool = False, tol: float = 1e-11) -> tuple[float, float]:
    """Mean excitation and absorbed power [W] of a regular-wave case over its last (or first) wave
    period, by :func:`~wavegrity.dynamics.integrators.reference_solution` (solve_ivp DOP853 at
    rtol = atol = ``tol``, on the same right-hand side): the accuracy reference."""
    p = _prepare(case)
    period = p.params.wave.period
    duration = p.n_steps * p.dt
    t0, t1 = (0.0, period) if first_period else (duration - period, duration)
    sol = reference_solution(
        p.params.system,
        p.y0,
        p.params.vector,
        p.params.harmonics,
        p.params.modes,
        duration,
        t_eval=[t0, t1],
        rtol=tol,
        atol=tol,
    )
    e = sol.y[-eq.N_ENERGY :]
    return (e[0, 1] - e[0, 0]) / period, (e[3, 1] - e[3, 0]) / period


def _window_powers(boundaries: np.ndarray, period: float, irregular: bool) -> tuple[float, float]:
    """Mean excitation and absorbed power [W] over the last full period (irregular: the last half
    of the run) from a configuration's energy integrals at the period boundaries."""
    ok = np.flatnonzero(np.isfinite(boundaries[:, 0]))
    if ok.size < 2:
        return float("nan"), float("nan")
    last = int(ok[-1])
    k0 = last - (max(1, last // 2) if irregular else 1)
    d = (boundaries[last] - boundaries[k0]) / ((last - k0) * period)
    return float(d[0]), float(d[3])


def energy_floor(case: Case) -> float:
    """The smallest energy the balance is measured against [J]: the float's full buoyancy
    ρ g L B Z moved through a millimetre (so a run in still water, whose energies are all
    near zero, is judged by the roundoff it really has)."""
    f, w = case["float"], case["wave"]
    return float(w["rho"] * w["g"] * f["length"] * f["beam"] * f["height"] * 1e-3)


def energy_residual(step_stats: np.ndarray, floor: float = 0.0) -> float:
    """The energy-balance residual of a run relative to its largest energy, or ``floor`` [J] if
    larger (dimensionless), from the kernel's ``step_stats`` row."""
    res, scale = step_stats[STEP_STATS.index("max_energy_residual")], step_stats[STEP_STATS.index("energy_scale")]
    scale = max(scale, floor)
    return float(res / scale) if scale > 0 else (0.0 if res == 0 else float("nan"))


def energy_refusal(step_stats: np.ndarray, energy_tolerance: float, tol: float, floor: float = 0.0) -> str:
    """The reason to refuse a run whose energy balance does not close within ``energy_tolerance``
    (relative); '' when it does. The balance is an identity of the exact solution, so its
    residual is an error of the integration that the step control's local estimate missed."""
    r = energy_residual(step_stats, floor)
    if math.isfinite(r) and r > energy_tolerance:
        return (
            f"refused: the energy balance closes only to {r:.2g} of the largest energy (simulation.energy_tolerance = {energy_tolerance:g}); "
            f"lower simulation.tolerance (now {tol:g}) or simulation.time_step"
        )
    return ""


def error_estimates(boundary_errors: np.ndarray, period: float, k0: int, last: int) -> tuple[float, float]:
    """Bounds [W] on the errors of the mean excitation and absorbed powers over periods k0..last,
    from the sum of the local error estimates of their energy integrals (no cancellation assumed)."""
    if last <= k0 or not np.isfinite(boundary_errors[last, 0]):
        return float("nan"), float("nan")
    d = (boundary_errors[last] - boundary_errors[k0]) / ((last - k0) * period)
    return float(d[0]), float(d[3])


def _discard_periods(case: Case, params: ModelParameters, n_periods: int) -> int:
    """Whole wave periods (of T_p) discarded before the statistics of an irregular run."""
    d = case["simulation"]["discard"]
    d = 10.0 * params.wave.period if d is None else d
    k = math.ceil(d / params.wave.period - 1e-9)
    if k >= n_periods:
        raise InputError(
            f"simulation.discard = {d:g} s leaves no full period of the {n_periods * params.wave.period:g}-s run for the statistics"
        )
    return k


def _window_stats(boundaries: np.ndarray, period: float, k0: int) -> dict:
    """Means over periods k0..end from the integrals, and batch-means statistics of the absorbed power."""
    ok = np.flatnonzero(np.isfinite(boundaries[:, 0]))
    last = int(ok[-1])
    span = (last - k0) * period
    work = (boundaries[last, 0] - boundaries[k0, 0]) / span
    absorbed = (boundaries[last, 3] - boundaries[k0, 3]) / span
    per = np.diff(boundaries[k0 : last + 1, 3]) / period
    n = per.size
    std = float(np.std(per, ddof=1)) if n > 1 else float("nan")
    se = std / math.sqrt(n) if n > 1 else float("nan")
    needed = (std / (0.05 * abs(absorbed))) ** 2 * period if absorbed and n > 1 else float("nan")
    dissipated = (boundaries[last, 1] + boundaries[last, 2] - boundaries[k0, 1] - boundaries[k0, 2]) / span
    return {
        "mean_excitation_power": float(work),
        "mean_dissipated_power": float(dissipated),
        "mean_absorbed_power": float(absorbed),
        "absorbed_std_per_period": std,
        "absorbed_standard_error": se,
        "window": span,
        "run_length_for_5_percent": float(needed),
    }


def simulate(case: Case) -> xr.Dataset:
    """Run one case. Returns the Dataset described in the module docstring.

    Raises
    ------
    SimulationError
        If the run diverges (``.partial`` keeps what was computed).
    """
    check_case(case)  # memory and steps estimated before the kernel's buffers are allocated
    prepared = _prepare(case)
    params, y0, dt, spp, n_steps = prepared[:5]
    sim = case["simulation"]
    stride = max(1, round(sim["output_interval"] / dt))
    out = run_prepared([prepared], store=True, stride=stride)
    ds = _single_dataset(case, params, out, dt, spp, n_steps, stride)
    fail = int(out["fail_step"][0])
    if fail >= 0:
        t_fail = fail * dt
        keep = fail // stride + 1
        partial = ds.isel(time=slice(0, keep))
        partial.attrs["failure"] = _fail_message(
            int(out["fail_code"][0]), t_fail, params.system, float(out["tolerance"][0]), params
        )
        raise SimulationError(partial.attrs["failure"], partial)
    why = out["refusal"][0]
    if why:
        ds.attrs["failure"] = why
        raise SimulationError(why, ds)
    if not bool(ds["settled"]) and params.sea is None:
        warnings.warn(
            f"the per-period mean power has not settled within {sim['duration']:g} s "
            f"(over the last {sim['settle_periods']} periods the mean power or an excursion changes by more than {sim['settle_tolerance']:.0%})",
            NotSettledWarning,
            stacklevel=2,
        )
    elif not bool(ds["settled"]):
        se, p = float(ds["absorbed_standard_error"]), float(ds["mean_absorbed_power"])
        need = float(ds["run_length_for_5_percent"])
        warnings.warn(
            "the mean absorbed power of this irregular sea has not settled: its standard error is "
            + (
                f"{se / abs(p):.0%} of it (above 5 %) over the {ds.attrs['analysis_window']:g}-s analysis window; "
                f"a window of about {need:.0f} s would bring it to 5 %"
                if p and math.isfinite(se) and math.isfinite(need)
                else "undetermined (too few wave periods in the analysis window)"
            ),
            NotSettledWarning,
            stacklevel=2,
        )
    return ds


def _attrs(units: str, long_name: str, **extra) -> dict:
    return {"units": units, "long_name": long_name, **extra}


def excitation_series(params: ModelParameters, time: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(F (n_t, 3) [N, N, N·m] in x, z, θ, η (n_t,) [m]) at ``time`` [s] from the excitation components."""
    t = np.asarray(time, float)
    ramp = params.vector[eq.RAMP]
    r = np.where((ramp > 0) & (t < ramp), 0.5 * (1 - np.cos(np.pi * t / max(ramp, 1e-300))), 1.0)
    f = np.zeros((t.size, 3))
    eta = np.zeros(t.size)
    for row in params.harmonics:  # memory-light for long series
        c, sn = np.cos(row[0] * t), np.sin(row[0] * t)
        for i in range(3):
            f[:, i] += row[1 + 2 * i] * c + row[2 + 2 * i] * sn
        eta += row[7] * c + row[8] * sn
    return f * r[:, None], eta


def _single_dataset(
    case: Case, params: ModelParameters, out: dict, dt: float, spp: int, n_steps: int, stride: int
) -> xr.Dataset:
    system = params.system
    dofs = DOFS[system]
    n_dof = len(dofs)
    active = list(ACTIVE[system])
    traj = out["traj"][0]
    time = np.arange(traj.shape[0]) * stride * dt
    valid = np.all(np.isfinite(traj), axis=1)
    q = traj[:, active]
    v = traj[:, [3 + i for i in active]]
    n = params.named()
    f_all, eta = excitation_series(params, time)
    forces = f_all[:, active]
    power = np.sum(forces * v, axis=1)  # (4-1)
    period = params.wave.period
    b = out["boundaries"][0]
    ranges = out["period_stats"][0][:, active]
    per_period = np.diff(b[:, 0]) / period  # (4-2), exact from the integrated work
    dissipated_pp = np.diff(b[:, 1]) / period
    radiated_pp = np.diff(b[:, 2]) / period
    absorbed_pp = np.diff(b[:, 3]) / period
    sim = case["simulation"]
    ok = per_period[np.isfinite(per_period)]
    mean_power = float(ok[-1]) if ok.size else float("nan")
    settled = _settled(per_period, ranges, sim["settle_periods"], sim["settle_tolerance"])
    code = np.int64(eq.SYSTEMS[system])
    ser = eq.series(int(code), time, traj, params.vector, params.harmonics)
    stored = ser[:, eq.SERIES.index("stored_energy")]
    large = bool(n["hydrostatics_nonlinear"] or n["froude_krylov_nonlinear"])
    if large:  # the wave forces as the work integral counts them: F_D + F_FK + (F_hs − F⁰)
        forces = ser[:, 0:3][:, active]
        power = np.sum(forces * v, axis=1)
    e = traj[:, -eq.N_ENERGY :]
    balance = e[:, 0] - e[:, 1] - e[:, 2] - e[:, 3] - e[:, 4] - (stored - stored[0])
    dof_units = ["m"] * n_dof if system == "heave" else ["m", "m", "rad"]
    data = {
        "position": (
            ("time", "dof"),
            q,
            _attrs(
                "m or rad",
                "generalized coordinates q (surge xm, heave zm [m]; pitch θ [rad])"
                if system == "tensegrity"
                else "heave displacement z",
                dof_units=" ".join(dof_units),
            ),
        ),
        "velocity": (("time", "dof"), v, _attrs("m/s or rad/s", "generalized velocities")),
        "wave_force": (
            ("time", "dof"),
            forces,
            _attrs(
                "N or N*m",
                "wave-induced force and moment Q(t) (2-62, 2-64)"
                if not large
                else "wave forces: diffraction + body-exact Froude-Krylov + the wave's part of the body-exact hydrostatics (docs/large-motions.md)",
            ),
        ),
        "power": (("time",), power, _attrs("W", "instantaneous power of the wave forces P(t) = Q·q̇ (4-1)")),
        "work": (("time",), e[:, 0], _attrs("J", "work done by the wave forces since t = 0")),
        "dissipated": (
            ("time",),
            e[:, 1],
            _attrs(
                "J",
                "energy dissipated by the constant linear damping (viscous, and radiation without memory) and the quadratic drag since t = 0",
            ),
        ),
        "radiated": (
            ("time",),
            e[:, 2],
            _attrs("J", "energy given to the radiated waves through the radiation memory (Cummins) since t = 0"),
        ),
        "absorbed": (("time",), e[:, 3], _attrs("J", "energy absorbed by the PTO since t = 0")),
        "end_stop_loss": (("time",), e[:, 4], _attrs("J", "energy lost in generator end stops since t = 0")),
        "stored_energy": (("time",), stored, _attrs("J", "kinetic + potential energy (3-37, 3-47)")),
        "energy_balance_error": (
            ("time",),
            balance,
            _attrs("J", "work − dissipated − radiated − absorbed − end-stop loss − Δ stored energy"),
        ),
        "mean_excitation_power_per_period": (
            ("period_index",),
            per_period,
            _attrs("W", "mean power of the wave forces over each wave period from t = 0 (4-2)"),
        ),
        "mean_dissipated_power_per_period": (
            ("period_index",),
            dissipated_pp,
            _attrs("W", "mean dissipated power over each wave period"),
        ),
        "mean_radiated_power_per_period": (
            ("period_index",),
            radiated_pp,
            _attrs("W", "mean power radiated through the radiation memory over each wave period"),
        ),
        "mean_absorbed_power_per_period": (
            ("period_index",),
            absorbed_pp,
            _attrs("W", "mean PTO power over each wave period"),
        ),
        "excursion_per_period": (
            ("period_index", "dof"),
            ranges,
            _attrs("m or rad", "peak-to-peak excursion of each coordinate within each wave period"),
        ),
        "mean_excitation_power": (
            (),
            mean_power,
            _attrs("W", "mean power of the wave forces over the last full wave period (4-2)"),
        ),
        "mean_dissipated_power": (
            (),
            _last_finite(dissipated_pp + radiated_pp),
            _attrs("W", "mean power dissipated by radiation and viscous damping over the last full wave period"),
        ),
        "settled": (
            (),
            settled,
            _attrs(
                "1",
                f"last {sim['settle_periods']} periods: mean power and excursions within {sim['settle_tolerance']:.0%}",
            ),
        ),
        "wave_power": (
            (),
            float(wave_power(params.wave.height, period, params.wave.depth, params.wave.rho, params.wave.g)),
            _attrs("W/m", "incident wave power per metre of crest (2-47)"),
        ),
    }
    slack = out["slack"][0]
    # Motion relative to the wave at the float (for the linear-theory validity check).
    heave_disp = traj[:, 1] - n["rest_z"]
    data["relative_heave"] = (
        ("time",),
        heave_disp - eta,
        _attrs("m", "heave displacement relative to the wave elevation at the float, z − η"),
    )
    last = time >= time[valid][-1] - period - 1e-9 if valid.any() else np.zeros(time.shape, bool)
    absorbed_last = float(absorbed_pp[np.isfinite(absorbed_pp)][-1]) if np.isfinite(absorbed_pp).any() else float("nan")
    eff = case["pto"]["efficiency"]
    data["mean_absorbed_power"] = (
        (),
        absorbed_last,
        _attrs("W", "mean power absorbed by the PTO over the last full wave period"),
    )
    data["mean_electrical_power"] = (
        (),
        eff * absorbed_last,
        _attrs("W", f"mean electrical power over the last full wave period, efficiency {eff:g}"),
    )
    data["relative_heave_amplitude"] = (
        (),
        float(np.nanmax(np.abs(data["relative_heave"][1][last]))) if last.any() else float("nan"),
        _attrs("m", "max |z − η| over the last full wave period"),
    )
    data.update(_large_motion_variables(params, out, ser, b, period, large))
    if system == "heave":
        data["generator_power"] = (
            ("time",),
            n["pto_heave"] * v[:, 0] ** 2,
            _attrs("W", "instantaneous mechanical power of the PTO b_pz ż²"),
        )
        data["stroke"] = (
            (),
            float(np.ptp(q[last, 0])) if last.any() else float("nan"),
            _attrs("m", "peak-to-peak PTO stroke over the last full wave period"),
        )
    if system == "tensegrity":
        frame = XFrame(n["platform_length"], n["base_length"], n["point_offset"])
        idx = np.flatnonzero(valid)
        joints = {k: np.full(time.shape, np.nan) for k in ("s2", "s5", "v2", "v5", "la", "lb")}
        if idx.size:
            st = reverse_position(frame, q[idx, 0], q[idx, 1], q[idx, 2] + np.pi)  # φ = θ + π
            jr = reverse_velocity(frame, st, v[idx, 0], v[idx, 1], v[idx, 2])
            for key, val in (("s2", st.s2), ("s5", st.s5), ("v2", jr.v2), ("v5", jr.v5), ("la", st.la), ("lb", st.lb)):
                joints[key][idx] = val
        names = {
            "s2": ("m", "generator 1S2"),
            "s5": ("m", "generator 4S5"),
            "v2": ("m/s", "generator rate 1v2"),
            "v5": ("m/s", "generator rate 4v5"),
            "la": ("m", "tie length LA"),
            "lb": ("m", "tie length LB"),
        }
        for key, (u, ln) in names.items():
            data[key] = (("time",), joints[key], _attrs(u, ln))
        for g, c_key in (("2", "pto_2"), ("5", "pto_5")):
            rate = joints[f"v{g}"]
            data[f"generator_power_{g}"] = (
                ("time",),
                n[c_key] * rate**2,
                _attrs("W", f"instantaneous mechanical power of generator {'1S2' if g == '2' else '4S5'}, c ṡ²"),
            )
            data[f"stroke_{g}"] = (
                (),
                float(np.ptp(joints[f"s{g}"][last])) if last.any() else float("nan"),
                _attrs(
                    "m",
                    f"peak-to-peak stroke of generator {'1S2' if g == '2' else '4S5'} over the last full wave period",
                ),
            )
            mean_g = (
                float(np.trapezoid(n[c_key] * rate[last] ** 2, time[last]) / period) if last.sum() > 1 else float("nan")
            )
            data[f"mean_generator_power_{g}"] = (
                (),
                mean_g,
                _attrs(
                    "W",
                    f"mean mechanical power of generator {'1S2' if g == '2' else '4S5'} over the last full wave period (trapezoid of the sampled series)",
                ),
            )
        data["slack_time_a"] = ((), float(slack[0]), _attrs("s", "first time tie A went slack (NaN: never)"))
        data["slack_time_b"] = ((), float(slack[1]), _attrs("s", "first time tie B went slack (NaN: never)"))
    coords = {
        "time": ("time", time, _attrs("s", "time")),
        "dof": ("dof", list(dofs)),
        "dof3": ("dof3", ["x", "z", "theta"]),
        "period_index": (
            "period_index",
            np.arange(per_period.size),
            _attrs("1", "index of the wave period from t = 0"),
        ),
    }
    attrs = {
        "system": system,
        "case": case.source,
        "time_step": dt,
        "time_step_units": "s",
        "steps_per_period": spp,
        "integrator": "classical RK4 with an embedded third-order error estimate and step control (wavegrity.dynamics.integrators)",
        "hydro_model": params.hydro_model,
        "radiation": "Cummins convolution through fitted modes"
        if params.memory
        else "constant coefficients at the wave frequency",
        "wave_period": period,
        "overridden_coefficients": ", ".join(params.overridden) or "none",
        "hydrostatics": "body-exact" if n["hydrostatics_nonlinear"] else "linear",
        "froude_krylov": "body-exact (the excitation keeps its diffraction part)"
        if n["froude_krylov_nonlinear"]
        else "linear",
    }
    if system == "tensegrity":
        coords["generator"] = ("generator", ["1S2", "4S5"])
    if n["end_stop_stiffness"] > 0:
        attrs["end_stop_stiffness"] = n["end_stop_stiffness"]
        attrs["end_stop_damping"] = n["end_stop_damping"]
        lims = (
            ("stroke_min_2", "stroke_max_2", "stroke_min_5", "stroke_max_5")
            if system == "tensegrity"
            else ("stroke_min_heave", "stroke_max_heave")
        )
        for key in lims:
            attrs[f"end_stop_{key}"] = n[key]
    for key, val in params.coefficients.items():
        attrs[f"coefficient_{key}"] = float(val)
    for key, val in params.radiation.items():
        attrs[key] = val
    if params.sea is not None:
        sea = params.sea
        k0 = _discard_periods(case, params, per_period.size)
        stats = _window_stats(b, period, k0)
        data["eta"] = (("time",), eta, _attrs("m", "surface elevation at the float η(t)"))
        data["mean_excitation_power"] = (
            (),
            stats["mean_excitation_power"],
            _attrs("W", "mean power of the wave forces over the analysis window"),
        )
        data["mean_dissipated_power"] = (
            (),
            stats["mean_dissipated_power"],
            _attrs("W", "mean power dissipated by radiation and viscous damping over the analysis window"),
        )
        data["mean_absorbed_power"] = (
            (),
            stats["mean_absorbed_power"],
            _attrs("W", "mean absorbed power over the analysis window"),
        )
        data["mean_electrical_power"] = (
            (),
            case["pto"]["efficiency"] * stats["mean_absorbed_power"],
            _attrs("W", "mean electrical power over the analysis window"),
        )
        data["absorbed_standard_error"] = (
            (),
            stats["absorbed_standard_error"],
            _attrs("W", "standard error of the mean absorbed power (batch means over wave periods of T_p)"),
        )
        data["absorbed_std_per_period"] = (
            (),
            stats["absorbed_std_per_period"],
            _attrs("W", "standard deviation of the per-period mean absorbed power"),
        )
        data["run_length_for_5_percent"] = (
            (),
            stats["run_length_for_5_percent"],
            _attrs("s", "analysis window needed for a 5 % standard error of the mean absorbed power"),
        )
        conv = bool(
            np.isfinite(stats["absorbed_standard_error"])
            and stats["absorbed_standard_error"] <= 0.05 * abs(stats["mean_absorbed_power"])
        )
        data["settled"] = ((), conv, _attrs("1", "irregular sea: standard error of the mean absorbed power <= 5 %"))
        data["wave_power"] = (
            (),
            sea.energy_flux,
            _attrs("W/m", "energy flux of the irregular sea per metre of crest, ρ g Σ S c_g Δf"),
        )
        data["spectrum"] = (("frequency",), sea.density, _attrs("m^2/Hz", "wave spectral density S(f)"))
        coords["frequency"] = ("frequency", sea.frequency, _attrs("Hz", "component frequency"))
        attrs.update(
            wave_type=case["wave"]["type"],
            seed=sea.components.seed,
            hm0=sea.hm0,
            tp=sea.tp,
            te=sea.te,
            df=sea.components.df,
            repeat_period=sea.components.repeat_period,
            n_components=int(sea.frequency.size),
            discard=k0 * period,
            analysis_window=stats["window"],
            note="frequency-dependent coefficients (radiation damping, linearised viscous damping) evaluated at T_p and H = H_m0/√2",
        )
    data.update(
        _accuracy_variables(
            out,
            0,
            period,
            [_discard_periods(case, params, per_period.size) if params.sea is not None else None],
            [energy_floor(case)],
            case["simulation"]["tolerance"],
        )
    )
    return xr.Dataset(data, coords=coords, attrs=attrs)


def _accuracy_variables(out: dict, rows, periods, k0s, floors, tol: float, dims: tuple = (), shape: tuple = ()) -> dict:
    """The achieved accuracy of the kernel's configurations ``rows``: estimates of the integration
    error of the mean powers [W] over each one's window (the last period, or from period
    ``k0s[i]`` of an irregular run; None: the last period), the energy-balance residual against
    ``floors`` [J], the step statistics, the power error and the tolerance used. Scalars when
    ``dims`` is empty (one run), else arrays of ``shape``."""
    rows = np.atleast_1d(rows)
    periods = np.broadcast_to(np.asarray(periods, float), rows.shape)
    exc = np.full(rows.size, np.nan)
    ab = np.full(rows.size, np.nan)
    res = np.full(rows.size, np.nan)
    st = out["step_stats"][rows]
    for i, r in enumerate(rows):
        be = out["boundary_errors"][r]
        ok = np.flatnonzero(np.isfinite(be[:, 0]))
        if ok.size > 1:
            last = int(ok[-1])
            k0 = last - 1 if k0s[i] is None else min(k0s[i], last - 1)
            exc[i], ab[i] = error_estimates(be, float(periods[i]), k0, last)
        res[i] = energy_residual(st[i], floors[i])

    def f(a):
        return a.reshape(shape) if dims else float(a[0])

    return {
        "excitation_power_error": (
            dims,
            f(exc),
            _attrs(
                "W",
                "estimated integration error of the mean excitation power: the sum of the step control's local error estimates over its window (without the propagated error)",
            ),
        ),
        "absorbed_power_error": (
            dims,
            f(ab),
            _attrs(
                "W",
                "estimated integration error of the mean absorbed power: the sum of the step control's local error estimates over its window (without the propagated error)",
            ),
        ),
        "energy_balance_residual": (
            dims,
            f(res),
            _attrs(
                "1",
                "largest |work − dissipated − radiated − absorbed − end-stop loss − Δ stored| at a period boundary, relative to the largest of those energies",
            ),
        ),
        "accepted_steps": (dims, f(st[:, 0]), _attrs("1", "steps the step control accepted")),
        "rejected_steps": (dims, f(st[:, 1]), _attrs("1", "steps the step control rejected and retook shorter")),
        "min_step": (dims, f(st[:, 2]), _attrs("s", "smallest accepted step")),
        "interpolated_outputs": (
            dims,
            f(st[:, 6]),
            _attrs(
                "1", "output times a step crossed, whose state is its cubic Hermite interpolant (docs/integrators.md)"
            ),
        ),
        "power_error": (
            dims,
            f(out["power_error"][rows]),
            _attrs(
                "1",
                "estimated relative error of the mean powers from a run at a 10 times looser tolerance (NaN: not checked, the step control rejected almost no step)",
            ),
        ),
        "tolerance": (
            dims,
            f(out["tolerance"][rows]),
            _attrs(
                "1",
                f"the step control's tolerance the result was computed with (simulation.tolerance = {tol:g}, divided by {REFINEMENT_FACTOR:g} per refinement of a run whose energy balance or power error missed its tolerance)",
            ),
        ),
    }


def _last_finite(values: np.ndarray) -> float:
    ok = values[np.isfinite(values)]
    return float(ok[-1]) if ok.size else float("nan")


#: The run's peaks (:data:`.integrators.PEAKS`) that sweeps and batches report, with units and meaning.
PEAK_VARIABLES = {
    "max_tension_a": ("N", "maximum tension of tie A over the run"),
    "max_tension_b": ("N", "maximum tension of tie B over the run"),
    "break_time_a": ("s", "first time tie A exceeded its breaking tension (NaN: never)"),
    "break_time_b": ("s", "first time tie B exceeded its breaking tension (NaN: never)"),
    "break_tension_a": ("N", "tension of tie A when it first exceeded its breaking tension (NaN: never)"),
    "break_tension_b": ("N", "tension of tie B when it first exceeded its breaking tension (NaN: never)"),
    "max_end_stop_force": ("N", "peak end-stop force over the run"),
    "end_stop_contact_time": ("s", "total time in contact with an end stop"),
    "end_stop_impacts": ("1", "number of contacts with an end stop"),
    "emergence_time": (
        "s",
        "first time the float's bottom at its reference point rose above the wave surface (NaN: never)",
    ),
    "full_emergence_time": ("s", "first time the submerged volume reached 0 (body-exact models; NaN: never or linear)"),
    "full_submersion_time": (
        "s",
        "first time the float was entirely under the wave surface (body-exact models; NaN: never or linear)",
    ),
    "min_submerged_volume": ("m^3", "smallest submerged volume over the run (body-exact models; NaN for linear ones)"),
    "max_submerged_volume": ("m^3", "largest submerged volume over the run (body-exact models; NaN for linear ones)"),
}
_TENSEGRITY_ONLY = (
    "max_tension_a",
    "max_tension_b",
    "break_time_a",
    "break_time_b",
    "break_tension_a",
    "break_tension_b",
)


def peak_variables(out: dict, system: str, dims: tuple, shape: tuple) -> dict:
    """Dataset variables (on ``dims`` of ``shape``) of the kernel's whole-run peaks for a batch."""
    d = {}
    for name, (units, long_name) in PEAK_VARIABLES.items():
        if name in _TENSEGRITY_ONLY and system != "tensegrity":
            continue
        d[name] = (dims, out["peaks"][:, PEAKS.index(name)].reshape(shape), _attrs(units, long_name))
    return d


def _peak(out: dict, name: str, b: int = 0) -> float:
    return float(out["peaks"][b, PEAKS.index(name)])


def _large_motion_variables(
    params: ModelParameters, out: dict, ser: np.ndarray, b: np.ndarray, period: float, large: bool
) -> dict:
    """Dataset variables of the submerged volume, tie tensions and limits, end stops (docs/large-motions.md)."""
    n = params.named()
    system = params.system
    vol_total = n["box_length"] * n["box_beam"] * n["box_height"]
    d = {
        "submerged_volume": (
            ("time",),
            ser[:, eq.SERIES.index("submerged_volume")],
            _attrs(
                "m^3",
                "volume of the float below the incident wave surface (body-exact geometry, for every model)",
                total_volume=vol_total,
            ),
        ),
        "hydrostatic_restoring": (
            ("time", "dof3"),
            ser[:, 9:12],
            _attrs(
                "N or N*m",
                "restoring force of the hydrostatics and weight in (x, z, theta): linear -C(q - q_r), or still-water buoyancy + weight (body-exact)",
            ),
        ),
        "emergence_time": (
            (),
            _peak(out, "emergence_time"),
            _attrs(
                "s", "first time the float's bottom at its reference point rose above the wave surface (NaN: never)"
            ),
        ),
        "full_emergence_time": (
            (),
            _peak(out, "full_emergence_time"),
            _attrs("s", "first time the submerged volume reached 0 (body-exact models only; NaN: never or linear)"),
        ),
        "full_submersion_time": (
            (),
            _peak(out, "full_submersion_time"),
            _attrs(
                "s",
                "first time the float was entirely under the wave surface (body-exact models only; NaN: never or linear)",
            ),
        ),
        "min_submerged_volume": (
            (),
            _peak(out, "min_submerged_volume"),
            _attrs(
                "m^3",
                "smallest submerged volume over the run (body-exact models; NaN for linear ones, see submerged_volume)",
            ),
        ),
        "max_submerged_volume": (
            (),
            _peak(out, "max_submerged_volume"),
            _attrs("m^3", "largest submerged volume over the run (body-exact models; NaN for linear ones)"),
        ),
        "end_stop_force": (
            ("time", "generator") if system == "tensegrity" else ("time",),
            ser[:, 7:9] if system == "tensegrity" else ser[:, 7],
            _attrs(
                "N",
                "end-stop force along each generator (1S2, 4S5)"
                if system == "tensegrity"
                else "end-stop force on the heave stroke (0: none or not in contact)",
            ),
        ),
        "max_end_stop_force": ((), _peak(out, "max_end_stop_force"), _attrs("N", "peak end-stop force over the run")),
        "end_stop_contact_time": (
            (),
            _peak(out, "end_stop_contact_time"),
            _attrs("s", "total time in contact with an end stop (sampled at the time step)"),
        ),
        "end_stop_impacts": (
            (),
            int(_peak(out, "end_stop_impacts")),
            _attrs("1", "number of contacts with an end stop"),
        ),
        "mean_end_stop_loss": (
            (),
            float((b[np.isfinite(b[:, 4])][-1, 4] - b[np.isfinite(b[:, 4])][-2, 4]) / period)
            if np.isfinite(b[:, 4]).sum() > 1
            else float("nan"),
            _attrs(
                "W", "mean power lost in the end stops over the last full wave period (not part of the absorbed power)"
            ),
        ),
    }
    if system == "tensegrity":
        d["tension_a"] = (("time",), ser[:, 5], _attrs("N", "tension of tie A"))
        d["tension_b"] = (("time",), ser[:, 6], _attrs("N", "tension of tie B"))
        for side in ("a", "b"):
            limit = n[f"breaking_tension_{side}"]
            d[f"max_tension_{side}"] = (
                (),
                _peak(out, f"max_tension_{side}"),
                _attrs("N", f"maximum tension of tie {side.upper()} over the run (sampled at the time step)"),
            )
            d[f"break_time_{side}"] = (
                (),
                _peak(out, f"break_time_{side}"),
                _attrs("s", f"first time tie {side.upper()} exceeded its breaking tension {limit:g} N (NaN: never)"),
            )
            d[f"break_tension_{side}"] = (
                (),
                _peak(out, f"break_tension_{side}"),
                _attrs("N", f"tension of tie {side.upper()} when it first exceeded its breaking tension (NaN: never)"),
            )
            d[f"breaking_tension_{side}"] = (
                (),
                float(limit),
                _attrs("N", f"breaking tension of tie {side.upper()} (inf: none given)"),
            )
    return d


def parse_vary(text: str) -> tuple[str, np.ndarray]:
    """``section.key=START:STOP:N`` → (key, N values from START to STOP inclusive)."""
    if "=" not in text:
        raise InputError(f"--vary expects section.key=START:STOP:N, got {text!r}")
    key, spec = text.split("=", 1)
    parts = spec.split(":")
    try:
        if len(parts) != 3:
            raise ValueError
        start, stop, count = float(parts[0]), float(parts[1]), int(parts[2])
    except ValueError:
        raise InputError(f"--vary {key}: expected START:STOP:N with N a whole number, got {spec!r}") from None
    if count < 1:
        raise InputError(f"--vary {key}: N must be >= 1, got {count}")
    return key.strip(), np.linspace(start, stop, count)


def sweep(case: Case, varies: list[tuple[str, np.ndarray]], progress=None) -> xr.Dataset:
    """Every combination of the varied keys (C order over ``varies``), integrated as one batch.

    Returns a Dataset with one dimension per varied key (named ``section.key``)
    holding ``mean_excitation_power``, ``mean_excitation_power_per_period``,
    ``mean_absorbed_power``, ``settled`` and, for the
    tensegrity, the slack times. ``progress``: optional callable(n_done, n_total).
    """
    if not varies:
        raise InputError("sweep needs at least one --vary")
    keys = [k for k, _ in varies]
    if len(set(keys)) != len(keys):
        raise InputError(f"--vary names a key twice: {keys}")
    grids = [vary_values(k, vals) for k, vals in varies]  # an integer key gets whole numbers or an error
    check_case(case, int(np.prod([len(g) for g in grids])), "this sweep")
    combos = list(itertools.product(*grids))
    prepared = []
    for i, combo in enumerate(combos):
        c = case.with_overrides({k: (int(v) if case_is_int(k) else float(v)) for k, v in zip(keys, combo)})
        prepared.append(_prepare(c))
        if progress:
            progress(i + 1, len(combos), "prepare")
    system = prepared[0][0].system
    dts = np.array([p[2] for p in prepared])
    out = run_prepared(prepared)
    if progress:
        progress(len(combos), len(combos), "integrate")
    periods = np.array([p[0].wave.period for p in prepared])
    per_period = np.diff(out["boundaries"][:, :, 0], axis=1) / periods[:, None]
    absorbed_pp = np.diff(out["boundaries"][:, :, 3], axis=1) / periods[:, None]
    sim = case["simulation"]

    def last(rows):
        return np.array([row[np.isfinite(row)][-1] if np.isfinite(row).any() else np.nan for row in rows])

    mean_power = last(per_period)
    mean_absorbed = last(absorbed_pp)
    irregular = prepared[0][0].sea is not None
    if irregular:
        for i, p in enumerate(prepared):
            n_p = int(np.isfinite(out["boundaries"][i, :, 0]).sum()) - 1
            st = _window_stats(out["boundaries"][i], periods[i], _discard_periods(case, p[0], n_p))
            mean_power[i], mean_absorbed[i] = st["mean_excitation_power"], st["mean_absorbed_power"]
    active = list(ACTIVE[system])
    settled = np.array(
        [
            _settled(row, rng[:, active], sim["settle_periods"], sim["settle_tolerance"])
            for row, rng in zip(per_period, out["period_stats"])
        ]
    )
    shape = tuple(len(g) for g in grids)
    dims = tuple(keys)
    coords = {k: (k, g) for k, g in zip(keys, grids)}
    data = {
        "mean_excitation_power": (
            dims,
            mean_power.reshape(shape),
            _attrs(
                "W",
                "mean power of the wave forces over the analysis window"
                if irregular
                else "mean power of the wave forces over the last full wave period (4-2)",
            ),
        ),
        "mean_excitation_power_per_period": (
            dims + ("period_index",),
            per_period.reshape(shape + (per_period.shape[1],)),
            _attrs("W", "mean power of the wave forces over each wave period (4-2)"),
        ),
        "mean_absorbed_power": (
            dims,
            mean_absorbed.reshape(shape),
            _attrs(
                "W",
                "mean power absorbed by the PTO over the analysis window"
                if irregular
                else "mean power absorbed by the PTO over the last full wave period",
            ),
        ),
        "settled": (dims, settled.reshape(shape), _attrs("1", "per-period mean power settled")),
    }
    if system == "tensegrity":
        data["slack_time_a"] = (
            dims,
            out["slack"][:, 0].reshape(shape),
            _attrs("s", "first slack time of tie A (NaN: never)"),
        )
        data["slack_time_b"] = (
            dims,
            out["slack"][:, 1].reshape(shape),
            _attrs("s", "first slack time of tie B (NaN: never)"),
        )
    data.update(peak_variables(out, system, dims, shape))
    wp = [
        p[0].sea.energy_flux
        if irregular
        else float(wave_power(p[0].wave.height, p[0].wave.period, p[0].wave.depth, p[0].wave.rho, p[0].wave.g))
        for p in prepared
    ]
    data["wave_power"] = (
        dims,
        np.array(wp).reshape(shape),
        _attrs("W/m", "incident wave power per metre of crest (2-47)"),
    )
    attrs = {"system": system, "case": case.source, "grid_order": "C order over " + ", ".join(keys)}
    if np.ptp(wp) == 0:
        attrs["wave_power"] = wp[0]
    ds = xr.Dataset(data, coords={**coords, "period_index": np.arange(per_period.shape[1])}, attrs=attrs)
    failed = np.flatnonzero(out["fail_step"] >= 0)
    if failed.size:
        i = int(failed[0])
        combo = dict(zip(keys, map(float, combos[i])))
        msg = (
            _fail_message(int(out["fail_code"][i]), out["fail_step"][i] * dts[i], system, None, prepared[i][0])
            + f" in configuration {combo} ({failed.size} of {len(combos)} failed)"
        )
        ds.attrs["failure"] = msg
        raise SimulationError(msg, ds)
    return ds


def case_is_int(dotted: str) -> bool:

    section, key = dotted.split(".") if dotted.count(".") == 1 else ("", "")
    return section in SCHEMA and key in SCHEMA[section] and SCHEMA[section][key][0] is int
