"""`wavegrity morphology FILE`: statics, stability, modes and the linear response of any morphology.

Lengths in m, forces in N, powers in W, periods in s; ``--heading`` in degrees.
"""

from __future__ import annotations

import math

import click

from ._common import emit, json_option


@click.command()
@click.argument("source")
@click.option("--height", type=float, default=None, help="Regular wave height H [m] (with --period).")
@click.option("--period", type=float, default=None, help="Regular wave period T [s] (with --height).")
@click.option("--heading", type=float, default=0.0, show_default=True, help="Wave heading β [deg] (0: along +x).")
@click.option(
    "--run",
    "duration",
    type=float,
    default=None,
    help="Also integrate the reference time-domain model for this many seconds [s] (needs the wave).",
)
@click.option(
    "--figure",
    "figure",
    type=click.Path(dir_okay=False),
    default=None,
    help="Draw the equilibrium here (png, svg, pdf).",
)
@click.option(
    "--optimal", is_flag=True, help="Also find the optimal resistive PTO (one damping, and one per generator)."
)
@click.option(
    "--set",
    "overrides",
    multiple=True,
    metavar="PATH=VALUE",
    help="Set a morphology key: members.T1.damping=3e4, nodes.tip1.z=-1.2, bodies.buoy.hull.draft=0.8, "
    "water.depth=40 (repeatable).",
)
@click.option(
    "--vary",
    "vary",
    default=None,
    metavar="PATH=START:STOP:N",
    help="Analyse N values of one morphology key in turn (linear response; needs --height and --period).",
)
@click.option(
    "--out",
    "out_path",
    type=click.Path(dir_okay=False),
    default=None,
    help="With --run: write the run here (NetCDF, .nc).",
)
@click.option(
    "--animate",
    "animate_path",
    type=click.Path(dir_okay=False),
    default=None,
    help="With --run: an animation of the run (GIF, .gif).",
)
@click.option(
    "--allow-breaking",
    is_flag=True,
    help="Accept a wave past the breaking limits (H/λ > 1/7, H > 0.78 h), with a warning.",
)
@json_option
def morphology(
    source,
    height,
    period,
    heading,
    duration,
    optimal,
    figure,
    overrides,
    vary,
    out_path,
    animate_path,
    allow_breaking,
    as_json,
):
    """Analyse a morphology: SOURCE is a TOML file with a [morphology] table, or a shipped one
    (xframe, three_tether, prism3, float_and_plate, two_tether).

    Prints the still-water equilibrium and its stability, the member tensions, the natural
    periods, and with --height and --period the linear response in that regular wave: the power
    each generator absorbs, with its bounds and flags.
    """
    # imported when the command runs: `wavegrity --help` loads no numpy (cli/__init__.py)
    from ..cases import parse_override
    from ..dynamics.morphology import load_morphology
    from ..errors import InputError
    from ..harvest.morphology import analyse
    from ..io import check_output_file, write_figure, write_netcdf

    if (duration is not None or optimal) and height is None:
        raise InputError("--run and --optimal need the wave: give --height and --period")
    if not math.isfinite(heading):
        raise InputError(f"--heading must be finite [deg], got {heading}")
    fig_path = check_output_file(figure, option="--figure", figure=True)
    if (out_path or animate_path) and duration is None:
        raise InputError("--out and --animate write a run: give --run DURATION")
    out_path = check_output_file(out_path, (".nc",))
    animate_path = check_output_file(animate_path, (".gif",), option="--animate")
    sets = dict(parse_override(o) for o in overrides)
    if vary is not None:
        if height is None or duration is not None or fig_path is not None:
            raise InputError("--vary needs --height and --period, and takes neither --run nor --figure")
        _vary(source, sets, vary, height, period, math.radians(heading), optimal, allow_breaking, as_json)
        return
    morph = load_morphology(source, sets)
    res = analyse(
        morph,
        height=height,
        period=period,
        heading=math.radians(heading),
        optimal=optimal,
        allow_breaking=allow_breaking,
    )
    out = res.as_dict()
    if duration is not None:
        from ..dynamics.morphology.timedomain import reference_run

        run = reference_run(
            morph,
            height=height,
            period=period,
            duration=duration,
            heading=math.radians(heading),
            q0=res.equilibrium.q,
            ramp=2 * period,  # a smooth start, as the compiled kernel's runs
            periods=max(1, min(5, int(duration // period))),  # averaged over up to 5 whole periods
        )
        out["time_domain"] = run.as_dict()
        if out_path is not None:
            write_netcdf(run.to_dataset(), out_path)
        if animate_path is not None:
            from ..plots.morphologies import write_run_animation  # matplotlib: only for the animation

            write_run_animation(morph, run, animate_path)
    if fig_path is not None:
        from ..mechanism.morphology.drawing import draw_morphology

        ax = draw_morphology(morph, res.equilibrium.q, title=f"{morph.name} at its still-water equilibrium")
        write_figure(ax.figure, fig_path)
    if as_json:
        emit(out, True)
        return
    _print(res, out)


#: The most values one --vary may ask for (each is a full linear analysis).
MAX_VARY_VALUES = 1000


def _vary(source, sets, vary, height, period, heading, optimal, allow_breaking, as_json):
    """One analysis per value of the varied key: powers and flags, a row each."""
    from ..dynamics.morphology import load_morphology
    from ..errors import InputError, WavegrityError
    from ..harvest.morphology import analyse
    from ..studies.sweep import parse_vary

    path, values = parse_vary(vary)
    if values.size > MAX_VARY_VALUES:
        raise InputError(f"--vary {path}: {values.size} values, more than {MAX_VARY_VALUES}")
    rows = []
    for v in values:
        try:
            res = analyse(
                load_morphology(source, {**sets, path: float(v)}),
                height=height,
                period=period,
                heading=heading,
                optimal=optimal,
                allow_breaking=allow_breaking,
            )
        except WavegrityError as exc:  # this value cannot stand or be held: say why, go on
            rows.append({path: float(v), "error": str(exc)})
            continue
        row = {path: float(v), "mean_absorbed_power": float(res.response.absorbed_power[0]), "flags": res.flags}
        if optimal:
            row["optimal_resistive_pto"] = res.optimal
        rows.append(row)
    if as_json:
        emit({"vary": path, "rows": rows}, True)
        return
    click.echo(f"{path}   mean absorbed power [W]   flags")
    for r in rows:
        if "error" in r:
            click.echo(f"  {r[path]:<14.6g} {'-':>16}   refused: {r['error']}")
            continue
        codes = ", ".join(f["code"] for f in r["flags"]) or "none"
        extra = ""
        if optimal:
            o = r["optimal_resistive_pto"]["common"]
            ocodes = ", ".join(f["code"] for f in o["flags"]) or "no flags"
            extra = f"   optimal (one damping) {o['mean_absorbed_power']:.5g} W [{ocodes}]"
        click.echo(f"  {r[path]:<14.6g} {r['mean_absorbed_power']:16.5g}   {codes}{extra}")


def _print(res, out):
    eq = res.equilibrium
    morph = res.morphology
    click.echo(f"{morph.name}: {morph.description}")
    if morph.source:
        click.echo(f"  source: {morph.source}")
    click.echo(f"  coordinates: {', '.join(eq.coordinates)}")
    click.echo("equilibrium (offset from the drawn pose)")
    for c, v in zip(eq.coordinates, eq.q):
        unit = "rad" if c.split(".")[-1] in ("roll", "pitch", "yaw") else "m"
        click.echo(f"  {c:<20} {v: .6g} {unit}")
    click.echo(
        f"  stable: {'yes' if eq.stable else 'no'} (smallest stiffness eigenvalue {eq.stiffness_eigenvalues[0]:.4g})"
    )
    click.echo("members at equilibrium")
    for m in morph.members:
        state = " (slack)" if m.name in eq.slack else ""
        click.echo(
            f"  {m.name:<10} {m.kind:<9} length {eq.length[m.name]:9.4f} m  tension {eq.tension[m.name]:12.5g} N{state}"
        )
    click.echo("natural periods (undamped, with added mass)")
    bare = set(out.get("natural_periods_without_added_mass", ()))
    for label, t in out["natural_periods_s"].items():
        note = "  (without added mass: the hydro model has none in this dof)" if label in bare else ""
        click.echo(f"  {label:<24} {t:8.4g} s{note}")
    if res.response is not None:
        b = res.bounds
        click.echo(f"regular wave H = {res.wave['height_m']:g} m, T = {res.wave['period_s']:g} s (linear response)")
        click.echo(f"  mean absorbed power      {out['mean_absorbed_power']:.5g} W")
        for name, p in res.absorbed_by_member.items():
            click.echo(f"    {name:<22} {p:.5g} W (length amplitude {res.member_amplitude[name]:.4g} m)")
        click.echo(f"  point-absorber limit     {b['point_absorber_limit']:.5g} W ({b['point_absorber_modes']})")
        if "budal_bound" in b:
            click.echo(f"  Budal's bound            {b['budal_bound']:.5g} W")
    for label, o in res.optimal.items():
        damping = ", ".join(f"{k} {v:.4g}" for k, v in o["damping_N_s_per_m"].items())
        codes = ", ".join(f["code"] for f in o["flags"]) or "no flags"
        click.echo(
            f"  optimal resistive PTO ({label.replace('_', ' ')}): {o['mean_absorbed_power']:.5g} W at {damping} N·s/m [{codes}]"
        )
    if "time_domain" in out:
        td = out["time_domain"]
        click.echo("reference time-domain run")
        click.echo(f"  mean absorbed power      {td['mean_absorbed_power']:.5g} W")
        click.echo(f"  energy-balance residual  {td['energy_balance_relative_residual']:.2g} of the wave work")
        for f in td["flags"]:
            click.echo(f"  {f['code']}: {f['message']}")
        if not td["flags"]:
            click.echo("  flags: none")
    if res.flags:
        click.echo("flags")
        for f in res.flags:
            click.echo(f"  {f['code']}: {f['message']}")
    else:
        click.echo("flags: none")


@click.command("rank-morphologies")
@click.option(
    "--hydro",
    type=click.Choice(["capytaine", "thesis"]),
    default="capytaine",
    show_default=True,
    help="The floats' hydrodynamics: BEM (Capytaine, solved once per hull and cached) or the thesis's formulas.",
)
@click.option("--height", type=float, default=0.6, show_default=True, help="Regular wave height H [m].")
@click.option("--period", type=float, default=6.0, show_default=True, help="Regular wave period T [s].")
@click.option(
    "--scatter",
    default="isla_fuerte",
    show_default=True,
    help="Scatter diagram CSV for the annual energy ('isla_fuerte': the bundled one; 'none': skip).",
)
@click.option(
    "--out", "out_dir", type=click.Path(file_okay=False), default=None, help="Write ranking.json and ranking.png here."
)
@json_option
def rank_morphologies_cmd(hydro, height, period, scatter, out_dir, as_json):
    """Which morphology? Each shipped morphology against the heaving buoy of its float.

    With the optimal resistive PTO (one damping, and one per generator) in the regular sea, and
    the annual energy over the scatter diagram, each with its flags; the best is chosen among
    unflagged results only.
    """
    import sys

    from tqdm import tqdm

    # imported when the command runs: `wavegrity --help` loads no numpy (cli/__init__.py)
    from ..io import check_output_dir, write_figure, write_json
    from ..studies.morphology_ranking import SHIPPED_MORPHOLOGIES, rank_morphologies
    from ..studies.power_matrix import read_scatter

    out = check_output_dir(out_dir) if out_dir is not None else None
    scatter = None if scatter == "none" else scatter
    n_bins = 0
    if scatter is not None:
        from ..mechanism.morphology.description import EXAMPLES

        scatter = read_scatter(EXAMPLES / "isla_fuerte_scatter.csv" if scatter == "isla_fuerte" else scatter)
        n_bins = int((scatter.values > 0).sum())
    bar = tqdm(
        total=2 * len(SHIPPED_MORPHOLOGIES) * (1 + n_bins),
        desc="rank morphologies",
        unit="step",
        disable=not sys.stderr.isatty(),
        file=sys.stderr,
    )
    result = rank_morphologies(
        hydro=hydro, height=height, period=period, scatter=scatter, progress=lambda: bar.update()
    )
    bar.close()
    if out is not None:
        from ..plots.morphologies import ranking_figure

        write_json(out / "ranking.json", result)
        write_figure(ranking_figure(result), out / "ranking.png")
    if as_json:
        emit(result, True)
        return
    click.echo(
        f"Which morphology? {hydro} hydrodynamics, H = {height:g} m, T = {period:g} s (linear, optimal resistive PTO)"
    )
    head = f"  {'device':<40} {'one damping [W]':>16} {'per generator [W]':>18} {'vs buoy':>8} {'AEP (flagged) [MWh]':>20}  flags"
    click.echo(head)
    for r in result["devices"]:
        c, g = r["common"], r["per_generator"]
        ratio = ""
        if "ratio_to_heaving_buoy" in c:
            ratio = f"{c['ratio_to_heaving_buoy']:.3f}" + ("*" if c["ratio_flags"] else " ")
        sc = r.get("scatter")
        aep = f"{sc['annual_energy_Wh'] / 1e6:.2f} ({sc['annual_energy_from_flagged_bins_Wh'] / 1e6:.2f})" if sc else ""
        flags = ", ".join(sorted(set(c["flags"]) | set(g["flags"]))) or "none"
        click.echo(
            f"  {r['device']:<40} {c['mean_absorbed_power']:16.1f} {g['mean_absorbed_power']:18.1f} {ratio:>8} {aep:>10}  {flags}"
        )
    click.echo("  (*: the ratio is flagged: the morphology's or its buoy's one-damping result carries a flag)")
    for key, label in (("common", "one damping"), ("per_generator", "one damping per generator")):
        best = result["best_unflagged"][key]
        click.echo(
            f"best unflagged gain over its float's heaving buoy ({label}): {best if best else 'none: every ratio is flagged'}"
        )
    if hydro == "capytaine":
        click.echo("(inviscid BEM: no drag damping; sway, roll and yaw have no coefficients, flagged where they move)")
