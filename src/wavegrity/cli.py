"""Command-line interface: a thin layer over the public API.

Every command prints a readable table by default and one JSON object with
``--json``. Inputs are SI (m, s, kg, N) unless an option says otherwise
(angles in degrees). Bad input exits with code 2 and one line on stderr.
"""

from __future__ import annotations

import json
import math
import sys
import warnings
from typing import Any

import click

from .constants import GRAVITY, RHO_SEAWATER
from .errors import WavegrityError

# ----------------------------------------------------------------- output


def _jsonable(value: Any) -> Any:
    import numpy as np  # deferred: `wavegrity --help` must start fast

    if isinstance(value, dict):
        return {k: _jsonable(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_jsonable(v) for v in value]
    if isinstance(value, np.ndarray):
        return _jsonable(value.tolist())
    if isinstance(value, (np.floating, float)):
        v = float(value)
        return v if math.isfinite(v) else None
    if isinstance(value, (np.integer,)):
        return int(value)
    if isinstance(value, np.bool_):
        return bool(value)
    return value


def _non_finite(value: Any, key: str = "") -> str | None:
    """The key of the first non-finite number in ``value`` (nested dicts, lists, arrays), or None."""
    import numpy as np  # deferred: `wavegrity --help` must start fast

    if isinstance(value, dict):
        return next((k2 for k, v in value.items() if (k2 := _non_finite(v, str(k))) is not None), None)
    if isinstance(value, (list, tuple)):
        return next((k2 for v in value if (k2 := _non_finite(v, key)) is not None), None)
    if isinstance(value, np.ndarray) and value.dtype.kind in "fc":
        return None if np.all(np.isfinite(value)) else key
    if isinstance(value, (float, np.floating)) and not math.isfinite(float(value)):
        return key
    return None


def extreme_parameter(params: dict[str, Any] | None = None) -> str:
    """``--name = value`` of the numeric option farthest from 1 in magnitude (the likeliest overflow), or ''."""
    if params is None:
        ctx = click.get_current_context(silent=True)
        params = ctx.params if ctx is not None else {}
    best, score = "", -1.0
    for name, value in params.items():
        if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value) or value == 0:
            continue
        s = abs(math.log10(abs(value)))
        if s > score:
            label = name if "." in name else f"--{name.replace('_', '-')}"  # a case key (--set) or an option
            best, score = f"{label} = {value:g}", s
    return best


def require_finite(result: dict[str, Any]) -> None:
    """Raise InputError if any number of a command's result is NaN or infinite (never print one silently)."""
    key = _non_finite(result)
    if key is not None:
        from .errors import InputError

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
        click.echo(json.dumps(_jsonable(payload), indent=2))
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


#: Commands defined in other modules: name → (module that registers it, short help). They are
#: imported only when used, so that `wavegrity --help` and every command start fast.
LAZY_COMMANDS = {
    "simulate": ("wavegrity.dynamics.cli", "Time-domain simulation of a case."),
    "sweep": ("wavegrity.dynamics.cli", "Every combination of varied case keys, as one batch."),
    "plot": ("wavegrity.dynamics.cli", "Figures of a simulate or sweep result."),
    "hydro": ("wavegrity.dynamics.cli", "Hydrodynamic coefficients of a case's float per period."),
    "rao": ("wavegrity.dynamics.cli", "Frequency-domain response and optimal linear PTO."),
    "optimize-pto": ("wavegrity.harvest.cli", "Optimal PTO damping of a case."),
    "spectrum": ("wavegrity.studies.cli", "A wave spectrum and its parameters."),
    "power-matrix": ("wavegrity.studies.cli", "Mean absorbed power over a scatter diagram, and the annual energy."),
    "study": ("wavegrity.studies.study_cli", "A design study over case keys, resumable, on Dask."),
    "optimize": ("wavegrity.studies.study_cli", "Design optimisation of a study's keys."),
    "xframe": ("wavegrity.mechanism.cli", "Position and velocity analysis of the X-frame mechanism."),
    "explore": ("wavegrity.explore.cli", "An interactive explorer of the harvester in the browser."),
    "animate": ("wavegrity.plots.cli", "An animation of a run: the harvester, the float and the sea (GIF or MP4)."),
}


