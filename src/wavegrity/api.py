"""The Python API: every command of the CLI as one function (the CLI is a thin layer over these).

- :func:`load_case`: a case from a TOML file, a dict (the TOML's tables) or a bundled
  example's name, with ``{"section.key": value}`` overrides checked against the system.
- :func:`simulate`: one time-domain run (:mod:`wavegrity.dynamics.simulate`) with its
  bounds and validity flags.
- :func:`sweep`: every combination of varied keys, one batch per chunk of configurations
  (:func:`wavegrity.dynamics.batch.run_batch`): powers, capture width and flags per
  configuration, on one dim per varied key.
- :func:`optimize_pto`: the PTO damping of largest mean absorbed power.
- :func:`power_matrix`: powers, capture width and flags per (H_m0, T_e) bin, and the AEP.
- :func:`reproduce`: the whole thesis regenerated into a folder.

Powers are named as everywhere in wavegrity (docs/conventions.md): ``mean_excitation_power``
(the wave forces), ``mean_dissipated_power`` (radiation and viscous damping),
``mean_absorbed_power`` (the PTO) and ``mean_electrical_power`` (efficiency × absorbed),
in W. Flags are ``[{"code", "message"}]`` lists (:mod:`wavegrity.flags`).
"""

from __future__ import annotations

import itertools
import math
import warnings
from pathlib import Path
from typing import Any, Callable, Mapping, Sequence

import numpy as np
import xarray as xr

from . import _deferred_dask
from . import cases as _cases
from . import flags as _flags
from .cases import Case
from .dynamics import simulate as _simulate
from .dynamics.batch import run_batch
from .dynamics.simulate import case_is_int
from .errors import InputError, Terminated
from .harvest import optimal as _optimal
from .harvest.bounds import run_bounds
from .studies import power_matrix as _power_matrix
from .studies.power_matrix import read_scatter

__all__ = [
    "load_case",
    "example_path",
    "example_names",
    "check_overrides_apply",
    "simulate",
    "run_flags",
    "sweep",
    "parse_vary",
    "flag_lists",
    "optimize_pto",
    "power_matrix",
    "reproduce",
]

Progress = Callable[[int, int], None]

_deferred_dask.install()  # 0.2 s off every command: no dask.array import until dask is used

# ----------------------------------------------------------------- cases


def example_path(name: str) -> Path:
    """Path of a bundled example case or data file (``"thesis_tensegrity"`` or ``"thesis_tensegrity.toml"``).

    The examples ship inside the package (``wavegrity/examples``), so they are found from a
    wheel install as from the checkout (where ``examples/`` at the root points to them).
    """
    root = _cases.EXAMPLES
    for candidate in (name, f"{name}.toml"):
        p = root / candidate
        if p.is_file():
            return p
    raise InputError(f"no bundled example {name!r} (known: {', '.join(example_names())})")


def example_names() -> list[str]:
    """File names of the bundled examples."""
    root = _cases.EXAMPLES
    return sorted(p.name for p in root.iterdir() if p.suffix in (".toml", ".csv"))


#: Keys that apply only to some systems: "section" or "section.key" → the systems they apply to.
SYSTEM_KEYS: dict[str, tuple[str, ...]] = {
    "mechanism": ("tensegrity",),
    "ties": ("tensegrity",),
    "mooring": ("heave",),
    "pto": ("heave", "tensegrity"),
    **{
        f"pto.{k}_{g}": ("tensegrity",)
        for k in ("damping", "stiffness", "stroke_min", "stroke_max")
        for g in ("2", "5")
    },
}


def check_overrides_apply(case: Case, keys) -> None:
    """Raise :class:`InputError` if an overridden key does not apply to the case's system."""
    for dotted in keys:
        section = dotted.split(".")[0]
        allowed = SYSTEM_KEYS.get(dotted, SYSTEM_KEYS.get(section))
        if allowed is not None and case.system not in allowed:
            raise InputError(
                f"{dotted} does not apply to a {case.system} case (case.system = {case.system!r}; it applies to {' and '.join(allowed)})"
            )


def load_case(source: str | Path | Mapping | Case, overrides: Mapping[str, Any] | None = None) -> Case:
    """A validated case from a TOML file, a dict of its tables, a bundled example's name, or a Case.

    ``overrides``: ``{"section.key": value}`` applied and validated (None removes a key);
    a key that does not apply to the case's system (``ties.stiffness`` for a heaving float)
    is an :class:`InputError` naming the system.
    """
    overrides = dict(overrides or {})
    if isinstance(source, Case):
        case = source.with_overrides(overrides) if overrides else source
    elif isinstance(source, Mapping):
        raw = {sec: dict(v) for sec, v in source.items()}
        for dotted, value in overrides.items():
            _cases.apply_override(raw, dotted, value)
        case = _cases.case_from_dict(raw)
    else:
        path = Path(source)
        if not path.exists() and path.parent == Path(".") and path.suffix in ("", ".toml"):
            try:
                path = example_path(str(source))
            except InputError:
                pass  # load_case below names the missing file
        case = _cases.load_case(path, overrides)
    check_overrides_apply(case, overrides)
    return case


