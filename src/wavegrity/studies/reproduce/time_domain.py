"""Chapter 4 of the report: the thesis's two simulations (§4.3, §4.4), their power results (§4.3–4.5) and Figure 4-9.

The mean power of the wave forces with no PTO, as the thesis reports it; Figures 4-3 to 4-9 and
the animation of the tensegrity run.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
from matplotlib.figure import Figure

from ...dynamics.heave_steady_state import heave_steady_state
from ...dynamics.model import system_parameters
from ...dynamics.run import simulate
from ...hydro import FloatCoefficients
from ...plots import save_figure
from ...plots.animation import save_animation
from ...plots.dynamics import run_figures
from ...waves import wave_power_deep
from ..comparison import compare
from ..examples import THESIS_SEA_STATE
from ..sweep import sweep
from .common import Section, mean_excitation_power, mean_excitation_power_per_period, quiet, thesis_case

__all__ = ["thesis_runs", "power_results", "figure_4_9"]


def thesis_runs(out: Path):
    """The thesis's two simulations in its 12-s window, with Figures 4-3 to 4-8 and the animation.

    Parameters
    ----------
    out : pathlib.Path
        The report's folder; ``figure_4-3.png`` to ``figure_4-8.png`` and
        ``animation_tensegrity.gif`` are written there.

    Returns
    -------
    tuple of xarray.Dataset
        ``(heave12, tens12, heave_long, tens_long)``: the shipped ``thesis_heave`` and
        ``thesis_tensegrity`` run for 12 s at a time step of 0.01 s, and for 120 s at the cases' own
        step (results of ``simulate``, SI units).
    """

    fine = {"simulation.time_step": 0.01}
    heave12 = quiet(simulate, thesis_case("thesis_heave", {**fine, "simulation.duration": 12.0}))
    tens12 = quiet(simulate, thesis_case("thesis_tensegrity", {**fine, "simulation.duration": 12.0}))
    ties = thesis_case("thesis_tensegrity")["ties"]
    for ds, free in ((heave12, None), (tens12, (ties["free_length_a"], ties["free_length_b"]))):
        for name, fig in run_figures(ds, 12.0, free_lengths=free).items():
            save_figure(fig, out, name, ("png",))
    # One wave period of the tensegrity run as a short GIF (about 50 frames: a few seconds of the report's run time).
    save_animation(
        tens12,
        thesis_case("thesis_tensegrity", {**fine, "simulation.duration": 12.0}),
        out / "animation_tensegrity.gif",
        t_start=6.0,
        t_end=12.0,
        fps=8.0,
        dpi=60.0,
    )
    heave_long = quiet(simulate, thesis_case("thesis_heave", {"simulation.duration": 120.0}))
    tens_long = quiet(simulate, thesis_case("thesis_tensegrity", {"simulation.duration": 120.0}))
    return heave12, tens12, heave_long, tens_long


def power_results(heave12, tens12, heave_long, tens_long) -> Section:
    """The report's §4.3–4.5: the mean power of the wave forces with no PTO, against the thesis's.

    Parameters
    ----------
    heave12, tens12, heave_long, tens_long : xarray.Dataset
        The runs of :func:`thesis_runs`: the heaving float and the tensegrity over 12 s and 120 s.

    Returns
    -------
    Section
        Key ``power_results``: mean powers [kW], shares of the wave power [%] and the advantage of
        the tensegrity [points of P], with Figures 4-3 to 4-8 and the animation.
    """
    pw = float(wave_power_deep(THESIS_SEA_STATE["height"], THESIS_SEA_STATE["period"]))  # 2.125 kW, (2-48), as §4.3
    p_h = float(mean_excitation_power_per_period(heave12)[-1])  # last full period of the 12-s window
    p_t = float(mean_excitation_power_per_period(tens12)[-1])
    c = system_parameters(thesis_case("thesis_heave")).coefficients
    fc = FloatCoefficients(**{k: c[k] for k in FloatCoefficients.__dataclass_fields__})
    fd = heave_steady_state(fc, 0.6, 30.0, 1.0)
    p_pub = 0.5 * fc.heave_force_amplitude * fc.omega * 0.6327 * math.sin(0.2090)
    heave_note = (
        f"the last full period of our 12-s run (6–12 s) gives {p_h:.1f} W; the steady state (120 s) {float(mean_excitation_power(heave_long)):.1f} W, equal to the frequency-domain "
        f"½F_zo ω Z_o sin ε_z = {fd.power_input:.1f} W. The published 0.82 kW is that same formula with the published Z_o = 0.6327 m and ε_z = 0.2090 rad "
        f"({p_pub:.1f} W), which do not solve (2-67) with the table's own coefficients (see Table 4-1)"
    )
    tens_note = (
        f"the last full period of our 12-s run (6–12 s) gives {p_t:.1f} W, {float(mean_excitation_power(tens_long)):.1f} W at 120 s (not settled: see the audit). "
        "Not reproduced, and we found no input that gives it: starting at the static equilibrium, removing the tie pretension, removing the ties or ramping the waves in "
        "all give 431–457 W in the same window. The tensegrity's heave damping, b_rz + 6.95 ≈ 2045 N·s/m, is well below the heaving float's ≈ 2740 N·s/m, "
        "which is why it dissipates less. The thesis's Figure 4-6A also shows a surge reaching −1.2 m within 12 s; ours stays within "
        f"±{float(abs(tens12.position.sel(dof='surge') - tens12.position.sel(dof='surge')[0]).max()):.3f} m: from the symmetric rest pose the ties' horizontal "
        "pulls cancel, and a drift of that size would need an unbalanced start or a different tie geometry, which the thesis does not state"
    )
    follows_h = "follows from the mean power above (the thesis's arithmetic is reproduced; the input differs)"
    adv_pub = 70.69 - 61.4
    adv = 100 * (p_h - p_t) / pw
    rows = [
        compare("heaving float: mean power over one period (4-2)", "P_ave", "kW", "0.82", p_h / 1e3, heave_note),
        compare("heaving float: share of wave power dissipated", "P_ave/P", "%", "38.6", 100 * p_h / pw, follows_h),
        compare("heaving float: power available for take-off (4-3)", "P_pz", "kW", "1.3", (pw - p_h) / 1e3, follows_h),
        compare("heaving float: share available", "P_pz/P", "%", "61.4", 100 * (pw - p_h) / pw, follows_h),
        compare("tensegrity: mean power over one period (4-2)", "P_ave", "kW", "0.6231", p_t / 1e3, tens_note),
        compare(
            "tensegrity: share of wave power dissipated",
            "P_ave/P",
            "%",
            "29.31",
            100 * p_t / pw,
            "follows from the tensegrity's mean power above",
        ),
        compare(
            "tensegrity: power available for take-off",
            "P_pz",
            "kW",
            "1.5",
            (pw - p_t) / 1e3,
            "follows from the tensegrity's mean power above",
        ),
        compare(
            "tensegrity: share available",
            "P_pz/P",
            "%",
            "70.69",
            100 * (pw - p_t) / pw,
            "follows from the tensegrity's mean power above",
        ),
        compare(
            "advantage of the tensegrity, share available (points)",
            "Δ",
            "points of P",
            f"{adv_pub:.2f}",
            adv,
            f"the thesis's 70.69 − 61.4 = {adv_pub:.2f} points, 'about 10 %' in §4.5; ours, from the same 12-s window: {adv:.2f} points. Whether any advantage survives consistent hydrodynamics: see the audit",
        ),
    ]
    text = (
        f"The wave power is P = {pw / 1e3:.4f} kW per metre of crest from (2-48), as §4.3 uses it (2.125 kW); the float's beam is 1 m. "
        "As in the thesis, 'mean power' is the mean power of the wave forces over one period (4-2) with no PTO, which equals the power dissipated by radiation and "
        "viscous damping once the motion is periodic, and 'available for take-off' is the wave power minus it (4-3). Both runs start at rest with the waves on at t = 0 "
        "(docs/conventions.md); the figures show the thesis's 12-s window."
    )
    return Section(
        "power_results",
        "§4.3–4.5 Power results",
        text,
        rows,
        ["figure_4-3", "figure_4-4", "figure_4-5", "figure_4-6", "figure_4-7", "figure_4-8", "animation_tensegrity"],
    )


def figure_4_9(out: Path, quick: bool) -> Section:
    """The report's Figure 4-9: the dissipated share against the base length L0 and the tie stiffness.

    Parameters
    ----------
    out : pathlib.Path
        The report's folder; ``figure_4-9A.png`` and ``figure_4-9B.png`` are written there.
    quick : bool
        Five points per sweep instead of nine (L0 = 2–10 m, kA = kB = 200–2000 N/m).

    Returns
    -------
    Section
        Key ``figure_4_9``: prose and the two figures, no rows.
    """
    pw = float(wave_power_deep(0.6, 6.0))
    n = 5 if quick else 9
    base = thesis_case("thesis_tensegrity", {"simulation.duration": 12.0, "simulation.time_step": 0.01})
    l0 = quiet(sweep, base, [("mechanism.base_length", np.linspace(2.0, 10.0, n))])
    kk = quiet(sweep, base, [("ties.stiffness", np.linspace(200.0, 2000.0, n))])
    long_base = thesis_case("thesis_tensegrity", {"simulation.duration": 120.0})
    l0_long = quiet(sweep, long_base, [("mechanism.base_length", np.linspace(2.0, 10.0, n))])
    kk_long = quiet(sweep, long_base, [("ties.stiffness", np.linspace(200.0, 2000.0, n))])
    for name, ds, ds_long, key, label, pub in (
        ("figure_4-9A", l0, l0_long, "mechanism.base_length", "L0 (m)", (28, 32)),
        ("figure_4-9B", kk, kk_long, "ties.stiffness", "kA, kB (N/m)", (29, 36)),
    ):
        fig = Figure(figsize=(5.5, 4))
        ax = fig.add_subplot()
        ax.plot(
            ds[key], 100 * mean_excitation_power(ds) / pw, "o-", label="last period of a 12-s run (the thesis's window)"
        )
        ax.plot(ds_long[key], 100 * mean_excitation_power(ds_long) / pw, "s--", label="last period of a 120-s run")
        ax.axhspan(*pub, color="0.9", label="range of the thesis's axis")
        ax.set(
            xlabel=label,
            ylabel="$P_{ave}$ (%)",
            title=f"{name.replace('figure_', 'Figure ')}. Variation of $P_{{ave}}$ with {label.split(' (')[0]}",
        )
        ax.grid(True, lw=0.3)
        ax.legend(fontsize=7)
        save_figure(fig, out, name, ("png",))
    v = 100 * mean_excitation_power(l0).values / pw
    w = 100 * mean_excitation_power(kk).values / pw
    text = (
        "P_ave is the mean power of the wave forces (no PTO) as a percentage of the wave power per metre, 2.125 kW. "
        f"Over L0 = 2–10 m we find {v.min():.1f}–{v.max():.1f} % (thesis axis: 28–32 %); over kA = kB = 200–2000 N/m, {w.min():.1f}–{w.max():.1f} % (thesis axis: 29–36 %). "
        "Our level is lower, as for the single run of §4.4 (20.4 % against 29.31 %), and the trend with the tie stiffness has the opposite sign: "
        "stiffer ties lower the dissipated share here, where the thesis's axis rises to 36 %. The 120-s values differ little from the 12-s ones except where surge grows."
    )
    return Section(
        "figure_4_9",
        "Figure 4-9: dissipated share against mechanism parameters",
        text,
        None,
        ["figure_4-9A", "figure_4-9B"],
    )
