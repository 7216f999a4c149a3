"""Figures of thesis ch. 4 from a run or a sweep: 4-3 to 4-9."""

from __future__ import annotations

import numpy as np
import xarray as xr
from matplotlib.figure import Figure

__all__ = ["run_figures", "sweep_figures", "settling_figure"]


def _window(ds: xr.Dataset, t_max: float | None):
    if t_max is None:
        return ds
    return ds.sel(time=slice(0, t_max))


def _pos_vel(ax, t, x, v, xl, vl, scale=1.0):
    ax.plot(t, x * scale, label=xl)
    ax.plot(t, v * scale, "--", label=vl)
    ax.set_xlabel("t (s)")
    ax.grid(True, lw=0.3)
    ax.legend(fontsize=7)


def run_figures(ds: xr.Dataset, t_max: float | None = 12.0) -> dict[str, Figure]:
    """The thesis's figures of a single run, over [0, t_max] s as in the thesis (None: the whole run).

    Heave: 4-3 (force), 4-4 (motion, power). Tensegrity: 4-5 (forces), 4-6
    (surge, heave, pitch), 4-7 (power), 4-8 (generators and ties).
    """
    w = _window(ds, t_max)
    t = w.time.values
    figs: dict[str, Figure] = {}
    if ds.attrs.get("system") == "heave":
        f = Figure(figsize=(6, 3.5))
        ax = f.add_subplot()
        ax.plot(t, w.wave_force.sel(dof="heave"))
        ax.set(xlabel="t (s)", ylabel="$F_z(t)$ (N)", title="Figure 4-3. Heaving body: wave-induced force")
        ax.grid(True, lw=0.3)
        figs["figure_4-3"] = f
        f = Figure(figsize=(11, 4), layout="constrained")
        a, b = f.subplots(1, 2)
        _pos_vel(a, t, w.position.sel(dof="heave"), w.velocity.sel(dof="heave"), "z(t)", "ż(t)")
        a.set(ylabel="z(t) (m), ż(t) (m/s)", title="A  Position and velocity")
        b.plot(t, w.power / 1e3)
        b.set(xlabel="t (s)", ylabel="P(t) (kW)", title="B  Instant power of the wave force")
        b.grid(True, lw=0.3)
        f.suptitle("Figure 4-4. Heaving body simulation response")
        figs["figure_4-4"] = f
        return figs
    f = Figure(figsize=(6, 5))
    a, b = f.subplots(2, 1, sharex=True)
    a.plot(t, w.wave_force.sel(dof="heave"))
    a.set(ylabel="$F_z(t)$ (N)")
    b.plot(t, w.wave_force.sel(dof="pitch"))
    b.set(xlabel="t (s)", ylabel=r"$M_\theta(t)$ (N·m)")
    for x in (a, b):
        x.grid(True, lw=0.3)
    f.suptitle("Figure 4-5. Tensegrity: wave-induced forces")
    figs["figure_4-5"] = f
    f = Figure(figsize=(13, 4), layout="constrained")
    axes = f.subplots(1, 3)
    _pos_vel(axes[0], t, w.position.sel(dof="surge") - float(ds.position.sel(dof="surge")[0]), w.velocity.sel(dof="surge"), "x(t) − x(0)", "ẋ(t)")
    axes[0].set(ylabel="x (m), ẋ (m/s)", title="A  Surging motion")
    _pos_vel(axes[1], t, w.position.sel(dof="heave") - float(ds.position.sel(dof="heave")[0]), w.velocity.sel(dof="heave"), "z(t) − z(0)", "ż(t)")
    axes[1].set(ylabel="z (m), ż (m/s)", title="B  Heaving motion")
    _pos_vel(axes[2], t, w.position.sel(dof="pitch"), w.velocity.sel(dof="pitch"), "θ(t)", "θ̇(t)", scale=180 / np.pi)
    axes[2].set(ylabel="θ (deg), θ̇ (deg/s)", title="C  Pitching motion")
    f.suptitle("Figure 4-6. Tensegrity: surging, heaving and pitching motions")
    figs["figure_4-6"] = f
    f = Figure(figsize=(6, 3.5))
    ax = f.add_subplot()
    ax.plot(t, w.power / 1e3)
    ax.set(xlabel="t (s)", ylabel="P(t) (kW)", title="Figure 4-7. Tensegrity: instant power of the wave forces")
    ax.grid(True, lw=0.3)
    figs["figure_4-7"] = f
    f = Figure(figsize=(11, 6), layout="constrained")
    axes = f.subplots(2, 2, sharex=True)
    axes[0, 0].plot(t, w.s2, label="$^1S_2$")
    axes[0, 0].plot(t, w.s5, label="$^4S_5$")
    axes[0, 0].set(ylabel="Position (m)", title="A  Motion of generators")
    axes[1, 0].plot(t, w.v2, label="$^1v_2$")
    axes[1, 0].plot(t, w.v5, label="$^4v_5$")
    axes[1, 0].set(ylabel="Velocity (m/s)", xlabel="t (s)")
    la0, lb0 = ds.attrs.get("coefficient_free_length_a"), ds.attrs.get("coefficient_free_length_b")
    axes[0, 1].plot(t, w.la, label="$L_A$")
    axes[1, 1].plot(t, w.lb, label="$L_B$")
    if la0:
        axes[0, 1].axhline(la0, color="k", ls="--", lw=1, label="$L_{A0}$")
    if lb0:
        axes[1, 1].axhline(lb0, color="k", ls="--", lw=1, label="$L_{B0}$")
    axes[0, 1].set(ylabel="Length (m)", title="B  Length of elastic ties")
    axes[1, 1].set(ylabel="Length (m)", xlabel="t (s)")
    for x in axes.flat:
        x.grid(True, lw=0.3)
        x.legend(fontsize=7)
    f.suptitle("Figure 4-8. Tensegrity: motion in generators and ties")
    figs["figure_4-8"] = f
    return figs


