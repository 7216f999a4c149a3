"""`wavegrity animate RUN.nc --out run.gif|run.mp4` (registered on import, see wavegrity.cli.LAZY_COMMANDS)."""

from __future__ import annotations

from pathlib import Path

import click

from ..cases import load_case
from ..cli import cli, emit, json_option
from ..errors import InputError
from ..io import read_netcdf
from .animation import save_animation

UNITS = {"frames": "", "width": "px", "height": "px", "fps": "1/s", "t_start": "s", "t_end": "s", "path": ""}


def _run_case(ds, run_path: Path, case_path: str | None):
    """The case a run was made from: ``--case``, else the run's ``case`` attribute (as written, or
    relative to the run's folder)."""
    if case_path is not None:
        return load_case(case_path)
    source = str(ds.attrs.get("case", ""))
    if not source:
        raise InputError(f"run {run_path} names no case file: pass the case it was run from with --case")
    for candidate in (Path(source), run_path.parent / source):
        if candidate.exists():
            return load_case(candidate)
    raise InputError(
        f"the run's case file {source} is not found (from here or from {run_path.parent}): pass it with --case"
    )


@cli.command()
@click.argument("run", metavar="RUN.nc", type=click.Path(dir_okay=False))
@click.option(
    "--out",
    "out",
    type=click.Path(dir_okay=False),
    required=True,
    help="Output file: .gif (Pillow) or .mp4 (ffmpeg, from imageio-ffmpeg or PATH).",
)
@click.option(
    "--case",
    "case_path",
    type=click.Path(dir_okay=False),
    default=None,
    help="The case file the run was made from [default: the run's `case` attribute].",
)
@click.option(
    "--fps",
    type=float,
    default=10.0,
    show_default=True,
    help="Frames per second of run time [1/s]; the file plays in real time.",
)
@click.option("--t-start", type=float, default=None, help="Start of the window [s] (default: the run's start).")
@click.option("--t-end", type=float, default=None, help="End of the window [s] (default: the run's end).")
@click.option(
    "--dpi", type=float, default=80.0, show_default=True, help="Resolution of the 7-in-wide frame [dots per inch]."
)
@json_option
def animate(run, out, case_path, fps, t_start, t_end, dpi, as_json):
    """An animation of a run (what `wavegrity simulate CASE --out run.nc` writes).

    Tensegrity: the X-frame (base, generators 1S2 and 4S5 as prismatic joints,
    platform), the float, the free surface and the ties (dashed red when slack).
    Heave and free-float runs: the float and the surface. Each frame shows the
    time and the instantaneous power of the wave forces (and the PTO's).
    """
    run_path = Path(run)
    ds = read_netcdf(run_path)
    if "time" not in ds.dims or "position" not in ds:
        raise InputError(
            f"run {run_path} is not a simulate result (no time series of position): animate needs one run, not a sweep or a matrix"
        )
    case = _run_case(ds, run_path, case_path)
    info = save_animation(ds, case, out, t_start=t_start, t_end=t_end, fps=fps, dpi=dpi)
    emit(info, as_json, UNITS, title=f"wrote {info['path']}")
