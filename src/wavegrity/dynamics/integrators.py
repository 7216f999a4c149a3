"""Batched fixed-step integration (RK4), compiled with numba, and a solve_ivp reference.

One kernel integrates every system of :mod:`.equations` (heaving float,
free float, tensegrity), with or without radiation memory, in regular or
irregular seas, for a batch of configurations in parallel (``numba.prange``).

Why fixed-step classical RK4 (docs/integrators.md has the accuracy study):

- every configuration of a sweep shares one time grid per wave period, so the
  per-period mean powers (4-2) are read exactly at period boundaries (the step
  divides the wave period);
- the energy integrals are integrated as extra states by the same scheme, so
  the energy balance closes to the integrator's own accuracy;
- the problems are smooth (highest rate a few rad/s), where RK4 at 30–100
  steps per shortest period is accurate to well below 0.1 % in mean power.

The kernel is laid out for what comes next: the step is one function
(:func:`_rk4_step`), so an embedded pair with step control can replace it;
the forcing is evaluated at the stage times from harmonic components (no
tabulated history, any time can be asked); the radiation memory is a set of
modal states; the monitor tracks per-period excursions, strokes, relative
heave, tie tensions and end-stop contact, from which every flag is derived.

Instant start: every compiled function is module-level with ``cache=True``
(no closures, no functions passed as arguments), so numba's on-disk cache
is keyed by this file and hits in every new process; :func:`cache_stats`
reports the hits and misses of the kernel's dispatcher.

A configuration stops at the first non-finite state or the first state
beyond the system's physical limits; the step is recorded and the rest of
its output is NaN, which the caller turns into an error after keeping the
part already computed.
"""

from __future__ import annotations

import hashlib
import math
import os
from pathlib import Path

import numba
import numpy as np
from numba import prange

from ..hydro import nonlinear
from . import equations as eq
from .equations import N_ENERGY, N_FORCE, N_HARM, N_WORK

__all__ = ["integrate_batch", "reference_solution", "plain_rhs", "cache_stats", "FAIL_NONFINITE", "FAIL_LIMITS", "N_PERIOD_STATS", "PERIOD_STATS", "PEAKS"]

FAIL_NONFINITE = 1
FAIL_LIMITS = 2

#: The modules whose compiled functions make up the kernel (in this package; "nonlinear" is
#: wavegrity.hydro.nonlinear, see :data:`KERNEL_SOURCES`).
KERNEL_MODULES = ("integrators", "equations", "tensegrity", "nonlinear")
#: Their source files, relative to this package.
KERNEL_SOURCES = {"integrators": "integrators.py", "equations": "equations.py", "tensegrity": "tensegrity.py", "nonlinear": "../hydro/nonlinear.py"}


def _cache_dirs() -> list[Path]:
    """Where numba keeps this package's cache: next to the sources, or under NUMBA_CACHE_DIR."""
    here = Path(__file__).resolve().parent
    dirs = [here / "__pycache__"]
    if numba.config.CACHE_DIR:
        dirs += [p for p in Path(numba.config.CACHE_DIR).rglob("dynamics") if p.is_dir()]
    return dirs


def invalidate_stale_cache() -> bool:
    """Drop numba's cached kernel when any of its source files changed; return True if dropped.

    numba keys a cached function by its own file only, so a kernel compiled from an
    older :mod:`.equations`, :mod:`.tensegrity` or :mod:`wavegrity.hydro.nonlinear` would
    otherwise be loaded after an edit of those files (an editable install, a patched copy).
    A digest of the kernel sources is kept beside the cache; when it differs, the cache
    files of this package's kernel modules are removed first (the callers: numba itself
    recompiles a changed module's own functions).
    """
    here = Path(__file__).resolve().parent
    digest = hashlib.sha256(b"".join((here / KERNEL_SOURCES[m]).read_bytes() for m in KERNEL_MODULES)).hexdigest()
    dropped = False
    for d in _cache_dirs():
        stamp = d / "wavegrity-kernel.sha256"
        try:
            if d.is_dir() and (not stamp.exists() or stamp.read_text().strip() != digest):
                for m in KERNEL_MODULES:
                    for f in list(d.glob(f"{m}.*.nbi")) + list(d.glob(f"{m}.*.nbc")):
                        f.unlink(missing_ok=True)
                        dropped = True
                tmp = stamp.with_suffix(f".tmp{os.getpid()}")
                tmp.write_text(digest)
                os.replace(tmp, stamp)
        except OSError:  # a read-only install: numba then caches elsewhere or not at all
            continue
    return dropped


