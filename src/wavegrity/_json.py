"""Plain JSON values from numpy ones: the one conversion every command and output file uses."""

from __future__ import annotations

import math
from typing import Any

import numpy as np


def jsonable(value: Any) -> Any:
    """``value`` with numpy arrays, scalars and booleans as Python ones; NaN and infinity as None."""
    if isinstance(value, dict):
        return {k: jsonable(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [jsonable(v) for v in value]
    if isinstance(value, np.ndarray):
        return jsonable(value.tolist())
    if isinstance(value, (np.floating, float)):
        v = float(value)
        return v if math.isfinite(v) else None
    if isinstance(value, (np.integer,)):
        return int(value)
    if isinstance(value, np.bool_):
        return bool(value)
    return value


def non_finite(value: Any, key: str = "") -> str | None:
    """The key of the first non-finite number in ``value`` (nested dicts, lists, arrays), or None."""
    if isinstance(value, dict):
        return next((k2 for k, v in value.items() if (k2 := non_finite(v, str(k))) is not None), None)
    if isinstance(value, (list, tuple)):
        return next((k2 for v in value if (k2 := non_finite(v, key)) is not None), None)
    if isinstance(value, np.ndarray) and value.dtype.kind in "fc":
        return None if np.all(np.isfinite(value)) else key
    if isinstance(value, (float, np.floating)) and not math.isfinite(float(value)):
        return key
    return None
