"""Design studies: a case and a design space, run in chunks by Dask into a Zarr store.

A study file (TOML, see docs/studies.md) names a case and what to vary:

- ``[vary]``: one dimension per case key, in the order given: a linear range
  ``{start, stop, num}``, a logarithmic one (``spacing = "log"``) or a list
  ``{values = [...]}`` (a bare list works too); integer keys stay integers;
- ``[study] table = "cases.csv"``: a table of cases, one row a case and one
  column a dotted case key (as WEC-Sim's MCR): one dimension ``case``;
- ``[study] scatter = "scatter.csv"``: a scatter diagram of sea states
  (:func:`~wavegrity.studies.power_matrix.read_scatter`): two dimensions
  ``hm0`` and ``te`` (or ``tp``), and the annual energy Σ P·hours;
- ``[set]``: overrides of the case for every configuration.

The configurations (the outer product of the dimensions, C order) are cut
into chunks, hyper-rectangular blocks of the grid, each one call of
:func:`wavegrity.dynamics.batch.run_batch`, scheduled by Dask: in-process
(the synchronous scheduler, nothing to start), on a
``dask.distributed.LocalCluster`` (``workers=N``) or on an existing cluster
(``scheduler="tcp://host:port"``). The client writes each chunk into the Zarr
store as it arrives, then marks it in the store's ``completed`` mask: a study
interrupted at any moment resumes (``resume=True``) with only the missing
chunks, and the final store is identical, byte for byte, to an
uninterrupted run. Every data variable of ``run_batch`` becomes one variable
on the study's dims with its ``units`` and ``long_name``. A configuration
that cannot be prepared (an invalid combination of values, a time step too
long for it) or that diverges is kept with ``failed`` true and its cause in
``failure``; nothing is dropped.
"""

from __future__ import annotations

import contextlib
import csv
import hashlib
import itertools
import json
import logging
import math
import os
import shutil
import time
import tomllib
import uuid
import warnings
from dataclasses import dataclass, field
from importlib import metadata
from pathlib import Path
from typing import Any, Callable, Iterable, Iterator, Sequence

import dask
import dask.array as da
import numpy as np
import xarray as xr
import zarr

from ..cases import SCHEMA, Case, _check_value, load_case
from ..dynamics.batch import FLAGS, run_batch
from ..errors import InputError, SolutionError, WavegrityError
from .power_matrix import read_scatter

__all__ = [
    "Factor",
    "Grid",
    "Study",
    "SeaStates",
    "Executor",
    "load_study",
    "parse_study",
    "chunk_shape",
    "run_study",
    "open_study",
    "evaluate_configurations",
    "DEFAULT_CHUNK_SIZE",
]

#: Configurations per chunk unless the study or the command line says otherwise.
DEFAULT_CHUNK_SIZE = 1000
#: Seconds to wait for a Dask scheduler before giving up.
CONNECT_TIMEOUT = 5.0
HOURS_PER_YEAR = 8766.0

_STUDY_KEYS = {
    "case": (str, "the case file, relative to the study file"),
    "name": (str, "a label"),
    "description": (str, "free text"),
    "scatter": (str, "a scatter diagram CSV (header hm0, period bin centres), relative to the study file"),
    "scatter_period": (str, "the scatter diagram's period: 'te' (energy period, default) or 'tp' (peak period)"),
    "scatter_units": (
        str,
        "'probability' (occurrences, normalised, x 8766 h; default) or 'hours' (hours per year as given)",
    ),
    "table": (str, "a CSV table of cases: one row a case, one column a dotted case key"),
    "chunk_size": (int, "configurations per chunk (one run_batch call)"),
}
_SECTIONS = ("study", "set", "vary", "optimize")
_SEA_KEYS = ("wave.hm0", "wave.te", "wave.tp")
STORE_FORMAT = "wavegrity-study-1"


# ----------------------------------------------------------------- the design space


@dataclass(frozen=True)
class Factor:
    """One dimension of a study: ``overrides[i]`` are the case keys set at index ``i``.

    ``coords`` maps a coordinate name to ``(values, attrs)``; the one named
    ``dim`` is the dimension's index coordinate, others (table columns) are
    auxiliary coordinates on the same dimension.
    """

    dim: str
    overrides: tuple
    coords: dict

    @property
    def size(self) -> int:
        return len(self.overrides)

    def label(self, i: int) -> dict:
        return {name: _py(values[i]) for name, (values, _attrs) in self.coords.items()}


@dataclass(frozen=True)
class Grid:
    """The outer product of ``factors`` (C order) applied to ``base``: one configuration per point."""

    base: Case
    factors: tuple

    @property
    def dims(self) -> tuple[str, ...]:
        return tuple(f.dim for f in self.factors)

    @property
    def shape(self) -> tuple[int, ...]:
        return tuple(f.size for f in self.factors)

    @property
    def size(self) -> int:
        return int(np.prod(self.shape, dtype=np.int64))

    def overrides(self, index: Sequence[int]) -> dict:
        out: dict = {}
        for f, i in zip(self.factors, index):
            out.update(f.overrides[i])
        return out

    def label(self, index: Sequence[int]) -> dict:
        out: dict = {}
        for f, i in zip(self.factors, index):
            out.update(f.label(int(i)))
        return out

    def cases(self, block: tuple[slice, ...]) -> list:
        """The configurations of ``block`` in C order: a :class:`Case`, or the message of why it is invalid."""
        out = []
        for index in itertools.product(*(range(s.start, s.stop) for s in block)):
            try:
                out.append(self.base.with_overrides(self.overrides(index)))
            except WavegrityError as exc:
                out.append(f"invalid configuration: {exc}")
        return out


