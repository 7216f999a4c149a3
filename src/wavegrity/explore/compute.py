"""What the explorer computes on a change, independent of the page (used by the app and the benchmark).

:func:`simulate_views` runs :func:`wavegrity.dynamics.run.simulate` on the
case and turns the Dataset into the arrays the views draw: the time series,
the per-period mean absorbed power, the animation frames of the X-frame
(joints from :func:`wavegrity.mechanism.reverse_position`, tie tensions,
the free surface), the bounds and flags of
:func:`wavegrity.harvest.bounds.run_bounds`.

:func:`sweep_views` is the live sweep: the mean absorbed power against one
key over a span of values, in ONE :func:`wavegrity.harvest.evaluation.evaluate_batch`
call that also holds the current configuration (last), whose validity flags
(:data:`wavegrity.flags.RUN_FLAGS`) the page shows beside the power.

Both accept ``check()``, called between stages (and on every progress step of
the batch), which raises :class:`Superseded` when a newer change has arrived:
a superseded computation stops at the next stage instead of piling up.
"""

from __future__ import annotations

import copy
import math
import warnings
from dataclasses import dataclass
from typing import Callable

import numpy as np

from ..cases import Case, case_from_dict
from ..dynamics.model import system_parameters
from ..dynamics.run import simulate
from ..errors import WavegrityError
from ..flags import flag_names
from ..harvest.bounds import run_bounds
from ..harvest.evaluation import evaluate_batch
from ..mechanism import XFrame, reverse_position
from ..waves.dispersion import wavenumber
from .controls import Control, sweep_values

__all__ = ["Superseded", "SweepResult", "simulate_views", "sweep_views", "MAX_FRAMES", "N_SURFACE", "N_SWEEP"]

#: Most animation frames sent to the page (the stored series is subsampled beyond).
MAX_FRAMES = 800
#: Points of the free surface drawn across the scene.
N_SURFACE = 49
#: Points of the live sweep.
N_SWEEP = 50


class Superseded(Exception):
    """A newer change arrived: the computation in progress is abandoned."""


def _noop():
    return None


def _tie_params(kernel) -> dict:
    """The ties' stiffness [N/m] and free lengths [m] of the run's kernel parameters."""
    (ka, kb), (la0, lb0) = kernel.tie_stiffness, kernel.tie_free_length
    return {"k_a": ka, "k_b": kb, "free_length_a": la0, "free_length_b": lb0}


def _surface(params, case: Case, x: np.ndarray, x0: float, t: np.ndarray) -> np.ndarray:
    """η(x, t) [m] on the grid (frames × points): right-travelling, η = (H/2) cos(k(x − x0) − ωt) or its sum."""
    w = case["wave"]
    if params.sea is None:
        wave = params.wave
        return 0.5 * wave.height * np.cos(wave.wavenumber * (x[None, :] - x0) - wave.angular_frequency * t[:, None])

    c = params.sea.components
    keep = c.amplitude > 0
    om, a, ph = c.omega[keep], c.amplitude[keep], c.phase[keep]
    k = np.asarray(wavenumber(om, w["depth"], w["g"]), float)
    et = a[None, :] * np.exp(1j * (om[None, :] * t[:, None] + ph[None, :]))  # frames × components
    ex = np.exp(-1j * k[:, None] * (x[None, :] - x0))  # components × points
    return (et @ ex).real


