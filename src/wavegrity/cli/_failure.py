"""How `wavegrity` reports a failure: one line naming the likeliest culprit, never a traceback.

Light on purpose (click and the standard library only): :func:`wavegrity.cli.main` uses it on
every start, and `wavegrity --help` must take < 0.5 s.
"""

from __future__ import annotations

import errno
import math
from typing import Any

import click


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


def argv_parameters(argv: list[str]) -> dict[str, float]:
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


def one_line(text: str) -> str:
    return " ".join(str(text).split())


def last_resort(exc: BaseException, argv: list[str]) -> tuple[int, str]:
    """Exit code and message for an exception no input check caught (never a traceback)."""
    worst = extreme_parameter(argv_parameters(argv))
    hint = f"; the most extreme input is {worst}" if worst else ""
    if isinstance(exc, MemoryError):
        return (
            2,
            f"error: not enough memory for this request ({one_line(exc)}); reduce the run length, the number of configurations or frequencies, or raise the output interval",
        )
    if isinstance(exc, (OverflowError, FloatingPointError, ZeroDivisionError)) or (
        isinstance(exc, ValueError) and "math domain error" in str(exc)
    ):
        return 2, f"error: an input is out of the computable range ({type(exc).__name__}: {one_line(exc)}){hint}"
    if isinstance(exc, UnicodeDecodeError):
        return 2, f"error: a file is not UTF-8 text ({one_line(exc)})"
    if isinstance(exc, OSError):
        what = "disk full" if exc.errno == errno.ENOSPC else (exc.strerror or type(exc).__name__)
        return 2, f"error: {what}: {exc.filename or one_line(exc)}"
    return 1, f"internal error: {type(exc).__name__}: {one_line(exc)} (please report the command line)"
