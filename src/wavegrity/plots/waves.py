"""Figures of thesis ch. 2 and §4.2: 2-4 (particle motion) and 4-2 (sea-state power)."""

from __future__ import annotations

import numpy as np
from matplotlib.figure import Figure

from ..waves import RegularWave, particle_displacement, particle_paths, power_map

__all__ = ["figure_2_4", "figure_4_2"]


def figure_2_4(wave: RegularWave | None = None) -> Figure:
    """Figure 2-4: water particles of the §2.5 wave at t = 0 (2-36), and the orbit of one surface particle."""
    wave = RegularWave(2.0, 3.0, 10.0) if wave is None else wave
    x0, z0 = np.meshgrid(np.arange(0.0, 30.01, 1.0), np.linspace(-wave.depth, 0.0, 11))
    xi, zeta = particle_displacement(wave, x0, z0, 0.0)
    fig = Figure(figsize=(8, 3.6))
    ax = fig.add_subplot()
    ax.plot(x0 + xi, z0 + zeta, "o", color="tab:blue", ms=2.5)
    px, pz = particle_paths(wave, [15.0], [0.0], n_points=200)
    ax.plot(px[0], pz[0], "k-", lw=1)
    ax.set(
        xlabel="Distance, x (m)",
        ylabel="Depth, z (m)",
        xlim=(0, 30),
        ylim=(-wave.depth - 0.5, 1.5),
        title=f"Figure 2-4. Water particle motion (H = {wave.height:g} m, T = {wave.period:g} s, h = {wave.depth:g} m)",
    )
    ax.set_aspect("equal")
    return fig


def figure_4_2(depth: float = 30.0) -> Figure:
    """Figure 4-2: wave power per metre of crest (2-48) over H in [0.4, 0.6] m and T in [4, 6] s."""
    pm = power_map(np.linspace(0.4, 0.6, 21), np.linspace(4.0, 6.0, 21), depth, method="deep")
    tt, hh = np.meshgrid(pm.period.values, pm.wave_height.values)
    fig = Figure(figsize=(6.5, 5))
    ax = fig.add_subplot(projection="3d")
    ax.plot_surface(tt, hh, pm.values / 1e3, cmap="viridis", edgecolor="none")
    ax.set(
        xlabel="T (s)", ylabel="H (m)", zlabel="P (kW/m)", title="Figure 4-2. Wave power, 9.408° N 76.180° W (h = 30 m)"
    )
    ax.view_init(elev=25, azim=-125)
    return fig