def simulate_views(case: Case, check: Callable[[], None] = _noop) -> dict:
    """Run the case and return the data of every view (plain dicts of numpy arrays and numbers).

    Raises the library's errors (InputError, SimulationError) unchanged.
    """

    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        ds = simulate(case)
    check()
    messages = list(dict.fromkeys(str(w.message) for w in caught))
    params = system_parameters(case)
    kernel = params.kernel  # the run's parameters, by name
    system = case.system
    mech = "s2" in ds and case["mechanism"]["base_length"] is not None
    t = ds["time"].values
    q = ds["position"].values
    dofs = [str(d) for d in ds["dof"].values]
    f = case["float"]
    if mech:
        l0 = float(kernel.base_length)
        hm = float(kernel.rest_pose[1])  # the base depth hm: p = (L0/2, hm) at rest
        rest = {"surge": 0.5 * l0, "heave": hm, "pitch": 0.0}
        water, x0 = hm, 0.5 * l0
    else:
        l0, hm = 0.0, 0.0
        rest = {}
        water, x0 = 0.0, 0.0
    series = {"t": t}
    for i, name in enumerate(dofs):
        col = q[:, i] - rest.get(name, 0.0)
        series[name] = np.degrees(col) if name == "pitch" else col
    for name in ("surge", "heave", "pitch"):
        series.setdefault(name, np.zeros_like(t))
    gens = [g for g in ("2", "5") if f"s{g}" in ds]
    for g in gens:
        s = ds[f"s{g}"].values
        neutral = kernel.generator_neutral_length[0 if g == "2" else 1]
        series[f"s{g}"] = s - neutral
    for g in ("2", "5"):
        series.setdefault(f"s{g}", np.zeros_like(t))
    gp = [ds[v].values for v in ("generator_power_2", "generator_power_5", "generator_power") if v in ds]
    series["p_abs"] = np.sum(gp, axis=0) if gp else np.zeros_like(t)
    series["p_wave"] = ds["power"].values
    series["eta"] = series["heave"] - ds["relative_heave"].values if "relative_heave" in ds else np.zeros_like(t)
    period = float(ds.attrs.get("wave_period", params.wave.period))
    pp = ds["mean_absorbed_power_per_period"].values
    periods = {"t_end": (np.arange(pp.size) + 1.0) * period, "p": pp}

    # Animation frames.
    stride = max(1, math.ceil(t.size / MAX_FRAMES))
    idx = np.arange(0, t.size, stride)
    tf = t[idx]
    length = float(f["length"])
    valid = np.all(np.isfinite(q[idx]), axis=1)
    if mech:
        frame = XFrame(float(kernel.platform_length), l0, float(kernel.point_offset))
        p1 = np.full((idx.size, 2), np.nan)
        p2 = np.full((idx.size, 2), np.nan)
        if valid.any():
            st = reverse_position(frame, q[idx][valid, 0], q[idx][valid, 1], q[idx][valid, 2] + np.pi)
            p1[valid], p2[valid] = np.asarray(st.p1), np.asarray(st.p2)
        px, pz = q[idx, 0], q[idx, 1]
        ties = _tie_params(kernel)
        la, lb = ds["la"].values[idx], ds["lb"].values[idx]
        ta = ties["k_a"] * np.maximum(la - ties["free_length_a"], 0.0)
        tb = ties["k_b"] * np.maximum(lb - ties["free_length_b"], 0.0)
        slack_a = (la < ties["free_length_a"]).astype(float)
        slack_b = (lb < ties["free_length_b"]).astype(float)
    else:
        px = q[idx, dofs.index("surge")] if "surge" in dofs else np.zeros(idx.size)
        pz = q[idx, dofs.index("heave")] if "heave" in dofs else np.zeros(idx.size)
        th = q[idx, dofs.index("pitch")] if "pitch" in dofs else np.zeros(idx.size)
        u = np.stack([np.cos(th), np.sin(th)], axis=1) * 0.5 * length
        p1 = np.stack([px, pz], axis=1) + u
        p2 = np.stack([px, pz], axis=1) - u
        ta = tb = slack_a = slack_b = la = lb = np.zeros(idx.size)
    # The animation only draws: single precision halves what the page receives.
    frames = {
        k: np.asarray(v, np.float32)
        for k, v in {
            "p1x": p1[:, 0],
            "p1z": p1[:, 1],
            "p2x": p2[:, 0],
            "p2z": p2[:, 1],
            "px": px,
            "pz": pz,
            "ta": ta,
            "tb": tb,
            "slack_a": slack_a,
            "slack_b": slack_b,
            "la": la,
            "lb": lb,
        }.items()
    }
    frames["t"] = tf
    depth = float(case["wave"]["depth"])
    height = float(f["height"])
    amp = float(np.nanmax(np.abs(series["eta"]))) if series["eta"].size else 0.0
    amp = max(amp, 0.5 * float(params.wave.height))
    if mech:
        xmin, xmax = -0.25 * l0 - 0.5 * length, 1.25 * l0 + 0.5 * length
        ymin = min(-0.6, water - depth - 0.3) if water - depth > -2.0 else -0.6
        ymax = water + max(height, amp) + 0.6 * max(length, 1.0)
    else:
        xmin, xmax = -1.5 * length - 1.0, 1.5 * length + 1.0
        ymin = max(-depth, -max(2.0 * height, 2.5 * amp, 1.0)) - 0.3
        ymax = max(2.0 * height, 2.5 * amp, 1.0)
    xs = np.linspace(xmin, xmax, N_SURFACE)
    check()
    eta = _surface(params, case, xs, x0, tf)
    scene = {
        "mech": float(mech),
        "water": water,
        "x0": x0,
        "floor": water - depth,
        "base_length": l0,
        "length": length,
        "height": height,
        "draft": float(f["draft"]),
        "xmin": xmin,
        "xmax": xmax,
        "ymin": ymin,
        "ymax": ymax,
        "n_frames": int(idx.size),
        "n_surface": N_SURFACE,
        "frame_dt": float(tf[1] - tf[0]) if tf.size > 1 else 1.0,
    }
    summary = {
        k: float(ds[k])
        for k in (
            "mean_absorbed_power",
            "mean_electrical_power",
            "mean_excitation_power",
            "mean_dissipated_power",
            "wave_power",
            "relative_heave_amplitude",
            "absorbed_standard_error",
        )
        if k in ds
    }
    summary["settled"] = bool(ds["settled"])
    summary["time_step"] = float(ds.attrs.get("time_step", float("nan")))
    summary["wave_period"] = period
    for k in (
        "slack_time_a",
        "slack_time_b",
        "stroke_2",
        "stroke_5",
        "stroke",
        "mean_generator_power_2",
        "mean_generator_power_5",
    ):
        if k in ds:
            summary[k] = float(ds[k])
    bounds, bound_flags = {}, []
    try:
        b = run_bounds(ds, case)
        bounds = {**b.bounds_dict(), "capture_width": b.capture_width, "capture_width_ratio": b.capture_width_ratio}
        bound_flags = list(b.flags)
    except (WavegrityError, KeyError, AttributeError) as exc:  # a system the bounds do not cover
        messages.append(f"bounds not available for this case: {exc}")
    return {
        "series": series,
        "periods": periods,
        "frames": frames,
        "surface": {"eta": eta.ravel().astype(np.float32)},
        "surface_x": {"x": xs},
        "scene": scene,
        "summary": summary,
        "bounds": bounds,
        "bound_flags": bound_flags,
        "warnings": messages,
        "system": system,
    }


