"""`wavegrity spectrum` and `wavegrity power-matrix` (registered on import)."""

from __future__ import annotations

import sys

import click
import numpy as np

from ..cli import cli, emit, json_option
from ..constants import GRAVITY, RHO_SEAWATER


@cli.command()
@click.option(
    "--type",
    "kind",
    type=click.Choice(["jonswap", "pierson-moskowitz"]),
    required=True,
    help="Spectral form (IEC TS 62600-2).",
)
@click.option("--hm0", type=float, required=True, help="Significant wave height H_m0 [m].")
@click.option("--tp", type=float, default=None, help="Peak period T_p [s] (or --te).")
@click.option("--te", type=float, default=None, help="Energy period T_e [s] (instead of --tp).")
@click.option("--gamma", type=float, default=3.3, show_default=True, help="JONSWAP peak enhancement γ [-].")
@click.option("--fmin", type=float, required=True, help="Lowest frequency [Hz].")
@click.option("--fmax", type=float, required=True, help="Highest frequency [Hz].")
@click.option("--n", "n", type=int, required=True, help="Number of frequencies (uniform grid).")
@click.option("--depth", type=float, default=None, help="Water depth h [m] for the energy flux (default: deep water).")
@click.option("--rho", type=float, default=RHO_SEAWATER, show_default=True, help="Water density [kg/m³].")
@click.option("--g", "g", type=float, default=GRAVITY, show_default=True, help="Gravitational acceleration [m/s²].")
@click.option(
    "--plot",
    "plot_path",
    type=click.Path(dir_okay=False),
    default=None,
    help="Also draw the spectrum to this PNG/SVG file.",
)
@json_option
def spectrum(kind, hm0, tp, te, gamma, fmin, fmax, n, depth, rho, g, plot_path, as_json):
    """A wave spectrum and its parameters: frequency [Hz], density [m²/Hz], hm0 [m], te, tp [s], energy_flux [W/m]."""
    from .._validation import positive
    from ..errors import InputError
    from ..io import check_output_file
    from ..resources import check_spectrum
    from ..waves import spectra

    check_output_file(plot_path, option="--plot", figure=True)  # before computing anything
    if (tp is None) == (te is None):
        raise InputError("give exactly one of --tp and --te")
    if n < 2:
        raise InputError(f"--n must be >= 2, got {n}")
    for name, value in (("--fmin", fmin), ("--fmax", fmax), ("--hm0", hm0), ("--rho", rho), ("--g", g)) + (
        (("--depth", depth),) if depth is not None else ()
    ):
        positive(name, value, {"--rho": "kg/m^3", "--g": "m/s^2", "--fmin": "Hz", "--fmax": "Hz"}.get(name, "m"))
    if not fmin < fmax:
        raise InputError(f"--fmin must be < --fmax, got {fmin:g} and {fmax:g} Hz")
    check_spectrum(n)
    gam = gamma if kind == "jonswap" else 1.0
    spectra.check_gamma(gam, "--gamma")
    tp = tp if tp is not None else float(spectra.peak_period_from_energy_period(te, gam))
    f = np.linspace(fmin, fmax, n)
    s = spectra.jonswap(f, hm0, tp, gam) if kind == "jonswap" else spectra.pierson_moskowitz(f, hm0, tp)
    h = np.inf if depth is None else depth
    result = {
        "frequency": f,
        "density": s,
        "hm0": spectra.significant_height(f, s),
        "te": spectra.energy_period(f, s),
        "tp": spectra.peak_period(f, s),
        "energy_flux": spectra.energy_flux(f, s, h, rho, g),
        "energy_flux_depth": "deep water" if depth is None else depth,
    }
    from ..cli import require_finite

    require_finite(result)
    if plot_path:
        from ..plots import save_figure
        from ..plots.seas import spectrum_figure
        from pathlib import Path

        p = Path(plot_path)
        save_figure(
            spectrum_figure(f, s, f"{kind}, H_m0 = {hm0:g} m, T_p = {tp:.3g} s"),
            p.parent,
            p.stem,
            (p.suffix.lstrip(".") or "png",),
        )
    units = {
        "frequency": "Hz",
        "density": "m^2/Hz",
        "hm0": "m",
        "te": "s",
        "tp": "s",
        "energy_flux": "W/m",
        "energy_flux_depth": "m",
    }
    if not as_json:
        result["frequency"] = f"{n} values, {fmin:g} to {fmax:g}"
        result["density"] = f"peak {float(np.max(s)):.4g} at {f[int(np.argmax(s))]:.4g} Hz"
        units = {**units, "density": "m^2/Hz"}
    emit(result, as_json, units)


