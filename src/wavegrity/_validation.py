"""Input checks shared by all layers (internal).

Each check returns the value as a float ``numpy`` array (or float) and raises
:class:`~wavegrity.errors.InputError` naming the parameter, its unit and the
first offending value.
"""

from __future__ import annotations

import math

import numpy as np

from .errors import InputError


def _first_bad(arr: np.ndarray, bad: np.ndarray) -> float:
    return float(np.asarray(arr)[bad].flat[0])


def _fmt(value: float) -> str:
    return f"{value:.6g}"


def as_finite(name: str, value, unit: str = "") -> np.ndarray | float:
    """Return ``value`` as float array/scalar; raise if any element is not finite."""
    if type(value) in (float, int):  # fast path for plain Python numbers
        if not math.isfinite(value):
            raise InputError(f"{name} must be finite, got {float(value)}")
        return float(value)
    try:
        arr = np.asarray(value, dtype=float)
    except (TypeError, ValueError) as exc:
        raise InputError(f"{name} must be a number, got {value!r}") from exc
    bad = ~np.isfinite(arr)
    if np.any(bad):
        raise InputError(f"{name} must be finite, got {_first_bad(arr, bad)}")
    return float(arr) if arr.ndim == 0 else arr


def positive(name: str, value, unit: str = "") -> np.ndarray | float:
    """Finite and strictly positive."""
    if type(value) in (float, int) and math.isfinite(value) and value > 0:
        return float(value)
    arr = np.asarray(as_finite(name, value, unit))
    bad = arr <= 0
    if np.any(bad):
        u = f" {unit}" if unit else ""
        raise InputError(f"{name} must be > 0{u}, got {_fmt(_first_bad(arr, bad))}")
    return float(arr) if arr.ndim == 0 else arr


def non_negative(name: str, value, unit: str = "") -> np.ndarray | float:
    """Finite and >= 0."""
    if type(value) in (float, int) and math.isfinite(value) and value >= 0:
        return float(value)
    arr = np.asarray(as_finite(name, value, unit))
    bad = arr < 0
    if np.any(bad):
        u = f" {unit}" if unit else ""
        raise InputError(f"{name} must be >= 0{u}, got {_fmt(_first_bad(arr, bad))}")
    return float(arr) if arr.ndim == 0 else arr
