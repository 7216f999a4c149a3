"""The figure of "Which morphology?": each morphology's power beside the heaving buoy of its float.

Draws what :func:`wavegrity.studies.morphology_ranking.rank_morphologies` computed; nothing here
computes a power. Bars: the optimal resistive PTO's mean absorbed power [W] (one damping per
generator) of each morphology and of its float's heaving buoy; a flagged bar is hatched and
labelled with its flags; the float's Budal bound is the black tick above each pair.
"""

from __future__ import annotations

import numpy as np
from matplotlib.figure import Figure

__all__ = ["ranking_figure"]


def ranking_figure(result: dict, key: str = "per_generator") -> Figure:
    """Grouped bars of ``result["devices"]`` at ``key`` ("per_generator" or "common")."""
    rows = result["devices"]
    pairs = [(rows[i], rows[i + 1]) for i in range(0, len(rows), 2)]
    fig = Figure(figsize=(9, 5))
    ax = fig.add_subplot(111)
    x = np.arange(len(pairs))
    width = 0.38
    for offset, which, color, label in (
        (-0.5, 0, "tab:blue", "morphology"),
        (0.5, 1, "tab:orange", "heaving buoy of its float"),
    ):
        for i, pair in enumerate(pairs):
            r = pair[which]
            p = r[key]["mean_absorbed_power_W"] / 1e3
            flagged = bool(r[key]["flags"])
            ax.bar(
                x[i] + offset * width,
                p,
                width,
                color=color,
                hatch="///" if flagged else None,
                edgecolor="black" if flagged else color,
                label=label if i == 0 else None,
            )
            if flagged:
                ax.text(
                    x[i] + offset * width,
                    p,
                    "\n".join(r[key]["flags"]),
                    fontsize=6,
                    ha="center",
                    va="bottom",
                    rotation=90,
                )
    for i, pair in enumerate(pairs):
        b = pair[0]["bounds_W"].get("budal_bound")
        if b:
            ax.plot(
                [x[i] - width, x[i] + width],
                [b / 1e3, b / 1e3],
                color="black",
                lw=2,
                label="Budal's bound" if i == 0 else None,
            )
    ax.set_xticks(x, [p[0]["morphology"] for p in pairs])
    ax.set_ylabel("mean absorbed power [kW]")
    sea = result["sea"]
    ax.set_title(
        f"optimal resistive PTO ({key.replace('_', ' ')}), H = {sea['height_m']:g} m, T = {sea['period_s']:g} s, "
        f"{result['hydro']} hydrodynamics (hatched: flagged)",
        fontsize=9,
    )
    ax.legend(fontsize=8, loc="upper left")
    ax.grid(True, axis="y", lw=0.3)
    return fig
