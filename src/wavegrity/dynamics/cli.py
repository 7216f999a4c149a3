"""`wavegrity simulate`, `wavegrity sweep`, `wavegrity plot` (registered on import)."""

from __future__ import annotations

import sys
import warnings

import click
import numpy as np

from ..cli import cli, emit, json_option

set_option = click.option("--set", "overrides", multiple=True, metavar="SECTION.KEY=VALUE", help="Override a case key (repeatable), e.g. --set ties.stiffness=500.")


def _load(case_path, overrides, duration):
    from ..cases import load_case, parse_override

    over = dict(parse_override(o) for o in overrides)
    if duration is not None:
        over["simulation.duration"] = float(duration)
    return load_case(case_path, over)


def _finite_or_none(x):
    x = float(x)
    return x if np.isfinite(x) else None


@cli.command()
@click.argument("case_path", metavar="CASE.toml", type=click.Path(dir_okay=False))
@click.option("--duration", type=float, default=None, help="Simulated time [s] (overrides simulation.duration).")
@set_option
@click.option("--out", "out_path", type=click.Path(dir_okay=False), default=None, help="Write the full result to this NetCDF file.")
@json_option
def simulate(case_path, duration, overrides, out_path, as_json):
    """Time-domain simulation of a case (heave: 2-53; tensegrity: 3-55).

    Prints mean_power [W] (mean power of the wave forces over the last full
    wave period, 4-2; in an irregular sea over the analysis window after
    simulation.discard), mean_absorbed_power [W], mean_power_per_period [W],
    settled, wave_power [W per metre of crest, 2-47 or the sea's energy flux]
    and slack (time of the first slack tie [s], or null). Irregular seas add
    the seed, the standard error of the absorbed power and the run length
    needed for a 5 % standard error.
    """
    from ..dynamics.simulate import NotSettledWarning, SimulationError, simulate as run
    from ..io import write_netcdf

    case = _load(case_path, overrides, duration)
    try:
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always", NotSettledWarning)
            ds = run(case)
    except SimulationError as exc:
        if out_path and exc.partial is not None:
            write_netcdf(exc.partial, out_path)
            raise SimulationError(f"{exc} (partial result written to {out_path})") from None
        raise
    for w in caught:
        click.echo(f"wavegrity: warning: {w.message}", err=True)
    if out_path:
        write_netcdf(ds, out_path)
    slack = None
    if "slack_time_a" in ds:
        times = [t for t in (float(ds.slack_time_a), float(ds.slack_time_b)) if np.isfinite(t)]
        slack = min(times) if times else None
    result = {
        "mean_power": float(ds.mean_power),
        "mean_absorbed_power": float(ds.mean_absorbed_power),
        "mean_power_per_period": [float(x) for x in ds.mean_power_per_period.values],
        "settled": bool(ds.settled),
        "wave_power": float(ds.wave_power),
        "slack": slack,
        "energy_balance_error": float(np.abs(ds.energy_balance_error).max()),
        "time_step": ds.attrs["time_step"],
    }
    from ..harvest.bounds import run_bounds

    bounds = run_bounds(ds, case)
    result.update(electrical_power=float(ds.electrical_power), capture_width=bounds.capture_width, bounds=bounds.bounds_dict(), flags=bounds.flags)
    if "mean_generator_power_2" in ds:
        eff = case["pto"]["efficiency"]
        result["generators"] = {
            name: {"mean_power": float(ds[f"mean_generator_power_{g}"]), "electrical_power": eff * float(ds[f"mean_generator_power_{g}"]), "stroke": float(ds[f"stroke_{g}"])}
            for name, g in (("1S2", "2"), ("4S5", "5"))
        }
    if "seed" in ds.attrs:
        result.update(seed=int(ds.attrs["seed"]), absorbed_standard_error=float(ds.absorbed_standard_error), run_length_for_5_percent=float(ds.run_length_for_5_percent), repeat_period=float(ds.attrs["repeat_period"]), analysis_window=float(ds.attrs["analysis_window"]))
    if not as_json:
        result["mean_power_per_period"] = f"{len(ds.mean_power_per_period)} values, last {float(ds.mean_power_per_period[-1]):.6g}"
        result["bounds"] = ", ".join(f"{k} {v:.4g}" for k, v in result["bounds"].items())
        result["flags"] = "; ".join(result["flags"]) or "none"
        if "generators" in result:
            result["generators"] = "; ".join(f"{k}: {v['mean_power']:.4g} W, stroke {v['stroke']:.3g} m" for k, v in result["generators"].items())
    emit(result, as_json, {"mean_power": "W", "mean_absorbed_power": "W", "absorbed_standard_error": "W", "run_length_for_5_percent": "s", "repeat_period": "s", "analysis_window": "s", "wave_power": "W/m", "slack": "s", "energy_balance_error": "J", "time_step": "s", "mean_power_per_period": "W", "capture_width": "m", "electrical_power": "W"})