class LazyGroup(click.Group):
    """A click group whose commands in :data:`LAZY_COMMANDS` are imported on first use."""

    def list_commands(self, ctx):
        return sorted(set(self.commands) | set(LAZY_COMMANDS))

    def get_command(self, ctx, name):
        if name not in self.commands and name in LAZY_COMMANDS:
            import importlib

            importlib.import_module(LAZY_COMMANDS[name][0])
        return self.commands.get(name)

    def format_commands(self, ctx, formatter):
        rows = []
        for name in self.list_commands(ctx):
            cmd = self.commands.get(name)
            text = cmd.get_short_help_str(limit=formatter.width - 6 - 14) if cmd is not None else LAZY_COMMANDS[name][1]
            rows.append((name, text))
        if rows:
            with formatter.section("Commands"):
                formatter.write_dl(rows)


@click.group(cls=LazyGroup, context_settings={"help_option_names": ["-h", "--help"], "max_content_width": 100})
@click.version_option(package_name="wavegrity")
def cli() -> None:
    """wavegrity: wave energy converters on tensegrity mechanisms.

    Linear waves, float hydrodynamics, the X-frame mechanism and the thesis
    "Analysis of a tensegrity system for ocean wave energy harvesting" (2011).
    SI units throughout (m, s, kg, N, W); angles in degrees at this interface.
    """


# ----------------------------------------------------------------- wave

WAVE_UNITS = {
    "height": "m",
    "period": "s",
    "depth": "m",
    "wavelength": "m",
    "wavelength_deep": "m",
    "wavenumber": "rad/m",
    "celerity": "m/s",
    "angular_frequency": "rad/s",
    "group_velocity": "m/s",
    "depth_to_wavelength": "-",
    "regime": "",
    "steepness": "-",
    "energy": "J/m",
    "energy_deep": "J/m",
    "power": "W/m",
    "power_deep": "W/m",
}


def wave_summary(
    height: float, period: float, depth: float, rho: float, g: float, allow_breaking: bool
) -> dict[str, Any]:
    """Everything `wavegrity wave` reports, as a dict of SI values."""
    from .waves import RegularWave, deep_water_wavelength, wave_energy, wave_energy_deep, wave_power, wave_power_deep

    w = RegularWave(height, period, depth, rho, g, allow_breaking=allow_breaking)
    return {
        "height": w.height,
        "period": w.period,
        "depth": w.depth,
        "wavelength": w.wavelength,
        "wavelength_deep": float(deep_water_wavelength(period, g)),
        "wavenumber": w.wavenumber,
        "celerity": w.celerity,
        "angular_frequency": w.angular_frequency,
        "group_velocity": w.group_velocity,
        "depth_to_wavelength": w.depth / w.wavelength,
        "regime": w.regime,
        "steepness": w.steepness,
        "energy": float(wave_energy(height, w.wavelength, rho, g)),
        "energy_deep": float(wave_energy_deep(height, period, rho, g)),
        "power": float(wave_power(height, period, depth, rho, g)),
        "power_deep": float(wave_power_deep(height, period, rho, g)),
    }


@cli.command()
@click.option("--height", type=float, required=True, help="Wave height H, trough to crest [m].")
@click.option("--period", type=float, required=True, help="Wave period T [s].")
@click.option("--depth", type=float, required=True, help="Water depth h [m].")
@physics_options
@json_option
def wave(height, period, depth, rho, g, allow_breaking, as_json):
    """Properties of a regular Airy wave (thesis chapter 2).

    Wavelength, wavenumber, celerity from the exact dispersion relation
    (2-24, 2-25); the regime by h/λ; energy per metre of crest in one
    wavelength (2-42 exact, 2-43 deep) [J/m]; power per metre of crest
    (2-47 exact, 2-48 deep) [W/m].
    """
    emit(wave_summary(height, period, depth, rho, g, allow_breaking), as_json, WAVE_UNITS, finite=True)