# ----------------------------------------------------------------- one run


def run_flags(ds: xr.Dataset, case: Case, bounds=None) -> list[dict]:
    """The validity flags of a run of :func:`simulate` (bounds, linear theory, settling, ties, end stops)."""

    bounds = bounds or run_bounds(ds, case)
    extra = []
    if not bool(ds.settled):
        if "seed" in ds.attrs:
            extra.append(
                _flags.flag(
                    "not_settled",
                    f"the mean absorbed power has not settled: standard error {float(ds.absorbed_standard_error):.4g} W over the {ds.attrs['analysis_window']:g}-s window (above 5 %); about {float(ds.run_length_for_5_percent):.0f} s needed",
                )
            )
        else:
            extra.append(
                _flags.flag(
                    "not_settled",
                    f"the per-period mean power has not settled within {case['simulation']['duration']:g} s: the mean powers depend on the run length",
                )
            )
    if "slack_time_a" in ds:
        times = [(t, s) for t, s in ((float(ds.slack_time_a), "A"), (float(ds.slack_time_b), "B")) if math.isfinite(t)]
        if times:
            t, side = min(times)
            extra.append(_flags.flag("slack_tie", f"tie {side} went slack at {t:.4g} s"))
    if "end_stop_contact_time" in ds and float(ds.end_stop_contact_time) > 0:
        extra.append(
            _flags.flag(
                "end_stop_contact",
                f"end stops in contact for {float(ds.end_stop_contact_time):.4g} s ({int(ds.end_stop_impacts)} impacts, peak {float(ds.max_end_stop_force):.4g} N)",
            )
        )
    for side in ("a", "b"):
        if f"break_time_{side}" in ds and math.isfinite(float(ds[f"break_time_{side}"])):
            extra.append(
                _flags.flag(
                    "tie_breaking_load",
                    f"tie {side.upper()} exceeded its breaking load at {float(ds[f'break_time_{side}']):.4g} s ({float(ds[f'break_tension_{side}']):.4g} N)",
                )
            )
    base = bounds.flag_list()
    if case["hydro"]["hydrostatics"] == "nonlinear" and case["hydro"]["froude_krylov"] == "nonlinear":
        # the body-exact model follows the wetted surface: "outside linear theory" is the linear model's flag
        base = [f for f in base if f["code"] not in ("leaves_water", "submerged", "leaves_water_and_submerged")]
    return _flags.merge(base, extra)


def _attach_flags(ds: xr.Dataset, flags: list[dict]) -> xr.Dataset:
    ds["flags"] = ((), np.int32(_flags.bits(flags)), _flags.cf_attrs("validity flags of the run (bit field)"))
    ds.attrs["flag_codes"] = " ".join(f["code"] for f in flags)
    ds.attrs["flag_messages"] = " | ".join(f["message"] for f in flags)
    return ds


def simulate(case, overrides: Mapping[str, Any] | None = None, duration: float | None = None) -> xr.Dataset:
    """One time-domain run of ``case`` (a Case, a path, a dict or an example's name).

    Returns the Dataset of :func:`wavegrity.dynamics.simulate.simulate` (SI units in each
    variable's ``units``; ``mean_excitation_power``, ``mean_dissipated_power``,
    ``mean_absorbed_power``, ``mean_electrical_power`` [W], ``capture_width`` [m]) with its
    validity flags: ``flags`` (CF bit field) and the attributes ``flag_codes`` and
    ``flag_messages``. An unsettled run also warns (NotSettledWarning).
    """

    over = dict(overrides or {})
    if duration is not None:
        over["simulation.duration"] = float(duration)
    case = load_case(case, over)
    ds = _simulate.simulate(case)
    bounds = run_bounds(ds, case)
    ds["capture_width"] = (
        (),
        bounds.capture_width,
        {"units": "m", "long_name": "capture width, mean absorbed power / incident wave power per metre"},
    )
    return _attach_flags(ds, run_flags(ds, case, bounds))


# ----------------------------------------------------------------- sweeps


def parse_vary(text: str) -> tuple[str, np.ndarray]:
    """``section.key=START:STOP:N`` → (key, N values from START to STOP inclusive)."""

    return _simulate.parse_vary(text)


