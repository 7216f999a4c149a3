"""§4.5 redone on absorbed power: both systems with their optimal PTO, in the audit's quadratic-drag hydrodynamics."""

from __future__ import annotations

from pathlib import Path

import numpy as np
from matplotlib.figure import Figure

from ...harvest import optimize_pto
from ...harvest.optimal import DAMPING_RANGE
from ...plots import save_figure
from ..comparison import compare
from .common import Section, mean_absorbed_power, quiet, thesis_case
from .consistency_audit import QUADRATIC

__all__ = ["optimal_ptos", "absorbed_figure", "absorbed_comparison"]


def _electrical(r) -> float:
    """Mean electrical power of an optimal-PTO result [W]."""
    return float(r.mean_electrical_power if hasattr(r, "mean_electrical_power") else r.electrical_power)


def optimal_ptos(quick: bool) -> dict:
    """Optimal PTO of both systems in the same (quadratic-drag) hydrodynamics.

    Parameters
    ----------
    quick : bool
        120-s runs and a damping grid of 9 points instead of 240 s and 17.

    Returns
    -------
    dict
        ``heave``, ``tensegrity`` (one damping on both generators) and
        ``tensegrity_per_generator`` (one each): results of :func:`wavegrity.harvest.optimize_pto`
        (dampings [N·s/m], powers [W]).
    """

    dur = 120.0 if quick else 240.0
    n = 9 if quick else 17
    return {
        "heave": quiet(
            optimize_pto, thesis_case("thesis_heave", {**QUADRATIC, "simulation.duration": dur}), "common", None, n
        ),
        "tensegrity": quiet(
            optimize_pto, thesis_case("thesis_tensegrity", {**QUADRATIC, "simulation.duration": dur}), "common", None, n
        ),
        "tensegrity_per_generator": quiet(
            optimize_pto,
            thesis_case("thesis_tensegrity", {**QUADRATIC, "simulation.duration": dur}),
            "per_generator",
            None,
            n,
        ),
    }


def _search_bound_note(values: list[float], key: str) -> str:
    """Say which optimal dampings sit at a bound of the search (DAMPING_RANGE): the optimum may lie beyond."""
    lo, hi = DAMPING_RANGE
    names = ["c₂ (1S2)", "c₅ (4S5)"] if len(values) == 2 else ["the damping"]
    hits = []
    for name, v in zip(names, values):
        if v <= lo * (1 + 1e-3):
            hits.append(f"{name} at the lower search bound {lo:g} N·s/m")
        elif v >= hi * (1 - 1e-3):
            hits.append(f"{name} at the upper search bound {hi:g} N·s/m")
    return (", ".join(hits) + "; the optimum may lie beyond it") if hits else ""


def absorbed_figure(pto: dict, labels: dict):
    """Absorbed power against the PTO damping; each optimum on its curve and in the legend.

    Parameters
    ----------
    pto : dict
        Results as :func:`optimal_ptos` returns them: ``heave`` and ``tensegrity`` with
        ``curve_damping`` [N·s/m], ``curve_power`` [W], ``optimal_damping`` [N·s/m],
        ``mean_absorbed_power`` [W] and ``bounds`` (``budal`` [W]);
        ``tensegrity_per_generator`` with two optimal dampings [N·s/m].
    labels : dict
        The legend's name of each of the three keys.

    Returns
    -------
    matplotlib.figure.Figure
    """

    fig = Figure(figsize=(7.5, 5.2), layout="constrained")
    ax = fig.add_subplot()
    for key, color in (("heave", "tab:blue"), ("tensegrity", "tab:orange")):
        r = pto[key]
        od = float(r.optimal_damping)
        # The optimum comes from a refined search between grid points: put it into the curve so the marker lies on it.
        d = np.append(np.asarray(r.curve_damping, float), od)
        p = np.append(np.asarray(r.curve_power, float), mean_absorbed_power(r))
        order = np.argsort(d)
        ax.semilogx(d[order], p[order], "-", color=color, lw=1.5, label=labels[key])
        ax.semilogx(r.curve_damping, r.curve_power, "o", color=color, ms=3.5)
        flag = " (at the search bound)" if _search_bound_note([od], key) else ""
        ax.semilogx(
            [od],
            [mean_absorbed_power(r)],
            "*",
            color=color,
            mec="k",
            ms=14,
            zorder=5,
            label=f"optimum: {od:.4g} N·s/m, {mean_absorbed_power(r):.0f} W{flag}",
        )
    r = pto["tensegrity_per_generator"]
    c2, c5 = (float(x) for x in r.optimal_damping)
    flag = " (at the search bound)" if _search_bound_note([c2, c5], "tensegrity_per_generator") else ""
    ax.axhline(
        mean_absorbed_power(r),
        color="tab:green",
        ls=":",
        lw=1.5,
        label=f"{labels['tensegrity_per_generator']}: optimum c₂ = {c2:.3g}, c₅ = {c5:.3g} N·s/m, {mean_absorbed_power(r):.0f} W{flag}",
    )
    b = pto["heave"].bounds
    ax.axhline(b.budal, color="tab:red", ls="--", lw=1, label=f"Budal's upper bound ({b.budal:.0f} W)")
    ax.set(
        xlabel="PTO damping (N·s/m)",
        ylabel="mean absorbed power (W)",
        title="Absorbed power against PTO damping (same hydrodynamics)",
    )
    ax.grid(True, lw=0.3)
    fig.legend(
        *ax.get_legend_handles_labels(), loc="outside lower center", ncols=2, fontsize=8, frameon=False
    )  # off the curves
    return fig


