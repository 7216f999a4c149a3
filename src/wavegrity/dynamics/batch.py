"""Many configurations in one call of the compiled integrator: the engine of sweeps and studies.

:func:`run_batch` takes a list of validated cases of one system and returns
an :class:`xarray.Dataset` on one dim, ``configuration``, with the summary
results of every configuration (SI units in each variable's ``units``):

- ``mean_excitation_power``: mean power of the wave (excitation) forces [W]
- ``mean_dissipated_power``: mean power dissipated by radiation and viscous damping [W]
- ``mean_absorbed_power``: mean power absorbed by the PTO [W]
- ``mean_electrical_power``: efficiency × absorbed [W]
- ``capture_width``: absorbed / incident wave power per metre [m]
- ``incident_wave_power``: J [W/m]; ``budal_bound``, ``point_absorber_limit`` [W]
- ``settled`` (bool), ``failed`` (bool), ``failure`` (str, empty if none)
- ``flags``: CF flag bits (``flag_masks``, ``flag_meanings`` attrs), see :data:`FLAGS`
- ``relative_heave_amplitude`` [m], ``max_stroke`` [m] over the analysis window
- tensegrity: ``slack_time_a``, ``slack_time_b`` [s] (NaN: never slack),
  ``max_tension_a``, ``max_tension_b`` [N], ``break_time_a``/``_b`` [s] and
  ``break_tension_a``/``_b`` [N] (first time and tension past ``[ties]
  breaking_tension``; flag ``tie_breaking_load``)
- end stops: ``max_end_stop_force`` [N], ``end_stop_contact_time`` [s],
  ``end_stop_impacts``, ``mean_end_stop_loss`` [W] (not in the absorbed
  power; flag ``end_stop_contact``)
- ``emergence_time`` [s]; with body-exact hydrostatics or Froude–Krylov also
  ``full_emergence_time``, ``full_submersion_time`` [s] and the extreme
  submerged volumes [m³] (docs/large-motions.md)

A configuration that diverges is kept, with ``failed`` true and its cause in
``failure``; the others are unaffected. ``progress(done, total)`` is called
as configurations are prepared and integrated.
"""

from __future__ import annotations

from typing import Callable, Sequence

import numpy as np
import xarray as xr

from ..cases import Case
from ..errors import InputError
from ..harvest.bounds import budal_upper_bound, point_absorber_limit
from ..resources import check_case
from ..waves import wave_power
from .integrators import FAIL_STEP, PEAKS, PERIOD_STATS
from .model import ACTIVE
from .simulate import (
    _accuracy_variables,
    _discard_periods,
    _fail_message,
    _prepare,
    _settled,
    _window_stats,
    energy_floor,
    peak_variables,
    run_prepared,
)

__all__ = ["FLAGS", "flag_names", "run_batch"]

#: Validity flags, one bit each (CF ``flag_masks``/``flag_meanings``).
FLAGS = {
    "diverged": 1,
    "not_settled": 2,
    "above_point_absorber_limit": 4,
    "above_budal_bound": 8,
    "leaves_water": 16,
    "submerged": 32,
    "stroke_above_limit": 64,
    "slack_tie": 128,
    "end_stop_contact": 256,
    "tie_breaking_load": 512,
    "inaccurate": 2048,
}


def flag_names(bits: int) -> list[str]:
    """The names of the flags set in ``bits``."""
    return [name for name, bit in FLAGS.items() if int(bits) & bit]


def _flag_attrs() -> dict:
    return {
        "units": "1",
        "long_name": "validity flags of the configuration (bit field)",
        "flag_masks": np.array(list(FLAGS.values()), dtype=np.int64),
        "flag_meanings": " ".join(FLAGS),
    }


