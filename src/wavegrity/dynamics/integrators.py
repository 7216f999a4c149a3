"""Batched fixed-step integration (RK4), compiled with numba, and a solve_ivp reference.

Why fixed-step classical RK4 (see docs/integrators.md for the accuracy study):

- every configuration of a sweep shares one time grid, so results stack on
  common ``time`` and ``period`` axes and the per-period mean powers (4-2) are
  read exactly at period boundaries (the step divides the wave period);
- the energy integrals (work of the wave forces, dissipation) are integrated
  as extra states by the same scheme, so the energy balance closes to the
  integrator's own accuracy;
- the problems are smooth and non-stiff (highest natural frequency a few
  rad/s), where RK4 at 30-100 steps per shortest period is accurate to well
  below 0.1 % in mean power, with no step-size control to branch on.

The batch loop runs in parallel (``numba.prange``) over configurations. A
configuration stops at the first non-finite state or the first state beyond
the system's physical limits; the step is recorded and the rest of its
output is NaN, which the caller turns into an error after keeping the part
already computed.
"""

from __future__ import annotations

import math

import numba
import numpy as np
from numba import prange

from . import heave, tensegrity

__all__ = ["rk4_batch", "reference_solution", "FAIL_NONFINITE", "FAIL_LIMITS"]

FAIL_NONFINITE = 1
FAIL_LIMITS = 2


@numba.njit(cache=True)
def _heave_monitor(t, y, p, work, slack):
    for i in range(y.shape[0]):
        if not math.isfinite(y[i]):
            return FAIL_NONFINITE
    if abs(y[0]) > 1.0e3:
        return FAIL_LIMITS
    return 0


@numba.njit(cache=True)
def _tensegrity_monitor(t, y, p, work, slack):
    for i in range(y.shape[0]):
        if not math.isfinite(y[i]):
            return FAIL_NONFINITE
    # work holds the tie lengths of the last right-hand side evaluated at (t, y).
    if work[8] < p[tensegrity.LA0] and math.isnan(slack[0]):
        slack[0] = t
    if work[9] < p[tensegrity.LB0] and math.isnan(slack[1]):
        slack[1] = t
    scale = max(p[tensegrity.BL], p[tensegrity.HM])
    if abs(y[2]) > 0.5 * math.pi or y[1] <= 0.0 or abs(y[0] - 0.5 * p[tensegrity.BL]) > 10.0 * scale:
        return FAIL_LIMITS
    return 0