@cli.command()
@click.argument("case_path", metavar="CASE.toml", type=click.Path(dir_okay=False))
@click.option("--vary", "varies", multiple=True, required=True, metavar="SECTION.KEY=START:STOP:N", help="A swept key, N values from START to STOP inclusive (repeatable).")
@click.option("--duration", type=float, default=None, help="Simulated time [s].")
@set_option
@click.option("--out", "out_path", type=click.Path(dir_okay=False), default=None, help="Write the sweep to this NetCDF file.")
@json_option
def sweep(case_path, varies, duration, overrides, out_path, as_json):
    """Run every combination of the --vary keys as one batch.

    --json prints {"parameters": {key: [values]}, "mean_power": [W, in grid
    order: C order over the --vary options as given]}.
    """
    from tqdm import tqdm

    from ..dynamics.simulate import SimulationError, parse_vary, sweep as run
    from ..io import write_netcdf

    case = _load(case_path, overrides, duration)
    grid = [parse_vary(v) for v in varies]
    total = int(np.prod([len(g) for _, g in grid]))
    bar = tqdm(total=total, desc="preparing", unit="config", disable=not sys.stderr.isatty(), file=sys.stderr)

    def progress(done, n, stage):
        bar.set_description(stage)
        bar.n = done
        bar.refresh()

    try:
        ds = run(case, grid, progress=progress)
    except SimulationError as exc:
        bar.close()
        if out_path and exc.partial is not None:
            write_netcdf(exc.partial, out_path)
            raise SimulationError(f"{exc} (partial result written to {out_path})") from None
        raise
    bar.close()
    if out_path:
        write_netcdf(ds, out_path)
    params = {k: [float(v) for v in g] for k, g in grid}
    result = {"parameters": params, "mean_power": [float(x) for x in ds.mean_power.values.ravel()], "settled": [bool(x) for x in ds.settled.values.ravel()]}
    if as_json:
        emit(result, True)
        return
    keys = list(params)
    click.echo("  " + "  ".join(f"{k:>24}" for k in keys) + f"  {'mean_power (W)':>16}  settled")
    for idx, (p, s) in enumerate(zip(result["mean_power"], result["settled"])):
        where = np.unravel_index(idx, tuple(len(v) for v in params.values()))
        click.echo("  " + "  ".join(f"{params[k][i]:>24.6g}" for k, i in zip(keys, where)) + f"  {p:>16.6g}  {s}")


@cli.command()
@click.argument("path", metavar="RUN.nc|SWEEP.nc", type=click.Path(dir_okay=False))
@click.option("--out", "out_dir", type=click.Path(file_okay=False), default="figures", show_default=True, help="Output folder.")
@click.option("--t-max", type=float, default=12.0, show_default=True, help="Time window of the run figures [s], as the thesis shows 12 s; 0 for the whole run.")
def plot(path, out_dir, t_max):
    """Figures 4-3 to 4-8 from a run (and its settling; for an irregular sea also its spectrum and elevation),
    power against the swept keys of a sweep (Figure 4-9 style), or the matrices of a power matrix; PNG and SVG."""
    from ..io import read_netcdf
    from ..plots import save_figure
    from ..plots.dynamics import run_figures, settling_figure, sweep_figures

    ds = read_netcdf(path)
    written = []
    if "probability" in ds:
        from ..plots.seas import power_matrix_figure

        written += save_figure(power_matrix_figure(ds), out_dir, "power_matrix")
    elif "time" in ds.dims:
        if "eta" in ds:
            from ..plots.seas import elevation_figure, spectrum_figure

            written += save_figure(spectrum_figure(ds.frequency.values, ds.spectrum.values, f"{ds.attrs.get('wave_type')} spectrum, seed {ds.attrs.get('seed')}"), out_dir, "spectrum")
            written += save_figure(elevation_figure(ds.time.values, ds.eta.values), out_dir, "elevation")
        for name, fig in run_figures(ds, t_max or None).items():
            written += save_figure(fig, out_dir, name)
        written += save_figure(settling_figure(ds), out_dir, "settling")
    else:
        for name, fig in sweep_figures(ds).items():
            written += save_figure(fig, out_dir, name)
    for p in written:
        click.echo(str(p))
