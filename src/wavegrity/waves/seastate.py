"""Wave power over a grid of sea states (thesis §4.2.1, Figure 4-2)."""

from __future__ import annotations

import numpy as np
import xarray as xr

from .._validation import positive
from ..constants import GRAVITY, RHO_SEAWATER
from ..errors import InputError
from .energy import wave_power, wave_power_deep

__all__ = ["power_map"]


def power_map(heights, periods, depth, method: str = "deep", rho=RHO_SEAWATER, g=GRAVITY) -> xr.DataArray:
    """Wave power per metre of crest over a grid of H and T (thesis Figure 4-2).

    Parameters
    ----------
    heights : array_like
        Wave heights H [m].
    periods : array_like
        Wave periods T [s].
    depth : float
        Water depth h [m].
    method : {'deep', 'exact'}
        'deep': eq. (2-48), as the thesis does for Figure 4-2; 'exact': eq. (2-47).
    rho, g : float
        Density [kg/m³] and gravity [m/s²].

    Returns
    -------
    xarray.DataArray
        ``power`` [W/m] with dims ``(wave_height, period)``.
    """
    heights = np.atleast_1d(positive("heights", heights, "m"))
    periods = np.atleast_1d(positive("periods", periods, "s"))
    depth = positive("depth", depth, "m")
    hh, tt = np.meshgrid(heights, periods, indexing="ij")
    if method == "deep":
        p = wave_power_deep(hh, tt, rho, g)
        eq = "(2-48)"
    elif method == "exact":
        p = wave_power(hh, tt, depth, rho, g)
        eq = "(2-47)"
    else:
        raise InputError(f"method must be 'deep' or 'exact', got {method!r}")
    return xr.DataArray(
        p,
        dims=("wave_height", "period"),
        coords={
            "wave_height": ("wave_height", heights, {"units": "m", "long_name": "wave height H"}),
            "period": ("period", periods, {"units": "s", "long_name": "wave period T"}),
        },
        name="power",
        attrs={"units": "W/m", "long_name": f"wave power per metre of crest {eq}", "depth": depth, "depth_units": "m"},
    )