def _make_rk4(rhs, rhs_forced, monitor, n_state, n_dof, tabulated):
    @numba.njit(inline="always")
    def evaluate(b, half, dt, y, p, out, work, forcing):
        """Right-hand side at t = half·dt/2: regular forcing from t, or the tabulated half-step forcing."""
        if tabulated:
            rhs_forced(y, p, forcing[b, half, 0], forcing[b, half, 1], out, work)
        else:
            rhs(half * 0.5 * dt, y, p, out, work)

    @numba.njit(inline="always")
    def record(boundaries, b, k, y):
        """The three energy integrals at period boundary k."""
        boundaries[b, k, 0] = y[n_state - 3]
        boundaries[b, k, 1] = y[n_state - 2]
        boundaries[b, k, 2] = y[n_state - 1]

    @numba.njit(parallel=True, cache=True)
    def integrate(y0, params, dts, n_steps_all, stride, spps, traj, boundaries, ranges, slack, fail_step, fail_code, forcing):
        n_batch = y0.shape[0]
        for b in prange(n_batch):
            p = params[b]
            dt = dts[b]
            n_steps = n_steps_all[b]
            steps_per_period = spps[b]
            y = y0[b].copy()
            k1 = np.empty(n_state)
            k2 = np.empty(n_state)
            k3 = np.empty(n_state)
            k4 = np.empty(n_state)
            tmp = np.empty(n_state)
            work = np.zeros(16)
            sl = slack[b]
            lo = np.empty(n_dof)
            hi = np.empty(n_dof)
            for i in range(n_dof):
                lo[i] = y[i]
                hi[i] = y[i]
            n_out = traj.shape[1]
            if n_out > 0:
                traj[b, 0] = y
            record(boundaries, b, 0, y)
            for step in range(n_steps):
                evaluate(b, 2 * step, dt, y, p, k1, work, forcing)
                code = monitor(step * dt, y, p, work, sl)
                if code != 0:
                    fail_step[b] = step
                    fail_code[b] = code
                    break
                for i in range(n_state):
                    tmp[i] = y[i] + 0.5 * dt * k1[i]
                evaluate(b, 2 * step + 1, dt, tmp, p, k2, work, forcing)
                for i in range(n_state):
                    tmp[i] = y[i] + 0.5 * dt * k2[i]
                evaluate(b, 2 * step + 1, dt, tmp, p, k3, work, forcing)
                for i in range(n_state):
                    tmp[i] = y[i] + dt * k3[i]
                evaluate(b, 2 * step + 2, dt, tmp, p, k4, work, forcing)
                for i in range(n_state):
                    y[i] += dt / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i])
                done = step + 1
                for i in range(n_dof):
                    lo[i] = min(lo[i], y[i])
                    hi[i] = max(hi[i], y[i])
                if n_out > 0 and done % stride == 0:
                    traj[b, done // stride] = y
                if done % steps_per_period == 0:
                    k = done // steps_per_period
                    for i in range(n_dof):
                        ranges[b, k - 1, i] = hi[i] - lo[i]
                        lo[i] = y[i]
                        hi[i] = y[i]
                    record(boundaries, b, k, y)
            if fail_step[b] < 0:
                evaluate(b, 2 * n_steps, dt, y, p, k1, work, forcing)
                code = monitor(n_steps * dt, y, p, work, sl)
                if code != 0:
                    fail_step[b] = n_steps
                    fail_code[b] = code

    return integrate


_KERNELS = {}


def _kernel(system: str, tabulated: bool = False):
    key = (system, tabulated)
    if key not in _KERNELS:
        if system == "heave":
            _KERNELS[key] = _make_rk4(heave.rhs, heave.rhs_forced, _heave_monitor, heave.N_STATE, 1, tabulated)
        elif system == "tensegrity":
            _KERNELS[key] = _make_rk4(tensegrity.rhs, tensegrity.rhs_forced, _tensegrity_monitor, tensegrity.N_STATE, 3, tabulated)
        else:  # pragma: no cover - guarded by the case schema
            raise ValueError(f"unknown system {system!r}")
    return _KERNELS[key]


def rk4_batch(system: str, y0: np.ndarray, params: np.ndarray, dt, n_steps, stride: int, steps_per_period, store: bool = True, forcing: np.ndarray | None = None):
    """Integrate a batch of configurations with classical RK4.

    Parameters
    ----------
    system : {'heave', 'tensegrity'}
    y0 : ndarray (batch, n_state)
        Initial states (q, q̇, then three zeroed energy integrals [J]).
    params : ndarray (batch, n_params)
        Parameter vectors, laid out as :data:`heave.PARAMS` / :data:`tensegrity.PARAMS`.
    dt : float or ndarray (batch,)
        Step [s] of each configuration.
    n_steps : int or ndarray (batch,)
        Number of steps; configuration b covers [0, n_steps[b]·dt[b]].
    stride : int
        Store the state every ``stride`` steps (when ``store``).
    steps_per_period : int or ndarray (batch,)
        Steps per wave period: the energy integrals are recorded at each boundary.
    forcing : ndarray (batch, 2·n_steps + 1, 2), optional
        Tabulated wave force and moment (F_z [N], M_θ [N·m]) at every half step,
        for irregular seas; ``params``' regular-wave amplitudes are then unused.

    Returns
    -------
    dict with ``traj`` (batch, n_out, n_state), ``boundaries`` (batch, n_periods + 1, 3)
    of (work, dissipated, absorbed) [J], ``ranges`` (batch, n_periods, n_dof) the
    peak-to-peak excursion of each coordinate within each period, ``slack`` (batch, 2) first slack time of
    ties A, B [s] (NaN if never), ``fail_step`` (batch,) (−1 if none) and
    ``fail_code`` (batch,).
    """
    y0 = np.ascontiguousarray(y0, dtype=float)
    params = np.ascontiguousarray(params, dtype=float)
    n_batch, n_state = y0.shape
    dts = np.broadcast_to(np.asarray(dt, float), (n_batch,)).copy()
    steps = np.broadcast_to(np.asarray(n_steps, np.int64), (n_batch,)).copy()
    spps = np.broadcast_to(np.asarray(steps_per_period, np.int64), (n_batch,)).copy()
    n_out = int(steps.max()) // stride + 1 if store else 0
    traj = np.full((n_batch, n_out, n_state), np.nan)
    n_periods = int((steps // spps).max())
    boundaries = np.full((n_batch, n_periods + 1, 3), np.nan)
    n_dof = 1 if system == "heave" else 3
    ranges = np.full((n_batch, n_periods, n_dof), np.nan)
    slack = np.full((n_batch, 2), np.nan)
    fail_step = np.full(n_batch, -1, dtype=np.int64)
    fail_code = np.zeros(n_batch, dtype=np.int64)
    tabulated = forcing is not None
    if tabulated:
        forcing = np.ascontiguousarray(forcing, dtype=float)
        if forcing.shape[0] != n_batch or forcing.shape[1] < 2 * int(steps.max()) + 1:
            raise ValueError(f"forcing must have shape (batch, >= 2·n_steps + 1, 2), got {forcing.shape}")
    else:
        forcing = np.zeros((1, 1, 2))
    _kernel(system, tabulated)(y0, params, dts, steps, int(stride), spps, traj, boundaries, ranges, slack, fail_step, fail_code, forcing)
    return {"traj": traj, "boundaries": boundaries, "ranges": ranges, "slack": slack, "fail_step": fail_step, "fail_code": fail_code}


def plain_rhs(system: str, params: np.ndarray):
    """fun(t, y) for scipy, calling the compiled per-configuration right-hand side."""
    mod = heave if system == "heave" else tensegrity
    p = np.ascontiguousarray(params, dtype=float)
    work = np.zeros(16)

    def fun(t, y):
        out = np.empty(mod.N_STATE)
        mod.rhs(t, y, p, out, work)
        return out

    return fun


def reference_solution(system: str, y0, params, duration: float, t_eval=None, rtol: float = 1e-10, atol: float = 1e-12, method: str = "DOP853"):
    """One configuration by :func:`scipy.integrate.solve_ivp` at tight tolerance (the accuracy reference)."""
    from scipy.integrate import solve_ivp

    sol = solve_ivp(plain_rhs(system, params), (0.0, duration), np.asarray(y0, float), method=method, rtol=rtol, atol=atol, t_eval=t_eval, dense_output=t_eval is None)
    if not sol.success:  # pragma: no cover
        raise RuntimeError(f"solve_ivp failed: {sol.message}")
    return sol