@dataclass
class SweepResult:
    """The live sweep of one key: values, powers, bounds and flags; the current configuration last in the batch."""

    key: str
    unit: str
    values: np.ndarray
    power: np.ndarray  # mean absorbed power [W], NaN where refused or failed
    budal: np.ndarray
    point_absorber: np.ndarray
    flags: list  # flag names of each point
    refused: list  # (value, library message) of the values the library refused
    current_value: float | None
    current_power: float
    current_flags: list
    current_bits: int
    batch_calls: int

    def as_source(self) -> dict:
        return {
            "x": self.values,
            "p": self.power,
            "budal": self.budal,
            "pal": self.point_absorber,
            "flagged": np.array([bool(f) for f in self.flags], float),
            "flags": [", ".join(f) or "none" for f in self.flags],
        }


def sweep_views(
    case: Case,
    raw: dict,
    source: str,
    control: Control,
    lo,
    hi,
    n: int = N_SWEEP,
    progress: Callable[[int, int], None] | None = None,
    check: Callable[[], None] = _noop,
) -> SweepResult:
    """Mean absorbed power against ``control`` over [lo, hi] (``n`` points), one ``evaluate_batch`` call."""

    values = sweep_values(control, lo, hi, n)
    cases, where, refused = [], [], []
    for i, v in enumerate(values):
        r = copy.deepcopy(raw)
        r.setdefault(control.section, {})[control.key] = v
        try:
            cases.append(case_from_dict(r, source))
            where.append(i)
        except WavegrityError as exc:
            refused.append((v, str(exc)))
    check()

    def prog(done, total):
        check()
        if progress:
            progress(done, total)

    def row(ds, j):
        return (
            float(ds["mean_absorbed_power"][j]),
            float(ds["budal_bound"][j]),
            float(ds["point_absorber_limit"][j]),
            int(ds["flags"][j]),
        )

    batch = cases + [case]
    try:
        out = evaluate_batch(batch, progress=prog)
        results = [row(out, j) for j in range(len(batch))]
        calls = 1
    except WavegrityError:
        # A configuration is refused inside the batch (e.g. the mechanism cannot be assembled
        # there): find which by running each alone. Only on this path is the sweep more than one call.
        results, kept = [], []
        for j, c in enumerate(cases):
            check()
            try:
                results.append(row(evaluate_batch([c]), 0))
                kept.append(where[j])
            except WavegrityError as exc:
                refused.append((values[where[j]], str(exc)))
        where = kept
        results.append(row(evaluate_batch([case]), 0))
        calls = len(cases) + 1
    check()
    m = len(values)
    power = np.full(m, np.nan)
    budal = np.full(m, np.nan)
    pal = np.full(m, np.nan)
    flags = [[] for _ in range(m)]
    for (p, b, pa, bits), i in zip(results[:-1], where):
        power[i], budal[i], pal[i] = p, b, pa
        flags[i] = flag_names(bits)
    cur = case.data[control.section].get(control.key)
    refused.sort(key=lambda vm: vm[0])
    return SweepResult(
        key=control.dotted,
        unit=control.unit,
        values=np.asarray(values, float),
        power=power,
        budal=budal,
        point_absorber=pal,
        flags=flags,
        refused=refused,
        current_value=None if cur is None else float(cur),
        current_power=results[-1][0],
        current_flags=flag_names(results[-1][3]),
        current_bits=results[-1][3],
        batch_calls=calls,
    )