def _messages(v: dict, i: int) -> dict[str, str]:
    """Messages with the numbers of configuration ``i`` (``v``: flattened variables)."""

    def get(name):
        return float(v[name][i]) if name in v else float("nan")

    p, rel = get("mean_absorbed_power"), get("relative_heave_amplitude")
    m = {
        "above_budal_bound": f"absorbed power {p:.4g} W exceeds Budal's upper bound ({get('budal_bound'):.4g} W)",
        "above_point_absorber_limit": f"absorbed power {p:.4g} W exceeds the point-absorber limit ({get('point_absorber_limit'):.4g} W)",
        "stroke_above_limit": f"stroke {get('max_stroke'):.3g} m exceeds pto.stroke_limit",
        "leaves_water": f"heave amplitude relative to the wave {rel:.3g} m exceeds the draft: the float leaves the water (outside linear theory)",
        "submerged": f"heave amplitude relative to the wave {rel:.3g} m exceeds the freeboard: the float goes under (outside linear theory)",
    }
    if "failure" in v and str(v["failure"][i]):
        m["diverged"] = str(v["failure"][i])
    return m


def flag_lists(ds: xr.Dataset) -> list[list[dict]]:
    """The ``[{"code", "message"}]`` list of every configuration (or bin) of a :func:`sweep`,
    :func:`power_matrix` or run_batch Dataset, in C order over the dims of its ``flags``."""
    names = (
        "flags",
        "mean_absorbed_power",
        "relative_heave_amplitude",
        "budal_bound",
        "point_absorber_limit",
        "max_stroke",
        "failure",
    )
    v = {k: ds[k].values.ravel() for k in names if k in ds and ds[k].dims == ds.flags.dims}
    out = []
    for i in range(v["flags"].size):
        fl = _flags.from_bits(int(v["flags"][i]), _messages(v, i))
        for f in fl:
            if f["code"] == _flags.MERGED:
                rel = float(v["relative_heave_amplitude"][i]) if "relative_heave_amplitude" in v else float("nan")
                f["message"] = (
                    f"heave amplitude relative to the wave {rel:.3g} m exceeds the draft and the freeboard: the float leaves the water and goes under (outside linear theory)"
                )
        out.append(fl)
    return out


def run_chunked(cases: Sequence[Case], progress: Progress | None = None, chunk: int | None = None) -> xr.Dataset:
    """:func:`~wavegrity.dynamics.batch.run_batch` over ``cases`` in chunks (one compiled batch each),
    calling ``progress(done, total)`` after every chunk; the results concatenated on ``configuration``."""

    cases = list(cases)
    n = len(cases)
    chunk = chunk or min(MAX_CHUNK, max(2, math.ceil(n / 20)))
    parts = []
    try:
        for start in range(0, n, chunk):
            parts.append(run_batch(cases[start : start + chunk]))
            if progress:
                progress(min(start + chunk, n), n)
    except BaseException as exc:  # Ctrl-C or SIGTERM between chunks: keep what was completed
        if parts and isinstance(exc, (KeyboardInterrupt, Terminated)):  # Terminated: SIGTERM
            done = sum(p.sizes["configuration"] for p in parts)
            part = xr.concat(parts, dim="configuration") if len(parts) > 1 else parts[0]
            part = part.assign_coords(configuration=np.arange(done))
            part.attrs["partial"] = (
                f"interrupted: {done} of {n} configurations completed (the first {done} in grid order); the rest were not run"
            )
            exc.partial = part
        raise
    ds = xr.concat(parts, dim="configuration") if len(parts) > 1 else parts[0]
    return ds.assign_coords(configuration=np.arange(n))


#: The largest chunk of configurations in one compiled call: Ctrl-C and SIGTERM are seen between
#: chunks (the compiled kernel cannot be interrupted), so a chunk stays a few seconds long.
MAX_CHUNK = 1000


#: Summary variables of a sweep (from run_batch), in this order.
SWEEP_VARIABLES = (
    "mean_excitation_power",
    "mean_dissipated_power",
    "mean_absorbed_power",
    "mean_electrical_power",
    "capture_width",
    "incident_wave_power",
    "budal_bound",
    "point_absorber_limit",
    "settled",
    "failed",
    "failure",
    "flags",
    "relative_heave_amplitude",
    "max_stroke",
    "mean_end_stop_loss",
    "slack_time_a",
    "slack_time_b",
)


def dim_name(key: str) -> str:
    """The dim of a varied key in a sweep's Dataset (the key as given, ``section.key``)."""
    return key


