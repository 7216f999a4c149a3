"""The figure of "Which morphology?": each morphology's power beside the heaving buoy of its float.

Draws what :func:`wavegrity.studies.morphology_ranking.rank_morphologies` computed; nothing here
computes a power. Bars: the optimal resistive PTO's mean absorbed power [W] (one damping per
generator) of each morphology and of its float's heaving buoy; a flagged bar is hatched and
labelled with its flags; the float's Budal bound is the black tick above each pair.
"""

from __future__ import annotations

import numpy as np
from matplotlib.figure import Figure
from matplotlib.lines import Line2D
from matplotlib.patches import Patch

from ..errors import InputError

__all__ = ["ranking_figure", "write_run_animation"]


def ranking_figure(result: dict, key: str = "common") -> Figure:
    """Grouped bars of ``result["devices"]`` at ``key`` ("common" or "per_generator"), on a log
    scale (the floats differ by two orders of magnitude in power), and each morphology's ratio
    to its float's heaving buoy."""
    rows = result["devices"]
    pairs = [(rows[i], rows[i + 1]) for i in range(0, len(rows), 2)]
    fig = Figure(figsize=(11, 5))
    ax, ax2 = fig.add_subplot(121), fig.add_subplot(122)
    x = np.arange(len(pairs))
    width = 0.38
    for offset, which, color in ((-0.5, 0, "tab:blue"), (0.5, 1, "tab:orange")):
        for i, pair in enumerate(pairs):
            r = pair[which]
            p = r[key]["mean_absorbed_power"] / 1e3
            flagged = bool(r[key]["flags"])
            ax.bar(
                x[i] + offset * width,
                p,
                width,
                color=color,
                hatch="///" if flagged else None,
                edgecolor="black" if flagged else color,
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
            )
    ax.set_xticks(x, [p[0]["morphology"] for p in pairs], rotation=20)
    ax.set_ylabel("mean absorbed power [kW]")
    ax.set_yscale("log")
    for i, pair in enumerate(pairs):
        r = pair[0][key]
        flagged = bool(r["ratio_flags"])
        ax2.bar(
            x[i],
            r["ratio_to_heaving_buoy"],
            0.6,
            color="tab:green",
            hatch="///" if flagged else None,
            edgecolor="black" if flagged else "tab:green",
        )
    ax2.axhline(1.0, color="black", lw=1)
    ax2.set_xticks(x, [p[0]["morphology"] for p in pairs], rotation=20)
    ax2.set_ylabel("power / heaving buoy of the same float [-]")
    ax2.set_title("gain over the heaving buoy (hatched: either result flagged)", fontsize=9)
    ax2.grid(True, axis="y", lw=0.3)
    sea = result["sea"]
    ax.set_title(f"optimal resistive PTO, {'one damping' if key == 'common' else 'one per generator'}", fontsize=9)
    fig.suptitle(
        f"Which morphology? H = {sea['height_m']:g} m, T = {sea['period_s']:g} s, {result['hydro']} hydrodynamics (linear)",
        fontsize=10,
    )
    handles = [
        Patch(color="tab:blue", label="morphology"),
        Patch(color="tab:orange", label="heaving buoy of its float"),
        Patch(facecolor="white", edgecolor="black", hatch="///", label="flagged"),
        Line2D([], [], color="black", lw=2, label="Budal's bound"),
    ]
    ax.legend(handles=handles, fontsize=8, loc="upper left")
    ax.grid(True, axis="y", lw=0.3)
    return fig


def write_run_animation(morph, run, path, *, fps: int = 10, max_frames: int = 150, dpi: int = 80):
    """A GIF of a reference run (:class:`wavegrity.dynamics.morphology.ReferenceRun`) at ``path``:
    the morphology drawn at each frame, strings coloured by tension, at most ``max_frames`` frames
    shown ``fps`` a second (its time is marked in each frame's title [s]). Written atomically: an
    existing file is replaced only when the new one is complete."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from PIL import Image  # Pillow comes with matplotlib

    from ..io import atomic_write
    from ..mechanism.morphology.drawing import draw_morphology

    if not (1 <= int(fps) <= 50):
        raise InputError(f"fps must be 1..50 frames per second, got {fps!r}")
    n = len(run.time)
    idx = np.unique(np.linspace(0, n - 1, min(n, int(max_frames))).round().astype(int))
    frames = []
    spatial = not morph.planar
    for i in idx:
        fig = Figure(figsize=(6, 5) if spatial else (7, 4.5), dpi=dpi)
        FigureCanvasAgg(fig)
        ax = fig.add_subplot(111, projection="3d") if spatial else fig.add_subplot(111)
        draw_morphology(morph, run.q[i], ax=ax, title=f"{morph.name}, t = {run.time[i]:6.2f} s")
        fig.canvas.draw()
        frames.append(Image.fromarray(np.asarray(fig.canvas.buffer_rgba())).convert("P", palette=Image.ADAPTIVE))
    duration = int(round(1000 / int(fps)))
    return atomic_write(
        path,
        lambda tmp: frames[0].save(
            tmp, format="GIF", save_all=True, append_images=frames[1:], duration=duration, loop=0
        ),
    )