def settling_figure(ds: xr.Dataset) -> Figure:
    """Per-period mean power and excursions over the whole run: does it settle?"""
    f = Figure(figsize=(11, 4), layout="constrained")
    a, b = f.subplots(1, 2)
    k = ds.period_index.values + 1
    a.plot(k * ds.attrs["wave_period"], ds.mean_power_per_period, "o-", ms=2)
    a.set(xlabel="end of wave period (s)", ylabel="mean power per period (W)", title="Per-period mean power (4-2)")
    for dof in ds.dof.values:
        b.semilogy(k * ds.attrs["wave_period"], ds.excursion_per_period.sel(dof=dof), label=str(dof))
    b.set(xlabel="end of wave period (s)", ylabel="peak-to-peak per period (m or rad)", title="Excursion per wave period")
    for x in (a, b):
        x.grid(True, lw=0.3)
    b.legend(fontsize=7)
    return f


def sweep_figures(ds: xr.Dataset) -> dict[str, Figure]:
    """Mean power against each swept key; with one key, also as % of the wave power (Figure 4-9 style)."""
    figs = {}
    keys = [d for d in ds.mean_power.dims]
    for key in keys:
        f = Figure(figsize=(6, 4))
        ax = f.add_subplot()
        other = [d for d in keys if d != key]
        series = ds.mean_power.transpose(key, *other).values.reshape(ds.sizes[key], -1)
        for j in range(series.shape[1]):
            ax.plot(ds[key].values, series[:, j], "o-", ms=3)
        ax.set(xlabel=key, ylabel="mean power (W)", title=f"Mean power of the wave forces vs {key}")
        ax.grid(True, lw=0.3)
        if "wave_power" in ds.attrs:
            sec = ax.secondary_yaxis("right", functions=(lambda p, w=ds.attrs["wave_power"]: 100 * p / w, lambda q, w=ds.attrs["wave_power"]: q * w / 100))
            sec.set_ylabel("$P_{ave}$ (% of wave power per metre)")
        figs[f"sweep_{key.replace('.', '_')}"] = f
    return figs