invalidate_stale_cache()

#: Per-period statistics the kernel records: peak-to-peak of x, z, θ and of the two
#: generator strokes (heave: the PTO's), max |z − η|, max tie tensions, max end-stop
#: force, time in end-stop contact, and (large-motion models only, else NaN) the smallest
#: and largest submerged volume.
PERIOD_STATS = ("range_x", "range_z", "range_theta", "range_stroke_2", "range_stroke_5", "max_relative_heave", "max_tension_a", "max_tension_b", "max_end_stop_force", "end_stop_contact_time", "min_submerged_volume", "max_submerged_volume")
N_PERIOD_STATS = len(PERIOD_STATS)
#: Whole-run peaks: max tensions, first time each tie exceeded its breaking load, max end-stop
#: force, contact time, number of impacts, first time the float left the water (its bottom at the
#: reference point above the wave), the tensions at the break times, and (large-motion models)
#: the extreme submerged volumes and the first times of full emergence (V = 0) and submersion (V = L B Z).
PEAKS = ("max_tension_a", "max_tension_b", "break_time_a", "break_time_b", "max_end_stop_force", "end_stop_contact_time", "end_stop_impacts", "emergence_time",
         "break_tension_a", "break_tension_b", "min_submerged_volume", "max_submerged_volume", "full_emergence_time", "full_submersion_time")
N_PEAKS = len(PEAKS)
#: PEAKS that start as NaN (times and tensions at events that may never happen).
_NAN_PEAKS = ("break_time_a", "break_time_b", "emergence_time", "break_tension_a", "break_tension_b", "full_emergence_time", "full_submersion_time")


@numba.njit(cache=True)
def _monitor(system, t, y, p, work, f, sl, ps, pk, in_contact, dt, draft):
    """Checks and statistics at the start of a step; returns a failure code (0: none)."""
    for i in range(y.shape[0]):
        if not math.isfinite(y[i]):
            return FAIL_NONFINITE
    rel = abs(y[1] - p[eq.QR + 1] - f[3])
    if rel > ps[5]:
        ps[5] = rel
    if rel > draft and math.isnan(pk[7]) and y[1] - p[eq.QR + 1] - f[3] > draft:
        pk[7] = t
    fs = max(abs(work[17]), abs(work[18]))
    if fs > ps[8]:
        ps[8] = fs
    if fs > pk[4]:
        pk[4] = fs
    if fs > 0.0:
        ps[9] += dt
        pk[5] += dt
        if in_contact[0] == 0:
            pk[6] += 1.0
        in_contact[0] = 1
    else:
        in_contact[0] = 0
    if p[eq.HSNL] != 0.0 or p[eq.FKNL] != 0.0:
        v = work[eq.W_VOL]
        if v < ps[10]:
            ps[10] = v
        if v > ps[11]:
            ps[11] = v
        if v < pk[10]:
            pk[10] = v
        if v > pk[11]:
            pk[11] = v
        if v <= 0.0 and math.isnan(pk[12]):
            pk[12] = t
        if v >= (1.0 - 1e-12) * p[eq.BOXL] * p[eq.BOXB] * p[eq.BOXH] and math.isnan(pk[13]):
            pk[13] = t
    if system == eq.TENSEGRITY:
        ta = work[14]
        tb = work[15]
        if ta > ps[6]:
            ps[6] = ta
        if tb > ps[7]:
            ps[7] = tb
        if ta > pk[0]:
            pk[0] = ta
        if tb > pk[1]:
            pk[1] = tb
        if ta > p[eq.tensegrity.TBA] and math.isnan(pk[2]):
            pk[2] = t
            pk[8] = ta
        if tb > p[eq.tensegrity.TBB] and math.isnan(pk[3]):
            pk[3] = t
            pk[9] = tb
        if work[8] < p[eq.tensegrity.LA0] and math.isnan(sl[0]):
            sl[0] = t
        if work[9] < p[eq.tensegrity.LB0] and math.isnan(sl[1]):
            sl[1] = t
        scale = max(p[eq.tensegrity.BL], p[eq.QR + 1])
        if abs(y[2]) > 0.5 * math.pi or y[1] <= 0.0 or abs(y[0] - 0.5 * p[eq.tensegrity.BL]) > 10.0 * scale:
            return FAIL_LIMITS
        return 0
    if abs(y[0]) > 1.0e3 or abs(y[1]) > 1.0e3 or abs(y[2]) > 0.5 * math.pi:
        return FAIL_LIMITS
    return 0


