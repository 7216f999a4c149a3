"""What the command modules share: printing a result (table or JSON), the shared options, the checks.

Imported by the command modules only, never by the root group (:mod:`wavegrity.cli`), so that
`wavegrity --help` does not load numpy.
"""

from __future__ import annotations

import json
from typing import Any

import click

from .._json import jsonable, non_finite
from ..constants import GRAVITY, RHO_SEAWATER
from ..errors import InputError, Terminated
from ._failure import extreme_parameter

__all__ = [
    "Terminated",
    "emit",
    "extreme_parameter",
    "json_option",
    "jsonable",
    "out_file_option",
    "out_dir_option",
    "physics_options",
    "pretty_unit",
    "require_finite",
]

# ----------------------------------------------------------------- output


def require_finite(result: dict[str, Any]) -> None:
    """Raise InputError if any number of a command's result is NaN or infinite (never print one silently)."""
    key = non_finite(result)
    if key is not None:
        worst = extreme_parameter()
        raise InputError(
            f"the inputs give a non-finite {key} (floating-point overflow or underflow)"
            + (f"; the most extreme input is {worst}" if worst else "")
        )


def emit(
    result: dict[str, Any],
    as_json: bool,
    units: dict[str, str] | None = None,
    title: str | None = None,
    finite: bool = False,
) -> None:
    """Print ``result`` as one JSON object or as an aligned table with units.

    ``finite``: refuse (InputError) a result holding NaN or infinity instead of printing it.
    """
    units = units or {}
    if finite:
        require_finite(result)
    if as_json:
        payload = dict(result)
        if units:
            payload["units"] = {k: v for k, v in units.items() if k in result}
        click.echo(json.dumps(jsonable(payload), indent=2))
        return
    if title:
        click.echo(title)
    width = max(len(k) for k in result)
    for key, value in result.items():
        if isinstance(value, float):
            text = f"{value:.6g}"
        elif isinstance(value, (list, tuple)) or type(value).__name__ == "ndarray":
            text = ", ".join(f"{v:.6g}" if isinstance(v, float) else str(v) for v in value)
        else:
            text = str(value)
        unit = pretty_unit(units.get(key, ""))
        click.echo(f"  {key:<{width}}  {text} {unit}".rstrip())


def pretty_unit(unit: str) -> str:
    """A unit of the JSON (ASCII: ``N*s/m``, ``m^3``) as tables and help print it (``N·s/m``, ``m³``)."""
    return unit.replace("*", "·").replace("^2", "²").replace("^3", "³").replace("^-1", "⁻¹")


# ----------------------------------------------------------------- shared options


def physics_options(f):
    """--rho, --g and --allow-breaking, shared by the wave commands."""
    f = click.option(
        "--allow-breaking",
        is_flag=True,
        help="Accept waves past the breaking limits (H/λ > 1/7, H > 0.78 h), with a warning.",
    )(f)
    f = click.option(
        "--g", "g", type=float, default=GRAVITY, show_default=True, help="Gravitational acceleration [m/s²]."
    )(f)
    f = click.option("--rho", type=float, default=RHO_SEAWATER, show_default=True, help="Water density [kg/m³].")(f)
    return f


json_option = click.option("--json", "as_json", is_flag=True, help="Print one JSON object on stdout.")


def out_file_option(help: str, name: str = "out_path", **extra):
    """``--out FILE`` (not a folder), passed as ``name``; None unless given (or ``required=True``)."""
    return click.option("--out", name, type=click.Path(dir_okay=False), default=None, help=help, **extra)


def out_dir_option(default: str | None, help: str = "Output folder."):
    """``--out FOLDER``, passed as ``out_dir``, with its ``default`` shown in --help when there is one."""
    return click.option(
        "--out",
        "out_dir",
        type=click.Path(file_okay=False),
        default=default,
        show_default=default is not None,
        help=help,
    )