@dataclass(frozen=True)
class SeaStates:
    """Sea states of a scatter diagram: ``hm0`` [m] × ``period`` [s] (T_e or T_p), with hours per year."""

    hm0: np.ndarray
    period: np.ndarray
    period_key: str  # "te" or "tp"
    probability: np.ndarray
    hours: np.ndarray
    units: str  # "probability" or "hours"
    source: str

    def factors(self) -> list[Factor]:
        other = "tp" if self.period_key == "te" else "te"
        long = "energy period T_e" if self.period_key == "te" else "peak period T_p"
        return [
            Factor(
                "hm0",
                tuple({"wave.hm0": float(h)} for h in self.hm0),
                {
                    "hm0": (
                        self.hm0,
                        {
                            "units": "m",
                            "long_name": "significant wave height H_m0 (scatter diagram bin centre)",
                            "case_key": "wave.hm0",
                        },
                    )
                },
            ),
            Factor(
                self.period_key,
                tuple({f"wave.{self.period_key}": float(t), f"wave.{other}": None} for t in self.period),
                {
                    self.period_key: (
                        self.period,
                        {
                            "units": "s",
                            "long_name": f"{long} (scatter diagram bin centre)",
                            "case_key": f"wave.{self.period_key}",
                        },
                    )
                },
            ),
        ]


@dataclass(frozen=True)
class Study:
    """A parsed, validated study file."""

    path: Path
    case: Case
    factors: tuple  # the design factors ([vary] then the table), without the sea states
    sea: SeaStates | None
    chunk_size: int
    name: str = ""
    raw: dict = field(default_factory=dict, repr=False)

    @property
    def grid(self) -> Grid:
        return Grid(self.case, tuple(self.factors) + (tuple(self.sea.factors()) if self.sea else ()))

    @property
    def design_dims(self) -> tuple[str, ...]:
        return tuple(f.dim for f in self.factors)

    def fingerprint(self) -> str:
        """A hash of everything that determines the results (the base case and every configuration's overrides)."""
        g = self.grid
        doc = {
            "format": STORE_FORMAT,
            "case": self.case.data,
            "factors": [(f.dim, list(f.overrides)) for f in g.factors],
        }
        text = json.dumps(doc, sort_keys=True, default=_py)
        return hashlib.sha256(text.encode()).hexdigest()


def _py(v):
    """A JSON-able Python scalar from a numpy one."""
    if isinstance(v, np.generic):
        return v.item()
    if isinstance(v, np.ndarray):
        return v.tolist()
    if isinstance(v, Path):
        return str(v)
    return v


def _split_key(key: str, where: str) -> tuple[str, str]:
    if not isinstance(key, str) or key.count(".") != 1:
        raise InputError(f"{where}: a key must be section.key, got {key!r}")
    section, name = key.split(".")
    if section not in SCHEMA:
        raise InputError(f"{where}: unknown section [{section}] in key {key!r} (known: {', '.join(SCHEMA)})")
    if name not in SCHEMA[section]:
        raise InputError(f"{where}: unknown key {key} (known in [{section}]: {', '.join(SCHEMA[section])})")
    if key == "case.system":
        raise InputError(f"{where}: case.system cannot vary (one study, one system)")
    return section, name


def _coord_attrs(key: str, **extra) -> dict:
    section, name = key.split(".")
    typ, _default, _check, unit, help_ = SCHEMA[section][name]
    attrs = {"long_name": f"{help_} ({key})" if help_ else key, "case_key": key}
    if typ in (float, int):
        attrs["units"] = "1" if unit in ("", "-") else unit
    attrs.update(extra)
    return attrs


def _as_array(values: list, typ) -> np.ndarray:
    if typ is float:
        return np.array(values, dtype=np.float64)
    if typ is int:
        return np.array(values, dtype=np.int64)
    if typ is bool:
        return np.array(values, dtype=bool)
    return np.array(values, dtype=np.dtypes.StringDType())


def parse_axis(key: str, spec, where: str = "[vary]") -> Factor:
    """One ``[vary]`` entry → a :class:`Factor` (values checked against the case schema)."""
    section, name = _split_key(key, where)
    typ = SCHEMA[section][name][0]
    label = f"{where} {key}"
    spacing = "list"
    if isinstance(spec, list):
        spec = {"values": spec}
    if not isinstance(spec, dict):
        raise InputError(f"{label}: expected {{start, stop, num}}, {{values = [...]}} or a list, got {spec!r}")
    if "values" in spec:
        extra = set(spec) - {"values"}
        if extra:
            raise InputError(f"{label}: 'values' excludes {', '.join(sorted(extra))}")
        values = spec["values"]
        if not isinstance(values, list) or not values:
            raise InputError(f"{label}: values must be a non-empty list, got {values!r}")
        values = [_check_value(section, name, v) for v in values]
    else:
        unknown = set(spec) - {"start", "stop", "num", "spacing"}
        if unknown:
            raise InputError(
                f"{label}: unknown field {sorted(unknown)[0]!r} (use start, stop, num and spacing, or values)"
            )
        missing = [k for k in ("start", "stop", "num") if k not in spec]
        if missing:
            raise InputError(
                f"{label}: missing {', '.join(missing)} (a range is {{start, stop, num}}; a list is {{values = [...]}})"
            )
        if typ not in (float, int):
            raise InputError(f"{label}: {key} is not a number; give values = [...]")
        start, stop, num = spec["start"], spec["stop"], spec["num"]
        for what, v in (("start", start), ("stop", stop)):
            if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
                raise InputError(f"{label}: {what} must be a finite number, got {v!r}")
        if isinstance(num, bool) or not isinstance(num, int):
            raise InputError(f"{label}: num must be a whole number, got {num!r}")
        if num < 1:
            raise InputError(f"{label}: empty range, num must be >= 1, got {num}")
        if num == 1 and start != stop:
            raise InputError(f"{label}: num = 1 with start {start!r} != stop {stop!r}; give values = [{start!r}]")
        spacing = spec.get("spacing", "linear")
        if spacing not in ("linear", "log"):
            raise InputError(f"{label}: spacing must be 'linear' or 'log', got {spacing!r}")
        if spacing == "log":
            if not (start > 0 and stop > 0):
                raise InputError(f"{label}: a log range needs start and stop > 0, got {start!r} and {stop!r}")
            grid = np.geomspace(float(start), float(stop), num)
            grid[0], grid[-1] = float(start), float(stop)
        else:
            grid = np.linspace(float(start), float(stop), num)
        if typ is int:
            rounded = np.round(grid)
            bad = np.abs(grid - rounded) > 1e-9 * np.maximum(1.0, np.abs(grid))
            if bad.any():
                raise InputError(
                    f"{label}: {key} is an integer key but the range gives {grid[bad][0]:.6g}; choose num so the steps are whole, or give values"
                )
            values = [int(v) for v in rounded]
        else:
            values = [float(v) for v in grid]
        values = [_check_value(section, name, v) for v in values]
    seen = set()
    for v in values:
        if v in seen:
            raise InputError(f"{label}: value {v!r} appears twice")
        seen.add(v)
    dim = key.replace(".", "_")
    arr = _as_array(values, typ)
    return Factor(dim, tuple({key: v} for v in values), {dim: (arr, _coord_attrs(key, spacing=spacing))})