def sweep(
    case,
    vary,
    overrides: Mapping[str, Any] | None = None,
    duration: float | None = None,
    progress: Progress | None = None,
) -> xr.Dataset:
    """Every combination of the varied keys of ``case``, integrated in batches.

    Parameters
    ----------
    case : Case, path, dict or example name
    vary : dict {"section.key": values} or list of (key, values) or of "section.key=START:STOP:N"
        The grid, C order over the keys as given (the last fastest).
    progress : callable(done, total), optional
        Called after each chunk of configurations.

    Returns
    -------
    xarray.Dataset
        One dim per varied key; ``mean_excitation_power``, ``mean_dissipated_power``,
        ``mean_absorbed_power``, ``mean_electrical_power`` [W], ``capture_width`` [m],
        ``incident_wave_power`` [W/m], ``budal_bound``, ``point_absorber_limit`` [W],
        ``settled``, ``failed``, ``flags`` (CF bit field; :func:`flag_lists` gives the
        ``[{"code", "message"}]`` list of each configuration) and the peaks of
        :func:`~wavegrity.dynamics.batch.run_batch`.
    """

    over = dict(overrides or {})
    if duration is not None:
        over["simulation.duration"] = float(duration)
    case = load_case(case, over)
    if isinstance(vary, Mapping):
        vary = list(vary.items())
    grid = [parse_vary(v) if isinstance(v, str) else (str(v[0]), np.atleast_1d(np.asarray(v[1], float))) for v in vary]
    if not grid:
        raise InputError("sweep needs at least one varied key")
    keys = [k for k, _ in grid]
    if len(set(keys)) != len(keys):
        raise InputError(f"a sweep names a key twice: {keys}")
    for k, g in grid:
        if g.size == 0:
            raise InputError(f"varied key {k} has no values")
    check_overrides_apply(case, keys)
    combos = list(itertools.product(*[g for _, g in grid]))
    cases = [
        case.with_overrides({k: (int(v) if case_is_int(k) else float(v)) for k, v in zip(keys, combo)})
        for combo in combos
    ]
    b = run_chunked(cases, progress)
    shape = tuple(g.size for _, g in grid)
    dims = tuple(dim_name(k) for k in keys)
    data = {}
    for name, var in b.data_vars.items():
        values = var.values.astype(np.int32) if name == "flags" else var.values
        data[name] = (dims, values.reshape(shape), dict(var.attrs))
    data["flags"][2].update(_flags.cf_attrs("validity flags of the configuration (bit field)"))
    ordered = {k: data[k] for k in SWEEP_VARIABLES if k in data}
    ordered.update({k: v for k, v in data.items() if k not in ordered})
    coords = {dim_name(k): (dim_name(k), g) for k, g in grid}
    attrs = {"system": case.system, "case": case.source, "grid_order": "C order over " + ", ".join(keys)}
    wp = b.incident_wave_power.values
    if np.ptp(wp) == 0:
        attrs["wave_power"] = float(wp[0])
    ds = xr.Dataset(ordered, coords=coords, attrs=attrs)
    ds.attrs["flag_codes"] = " ".join(sorted({f["code"] for fl in flag_lists(ds) for f in fl}))
    return ds


# ----------------------------------------------------------------- studies


def optimize_pto(
    case, mode: str = "common", overrides: Mapping[str, Any] | None = None, progress: Progress | None = None
):
    """The PTO damping of largest mean absorbed power (:func:`wavegrity.harvest.optimal.optimize_pto`).

    Returns an :class:`~wavegrity.harvest.optimal.OptimalPTO`: ``optimal_damping`` [N·s/m],
    ``mean_absorbed_power``, ``mean_electrical_power`` [W], ``bounds``, ``flag_list()``
    (with ``optimum_at_search_bound`` when the optimum lies at a bound of the search range).
    """

    return _optimal.optimize_pto(load_case(case, overrides), mode, progress=progress)


def power_matrix(
    case, scatter, overrides: Mapping[str, Any] | None = None, progress: Progress | None = None
) -> xr.Dataset:
    """Powers, capture width and flags per (H_m0, T_e) bin of a scatter diagram, and the annual energy.

    ``scatter``: a CSV path (or bundled example name) or the DataArray of
    :func:`wavegrity.studies.power_matrix.read_scatter`. See
    :func:`wavegrity.studies.power_matrix.power_matrix`.
    """

    if not isinstance(scatter, xr.DataArray):
        path = Path(scatter)
        if not path.exists() and path.parent == Path("."):
            try:
                path = example_path(str(scatter))
            except InputError:
                pass
        scatter = read_scatter(path)
    return _power_matrix.power_matrix(load_case(case, overrides), scatter, progress=progress)


def reproduce(out_dir: str | Path = "reproduction", quick: bool = False, progress=None):
    """Regenerate the thesis into ``out_dir`` (report.html, report.md, figures, CSVs); returns its sections.

    ``progress``: optional callable(step_name, i, n).
    """
    from .studies import reproduce as rep  # heavy optional dependency: the report's stack (matplotlib, Jinja2, BEM)

    with warnings.catch_warnings():
        return rep.reproduce(out_dir, quick=quick, progress=progress)