def absorbed_comparison(out: Path, pto: dict) -> Section:
    """The report's §4.5 redone on absorbed power: both systems with their optimal PTO.

    Parameters
    ----------
    out : pathlib.Path
        The report's folder; ``absorbed_power_vs_damping.png`` is written there.
    pto : dict
        The optimal PTOs of :func:`optimal_ptos`.

    Returns
    -------
    Section
        Key ``absorbed_power``: optimal dampings [N·s/m], absorbed and electrical powers [W],
        capture widths [m], strokes [m] and the bounds of absorption [W].
    """
    labels = {
        "heave": "heaving float (b_pz)",
        "tensegrity": "tensegrity, one damping on both generators",
        "tensegrity_per_generator": "tensegrity, one damping per generator",
    }
    rows = []
    for key, r in pto.items():
        lab = labels[key]
        values = [r.optimal_damping] if isinstance(r.optimal_damping, float) else [float(x) for x in r.optimal_damping]
        damping = " / ".join(f"{v:.4g}" for v in values)
        bound = _search_bound_note(values, key)
        if not bound and getattr(r, "at_search_bound", False):  # optimize_pto's own flag (its tolerance may differ)
            bound = f"at a bound of the search range {DAMPING_RANGE[0]:g}–{DAMPING_RANGE[1]:g} N·s/m; the optimum may lie beyond it"
        rows.append(
            compare(
                f"{lab}: optimal PTO damping",
                "b_opt",
                "N·s/m",
                None,
                values[0],
                f"{damping} N·s/m" + (f"; AT SEARCH BOUND: {bound}" if bound else ""),
            )
        )
        rows.append(
            compare(
                f"{lab}: mean absorbed power",
                "P_pto",
                "W",
                None,
                mean_absorbed_power(r),
                "; ".join(r.bounds.flags) or "no flag",
            )
        )
        rows.append(compare(f"{lab}: electrical power (efficiency 0.8)", "P_el", "W", None, _electrical(r)))
        rows.append(
            compare(
                f"{lab}: capture width",
                "P/J",
                "m",
                None,
                r.bounds.capture_width,
                f"capture-width ratio {r.bounds.capture_width_ratio:.3f} (beam 1 m)",
            )
        )
        rows.append(
            compare(
                f"{lab}: largest generator stroke",
                "stroke",
                "m",
                None,
                max(r.strokes.values()),
                ", ".join(f"{k} {v:.3g} m" for k, v in r.strokes.items()),
            )
        )
    b = pto["heave"].bounds
    rows.append(compare("incident wave power per metre of crest (2-47)", "J", "W/m", None, b.incident_wave_power))
    rows.append(compare("point-absorber limit, heave (J λ/2π)", "P_max", "W", None, b.point_absorber_heave))
    rows.append(
        compare(
            "point-absorber limit, heave + surge + pitch (3 J λ/2π)", "P_max", "W", None, b.point_absorber_all_modes
        )
    )
    rows.append(compare("Budal's upper bound, (π/4) ρ g H V / T, V = L·B·Z", "P_B", "W", None, b.budal))
    save_figure(absorbed_figure(pto, labels), out, "absorbed_power_vs_damping", ("png",))
    h, t, tp = (
        mean_absorbed_power(pto["heave"]),
        mean_absorbed_power(pto["tensegrity"]),
        mean_absorbed_power(pto["tensegrity_per_generator"]),
    )
    text = (
        "The comparison of §4.5 made on what a generator takes: each system with the PTO that maximises its mean absorbed power, in the same sea "
        "(H = 0.6 m, T = 6 s, h = 30 m) and with the same hydrodynamics (quadratic drag, C_d = 1.2, as in the audit), the PTO in the equations of motion "
        "(a damper b_pz on the heaving float; dampers on the generator joints 1S2 and 4S5 of the tensegrity, through the mechanism's Jacobian). "
        f"The heaving float absorbs {h:.0f} W; the tensegrity {t:.0f} W with one damping on both generators and {tp:.0f} W with one each. "
        + "".join(
            f"**{labels[k].capitalize()}: optimum at the search bound ({note})** (the search stopped there, so its power is a lower estimate of the optimum). "
            for k, note in (
                (
                    k,
                    _search_bound_note(
                        [r.optimal_damping]
                        if isinstance(r.optimal_damping, float)
                        else [float(x) for x in r.optimal_damping],
                        k,
                    ),
                )
                for k, r in pto.items()
            )
            if note
        )
        + (
            "The tensegrity does not beat the heaving float. "
            if max(t, tp) < h
            else "The tensegrity absorbs more than the heaving float. "
        )
        + f"Every one of these results is flagged: each exceeds Budal's upper bound for a body of the float's volume ({b.budal:.0f} W), and the float's motion "
        "relative to the wave exceeds its draft and freeboard, so the linear model is outside its validity. Both point to the excitation (2-63), which in long waves is "
        "twice the Froude–Krylov force, and to a float too small for this sea; the ranking is a statement about this model, not yet about the devices."
    )
    return Section(
        "absorbed_power",
        "§4.5 redone on absorbed power: both systems with their optimal PTO",
        text,
        rows,
        ["absorbed_power_vs_damping"],
    )
