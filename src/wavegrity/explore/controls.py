"""The explorer's controls, derived from the case schema (:data:`wavegrity.cases.SCHEMA`).

Every key of every section becomes one :class:`Control`: its widget kind from
the key's type and check (a choice tuple → a select, ``bool`` → a checkbox,
``int``/``float`` → a slider with a numeric field, other strings → a text
field), its unit, and its hard range from the check (``positive`` → > 0,
``non-negative`` → ≥ 0). Nothing here names a key to *create* a control, so a
key added to the schema appears in the page without a code change. Two
optional tables only refine the presentation of known keys:

- :data:`SLIDER_RANGES`: a useful slider span (the span of the live sweep) for
  keys whose generic span (a factor of 4 around the value) is poor;
- :data:`PRIMARY`: sections shown open; the others start collapsed.

The slider span is a *view* of the hard range, never wider: a value typed in
the numeric field outside the span widens the span, a value outside the hard
range is refused by the field.

A key whose help text starts with a choice of another key ("regular: ...",
"jonswap: ...", "capytaine model: ...", "tensegrity: ...") is shown only when
that choice is selected ("irregular" means any wave type but "regular").
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass
from typing import Any, Callable

from ..cases import REQUIRED, SCHEMA

__all__ = ["Control", "controls", "control_map", "PRIMARY", "SLIDER_RANGES", "visible", "sweep_values"]

#: Sections whose card is open when the page loads.
PRIMARY = ("wave", "float", "mechanism", "ties", "pto", "hydro", "simulation")

#: Smallest positive float: the lower bound of a "positive" numeric field (the field refuses 0).
TINY = math.ulp(0.0)


def _length(d):
    return d["float"]["length"] or 2.0


#: Slider spans [SI units of the key] of known keys; callables take the validated case data.
SLIDER_RANGES: dict[str, tuple | Callable[[dict], tuple]] = {
    "wave.height": (0.05, 3.0),
    "wave.period": (2.0, 16.0),
    "wave.hm0": (0.1, 4.0),
    "wave.tp": (3.0, 16.0),
    "wave.te": (3.0, 14.0),
    "wave.gamma": (1.0, 7.0),
    "wave.depth": (5.0, 100.0),
    "wave.seed": (0, 99),
    "wave.n_frequencies": (20, 400),
    "wave.ramp": (0.0, 30.0),
    "wave.rho": (990.0, 1050.0),
    "wave.g": (9.78, 9.83),
    "wave.fmin": (0.02, 0.3),
    "wave.fmax": (0.2, 1.0),
    "float.length": (0.5, 6.0),
    "float.beam": (0.5, 6.0),
    "float.height": (0.1, 2.0),
    "float.draft": (0.05, 1.5),
    "float.km": (0.1, 2.0),
    "float.ki": (0.01, 0.5),
    "float.cd": (0.3, 3.0),
    "float.cd_surge": (0.3, 3.0),
    "mechanism.base_length": (1.0, 12.0),
    "mechanism.point_offset": lambda d: (0.05 * _length(d), 0.95 * _length(d)),
    "mechanism.base_depth": lambda d: (1.0, max(2.0, min(20.0, 0.9 * d["wave"]["depth"]))),
    "ties.stiffness": (0.0, 2000.0),
    "ties.stiffness_a": (0.0, 2000.0),
    "ties.stiffness_b": (0.0, 2000.0),
    "ties.free_length_a": (1.0, 10.0),
    "ties.free_length_b": (1.0, 10.0),
    "pto.damping": (0.0, 2000.0),
    "pto.damping_2": (0.0, 2000.0),
    "pto.damping_5": (0.0, 2000.0),
    "pto.stiffness": (0.0, 2000.0),
    "pto.stiffness_2": (0.0, 2000.0),
    "pto.stiffness_5": (0.0, 2000.0),
    "pto.efficiency": (0.5, 1.0),
    "pto.stroke_limit": (0.5, 5.0),
    "mooring.lines": (0, 8),
    "mooring.stiffness": (0.0, 5000.0),
    "simulation.duration": (10.0, 300.0),
    "simulation.time_step": (0.005, 0.1),
    "simulation.output_interval": (0.01, 0.5),
    "simulation.discard": (0.0, 200.0),
    "simulation.settle_periods": (1, 10),
    "simulation.settle_tolerance": (0.001, 0.1),
    "hydro.mesh_resolution": (2.0, 20.0),
    "hydro.n_frequencies": (10, 100),
}

#: Context words of help texts that are not a choice value themselves.
_ALIASES = {"irregular": ("wave", "type", lambda v: v != "regular")}


@dataclass(frozen=True)
class Control:
    """One key of the schema as a control of the page."""

    section: str
    key: str
    typ: type
    default: Any
    check: Any
    unit: str
    help: str

    @property
    def dotted(self) -> str:
        return f"{self.section}.{self.key}"

    @property
    def kind(self) -> str:
        """'choice', 'bool', 'int', 'float' or 'text'."""
        if isinstance(self.check, tuple):
            return "choice"
        if self.typ is bool:
            return "bool"
        if self.typ is int:
            return "int"
        if self.typ is float:
            return "float"
        return "text"

    @property
    def numeric(self) -> bool:
        return self.kind in ("int", "float")

    @property
    def required(self) -> bool:
        return self.default is REQUIRED

    @property
    def optional(self) -> bool:
        """No default: unset means "computed by the library" (e.g. Km from its table)."""
        return self.default is None

    @property
    def low(self):
        """The smallest value the library accepts (inclusive), or None."""
        if self.check == "positive":
            return 1 if self.typ is int else TINY
        if self.check == "non-negative":
            return 0 if self.typ is int else 0.0
        return None

    @property
    def range_text(self) -> str:
        u = f" {self.unit}" if self.unit and self.unit != "-" else ""
        if self.check == "positive":
            return f"> 0{u}"
        if self.check == "non-negative":
            return f"≥ 0{u}"
        if isinstance(self.check, tuple):
            return " | ".join(self.check)
        return "any" + (u and f",{u}")

    @property
    def label(self) -> str:
        unit = f" [{self.unit}]" if self.unit and self.unit != "-" else ""
        return f"{self.key}{unit}"

    def accepts(self, value) -> bool:
        """Whether the library's type and range check accepts ``value`` (combinations aside)."""
        if value is None:
            return not self.required
        if self.kind == "choice":
            return value in self.check
        if self.kind == "bool":
            return isinstance(value, bool)
        if self.kind == "text":
            return isinstance(value, str)
        if (
            isinstance(value, bool)
            or not isinstance(value, (int, float))
            or (self.kind == "int" and not isinstance(value, int))
        ):
            return False
        if not math.isfinite(value):
            return False
        low = self.low
        return low is None or value >= low

    def slider_range(self, data: dict | None = None, value=None) -> tuple:
        """(start, end) of the slider: the known span, or a factor of 4 around ``value``; widened to hold ``value``."""
        spec = SLIDER_RANGES.get(self.dotted)
        if callable(spec):
            try:
                spec = spec(data) if data is not None else None
            except (KeyError, TypeError):
                spec = None
        if spec is None:
            v = abs(float(value)) if value is not None else 0.0
            if self.check == "positive":
                spec = (v / 4, 4 * v) if v > 0 else (0.01, 1.0)
            elif self.check == "non-negative":
                spec = (0.0, 4 * v) if v > 0 else (0.0, 1.0)
            else:
                spec = (-4 * v, 4 * v) if v > 0 else (-1.0, 1.0)
        lo, hi = float(spec[0]), float(spec[1])
        if value is not None and math.isfinite(float(value)):
            lo, hi = min(lo, float(value)), max(hi, float(value))
        if self.low is not None:
            lo = max(lo, float(self.low))
        if self.check == "positive" and lo <= 0:
            lo = hi / 1000
        if self.kind == "int":
            lo, hi = int(math.floor(lo)), int(math.ceil(hi))
            if self.low is not None:
                lo = max(lo, int(self.low))
            hi = max(hi, lo + 1)
        elif not hi > lo:
            hi = lo + 1.0
        return lo, hi

    def contexts(self) -> list[tuple[str, str, Callable[[Any], bool]]]:
        """(section, key, predicate) of the choices this key applies to (empty: always)."""
        out = []
        for segment in self.help.split("; "):
            m = re.match(r"\s*([A-Za-z_]+)(?: model)?:", segment)
            if not m:
                continue
            word = m.group(1)
            if word in _ALIASES:
                out.append(_ALIASES[word])
                continue
            for sec in [self.section, "case"] + [s for s in SCHEMA if s not in (self.section, "case")]:
                hit = [
                    k
                    for k, spec in SCHEMA[sec].items()
                    if isinstance(spec[2], tuple) and word in spec[2] and (sec, k) != (self.section, self.key)
                ]
                if hit:
                    out.append((sec, hit[0], lambda v, w=word: v == w))
                    break
        return out


def controls() -> list[Control]:
    """One control per key of the schema, in schema order (read at call time)."""
    return [Control(sec, key, *spec[:5]) for sec, keys in SCHEMA.items() for key, spec in keys.items()]


def control_map() -> dict[str, Control]:
    return {c.dotted: c for c in controls()}


def visible(control: Control, data: dict) -> bool:
    """Whether ``control`` applies to the case ``data`` (validated or raw-with-defaults)."""
    ctx = control.contexts()
    if not ctx:
        return True
    return any(pred(data.get(sec, {}).get(key)) for sec, key, pred in ctx)


def sweep_values(control: Control, lo, hi, n: int = 50) -> list:
    """``n`` values from ``lo`` to ``hi`` inclusive (integers: the distinct rounded ones)."""
    if control.kind == "int":
        vals = sorted({int(round(lo + (hi - lo) * i / max(n - 1, 1))) for i in range(n)})
        return vals
    return [float(lo + (hi - lo) * i / max(n - 1, 1)) for i in range(n)]
