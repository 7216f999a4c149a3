"""Figures of irregular seas: spectrum, surface elevation, power matrix."""

from __future__ import annotations

import numpy as np
import xarray as xr
from matplotlib.figure import Figure

__all__ = ["spectrum_figure", "elevation_figure", "power_matrix_figure"]


def spectrum_figure(frequency, density, title: str = "Wave spectrum") -> Figure:
    fig = Figure(figsize=(6, 3.8))
    ax = fig.add_subplot()
    ax.plot(frequency, density)
    ax.fill_between(frequency, density, alpha=0.2)
    ax.set(xlabel="frequency f (Hz)", ylabel="S(f) (m²/Hz)", title=title)
    ax.grid(True, lw=0.3)
    return fig


def elevation_figure(time, eta, title: str = "Surface elevation at the float") -> Figure:
    fig = Figure(figsize=(9, 3.2))
    ax = fig.add_subplot()
    ax.plot(time, eta, lw=0.8)
    ax.set(xlabel="t (s)", ylabel="η (m)", title=title)
    ax.grid(True, lw=0.3)
    return fig


def power_matrix_figure(ds: xr.Dataset) -> Figure:
    """Mean absorbed power and capture width over (H_m0, T_e), with the bin probabilities."""
    fig = Figure(figsize=(14, 4.4), layout="constrained")
    axes = fig.subplots(1, 3)
    te, hm0 = ds.te.values, ds.hm0.values
    for ax, var, label, scale in (
        (axes[0], ds.mean_absorbed_power, "mean absorbed power (kW)", 1e-3),
        (axes[1], ds.capture_width, "capture width (m)", 1.0),
        (axes[2], ds.probability * 100, "probability (%)", 1.0),
    ):
        data = var.values * scale
        im = ax.pcolormesh(te, hm0, np.ma.masked_invalid(data), shading="nearest", cmap="viridis")
        fig.colorbar(im, ax=ax, label=label)
        for i, h in enumerate(hm0):
            for j, t in enumerate(te):
                if np.isfinite(data[i, j]):
                    ax.text(t, h, f"{data[i, j]:.2g}", ha="center", va="center", fontsize=6, color="w")
        ax.set(xlabel="$T_e$ (s)", ylabel="$H_{m0}$ (m)")
    fig.suptitle(f"Power matrix; annual energy {float(ds.annual_energy) / 1e6:.3g} MWh")
    return fig