@cli.command("power-matrix")
@click.argument("case_path", metavar="CASE.toml", type=click.Path(dir_okay=False))
@click.option(
    "--scatter",
    "scatter_path",
    type=click.Path(dir_okay=False),
    required=True,
    help="Scatter diagram CSV: header 'hm0, <Te bin centres [s]>', rows of H_m0 [m] then occurrences.",
)
@click.option(
    "--set", "overrides", multiple=True, metavar="SECTION.KEY=VALUE", help="Override a case key (repeatable)."
)
@click.option(
    "--out", "out_path", type=click.Path(dir_okay=False), default=None, help="Write the matrices to this NetCDF file."
)
@click.option(
    "--plot",
    "plot_path",
    type=click.Path(dir_okay=False),
    default=None,
    help="Also draw the matrices to this PNG/SVG file.",
)
@json_option
def power_matrix_cmd(case_path, scatter_path, overrides, out_path, plot_path, as_json):
    """Mean powers, capture width and validity flags over (H_m0, T_e) bins, and the annual energy [Wh] of a scatter diagram.

    --json prints hm0 [m], te [s], the matrices (rows H_m0, columns T_e; null for bins that
    do not occur) mean_excitation_power, mean_dissipated_power, mean_absorbed_power,
    mean_electrical_power [W], capture_width [m], settled, flags (per bin a list of
    {"code", "message"}), annual_energy [Wh] and the seed; and per bin, when the case has
    them, the large-motion quantities (max_tension_a/_b [N], break_time_a/_b [s],
    max_end_stop_force [N], end_stop_contact_time [s], end_stop_impacts, mean_end_stop_loss
    [W], emergence_time, full_emergence_time, full_submersion_time [s], min/max_submerged_volume
    [m³]) and the achieved accuracy (energy_balance_residual, power_error, tolerance).
    """
    from tqdm import tqdm

    from ..api import flag_lists, load_case
    from ..cases import parse_override
    from ..io import write_netcdf
    from .power_matrix import OPTIONAL_BIN_VARIABLES, power_matrix, read_scatter

    from ..io import check_output_file, read_text

    check_output_file(out_path, (".nc",))  # before computing
    check_output_file(plot_path, option="--plot", figure=True)
    case = load_case(case_path, dict(parse_override(o) for o in overrides))
    read_text(scatter_path, "scatter file")  # one line if it is missing or not UTF-8
    scatter = read_scatter(scatter_path)
    bar = tqdm(
        total=int((scatter.values > 0).sum()),
        desc="power matrix",
        unit="bin",
        disable=not sys.stderr.isatty(),
        file=sys.stderr,
    )

    def progress(done, total):
        bar.n = done
        bar.refresh()

    ds = power_matrix(case, scatter, progress=progress)
    bar.close()
    if out_path:
        write_netcdf(ds, out_path)
    if plot_path:
        from pathlib import Path

        from ..plots import save_figure
        from ..plots.seas import power_matrix_figure

        p = Path(plot_path)
        save_figure(power_matrix_figure(ds), p.parent, p.stem, (p.suffix.lstrip(".") or "png",))
    run = ds.probability.values > 0
    fl = np.empty(ds.flags.shape, dtype=object)
    for k, f in enumerate(flag_lists(ds)):
        fl[np.unravel_index(k, ds.flags.shape)] = f

    def matrix(name):
        return [[None if not np.isfinite(x) else float(x) for x in row] for row in ds[name].values]

    result = {
        "hm0": ds.hm0.values,
        "te": ds.te.values,
        **{
            name: matrix(name)
            for name in (
                "mean_excitation_power",
                "mean_dissipated_power",
                "mean_absorbed_power",
                "mean_electrical_power",
                "capture_width",
            )
        },
        "settled": [[bool(s) if r else None for s, r in zip(row, rr)] for row, rr in zip(ds.settled.values, run)],
        "flags": [[list(fl[i, j]) if run[i, j] else None for j in range(ds.te.size)] for i in range(ds.hm0.size)],
        "annual_energy": float(ds.annual_energy),
        "seed": int(ds.attrs["seed"]),
    }
    extra = [k for k in OPTIONAL_BIN_VARIABLES if k in ds]
    result.update({k: matrix(k) for k in extra})
    units = {
        "hm0": "m",
        "te": "s",
        "mean_excitation_power": "W",
        "mean_dissipated_power": "W",
        "mean_absorbed_power": "W",
        "mean_electrical_power": "W",
        "capture_width": "m",
        "annual_energy": "Wh",
        **{k: ds[k].attrs["units"] for k in extra if ds[k].attrs.get("units")},
    }
    if as_json:
        emit(result, True, units)
        return
    for name, what, fmt in (
        ("mean_absorbed_power", "mean absorbed power [W]", ".4g"),
        ("capture_width", "capture width [m]", ".3g"),
    ):
        click.echo(f"  {what}; rows H_m0 [m], columns T_e [s]; * flagged (below)")
        click.echo("  " + " " * 8 + "".join(f"{t:>10.3g}" for t in ds.te.values))
        for i, (h, row) in enumerate(zip(ds.hm0.values, ds[name].values)):
            click.echo(
                f"  {h:>8.3g}"
                + "".join(
                    (f"{x:>9{fmt}}" + ("*" if fl[i, j] else " ")) if np.isfinite(x) else f"{'-':>9} "
                    for j, x in enumerate(row)
                )
            )
    flagged = [
        (ds.hm0.values[i], ds.te.values[j], fl[i, j])
        for i in range(ds.hm0.size)
        for j in range(ds.te.size)
        if run[i, j] and fl[i, j]
    ]
    click.echo("  flags:" + ("" if flagged else " none"))
    for h, t, f in flagged:
        click.echo(f"    H_m0 {h:g} m, T_e {t:g} s: " + "; ".join(x["message"] for x in f))
    for name, what in (("max_tension_a", "tie A"), ("max_tension_b", "tie B")):
        if name in ds and np.isfinite(ds[name].values).any():
            click.echo(f"  largest tension of {what} over the bins: {float(np.nanmax(ds[name].values)):.4g} N")
    if "end_stop_contact_time" in ds and np.nansum(ds.end_stop_contact_time.values) > 0:
        click.echo(
            f"  end stops: in contact in {int(np.sum(ds.end_stop_contact_time.values > 0))} bins, peak force {float(np.nanmax(ds.max_end_stop_force.values)):.4g} N"
        )
    click.echo(f"  annual energy production: {float(ds.annual_energy) / 1e6:.4g} MWh (illustrative if the scatter is)")