# ----------------------------------------------------------------- float


def _float_units() -> dict[str, str]:
    from .hydro.coefficients import UNITS

    return {
        **{k: ("-" if v == "1" else v) for k, v in UNITS.items()},
        "viscous_damping_heave": "N*s/m",
        "natural_frequency_heave": "rad/s",
        "critical_damping_heave": "N*s/m",
        "phase_heave": "rad",
        "heave_amplitude": "m",
        "pto_damping": "N*s/m",
        "mean_excitation_power": "W",
        "mean_radiated_power": "W",
        "mean_viscous_power": "W",
        "mean_dissipated_power": "W",
        "mean_absorbed_power": "W",
        "wave_power": "W",
        "wave_power_deep": "W",
        "available_power": "W",
        "max_pto_damping": "N*s/m",
    }


def float_summary(
    length,
    beam,
    height,
    draft,
    wave_height,
    period,
    depth,
    km=None,
    ki=None,
    pto_damping=0.0,
    rho=RHO_SEAWATER,
    g=GRAVITY,
    allow_breaking=False,
) -> dict[str, Any]:
    """Everything `wavegrity float` reports, as a dict of SI values."""
    from .dynamics import heave_steady_state
    from .hydro import RectangularFloat, float_coefficients
    from .waves import RegularWave

    from .errors import InputError

    body = RectangularFloat(length, beam, height, draft)
    if not body.draft < depth:
        raise InputError(
            f"draft must be < depth = {depth:g} m (the float cannot stand on the sea floor), got {body.draft:g} m"
        )
    w = RegularWave(wave_height, period, depth, rho, g, allow_breaking=allow_breaking)
    c = float_coefficients(body, w, km=km, ki=ki)
    s = heave_steady_state(c, wave_height, depth, beam, pto_damping=pto_damping, rho=rho, g=g)
    out = {k: v for k, v in c.as_dict().items() if k not in ("omega",)}
    out.update(
        viscous_damping_heave=s.viscous_damping,
        natural_frequency_heave=s.natural_frequency,
        critical_damping_heave=s.critical_damping,
        phase_heave=s.phase,
        heave_amplitude=s.amplitude,
        pto_damping=s.pto_damping,
        mean_excitation_power=s.power_input,
        mean_radiated_power=s.power_radiated,
        mean_viscous_power=s.power_viscous,
        mean_dissipated_power=s.power_dissipated,
        mean_absorbed_power=s.power_pto,
        wave_power=s.wave_power,
        wave_power_deep=s.wave_power_deep,
        available_power=s.available_power,
        max_pto_damping=s.max_pto_damping,
    )
    return out


@cli.command("float")
@click.option("--length", type=float, required=True, help="Float length L, along the wave [m].")
@click.option("--beam", type=float, required=True, help="Float beam B, along the crest [m].")
@click.option("--height", type=float, required=True, help="Float height Z [m].")
@click.option("--draft", type=float, required=True, help="Float draft d [m].")
@click.option("--wave-height", type=float, required=True, help="Wave height H [m].")
@click.option("--period", type=float, required=True, help="Wave period T [s].")
@click.option("--depth", type=float, required=True, help="Water depth h [m].")
@click.option(
    "--km", type=float, default=None, help="Heave added-mass coefficient Km [-] (default: table of Fig. 2-8A)."
)
@click.option(
    "--ki", type=float, default=None, help="Pitch added-inertia coefficient KI [-] (default: table of Fig. 2-8B)."
)
@click.option("--pto-damping", type=float, default=0.0, show_default=True, help="Linear PTO damping b_pz [N·s/m].")
@physics_options
@json_option
def float_(
    length, beam, height, draft, wave_height, period, depth, km, ki, pto_damping, rho, g, allow_breaking, as_json
):
    """Coefficients and heave steady state of a rectangular float (thesis §2.6, §4.3).

    Mass (2-54), added masses (2-56, 3-37, 2-57), radiation damping (2-58,
    3-53), viscous damping linearised at the solved amplitude (2-60, 2-61),
    excitation (2-63, 2-65), and the steady heave (2-66 to 2-70).
    mean_excitation_power [W] is the mean power of the wave force on the float,
    equal to mean_dissipated_power (mean_radiated_power + mean_viscous_power)
    + mean_absorbed_power (absorbed by b_pz); docs/conventions.md.
    """
    emit(
        float_summary(
            length, beam, height, draft, wave_height, period, depth, km, ki, pto_damping, rho, g, allow_breaking
        ),
        as_json,
        _float_units(),
        finite=True,
    )