def run_batch(cases: Sequence[Case], progress: Callable[[int, int], None] | None = None) -> xr.Dataset:
    """Integrate every case of ``cases`` (one system) in one batch; see the module docstring."""
    cases = list(cases)
    if not cases:
        raise InputError("run_batch needs at least one configuration")
    systems = {c.system for c in cases}
    if len(systems) != 1:
        raise InputError(f"a batch holds one system, got {sorted(systems)}")
    system = systems.pop()
    check_case(cases[0], len(cases), "this batch")  # memory and steps estimated before allocation
    prepared = []
    for i, c in enumerate(cases):
        prepared.append(_prepare(c))
        if progress:
            progress(i + 1, 2 * len(cases))
    n = len(prepared)
    dts = np.array([p[2] for p in prepared])
    out = run_prepared(prepared)
    periods = np.array([p[0].wave.period for p in prepared])
    b = out["boundaries"]
    res = {k: np.full(n, np.nan) for k in ("exc", "dis", "abs", "j", "budal", "pal", "stop")}
    settled = np.zeros(n, bool)
    failed = out["fail_step"] >= 0
    failure = np.array([""] * n, dtype=object)
    flags = np.zeros(n, np.int64)
    rel_heave = np.full(n, np.nan)
    stroke = np.full(n, np.nan)
    wave_cache: dict = {}  # a sweep over design keys meets the same sea in every configuration
    k0s = [None] * n  # irregular: the first period of the analysis window
    for i, (c, p) in enumerate(zip(cases, prepared)):
        mp = p[0]
        rows = np.flatnonzero(np.isfinite(b[i, :, 0]))
        wkey = (mp.wave.height, mp.wave.period, mp.wave.depth, mp.wave.rho, mp.wave.g)
        if mp.sea is None and wkey not in wave_cache:
            wave_cache[wkey] = (float(wave_power(*wkey)), float(mp.wave.wavelength))
        if mp.sea is not None:
            if rows.size > 1:
                k0 = k0s[i] = _discard_periods(c, mp, rows.size - 1)
                st = _window_stats(b[i], periods[i], k0)
                res["exc"][i], res["abs"][i] = st["mean_excitation_power"], st["mean_absorbed_power"]
                res["dis"][i] = (b[i, rows[-1], 1] + b[i, rows[-1], 2] - b[i, k0, 1] - b[i, k0, 2]) / (
                    (rows[-1] - k0) * periods[i]
                )
                res["stop"][i] = (b[i, rows[-1], 4] - b[i, k0, 4]) / ((rows[-1] - k0) * periods[i])
            res["j"][i] = mp.sea.energy_flux
        else:
            if rows.size > 1:
                last = rows[-1]
                d = (b[i, last] - b[i, last - 1]) / periods[i]
                res["exc"][i], res["dis"][i], res["abs"][i], res["stop"][i] = d[0], d[1] + d[2], d[3], d[4]
            res["j"][i] = wave_cache[wkey][0]
        pp = np.diff(b[i, :, 0]) / periods[i]
        sim = c["simulation"]
        settled[i] = (
            _settled(
                pp, out["period_stats"][i][:, list(ACTIVE[system])], sim["settle_periods"], sim["settle_tolerance"]
            )
            if mp.sea is None
            else True
        )
        # Validity over the analysis window: the last period (regular) or after the discard (irregular).
        ps = out["period_stats"][i]
        okp = np.flatnonzero(np.isfinite(ps[:, 0]))
        if okp.size:
            k0 = okp[-1] if mp.sea is None else min(_discard_periods(c, mp, okp.size), okp[-1])
            window = ps[k0 : okp[-1] + 1]
            rel = float(np.max(window[:, PERIOD_STATS.index("max_relative_heave")]))
            rel_heave[i] = rel
            stroke[i] = (
                float(np.max(window[:, [PERIOD_STATS.index("range_stroke_2"), PERIOD_STATS.index("range_stroke_5")]]))
                if system == "tensegrity"
                else float(np.max(window[:, 1]))
            )
            # Linear hydrostatics and Froude-Krylov forces hold while the float neither leaves the
            # water nor goes under; the body-exact model (both nonlinear) follows the wetted surface,
            # so these flags do not apply to it (its emergence and submersion times are reported).
            body_exact = c["hydro"]["hydrostatics"] == "nonlinear" and c["hydro"]["froude_krylov"] == "nonlinear"
            if rel > f_draft(c) and not body_exact:
                flags[i] |= FLAGS["leaves_water"]
            if rel > c["float"]["height"] - c["float"]["draft"] and not body_exact:
                flags[i] |= FLAGS["submerged"]
            limited = system == "tensegrity" or c["pto"]["damping"] > 0
            if limited and stroke[i] > c["pto"]["stroke_limit"]:
                flags[i] |= FLAGS["stroke_above_limit"]
        pk = out["peaks"][i]
        if pk[PEAKS.index("end_stop_contact_time")] > 0:
            flags[i] |= FLAGS["end_stop_contact"]
        if np.isfinite(pk[PEAKS.index("break_time_a")]) or np.isfinite(pk[PEAKS.index("break_time_b")]):
            flags[i] |= FLAGS["tie_breaking_load"]
        f = c["float"]
        res["budal"][i] = budal_upper_bound(
            mp.wave.height, mp.wave.period, f["length"] * f["beam"] * f["height"], mp.wave.rho, mp.wave.g
        )
        wl = wave_cache[wkey][1] if mp.sea is None else mp.wave.wavelength
        res["pal"][i] = point_absorber_limit(res["j"][i], wl, "heave" if system == "heave" else "all")
        if failed[i]:
            failure[i] = _fail_message(
                int(out["fail_code"][i]), out["fail_step"][i] * dts[i], system, float(out["tolerance"][i]), mp
            )
            flags[i] |= FLAGS["inaccurate"] if out["fail_code"][i] == FAIL_STEP else FLAGS["diverged"]
        else:
            why = out["refusal"][i]
            if why:  # a residual above tolerance is an error, not a number in a table
                failed[i] = True
                failure[i] = why
                flags[i] |= FLAGS["inaccurate"]
        if failed[i]:  # diverged or inaccurate: no mean power of a run that did not finish well
            for k in ("exc", "dis", "abs", "stop"):
                res[k][i] = np.nan
        if not settled[i]:
            flags[i] |= FLAGS["not_settled"]
        if res["abs"][i] > res["pal"][i]:
            flags[i] |= FLAGS["above_point_absorber_limit"]
        if res["abs"][i] > res["budal"][i]:
            flags[i] |= FLAGS["above_budal_bound"]
        if system == "tensegrity" and np.isfinite(out["slack"][i]).any():
            flags[i] |= FLAGS["slack_tie"]
    if progress:
        progress(2 * n, 2 * n)
    eff = np.array([c["pto"]["efficiency"] for c in cases])
    dims = ("configuration",)
    data = {
        "mean_excitation_power": (
            dims,
            res["exc"],
            {"units": "W", "long_name": "mean power of the wave excitation forces"},
        ),
        "mean_dissipated_power": (
            dims,
            res["dis"],
            {"units": "W", "long_name": "mean power dissipated by radiation and viscous damping"},
        ),
        "mean_absorbed_power": (dims, res["abs"], {"units": "W", "long_name": "mean power absorbed by the PTO"}),
        "mean_electrical_power": (
            dims,
            eff * res["abs"],
            {"units": "W", "long_name": "mean electrical power (PTO efficiency x absorbed)"},
        ),
        "incident_wave_power": (
            dims,
            res["j"],
            {"units": "W/m", "long_name": "incident wave power per metre of crest"},
        ),
        "capture_width": (
            dims,
            np.maximum(res["abs"], 0.0) / res["j"],
            {"units": "m", "long_name": "capture width, absorbed power / incident wave power per metre"},
        ),
        "budal_bound": (dims, res["budal"], {"units": "W", "long_name": "Budal's upper bound (pi/4) rho g H V / T"}),
        "point_absorber_limit": (
            dims,
            res["pal"],
            {"units": "W", "long_name": "point-absorber limit J lambda/2pi (heave) or 3 J lambda/2pi (all modes)"},
        ),
        "settled": (dims, settled, {"units": "1", "long_name": "per-period mean power settled"}),
        "failed": (
            dims,
            failed,
            {"units": "1", "long_name": "the run diverged, or was refused for not meeting its tolerance (see failure)"},
        ),
        "failure": (dims, failure.astype(str), {"long_name": "cause of the failure (empty: none)"}),
        "flags": (dims, flags, _flag_attrs()),
        "relative_heave_amplitude": (
            dims,
            rel_heave,
            {"units": "m", "long_name": "max |z - eta| over the analysis window (sampled at the time step)"},
        ),
        "max_stroke": (
            dims,
            stroke,
            {
                "units": "m",
                "long_name": "largest peak-to-peak generator stroke (heave: PTO stroke) in a wave period of the analysis window",
            },
        ),
        "mean_end_stop_loss": (
            dims,
            res["stop"],
            {
                "units": "W",
                "long_name": "mean power lost in the end stops over the analysis window (not part of the absorbed power)",
            },
        ),
    }
    if system == "tensegrity":
        data["slack_time_a"] = (
            dims,
            out["slack"][:, 0],
            {"units": "s", "long_name": "first time tie A went slack (NaN: never)"},
        )
        data["slack_time_b"] = (
            dims,
            out["slack"][:, 1],
            {"units": "s", "long_name": "first time tie B went slack (NaN: never)"},
        )
    data.update(peak_variables(out, system, dims, (n,)))
    data.update(
        _accuracy_variables(
            out,
            np.arange(n),
            periods,
            k0s,
            [energy_floor(c) for c in cases],
            cases[0]["simulation"]["tolerance"],
            dims,
            (n,),
        )
    )
    return xr.Dataset(data, coords={"configuration": np.arange(n)}, attrs={"system": system})


def f_draft(case: Case) -> float:
    return case["float"]["draft"]