def _parse_cell(section: str, name: str, text: str, where: str):
    typ = SCHEMA[section][name][0]
    t = text.strip()
    if t == "":
        raise InputError(f"{where}: empty cell for {section}.{name}")
    try:
        if typ is float:
            value = float(t)
        elif typ is int:
            value = int(t)
        elif typ is bool:
            if t.lower() not in ("true", "false"):
                raise ValueError
            value = t.lower() == "true"
        else:
            value = t
    except ValueError:
        raise InputError(f"{where}: {section}.{name} = {t!r} is not a valid {typ.__name__}") from None
    try:
        return _check_value(section, name, value)
    except InputError as exc:
        raise InputError(f"{where}: {exc}") from None


def read_table(path: str | Path) -> Factor:
    """A CSV table of cases (header: dotted case keys; one row a case) → the ``case`` factor."""
    path = Path(path)
    if not path.exists():
        raise InputError(f"table of cases not found: {path}")
    with path.open(newline="") as fh:
        rows = [r for r in csv.reader(fh) if r and any(c.strip() for c in r) and not r[0].strip().startswith("#")]
    if len(rows) < 2:
        raise InputError(f"table of cases {path}: needs a header of case keys and at least one row")
    header = [h.strip() for h in rows[0]]
    if len(set(header)) != len(header):
        raise InputError(f"table of cases {path}: a column appears twice in {header}")
    keys = [_split_key(h, f"table of cases {path}") for h in header]
    columns: list[list] = [[] for _ in header]
    overrides = []
    for n, row in enumerate(rows[1:], start=2):
        if len(row) != len(header):
            raise InputError(f"table of cases {path}, row {n}: {len(row)} values for {len(header)} columns")
        over = {}
        for j, ((section, name), cell) in enumerate(zip(keys, row)):
            v = _parse_cell(section, name, cell, f"table of cases {path}, row {n}")
            columns[j].append(v)
            over[f"{section}.{name}"] = v
        overrides.append(over)
    coords = {
        "case": (
            np.arange(len(overrides), dtype=np.int64),
            {"long_name": f"row of the table of cases {path.name} (0 = first row)", "units": "1"},
        )
    }
    for h, (section, name), col in zip(header, keys, columns):
        coords[h.replace(".", "_")] = (_as_array(col, SCHEMA[section][name][0]), _coord_attrs(h))
    return Factor("case", tuple(overrides), coords)


def read_sea_states(path: str | Path, period_key: str = "te", units: str = "probability") -> SeaStates:
    """A scatter diagram (as :func:`~wavegrity.studies.power_matrix.read_scatter`) → :class:`SeaStates`."""

    if period_key not in ("te", "tp"):
        raise InputError(f"[study] scatter_period must be 'te' or 'tp', got {period_key!r}")
    if units not in ("probability", "hours"):
        raise InputError(f"[study] scatter_units must be 'probability' or 'hours', got {units!r}")
    path = Path(path)
    what = "hours" if units == "hours" else "occurrence"
    if path.exists():  # name the first negative cell (read_scatter checks the rest)
        with path.open(newline="") as fh:
            rows = [r for r in csv.reader(fh) if r and not r[0].strip().startswith("#")]
        for r in rows[1:]:
            for head, cell in zip(rows[0][1:], r[1:]):
                try:
                    value = float(cell)
                except ValueError:
                    continue  # read_scatter names it
                if value < 0:
                    raise InputError(
                        f"scatter diagram {path}: {what} at hm0 = {r[0].strip()} m, {period_key} = {head.strip()} s must be >= 0, got {cell.strip()}"
                    )
    sc = read_scatter(path)
    prob = sc.values.astype(float)
    if units == "hours":
        hours = np.array([[float(x) for x in r[1:]] for r in rows[1:]])
    else:
        hours = prob * HOURS_PER_YEAR
    return SeaStates(sc.hm0.values.astype(float), sc.te.values.astype(float), period_key, prob, hours, units, str(path))


def _read_toml(path: Path) -> dict:
    try:
        return tomllib.loads(path.read_text())
    except FileNotFoundError:
        raise InputError(f"study file not found: {path}") from None
    except IsADirectoryError:
        raise InputError(f"study file {path} is a directory") from None
    except tomllib.TOMLDecodeError as exc:
        raise InputError(f"study file {path} is not valid TOML: {exc}") from None


