"""Files: NetCDF read/write of result datasets (netCDF3 through scipy: no extra library)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import xarray as xr

from .errors import InputError

__all__ = ["write_netcdf", "read_netcdf"]


def write_netcdf(ds: xr.Dataset, path: str | Path) -> Path:
    """Write ``ds`` to ``path`` (booleans stored as int8 with ``flag_type = bool``)."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    out = ds.copy()
    for name, var in out.variables.items():
        if var.dtype == bool:
            out[name] = var.astype(np.int8)
            out[name].attrs = {**var.attrs, "flag_type": "bool"}
    for key, value in list(out.attrs.items()):
        if isinstance(value, (bool, np.bool_)):
            out.attrs[key] = int(value)
    out.to_netcdf(path, engine="scipy")
    return path


def read_netcdf(path: str | Path) -> xr.Dataset:
    """Read a dataset written by :func:`write_netcdf`, restoring booleans."""
    path = Path(path)
    if not path.exists():
        raise InputError(f"file not found: {path}")
    try:
        ds = xr.load_dataset(path, engine="scipy")
    except Exception as exc:  # noqa: BLE001 - report any unreadable file the same way
        raise InputError(f"cannot read {path} as a wavegrity NetCDF file: {exc}") from None
    for name, var in ds.variables.items():
        if var.attrs.get("flag_type") == "bool":
            attrs = {k: v for k, v in var.attrs.items() if k != "flag_type"}
            ds[name] = var.astype(bool)
            ds[name].attrs = attrs
    return ds
