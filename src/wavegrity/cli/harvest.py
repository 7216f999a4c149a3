"""`wavegrity optimize-pto`."""

from __future__ import annotations

import sys

import click
from tqdm import tqdm

from ..api import load_case
from ..cases import parse_override
from ..harvest.optimal import optimize_pto
from ._common import emit, json_option


@click.command("optimize-pto")
@click.argument("case_path", metavar="CASE.toml", type=click.Path(dir_okay=False))
@click.option(
    "--per-generator", is_flag=True, help="Tensegrity: one damping per generator (default: one common damping)."
)
@click.option(
    "--set", "overrides", multiple=True, metavar="SECTION.KEY=VALUE", help="Override a case key (repeatable)."
)
@json_option
def optimize_pto_cmd(case_path, per_generator, overrides, as_json):
    """PTO damping that maximises the mean absorbed power in the case's regular sea.

    Prints optimal_damping [N·s/m] (a list, per generator, with
    --per-generator), mean_absorbed_power [W], mean_electrical_power [W, with
    pto.efficiency], capture_width [m], bounds (incident power per metre
    [W/m], point-absorber limits and Budal's bound [W]) and flags (a list of
    {"code", "message"}: results above a bound or outside linear theory,
    generator strokes above pto.stroke_limit, an unsettled run, an optimum at
    a bound of the search range 10 to 2e5 N·s/m).
    """

    case = load_case(case_path, dict(parse_override(o) for o in overrides))
    bar = tqdm(total=1, desc="optimize-pto", unit="run", disable=not sys.stderr.isatty(), file=sys.stderr)

    def progress(done, total):
        bar.total = total
        bar.n = done
        bar.refresh()

    result = optimize_pto(case, "per_generator" if per_generator else "common", progress=progress)
    bar.close()
    d = result.as_dict()
    if isinstance(d["optimal_damping"], list):
        d["optimal_damping"] = [float(x) for x in d["optimal_damping"]]
    units = {
        "optimal_damping": "N*s/m",
        "mean_absorbed_power": "W",
        "mean_electrical_power": "W",
        "capture_width": "m",
        "capture_width_ratio": "-",
        "closed_form_damping": "N*s/m",
        "closed_form_power": "W",
    }
    if as_json:
        emit(d, True, units)
        return
    flat = {k: v for k, v in d.items() if k not in ("bounds", "flags", "strokes")}
    flat = {k: ("none" if v is None else ("yes" if v else "no") if isinstance(v, bool) else v) for k, v in flat.items()}
    emit(flat, False, units)
    click.echo("  bounds:")
    for k, v in d["bounds"].items():
        click.echo(f"    {k:<32} {v:.6g} {'W/m' if 'per_metre' in k else 'W'}")
    click.echo("  strokes: " + ", ".join(f"{k} {v:.3g} m" for k, v in d["strokes"].items()))
    click.echo("  flags:" + ("" if d["flags"] else " none"))
    for f in d["flags"]:
        click.echo(f"    - {f['message']} [{f['code']}]")