def load_study(path: str | Path, chunk_size: int | None = None, require_design: bool = True) -> Study:
    """Read and validate a study file; ``chunk_size`` overrides ``[study] chunk_size``."""
    path = Path(path)
    return parse_study(_read_toml(path), path, chunk_size, require_design)


def parse_study(raw: dict, path: str | Path, chunk_size: int | None = None, require_design: bool = True) -> Study:
    """Validate a parsed study document (``path``: the file, for relative paths and messages)."""
    path = Path(path)
    for section in raw:
        if section not in _SECTIONS:
            raise InputError(
                f"study {path.name}: unknown section [{section}] (known: {', '.join(f'[{s}]' for s in _SECTIONS)})"
            )
    st = raw.get("study")
    if not isinstance(st, dict):
        raise InputError(f'study {path.name}: missing [study] section with case = "CASE.toml"')
    for key, value in st.items():
        if key not in _STUDY_KEYS:
            raise InputError(f"unknown key study.{key} (known in [study]: {', '.join(_STUDY_KEYS)})")
        typ = _STUDY_KEYS[key][0]
        if typ is int and (isinstance(value, bool) or not isinstance(value, int)):
            raise InputError(f"study.{key} must be a whole number, got {value!r}")
        if typ is str and not isinstance(value, str):
            raise InputError(f"study.{key} must be a string, got {value!r}")
    if "case" not in st:
        raise InputError(f"study {path.name}: missing required key study.case")
    here = path.resolve().parent
    sets = raw.get("set", {})
    if not isinstance(sets, dict):
        raise InputError(f'[set] must be a table of "section.key" = value, got {sets!r}')
    for key in sets:
        _split_key(key, "[set]")
    case = load_case(here / st["case"], dict(sets))
    vary = raw.get("vary", {})
    if not isinstance(vary, dict):
        raise InputError(f'[vary] must be a table of "section.key" = range, got {vary!r}')
    factors = [parse_axis(k, v) for k, v in vary.items()]
    if st.get("table"):
        factors.append(read_table(here / st["table"]))
    sea = None
    if st.get("scatter"):
        sea = read_sea_states(
            here / st["scatter"], st.get("scatter_period", "te"), st.get("scatter_units", "probability")
        )
        if case["wave"]["type"] not in ("jonswap", "pierson_moskowitz"):
            raise InputError(
                f"study.scatter needs a case with a parametric sea (wave.type jonswap or pierson_moskowitz), got wave.type = {case['wave']['type']!r}"
            )
    elif "scatter_period" in st or "scatter_units" in st:
        raise InputError("study.scatter_period and study.scatter_units need study.scatter")
    # One key, one dimension: a key may not be set by two factors.
    owner: dict[str, str] = {}
    for f in factors + (sea.factors() if sea else []):
        for key in {k for over in f.overrides for k in over}:
            if key in owner and not (
                key in _SEA_KEYS and owner[key] in ("hm0", "te", "tp") and f.dim in ("hm0", "te", "tp")
            ):
                raise InputError(f"{key} is set by two dimensions ({owner[key]} and {f.dim}); vary each key once")
            owner.setdefault(key, f.dim)
    dims = [f.dim for f in factors] + (["hm0", sea.period_key] if sea else [])
    if len(set(dims)) != len(dims):
        raise InputError(f"two dimensions share a name: {dims}")
    if require_design and not factors and sea is None:
        raise InputError(f"study {path.name} varies nothing: give [vary] ranges, study.table or study.scatter")
    size = chunk_size if chunk_size is not None else st.get("chunk_size", DEFAULT_CHUNK_SIZE)
    if isinstance(size, bool) or not isinstance(size, int) or size < 1:
        raise InputError(f"chunk size must be a whole number >= 1, got {size!r}")
    return Study(path.resolve(), case, tuple(factors), sea, int(size), st.get("name", ""), raw)


# ----------------------------------------------------------------- chunks