# ----------------------------------------------------------------- demo


@cli.command()
@json_option
def demo(as_json):
    """Run the thesis's worked examples and print them beside the published numbers.

    §2.5 (h = 10 m, T = 3 s, H = 2 m), §4.2.1 (h = 30 m, T = 6 s, H = 0.6 m),
    Table 4-1 (the heaving float) and, where the mechanism layer is present,
    Table 3-2.
    """
    from .studies.examples import all_examples

    tables = all_examples()
    if as_json:
        click.echo(json.dumps(_jsonable({name: rows for name, rows in tables.items()}), indent=2))
        return
    for name, rows in tables.items():
        click.echo(f"\n{name}")
        click.echo(f"  {'quantity':<44} {'unit':<8} {'published':>12} {'computed':>12} {'rel. diff':>9}  status")
        for r in rows:
            pub = "" if r["published"] is None else f"{r['published']:.6g}"
            rel = "" if r["relative_difference"] is None else f"{r['relative_difference']:+.2%}"
            click.echo(f"  {r['quantity']:<44} {r['unit']:<8} {pub:>12} {r['computed']:>12.6g} {rel:>9}  {r['status']}")


# ----------------------------------------------------------------- reproduce


@cli.command()
@click.option(
    "--out",
    "out_dir",
    type=click.Path(file_okay=False),
    default="reproduction",
    show_default=True,
    help="Output folder.",
)
@click.option(
    "--quick", is_flag=True, help="Coarser sweeps and shorter audit runs (every row and figure still written)."
)
def reproduce(out_dir, quick):
    """Regenerate the whole thesis and compare it number by number.

    Writes report.html (self-contained), report.md, every data figure of
    chapters 2-4 (PNG) and every published number as CSV with the columns
    quantity, symbol, unit, published, computed, relative_difference,
    status, note.
    """
    import time

    from tqdm import tqdm

    from .studies.reproduce import reproduce as run

    bar = tqdm(total=7, desc="reproduce", unit="step", disable=not sys.stderr.isatty(), file=sys.stderr)

    def progress(name, i, n):
        bar.set_description(name)
        bar.n = i
        bar.refresh()

    start = time.perf_counter()
    sections = run(out_dir, quick=quick, progress=progress)
    bar.close()
    rows = [r for s in sections if s.rows for r in s.rows]
    n_match = sum(r["status"] == "match" for r in rows)
    n_diff = sum(r["status"] == "differs" for r in rows)
    click.echo(f"wrote {out_dir}/report.html and {out_dir}/report.md in {time.perf_counter() - start:.1f} s")
    click.echo(f"published numbers: {n_match} match, {n_diff} differ (each with a note); see {out_dir}/all_numbers.csv")


# ----------------------------------------------------------------- entry point


def _register_subcommands() -> None:
    """Import every lazily registered command (for tools that walk the whole CLI)."""
    import importlib

    for module in sorted({m for m, _ in LAZY_COMMANDS.values()}):
        importlib.import_module(module)


class Terminated(BaseException):
    """SIGTERM received: unwinds the stack (so that files being written are cleaned up) like Ctrl-C."""


