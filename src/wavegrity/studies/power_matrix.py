"""Power matrix, capture-width matrix and annual energy production from a scatter diagram.

Orchestration only: each (H_m0, T_e) bin is the case's irregular sea with
``wave.hm0`` and ``wave.te`` set to the bin centre, all bins integrated as
one batch by :func:`wavegrity.dynamics.simulate.sweep`. The scatter diagram
is a CSV of occurrences (counts or probabilities; normalised to
probabilities): header ``hm0`` then the T_e bin centres [s], one row per
H_m0 bin centre [m].

AEP = Σ_ij P_ij · p_ij · 8766 h [Wh], P_ij the mean absorbed power of bin ij
[W] and p_ij its probability (8766 h: the mean year of 365.25 days).
"""

from __future__ import annotations

import csv
from pathlib import Path

import numpy as np
import xarray as xr

from ..cases import Case
from ..errors import InputError

__all__ = ["read_scatter", "power_matrix", "annual_energy", "HOURS_PER_YEAR"]

HOURS_PER_YEAR = 8766.0


def read_scatter(path: str | Path) -> xr.DataArray:
    """Read a scatter diagram CSV → probabilities over (hm0 [m], te [s]), summing to 1."""
    path = Path(path)
    if not path.exists():
        raise InputError(f"scatter file not found: {path}")
    with path.open(newline="") as fh:
        rows = [r for r in csv.reader(fh) if r and not r[0].strip().startswith("#")]
    if len(rows) < 2 or rows[0][0].strip().lower() != "hm0":
        raise InputError(f"scatter file {path}: first row must be 'hm0, <Te bin centres in s>'")
    try:
        te = np.array([float(x) for x in rows[0][1:]])
        hm0 = np.array([float(r[0]) for r in rows[1:]])
        occ = np.array([[float(x) for x in r[1:]] for r in rows[1:]])
    except ValueError as exc:
        raise InputError(f"scatter file {path}: {exc}") from None
    if occ.shape != (hm0.size, te.size):
        raise InputError(f"scatter file {path}: every row needs one value per Te bin ({te.size})")
    if np.any(occ < 0) or not np.isfinite(occ).all() or occ.sum() <= 0:
        raise InputError(f"scatter file {path}: occurrences must be finite, >= 0 and not all zero")
    if np.any(hm0 <= 0) or np.any(te <= 0):
        raise InputError(f"scatter file {path}: bin centres must be > 0")
    return xr.DataArray(
        occ / occ.sum(),
        dims=("hm0", "te"),
        coords={"hm0": ("hm0", hm0, {"units": "m", "long_name": "significant wave height H_m0"}), "te": ("te", te, {"units": "s", "long_name": "energy period T_e"})},
        name="probability",
        attrs={"units": "1", "long_name": "probability of occurrence", "source": str(path)},
    )


def power_matrix(case: Case, scatter: xr.DataArray, progress=None, only_occurring: bool = True) -> xr.Dataset:
    """Mean absorbed power and capture width over the scatter diagram's bins, and the AEP.

    ``only_occurring``: skip bins of zero probability (NaN in the matrices).
    """
    from ..dynamics.simulate import sweep

    if case["wave"]["type"] not in ("jonswap", "pierson_moskowitz"):
        raise InputError(f"power-matrix needs a case with a parametric sea (wave.type jonswap or pierson_moskowitz), got {case['wave']['type']!r}")
    hm0, te = scatter.hm0.values, scatter.te.values
    power = np.full((hm0.size, te.size), np.nan)
    flux = np.full_like(power, np.nan)
    cells = [(i, j) for i in range(hm0.size) for j in range(te.size) if not only_occurring or scatter.values[i, j] > 0]
    # One batch per T_e column (the same time grid), every H_m0 of that column together.
    for j in sorted({j for _, j in cells}):
        rows = [i for i, jj in cells if jj == j]
        col = case.with_overrides({"wave.tp": None, "wave.te": float(te[j])})
        ds = sweep(col, [("wave.hm0", hm0[rows])])
        power[rows, j] = ds.mean_absorbed_power.values
        flux[rows, j] = ds.wave_power.values
        if progress:
            progress(sum(1 for _, jj in cells if jj <= j), len(cells))
    out = xr.Dataset(
        {
            "mean_absorbed_power": (("hm0", "te"), power, {"units": "W", "long_name": "mean absorbed power"}),
            "energy_flux": (("hm0", "te"), flux, {"units": "W/m", "long_name": "energy flux of the sea per metre of crest"}),
            "capture_width": (("hm0", "te"), power / flux, {"units": "m", "long_name": "capture width P/J"}),
            "probability": scatter,
        },
        coords={"hm0": scatter.hm0, "te": scatter.te},
        attrs={"system": case.system, "case": case.source, "scatter": scatter.attrs.get("source", ""), "seed": case["wave"]["seed"], "hours_per_year": HOURS_PER_YEAR},
    )
    out["annual_energy"] = ((), annual_energy(out), {"units": "Wh", "long_name": "annual energy production Σ P p 8766 h"})
    out["capture_width_ratio"] = out.capture_width / case["float"]["beam"]
    out["capture_width_ratio"].attrs = {"units": "1", "long_name": "capture width over the float's beam"}
    return out


def annual_energy(ds: xr.Dataset) -> float:
    """Σ_ij P_ij p_ij · 8766 h [Wh] over the bins that occur (bins not run count as zero power)."""
    p = np.nan_to_num(ds.mean_absorbed_power.values, nan=0.0)
    return float(np.sum(p * ds.probability.values) * HOURS_PER_YEAR)