def chunk_shape(shape: Sequence[int], target: int) -> tuple[int, ...]:
    """Block shape of at most ``target`` configurations: trailing dims whole, then a slice of the next."""
    out = [1] * len(shape)
    inner = 1
    for d in range(len(shape) - 1, -1, -1):
        if inner * shape[d] <= target:
            out[d] = shape[d]
            inner *= shape[d]
        else:
            out[d] = max(1, target // inner)
            break
    return tuple(out)


def chunk_grid(shape: Sequence[int], cshape: Sequence[int]) -> tuple[int, ...]:
    return tuple(-(-s // c) for s, c in zip(shape, cshape))


def chunk_block(shape: Sequence[int], cshape: Sequence[int], k: int) -> tuple[slice, ...]:
    """The slices of chunk ``k`` (C order over the chunk grid)."""
    idx = np.unravel_index(k, chunk_grid(shape, cshape))
    return tuple(slice(int(i) * c, min((int(i) + 1) * c, s)) for i, c, s in zip(idx, cshape, shape))


def _block_shape(block) -> tuple[int, ...]:
    return tuple(s.stop - s.start for s in block)


# ----------------------------------------------------------------- evaluating configurations (runs on workers)


def _kind(dtype) -> str:
    dtype = np.dtype(dtype) if not isinstance(dtype, np.dtypes.StringDType) else dtype
    if dtype.kind == "f":
        return "f"
    if dtype.kind == "b":
        return "b"
    if dtype.kind in "iu":
        return "i"
    return "U"


def schema_of(ds) -> dict:
    """``{variable: {"kind", "extra_dims", "extra_shape", "attrs"}}`` of a run_batch Dataset."""
    out = {}
    for name, var in ds.data_vars.items():
        if var.dims[:1] != ("configuration",):
            continue
        attrs = {k: _py(v) for k, v in var.attrs.items()}
        out[name] = {
            "kind": _kind(var.dtype),
            "extra_dims": list(var.dims[1:]),
            "extra_shape": list(var.shape[1:]),
            "attrs": attrs,
        }
    return out


_FILL = {"f": np.nan, "b": False, "i": 0, "U": ""}
_NUMPY = {"f": np.float64, "b": bool, "i": np.int64, "U": object}


def _bisect(cases: list, positions: list[int]) -> list:
    """run_batch on ``cases``; when it refuses the batch, halve it until the culprits are alone."""

    try:
        return [(positions, run_batch(cases))]
    except Exception as exc:  # noqa: BLE001 - any error: set the configuration aside with its cause
        if len(cases) == 1:
            cause = str(exc) if isinstance(exc, WavegrityError) else f"{type(exc).__name__}: {exc}"
            return [(positions, f"not run: {cause}")]
        mid = len(cases) // 2
        return _bisect(cases[:mid], positions[:mid]) + _bisect(cases[mid:], positions[mid:])


def _run_pieces(cases: list, positions: list[int]) -> list:
    """run_batch on ``cases``: ``[(positions, Dataset or the message of why they were not run)]``.

    run_batch refuses a whole batch when one configuration cannot be prepared
    (for example a time step too long for its stiffness). Its progress
    callback counts the configurations prepared, which locates the culprit:
    it is set aside and the search goes on after it, so that finding k
    culprits prepares each configuration at most twice. Should the count not
    locate it, halving the batch does.
    """

    n = len(cases)
    pieces: list = []
    good: list[int] = []
    unknown = list(range(n))
    while unknown:
        prepared = [0]

        def count(done, total, prepared=prepared):
            prepared[0] = done

        try:
            ds = run_batch([cases[i] for i in unknown], progress=count)
        except Exception as exc:  # noqa: BLE001 - located below, or by halving
            p = prepared[0]
            if p >= len(unknown) or not isinstance(exc, WavegrityError):  # not a preparation refusal: halve
                return _bisect(cases, positions)
            good += unknown[:p]
            pieces.append(([positions[unknown[p]]], f"not run: {exc}"))
            unknown = unknown[p + 1 :]
            continue
        pieces.append(([positions[i] for i in unknown], ds))
        break
    if good:
        pieces += _bisect([cases[i] for i in good], [positions[i] for i in good])
    return pieces


def evaluate_configurations(cases: list, schema: dict | None):
    """Results of ``cases`` (a :class:`Case` or an invalid-configuration message each) as flat arrays.

    With ``schema`` None (the probe) returns the first run_batch Dataset.
    """
    valid = [i for i, c in enumerate(cases) if not isinstance(c, str)]
    pieces = _run_pieces([cases[i] for i in valid], valid) if valid else []
    pieces += [([i], c) for i, c in enumerate(cases) if isinstance(c, str)]
    if schema is None:
        for _pos, res in pieces:
            if not isinstance(res, str):
                return res
        return next(res for _pos, res in pieces)
    n = len(cases)
    out = {}
    for name, s in schema.items():
        arr = np.empty((n, *s["extra_shape"]), dtype=_NUMPY[s["kind"]])
        arr[...] = _FILL[s["kind"]]
        out[name] = arr
    for pos, res in pieces:
        if isinstance(res, str):
            if "failed" in out:
                out["failed"][pos] = True
            if "failure" in out:
                out["failure"][pos] = res
            continue
        for name, arr in out.items():
            if name in res:
                v = res[name].values
                arr[pos] = v.astype(object) if arr.dtype == object else v
    return out


def evaluate_block(grid: Grid, schema: dict | None, block: tuple[slice, ...]):
    """One chunk: the configurations of ``block`` through one run_batch call (see :func:`evaluate_configurations`)."""
    return evaluate_configurations(grid.cases(block), schema)


def _chunk_task(shared, k):
    grid, schema, cshape = shared
    return evaluate_block(grid, schema, chunk_block(grid.shape, cshape, k))


def _probe_task(grid: Grid):
    """The schema of the results from the first configuration that can be prepared (first, middle, last)."""
    n = grid.size
    first_message = None
    for flat in dict.fromkeys((0, n // 2, n - 1)):
        index = np.unravel_index(flat, grid.shape)
        block = tuple(slice(int(i), int(i) + 1) for i in index)
        res = evaluate_block(grid, None, block)
        if not isinstance(res, str):
            return schema_of(res), dict(res.attrs)
        first_message = first_message or (grid.label(index), res)
    label, msg = first_message
    raise InputError(f"no configuration of the study can be run; e.g. {json.dumps(label, default=_py)}: {msg}")


# ----------------------------------------------------------------- Dask


class Executor:
    """Where chunks run: in-process (Dask's synchronous scheduler), a LocalCluster, or an existing scheduler.

    Use as a context manager; :meth:`map_unordered` yields ``(item, result)``
    as each task finishes.
    """

    def __init__(
        self,
        workers: int | None = None,
        scheduler: str | None = None,
        threads_per_worker: int = 1,
        connect_timeout: float = CONNECT_TIMEOUT,
        quiet: bool = True,
    ):
        if workers is not None and scheduler is not None:
            raise InputError("give --workers N or --scheduler ADDRESS, not both")
        if workers is not None and (isinstance(workers, bool) or not isinstance(workers, int) or workers < 1):
            raise InputError(f"--workers must be a whole number >= 1, got {workers!r}")
        if isinstance(threads_per_worker, bool) or not isinstance(threads_per_worker, int) or threads_per_worker < 1:
            raise InputError(f"--threads-per-worker must be a whole number >= 1, got {threads_per_worker!r}")
        self.workers, self.scheduler, self.threads = workers, scheduler, threads_per_worker
        self.connect_timeout, self.quiet = connect_timeout, quiet
        self.client = None
        self.cluster = None

    @property
    def description(self) -> str:
        if self.scheduler:
            return f"Dask scheduler {self.scheduler}"
        if self.workers:
            return f"dask.distributed.LocalCluster, {self.workers} workers x {self.threads} thread"
        return "in-process (Dask synchronous scheduler)"

    def __enter__(self) -> "Executor":
        if self.scheduler is None and self.workers is None:
            return self

        from distributed import Client, LocalCluster  # heavy optional dependency: only for a cluster

        if self.scheduler is not None:
            address = self.scheduler
            if not isinstance(address, str) or "://" not in address and ":" not in address:
                raise InputError(f"--scheduler must be an address such as tcp://host:8786, got {address!r}")
            try:
                with warnings.catch_warnings():
                    warnings.simplefilter("ignore")
                    self.client = Client(address, timeout=self.connect_timeout, set_as_default=False)
            except (OSError, TimeoutError, ValueError) as exc:
                raise InputError(
                    f"cannot reach the Dask scheduler at {address} within {self.connect_timeout:g} s: {exc}"
                ) from None
            return self
        env = {"NUMBA_NUM_THREADS": str(self.threads)}
        self.cluster = LocalCluster(
            n_workers=self.workers,
            threads_per_worker=self.threads,
            processes=True,
            dashboard_address=None,
            silence_logs=logging.ERROR if self.quiet else logging.WARNING,
            env=env,
        )
        self.client = Client(self.cluster, set_as_default=False)
        return self

    def __exit__(self, *exc) -> None:
        with contextlib.suppress(Exception):
            if self.client is not None:
                self.client.close()
        with contextlib.suppress(Exception):
            if self.cluster is not None:
                self.cluster.close()
        self.client = self.cluster = None

    def run(self, fn: Callable, *args):
        """One task, its result."""

        if self.client is None:
            wrapped = [dask.delayed(a, name=f"wavegrity-arg-{uuid.uuid4().hex}", traverse=False) for a in args]
            return dask.delayed(fn, pure=False)(*wrapped).compute(scheduler="synchronous")
        return self.client.submit(fn, *args, pure=False).result()

    def map_unordered(self, fn: Callable, shared, items: Iterable) -> Iterator[tuple[Any, Any]]:
        """``fn(shared, item)`` for every item, yielded as ``(item, result)`` when done."""

        items = list(items)
        if self.client is None:
            shared_d = dask.delayed(shared, name=f"wavegrity-shared-{uuid.uuid4().hex}", traverse=False)
            for item in items:
                yield item, dask.delayed(fn, pure=False)(shared_d, item).compute(scheduler="synchronous")
            return
        # heavy optional dependency: distributed (~1 s to import), only on a cluster
        from distributed import as_completed
        from distributed.scheduler import KilledWorker

        token = uuid.uuid4().hex[:8]
        [shared_f] = self.client.scatter([shared], broadcast=True, hash=False)
        futures = {
            self.client.submit(fn, shared_f, item, key=f"wavegrity-{token}-{item}", pure=False): item for item in items
        }
        try:
            for fut in as_completed(futures, loop=self.client.loop):
                item = futures[fut]
                try:
                    result = fut.result()
                except KilledWorker as exc:
                    raise SolutionError(
                        f"task {item} killed every worker it ran on, {exc}; completed work is kept (rerun with --resume)"
                    ) from None
                fut.release()
                yield item, result
        finally:
            for fut in futures:
                if not fut.done():
                    fut.cancel()


# ----------------------------------------------------------------- the Zarr store


def _string_array(values) -> np.ndarray:
    return np.array(list(values), dtype=np.dtypes.StringDType())


def _template(study: Study, schema: dict, batch_attrs: dict, cshape: tuple[int, ...]):
    """The study's Dataset with lazy (dask) result arrays: written with compute=False it creates the store."""

    grid = study.grid
    dims, shape = grid.dims, grid.shape
    coords = {}
    for f in grid.factors:
        for name, (values, attrs) in f.coords.items():
            coords[name] = ((f.dim,), values if values.dtype.kind != "U" else _string_array(values), attrs)
    data = {}
    for name, s in schema.items():
        full = shape + tuple(s["extra_shape"])
        chunks = cshape + tuple(s["extra_shape"])
        kind = s["kind"]
        dtype = np.dtypes.StringDType() if kind == "U" else _NUMPY[kind]
        arr = da.full(full, _FILL[kind], dtype=dtype, chunks=chunks)
        attrs = dict(s["attrs"])
        if name == "flags" and "flag_masks" in attrs:
            attrs["flag_masks"] = np.asarray(attrs["flag_masks"], dtype=np.int64)
        data[name] = (dims + tuple(s["extra_dims"]), arr, attrs)
    n_chunks = int(np.prod(chunk_grid(shape, cshape)))
    data["completed"] = (
        ("chunk",),
        da.zeros(n_chunks, dtype=bool, chunks=n_chunks),
        {"units": "1", "long_name": "chunk written (C order over the chunk grid of chunk_shape)"},
    )
    if study.sea is not None:
        sd = ("hm0", study.sea.period_key)
        data["probability"] = (
            sd,
            study.sea.probability,
            {"units": "1", "long_name": "probability of occurrence of the sea state"},
        )
        data["hours"] = (sd, study.sea.hours, {"units": "h", "long_name": "hours per year in the sea state"})
        ddims = study.design_dims
        dshape = tuple(f.size for f in study.factors)
        dchunks = cshape[: len(ddims)]
        for name, source, what in (
            ("annual_energy", "mean_absorbed_power", "absorbed"),
            ("annual_electrical_energy", "mean_electrical_power", "electrical"),
        ):
            if source in schema:
                data[name] = (
                    ddims,
                    da.full(dshape, np.nan, chunks=dchunks),
                    {
                        "units": "Wh",
                        "long_name": f"annual {what} energy, sum over sea states of {source} x hours (NaN: a sea state that occurs failed)",
                    },
                )
    c = study.case
    attrs = {
        "title": f"wavegrity study {study.name or study.path.stem}",
        "Conventions": "CF-1.10",
        "wavegrity_format": STORE_FORMAT,
        "study_fingerprint": study.fingerprint(),
        "study_file": str(study.path),
        "case_file": c.source,
        "case": json.dumps(c.data, sort_keys=True, default=_py),
        "system": c.system,
        "grid_dims": list(dims),
        "grid_order": "C order over " + ", ".join(dims),
        "chunk_shape": list(cshape),
        "result_variables": list(schema),
        "wavegrity_version": _version(),
    }
    attrs.update({f"batch_{k}": _py(v) for k, v in batch_attrs.items() if k != "system"})
    if study.sea is not None:
        attrs.update(scatter=study.sea.source, scatter_units=study.sea.units, hours_per_year=HOURS_PER_YEAR)
    return xr.Dataset(data, coords=coords, attrs=attrs)


def _version() -> str:
    try:
        return metadata.version("wavegrity")
    except Exception:  # noqa: BLE001
        return "unknown"


@contextlib.contextmanager
def _quiet_zarr():
    with warnings.catch_warnings():
        warnings.filterwarnings("ignore", message=".*[Cc]onsolidated metadata.*")
        warnings.filterwarnings("ignore", message=".*does not have a Zarr V3 specification.*")
        yield


def _create_store(out: Path, template) -> None:
    """Write the store's metadata and coordinates into a sibling folder, then rename it into place."""
    tmp = out.with_name(f".{out.name}.{uuid.uuid4().hex[:8]}.creating")
    try:
        with _quiet_zarr():
            template.to_zarr(tmp, mode="w-", compute=False, zarr_format=3, consolidated=True)
        os.replace(tmp, out)
    finally:
        if tmp.exists():
            shutil.rmtree(tmp, ignore_errors=True)


def _is_store(path: Path) -> bool:
    return (path / "zarr.json").is_file()


def _clean_partials(out: Path) -> None:
    """Remove the temporary files of an atomic write cut short by a kill."""
    for p in out.rglob("*.partial"):
        with contextlib.suppress(OSError):
            p.unlink()


def open_study(out: str | Path):
    """The store as an :class:`xarray.Dataset` (lazy)."""

    out = Path(out)
    if not _is_store(out):
        raise InputError(f"{out} is not a Zarr store")
    with _quiet_zarr():
        return xr.open_zarr(out, consolidated=True)


class _Store:
    """The client's handle on the store: chunk writes, then the completed mask."""

    def __init__(self, out: Path):

        with _quiet_zarr():
            self.group = zarr.open_group(out, mode="r+", use_consolidated=True)
        self.attrs = dict(self.group.attrs)
        if self.attrs.get("wavegrity_format") != STORE_FORMAT:
            raise InputError(f"{out} is not a wavegrity study store (no wavegrity_format = {STORE_FORMAT!r})")
        self.cshape = tuple(self.attrs["chunk_shape"])
        self.names = list(self.attrs["result_variables"])
        self.arrays = {name: self.group[name] for name in self.names}
        self.completed_array = self.group["completed"]
        self.completed = np.asarray(self.completed_array[...], dtype=bool)

    def schema(self) -> dict:
        dims = self.attrs["grid_dims"]
        out = {}
        for name, arr in self.arrays.items():
            dn = list(arr.metadata.dimension_names)
            out[name] = {
                "kind": _kind(arr.dtype),
                "extra_dims": dn[len(dims) :],
                "extra_shape": list(arr.shape[len(dims) :]),
                "attrs": {},
            }
        return out

    def write(self, k: int, block: tuple[slice, ...], result: dict) -> None:
        bshape = _block_shape(block)
        for name, arr in self.arrays.items():
            values = result[name]
            values = values.reshape(bshape + values.shape[1:])
            arr[block + (slice(None),) * (values.ndim - len(bshape))] = values
        self.completed[k] = True
        self.completed_array[...] = self.completed


def _lock(out: Path):
    """An advisory lock beside the store (released by the OS if the process dies)."""
    import fcntl  # POSIX only: imported here so that the module loads on every platform

    path = out.with_name(out.name + ".lock")
    fh = path.open("w")
    try:
        fcntl.flock(fh, fcntl.LOCK_EX | fcntl.LOCK_NB)
    except OSError:
        fh.close()
        raise InputError(f"{out} is in use by another study (lock {path})") from None
    return fh, path


# ----------------------------------------------------------------- running a study


def _prepare_out(out: Path, resume: bool, overwrite: bool) -> bool:
    """Check the output policy; return True when an existing store is to be resumed."""
    if resume and overwrite:
        raise InputError("give --resume or --overwrite, not both")
    if not out.exists():
        if not out.parent.exists():
            raise InputError(f"folder of --out does not exist: {out.parent}")
        return False
    if not out.is_dir() or not _is_store(out):
        raise InputError(f"{out} exists and is not a Zarr store; not touching it")
    if resume:
        return True
    if overwrite:
        return False
    raise InputError(f"{out} exists; pass --resume to continue that study or --overwrite to replace it")


def run_study(
    study: Study,
    out: str | Path,
    *,
    resume: bool = False,
    overwrite: bool = False,
    workers: int | None = None,
    scheduler: str | None = None,
    threads_per_worker: int = 1,
    progress: Callable[[int, int], None] | None = None,
    connect_timeout: float = CONNECT_TIMEOUT,
) -> dict:
    """Run (or resume) ``study`` into the Zarr store ``out``; return the summary.

    The summary holds ``configurations``, ``completed`` (configurations in
    written chunks), ``failed`` (with ``failures``: the first 20 with their
    coordinates and cause), ``elapsed_s``, ``chunks``, ``chunks_run`` and
    ``flag_counts``. ``progress(done, total)`` counts configurations.
    """
    start = time.perf_counter()
    out = Path(out)
    existing = _prepare_out(out, resume, overwrite)
    grid = study.grid
    executor = Executor(workers, scheduler, threads_per_worker, connect_timeout)
    lock, lock_path = _lock(out)
    try:
        store = None
        if existing:
            store = _Store(out)
            if store.attrs.get("study_fingerprint") != study.fingerprint():
                raise InputError(
                    f"{out} holds a different study (its case or design space differ from {study.path.name}); use another --out or --overwrite"
                )
            _clean_partials(out)
        with executor:
            if store is None:
                schema, batch_attrs = executor.run(_probe_task, grid)
                cshape = chunk_shape(grid.shape, study.chunk_size)
                if out.exists():  # --overwrite, checked above to be a Zarr store
                    shutil.rmtree(out)
                _create_store(out, _template(study, schema, batch_attrs, cshape))
                store = _Store(out)
            cshape = store.cshape
            n_chunks = store.completed.size
            sizes = [int(np.prod(_block_shape(chunk_block(grid.shape, cshape, k)))) for k in range(n_chunks)]
            done = sum(s for s, c in zip(sizes, store.completed) if c)
            total = grid.size
            if progress:
                progress(done, total)
            pending = [k for k in range(n_chunks) if not store.completed[k]]
            schema = store.schema()
            ran = 0
            for k, result in executor.map_unordered(_chunk_task, (grid, schema, cshape), pending):
                store.write(k, chunk_block(grid.shape, cshape, k), result)
                ran += 1
                done += sizes[k]
                if progress:
                    progress(done, total)
            _finalize(study, out, store)
        summary = summarize(out, study)
        summary.update(
            chunks=n_chunks,
            chunks_run=ran,
            elapsed_s=time.perf_counter() - start,
            executor=executor.description,
            out=str(out),
        )
        return summary
    finally:
        lock.close()
        with contextlib.suppress(OSError):
            lock_path.unlink()


def _finalize(study: Study, out: Path, store: _Store) -> None:
    """Derived variables once every chunk is in: the annual energy over the scatter diagram."""
    if study.sea is None or not store.completed.all():
        return
    hours = study.sea.hours
    for name, source in (
        ("annual_energy", "mean_absorbed_power"),
        ("annual_electrical_energy", "mean_electrical_power"),
    ):
        if name not in store.group or source not in store.arrays:
            continue
        p = np.asarray(store.arrays[source][...], dtype=float)
        contrib = np.where(hours > 0, p * hours, 0.0)
        store.group[name][...] = contrib.sum(axis=(-2, -1))


def summarize(out: str | Path, study: Study | None = None, max_failures: int = 20) -> dict:
    """Counts, failures (with coordinates and cause) and flag counts of a study store."""

    out = Path(out)
    with _quiet_zarr():
        g = zarr.open_group(out, mode="r", use_consolidated=True)
    attrs = dict(g.attrs)
    dims = list(attrs["grid_dims"])
    cshape = tuple(attrs["chunk_shape"])
    completed = np.asarray(g["completed"][...], dtype=bool)
    shape = tuple(g[attrs["result_variables"][0]].shape[: len(dims)])
    total = int(np.prod(shape, dtype=np.int64))
    done = 0
    for k in np.flatnonzero(completed):
        done += int(np.prod(_block_shape(chunk_block(shape, cshape, int(k)))))
    result = {"configurations": total, "completed": done, "dims": dict(zip(dims, shape))}
    mask = np.zeros(shape, dtype=bool)
    for k in np.flatnonzero(completed):
        mask[chunk_block(shape, cshape, int(k))] = True
    failures = []
    n_failed = 0
    if "failed" in g:
        failed = np.asarray(g["failed"][...], dtype=bool) & mask
        n_failed = int(failed.sum())
        idx = np.argwhere(failed)[:max_failures]
        if idx.size:
            causes = g["failure"].vindex[tuple(idx.T)] if "failure" in g else [""] * len(idx)
            for index, cause in zip(idx, causes):
                where = study.grid.label(index) if study is not None else {d: int(i) for d, i in zip(dims, index)}
                failures.append({"configuration": where, "cause": str(cause)})
    result["failed"] = n_failed
    result["failures"] = failures
    # The best configuration: the largest annual energy (scatter diagram) or mean absorbed power.
    target = "annual_energy" if "annual_energy" in g and completed.all() else "mean_absorbed_power"
    if target in g:
        values = np.asarray(g[target][...], dtype=float)
        if target == "mean_absorbed_power":
            values = np.where(mask, values, np.nan)
        if np.isfinite(values).any():
            index = np.unravel_index(int(np.nanargmax(values)), values.shape)
            if study is not None:
                where = {}
                for f, i in zip(study.grid.factors, index):
                    where.update(f.label(int(i)))
            else:
                where = {d: int(i) for d, i in zip(dims, index)}
            result["best"] = {
                "variable": target,
                "value": float(values[index]),
                "units": dict(g[target].attrs).get("units", ""),
                "configuration": where,
            }
    if "flags" in g:
        flags = np.asarray(g["flags"][...])
        result["flag_counts"] = {
            name: int(((flags & bit) != 0)[mask].sum())
            for name, bit in FLAGS.items()
            if ((flags & bit) != 0)[mask].any()
        }
    return result