def _argv_parameters(argv: list[str]) -> dict[str, float]:
    """Numeric values of ``--option value`` and ``--set key=value`` pairs in ``argv`` (for error messages)."""
    out: dict[str, float] = {}
    for name, value in zip(argv, argv[1:]):
        if not name.startswith("--"):
            continue
        key = name[2:]
        if key in ("set", "vary") and "=" in value:
            key, value = value.split("=", 1)
        try:
            out[key] = float(value.split(":")[0])
        except ValueError:
            continue
    return out


def _one_line(text: str) -> str:
    return " ".join(str(text).split())


def _last_resort(exc: BaseException, argv: list[str]) -> tuple[int, str]:
    """Exit code and message for an exception no input check caught (never a traceback)."""
    import errno

    worst = extreme_parameter(_argv_parameters(argv))
    hint = f"; the most extreme input is {worst}" if worst else ""
    if isinstance(exc, MemoryError):
        return (
            2,
            f"error: not enough memory for this request ({_one_line(exc)}); reduce the run length, the number of configurations or frequencies, or raise the output interval",
        )
    if isinstance(exc, (OverflowError, FloatingPointError, ZeroDivisionError)) or (
        isinstance(exc, ValueError) and "math domain error" in str(exc)
    ):
        return 2, f"error: an input is out of the computable range ({type(exc).__name__}: {_one_line(exc)}){hint}"
    if isinstance(exc, UnicodeDecodeError):
        return 2, f"error: a file is not UTF-8 text ({_one_line(exc)})"
    if isinstance(exc, OSError):
        what = "disk full" if exc.errno == errno.ENOSPC else (exc.strerror or type(exc).__name__)
        return 2, f"error: {what}: {exc.filename or _one_line(exc)}"
    return 1, f"internal error: {type(exc).__name__}: {_one_line(exc)} (please report the command line)"


def main(argv: list[str] | None = None) -> int:
    """Console entry point: one line on stderr and exit code 2 for bad input.

    Never a traceback: project errors and click's usage errors exit with 2; a
    floating-point overflow, a memory, encoding or file-system error that no
    input check caught is reported in one line too (exit 2), and anything else
    as an internal error (exit 1). Ctrl-C exits with 130, SIGTERM with 143,
    both after the files being written are cleaned up (existing results kept).
    """
    import signal
    import threading

    argv = list(sys.argv[1:] if argv is None else argv)
    warnings.simplefilter("default")
    warnings.showwarning = lambda message, category, *args, **kwargs: click.echo(
        f"wavegrity: warning: {message}", err=True
    )
    previous = None
    if threading.current_thread() is threading.main_thread():

        def _terminate(signum, frame):
            raise Terminated()

        previous = signal.signal(signal.SIGTERM, _terminate)
    try:
        cli.main(args=argv, prog_name="wavegrity", standalone_mode=False)
    except click.exceptions.Exit as exc:
        return exc.exit_code
    except click.UsageError as exc:
        click.echo(f"wavegrity: error: {_one_line(exc.format_message())}", err=True)
        return 2
    except WavegrityError as exc:
        click.echo(f"wavegrity: error: {_one_line(exc)}", err=True)  # one line, whatever the message held
        return 2
    except (click.Abort, KeyboardInterrupt) as exc:
        note = getattr(exc, "note", "") or getattr(
            exc.__context__, "note", ""
        )  # where a partial result went (click wraps Ctrl-C in Abort)
        click.echo("wavegrity: aborted" + note, err=True)
        return 130
    except Terminated as exc:
        click.echo("wavegrity: terminated" + getattr(exc, "note", ""), err=True)
        return 143
    except click.ClickException as exc:
        click.echo(f"wavegrity: error: {_one_line(exc.format_message())}", err=True)
        return 2
    except Exception as exc:  # noqa: BLE001 - the last resort: one line, never a traceback
        code, text = _last_resort(exc, argv)
        click.echo(f"wavegrity: {text}", err=True)
        return code
    finally:
        if previous is not None:
            signal.signal(signal.SIGTERM, previous)
    return 0


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