@numba.njit(cache=True)
def _rk4_step(system, t, dt, y, p, fa, fm, fb, modes, n_modes, k1, k2, k3, k4, tmp, work):
    """One classical RK4 step from (t, y) in place; k1 must already hold dy/dt at (t, y)."""
    n = y.shape[0]
    for i in range(n):
        tmp[i] = y[i] + 0.5 * dt * k1[i]
    eq.rhs(system, tmp, p, fm, modes, n_modes, k2, work, False)
    for i in range(n):
        tmp[i] = y[i] + 0.5 * dt * k2[i]
    eq.rhs(system, tmp, p, fm, modes, n_modes, k3, work, False)
    for i in range(n):
        tmp[i] = y[i] + dt * k3[i]
    eq.rhs(system, tmp, p, fb, modes, n_modes, k4, work, False)
    for i in range(n):
        y[i] += dt / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i])


@numba.njit(parallel=True, cache=True)
def _integrate(system, y0, params, harm, modes, n_modes, drafts, dts, n_steps_all, stride, spps, traj, boundaries, pstats, slack, peaks, fail_step, fail_code):
    n_batch = y0.shape[0]
    n_state = y0.shape[1]
    ne = n_state - N_ENERGY
    n_out = traj.shape[1]
    for b in prange(n_batch):
        p = params[b]
        hb = harm[b]
        mb = modes[b]
        dt = dts[b]
        n_steps = n_steps_all[b]
        spp = spps[b]
        draft = drafts[b]
        y = y0[b].copy()
        k1 = np.empty(n_state)
        k2 = np.empty(n_state)
        k3 = np.empty(n_state)
        k4 = np.empty(n_state)
        tmp = np.empty(n_state)
        nl = p[eq.HSNL] != 0.0 or p[eq.FKNL] != 0.0
        n_comp = hb.shape[0]
        work = np.zeros(N_WORK + (nonlinear.scratch_size(n_comp) if nl else 0))
        fa = np.zeros(N_FORCE + 4 * n_comp)
        fm = np.zeros(N_FORCE + 4 * n_comp)
        fb = np.zeros(N_FORCE + 4 * n_comp)
        lo = np.empty(5)
        hi = np.empty(5)
        obs = np.empty(5)
        ps = np.zeros(N_PERIOD_STATS)
        ps[10] = np.inf
        ps[11] = -np.inf
        in_contact = np.zeros(1, np.int64)
        sl = slack[b]
        pk = peaks[b]
        eq.forcing(0.0, p, hb, fa, nl)
        eq.rhs(system, y, p, fa, mb, n_modes, k1, work, True)
        obs[0] = y[0]
        obs[1] = y[1]
        obs[2] = y[2]
        obs[3] = work[10]
        obs[4] = work[11]
        for i in range(5):
            lo[i] = obs[i]
            hi[i] = obs[i]
        if n_out > 0:
            traj[b, 0] = y
        for i in range(N_ENERGY):
            boundaries[b, 0, i] = y[ne + i]
        for step in range(n_steps):
            t = step * dt
            if step > 0:
                eq.rhs(system, y, p, fa, mb, n_modes, k1, work, True)  # full: the monitor reads the strokes
            code = _monitor(system, t, y, p, work, fa, sl, ps, pk, in_contact, dt, draft)
            if code != 0:
                fail_step[b] = step
                fail_code[b] = code
                break
            obs[3] = work[10]
            obs[4] = work[11]
            lo[3] = min(lo[3], obs[3])
            hi[3] = max(hi[3], obs[3])
            lo[4] = min(lo[4], obs[4])
            hi[4] = max(hi[4], obs[4])
            eq.forcing((2 * step + 1) * 0.5 * dt, p, hb, fm, nl)
            eq.forcing((2 * step + 2) * 0.5 * dt, p, hb, fb, nl)
            _rk4_step(system, t, dt, y, p, fa, fm, fb, mb, n_modes, k1, k2, k3, k4, tmp, work)
            for i in range(fa.shape[0]):
                fa[i] = fb[i]
            done = step + 1
            for i in range(3):
                lo[i] = min(lo[i], y[i])
                hi[i] = max(hi[i], y[i])
            if n_out > 0 and done % stride == 0:
                traj[b, done // stride] = y
            if done % spp == 0:
                k = done // spp
                for i in range(5):
                    pstats[b, k - 1, i] = hi[i] - lo[i]
                for i in range(5, 10):
                    pstats[b, k - 1, i] = ps[i]
                    ps[i] = 0.0
                pstats[b, k - 1, 10] = ps[10] if math.isfinite(ps[10]) else np.nan
                pstats[b, k - 1, 11] = ps[11] if math.isfinite(ps[11]) else np.nan
                ps[10] = np.inf
                ps[11] = -np.inf
                for i in range(3):
                    lo[i] = y[i]
                    hi[i] = y[i]
                lo[3] = hi[3] = obs[3]
                lo[4] = hi[4] = obs[4]
                for i in range(N_ENERGY):
                    boundaries[b, k, i] = y[ne + i]
        if fail_step[b] < 0:
            eq.rhs(system, y, p, fa, mb, n_modes, k1, work, True)
            code = _monitor(system, n_steps * dt, y, p, work, fa, sl, ps, pk, in_contact, dt, draft)
            if code != 0:
                fail_step[b] = n_steps
                fail_code[b] = code


def cache_stats() -> dict:
    """Hits and misses of numba's on-disk cache for the kernel in this process."""
    st = _integrate.stats
    return {"cache_hits": sum(st.cache_hits.values()), "cache_misses": sum(st.cache_misses.values())}


def _batch_array(a, n_batch, name, dtype=float):
    arr = np.ascontiguousarray(np.broadcast_to(np.asarray(a, dtype), (n_batch,)))
    return arr.copy()


def integrate_batch(system: str, y0, params, harmonics, modes, dt, n_steps, stride: int, steps_per_period, store: bool = True, draft=np.inf):
    """Integrate a batch of configurations with classical RK4 (see the module docstring).

    Parameters
    ----------
    system : {'heave', 'float', 'tensegrity'}
    y0 : ndarray (batch, n_state)
        Initial states: q, q̇, 2 per radiation mode, then five zeroed energy integrals [J].
    params : ndarray (batch, N_PARAMS)
        Parameter vectors laid out as :data:`.equations.PARAMS`.
    harmonics : ndarray (batch, n_components, N_HARM)
        Excitation and elevation components (ω [rad/s], a, b per dof [N, N·m], a, b of η [m],
        wavenumber k [rad/m], e^{−2kh}).
    modes : ndarray (batch, n_modes, 6)
        Radiation modes (Re λ, Im λ [1/s], Re r, Im r, influenced dof, radiating dof); n_modes may be 0.
    dt : float or ndarray (batch,)
        Step [s].
    n_steps : int or ndarray (batch,)
        Number of steps; configuration b covers [0, n_steps[b]·dt[b]].
    stride : int
        Store the state every ``stride`` steps (when ``store``).
    steps_per_period : int or ndarray (batch,)
        Steps per wave period: energies and period statistics are recorded at each boundary.
    draft : float or ndarray (batch,)
        Draft [m], for the first time the float leaves the water.

    Returns
    -------
    dict with ``traj`` (batch, n_out, n_state), ``boundaries`` (batch, n_periods + 1, 5)
    of (work, dissipated, radiated, absorbed, end-stop loss) [J], ``period_stats``
    (batch, n_periods, :data:`PERIOD_STATS`), ``peaks`` (batch, :data:`PEAKS`), ``slack``
    (batch, 2) first slack time of ties A, B [s] (NaN: never), ``fail_step`` (batch,)
    (−1: none) and ``fail_code`` (batch,).
    """
    if system not in eq.SYSTEMS:
        raise ValueError(f"unknown system {system!r} (known: {', '.join(eq.SYSTEMS)})")
    y0 = np.ascontiguousarray(y0, dtype=float)
    params = np.ascontiguousarray(params, dtype=float)
    harmonics = np.ascontiguousarray(harmonics, dtype=float)
    modes = np.ascontiguousarray(modes, dtype=float)
    if y0.ndim != 2 or params.ndim != 2 or harmonics.ndim != 3 or modes.ndim != 3:
        raise ValueError("y0 and params must be 2-D, harmonics and modes 3-D (batch first)")
    n_batch = y0.shape[0]
    n_modes = modes.shape[1]
    for name, arr in (("params", params), ("harmonics", harmonics), ("modes", modes)):
        if arr.shape[0] != n_batch:
            raise ValueError(f"{name} has {arr.shape[0]} configurations, y0 has {n_batch}")
    if params.shape[1] != eq.N_PARAMS:
        raise ValueError(f"params must have {eq.N_PARAMS} columns, got {params.shape[1]}")
    if harmonics.shape[2] != N_HARM or harmonics.shape[1] < 1:
        raise ValueError(f"harmonics must have shape (batch, >= 1, {N_HARM}), got {harmonics.shape}")
    if modes.shape[2] != 6:
        raise ValueError(f"modes must have shape (batch, n_modes, 6), got {modes.shape}")
    if y0.shape[1] != eq.n_state(n_modes):
        raise ValueError(f"y0 must have {eq.n_state(n_modes)} columns for {n_modes} modes, got {y0.shape[1]}")
    if n_modes and (np.any(modes[:, :, 4:] < 0) or np.any(modes[:, :, 4:] > 2)):
        raise ValueError("mode dof indices must be 0, 1 or 2")
    dts = _batch_array(dt, n_batch, "dt")
    steps = _batch_array(n_steps, n_batch, "n_steps", np.int64)
    spps = _batch_array(steps_per_period, n_batch, "steps_per_period", np.int64)
    drafts = _batch_array(draft, n_batch, "draft")
    if np.any(~(dts > 0)) or np.any(steps < 1) or np.any(spps < 1) or int(stride) < 1:
        raise ValueError("dt must be > 0 and n_steps, steps_per_period, stride >= 1")
    n_out = int(steps.max()) // int(stride) + 1 if store else 0
    traj = np.full((n_batch, n_out, y0.shape[1]), np.nan)
    n_periods = int((steps // spps).max())
    boundaries = np.full((n_batch, n_periods + 1, N_ENERGY), np.nan)
    pstats = np.full((n_batch, n_periods, N_PERIOD_STATS), np.nan)
    slack = np.full((n_batch, 2), np.nan)
    peaks = np.zeros((n_batch, N_PEAKS))
    peaks[:, [PEAKS.index(k) for k in _NAN_PEAKS]] = np.nan
    peaks[:, PEAKS.index("min_submerged_volume")] = np.inf
    peaks[:, PEAKS.index("max_submerged_volume")] = -np.inf
    fail_step = np.full(n_batch, -1, dtype=np.int64)
    fail_code = np.zeros(n_batch, dtype=np.int64)
    _integrate(np.int64(eq.SYSTEMS[system]), y0, params, harmonics, modes, np.int64(n_modes), drafts, dts, steps, np.int64(stride), spps, traj, boundaries, pstats, slack, peaks, fail_step, fail_code)
    for name in ("min_submerged_volume", "max_submerged_volume"):
        col = peaks[:, PEAKS.index(name)]
        col[~np.isfinite(col)] = np.nan
    return {"traj": traj, "boundaries": boundaries, "period_stats": pstats, "peaks": peaks, "slack": slack, "fail_step": fail_step, "fail_code": fail_code}


def plain_rhs(system: str, params, harmonics, modes):
    """fun(t, y) for scipy, calling the compiled per-configuration right-hand side."""
    code = np.int64(eq.SYSTEMS[system])
    p = np.ascontiguousarray(params, dtype=float)
    h = np.ascontiguousarray(harmonics, dtype=float)
    m = np.ascontiguousarray(modes, dtype=float).reshape(-1, 6)
    nm = np.int64(m.shape[0])
    work = np.zeros(N_WORK + nonlinear.scratch_size(h.shape[0]))
    f = np.zeros(N_FORCE + 4 * h.shape[0])
    nl = bool(p[eq.HSNL] != 0.0 or p[eq.FKNL] != 0.0)

    def fun(t, y):
        out = np.empty(y.shape[0])
        eq.forcing(float(t), p, h, f, nl)
        eq.rhs(code, np.ascontiguousarray(y, float), p, f, m, nm, out, work, True)
        return out

    return fun


def reference_solution(system: str, y0, params, harmonics, modes, duration: float, t_eval=None, rtol: float = 1e-10, atol: float = 1e-12, method: str = "DOP853"):
    """One configuration by :func:`scipy.integrate.solve_ivp` at tight tolerance (the accuracy reference)."""
    from scipy.integrate import solve_ivp

    sol = solve_ivp(plain_rhs(system, params, harmonics, modes), (0.0, duration), np.asarray(y0, float), method=method, rtol=rtol, atol=atol, t_eval=t_eval, dense_output=t_eval is None)
    if not sol.success:  # pragma: no cover
        raise RuntimeError(f"solve_ivp failed: {sol.message}")
    return sol
