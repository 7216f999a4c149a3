"""`wavegrity reproduce`: the thesis regenerated from the models and compared number by number.

Orchestration only: every number comes from :mod:`wavegrity.waves`,
:mod:`wavegrity.hydro`, :mod:`wavegrity.mechanism` and
:mod:`wavegrity.dynamics`. The report is honest by construction: a computed
number is never adjusted toward a published one, a row that differs carries
a note saying why (:func:`.comparison.compare` refuses one without), and the
consistency audit reruns the thesis's comparison with the same
hydrodynamics for both systems.
"""

from __future__ import annotations

import base64
import csv
import hashlib
import importlib.metadata
import io
import math
import os
import platform
import re
import subprocess
import time
import warnings
from dataclasses import dataclass, field
from pathlib import Path

import jinja2
import numpy as np
from markdown_it import MarkdownIt
from markupsafe import Markup
from matplotlib.figure import Figure

from ..cases import EXAMPLES, Case, load_case
from ..dynamics.heave_steady_state import heave_steady_state
from ..dynamics.model import system_parameters
from ..dynamics.simulate import NotSettledWarning, simulate, sweep
from ..harvest import optimize_pto
from ..harvest.optimal import DAMPING_RANGE
from ..hydro import FloatCoefficients
from ..hydro.rectangular_float import drag_damping_coefficient, pitch_excitation_amplitude
from ..io import write_text
from ..plots import save_figure
from ..plots.animation import save_animation
from ..plots.dynamics import run_figures
from ..plots.mechanism import figure_3_4, figure_3_5, figure_3_6
from ..plots.waves import figure_2_4, figure_4_2
from ..waves import wave_power_deep
from . import hydro_comparison as hc
from .comparison import COLUMNS, compare
from .examples import THESIS_SEA_STATE, section_2_5, section_4_2_1, table_4_1
from .mechanism_examples import TABLE_3_2_PATH, TABLE_3_2_PUBLISHED, circle_example, table_3_2, table_3_2_data

__all__ = ["Section", "reproduce", "thesis_case"]


def _examples_dir() -> Path:
    """The shipped cases (package data, :data:`wavegrity.cases.EXAMPLES`)."""
    if not (EXAMPLES / "thesis_heave.toml").exists():
        raise FileNotFoundError(f"the shipped thesis cases are not found in {EXAMPLES}; reinstall wavegrity")
    return EXAMPLES


def thesis_case(name: str, overrides: dict | None = None) -> Case:
    """The shipped case ``thesis_heave`` or ``thesis_tensegrity``, with overrides."""
    return load_case(_examples_dir() / f"{name}.toml", overrides or {})


@dataclass
class Section:
    """One section of the report: prose (Markdown), optional comparison rows, figures (names of PNG files)."""

    key: str
    title: str
    text: str = ""
    rows: list[dict] | None = None
    figures: list[str] = field(default_factory=list)
    after: str = ""
    table: list[dict] | None = None  # free-form rows (any columns), written to <key>_table.csv
    matrix: dict | None = None  # a table laid out as in the thesis (Table 3-2), shown in place of the rows
    show_rows: bool = True  # show the comparison rows in the report (they always go to <key>.csv)


def _quiet(fn, *args, **kwargs):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", NotSettledWarning)
        return fn(*args, **kwargs)


# --------------------------------------------------------------------------- sections


def _excitation(ds):
    """Mean power of the wave forces [W] of a run or sweep (4-2)."""
    return ds["mean_excitation_power"]


def _per_period(ds):
    """Mean power of the wave forces per wave period [W] (4-2)."""
    return ds["mean_excitation_power_per_period"]


def _absorbed(r) -> float:
    """Mean absorbed (PTO) power of an optimal-PTO result [W]."""
    return float(r.mean_absorbed_power)


def _electrical(r) -> float:
    """Mean electrical power of an optimal-PTO result [W]."""
    return float(r.mean_electrical_power if hasattr(r, "mean_electrical_power") else r.electrical_power)


def _chapter_2(out: Path) -> list[Section]:

    save_figure(figure_2_4(), out, "figure_2-4", ("png",))
    save_figure(figure_4_2(), out, "figure_4-2", ("png",))
    return [
        Section(
            "section_2_5",
            "§2.5 Wave mechanics numerical example",
            "h = 10 m, T = 3 s, H = 2 m; energy and power per metre of crest from (2-43) and (2-48) as the thesis does.",
            section_2_5(),
            ["figure_2-4"],
        ),
        Section(
            "section_4_2_1",
            "§4.2.1 Wave power and kinematic properties at Isla Fuerte",
            "h = 30 m, H = 0.6 m, T = 6 s. Figure 4-2 uses (2-48).",
            section_4_2_1(),
            ["figure_4-2"],
        ),
    ]


def _chapter_3(out: Path) -> Section:

    circle = circle_example()
    save_figure(figure_3_4(), out, "figure_3-4", ("png",))
    save_figure(figure_3_5(circle), out, "figure_3-5", ("png",))
    save_figure(figure_3_6(circle), out, "figure_3-6", ("png",))
    text = (
        "L = 3 m, L0 = 4.5 m, Lpxz = 1.5 m. Reverse position analysis (3-12 to 3-15) along the path, then forward (3-1 to 3-9). "
        f"Figures 3-5 and 3-6: the circle of §3.3.3 (radius 0.5 m about (2.5, 3) m in 5 s, φ = 190°) by the reverse position and screw-theory velocity analyses: "
        f"1S2 spans {float(circle.s2.min()):.3f}–{float(circle.s2.max()):.3f} m, 4S5 {float(circle.s5.min()):.3f}–{float(circle.s5.max()):.3f} m, "
        f"0θ1 {float(circle.theta1.min()):.2f}°–{float(circle.theta1.max()):.2f}°, |0ω1| ≤ {float(abs(circle.omega1).max()):.3f} rad/s. "
        "The axis ticks of the thesis's Figure 3-6 (3.5–5.5 m, 35°–50°) suggest a slightly different range for 1S2 and 0θ1; without the figure's data we cannot say more."
    )
    return Section(
        "table_3_2",
        "Table 3-2 and §3.3.3: position and velocity analysis of the X-frame",
        text,
        table_3_2(),
        ["figure_3-4", "figure_3-5", "figure_3-6"],
        matrix=_table_3_2_matrix(),
        show_rows=False,
    )


def _table_4_2() -> list[dict]:

    case = thesis_case("thesis_tensegrity")
    p = system_parameters(case)
    c, n = p.coefficients, p.named()

    m_thesis_lambda = float(pitch_excitation_amplitude(0.6, 56.1081, 2.0, 1.0, 0.25))
    rest_la = math.hypot(0.5 * n["base_length"] - 0.5 * n["platform_length"], n["rest_z"])
    lam_note = f"M_θo is a near-cancellation ∝ (πL/λ)²: with the thesis's λ = 56.1081 m (2-65) gives {m_thesis_lambda:.1f} N·m; with the exact λ = {p.wave.wavelength:.4f} m, {c['pitch_moment_amplitude']:.2f} N·m"
    free_note = (
        f"an input as published. The thesis says 'reverse kinematics', but at the stated rest pose p = (L0/2, hm), θ = 0 the tie length is {rest_la:.3f} m, "
        f"so the ties carry a pretension kA (LA − LA0) = {200 * (rest_la - 4.32):.0f} N each; see docs/conventions.md"
    )
    visc_note = "overridden to the published value; (2-61) at the float's heave amplitude gives about 702 N·s/m (see the consistency audit)"
    return [
        compare("mass (2-54)", "m", "kg", "515", c["mass"]),
        compare("surge added mass (3-37)", "a_wx", "kg", "50.56", c["added_mass_surge"]),
        compare(
            "heave added mass (2-56)",
            "a_wz",
            "kg",
            "1.09e3",
            c["added_mass_heave"],
            "Km = 0.6737 is set to reproduce this value (an input, not a check)",
        ),
        compare(
            "pitch added inertia (2-57)",
            "A_w",
            "kg·m²",
            "240.45",
            c["added_inertia_pitch"],
            "KI = 0.07431 is set to reproduce this value; the thesis prints the unit as kg",
        ),
        compare("pitch inertia (3-37)", "I_y", "kg·m²", "182.4", c["pitch_inertia"]),
        compare("pitch restoring constant (3-44)", "C", "N·m/rad", "7.15e3", c["restoring_pitch"]),
        compare("free length of tie A", "L_A0", "m", "4.32", n["free_length_a"], free_note),
        compare("free length of tie B", "L_B0", "m", "4.32", n["free_length_b"], free_note),
        compare("stiffness of tie A", "k_A", "N/m", "200", n["k_a"], "assumed in the thesis (an input)"),
        compare("stiffness of tie B", "k_B", "N/m", "200", n["k_b"], "assumed in the thesis (an input)"),
        compare("heave radiation damping (2-58)", "b_rz", "N·s/m", "2.04e3", c["radiation_damping_heave"]),
        compare("pitch radiation damping (3-53)", "b_rθ", "N·m·s/rad", "679.24", c["radiation_damping_pitch"]),
        compare("surge viscous damping (2-61)", "b_vx", "N·s/m", "6.95", c["viscous_damping_surge"], visc_note),
        compare("heave viscous damping (2-61)", "b_vz", "N·s/m", "6.95", c["viscous_damping_heave"], visc_note),
        compare("waterplane area (2-55)", "A_wp", "m²", "2", c["waterplane_area"]),
        compare("heave force amplitude (2-63)", "F_zo", "N", "1.19e4", c["heave_force_amplitude"]),
        compare("pitch moment amplitude (2-65)", "M_θo", "N·m", "445", c["pitch_moment_amplitude"], lam_note),
    ]


def _runs(out: Path, quick: bool):
    """The thesis's two simulations in its 12-s window, with figures 4-3 to 4-8."""

    fine = {"simulation.time_step": 0.01}
    heave12 = _quiet(simulate, thesis_case("thesis_heave", {**fine, "simulation.duration": 12.0}))
    tens12 = _quiet(simulate, thesis_case("thesis_tensegrity", {**fine, "simulation.duration": 12.0}))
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
    heave_long = _quiet(simulate, thesis_case("thesis_heave", {"simulation.duration": 120.0}))
    tens_long = _quiet(simulate, thesis_case("thesis_tensegrity", {"simulation.duration": 120.0}))
    return heave12, tens12, heave_long, tens_long


def _power_results(heave12, tens12, heave_long, tens_long) -> Section:

    pw = float(wave_power_deep(THESIS_SEA_STATE["height"], THESIS_SEA_STATE["period"]))  # 2.125 kW, (2-48), as §4.3
    p_h = float(_per_period(heave12)[-1])  # last full period of the 12-s window
    p_t = float(_per_period(tens12)[-1])
    c = system_parameters(thesis_case("thesis_heave")).coefficients
    fc = FloatCoefficients(**{k: c[k] for k in FloatCoefficients.__dataclass_fields__})
    fd = heave_steady_state(fc, 0.6, 30.0, 1.0)
    p_pub = 0.5 * fc.heave_force_amplitude * fc.omega * 0.6327 * math.sin(0.2090)
    heave_note = (
        f"the last full period of our 12-s run (6–12 s) gives {p_h:.1f} W; the steady state (120 s) {float(_excitation(heave_long)):.1f} W, equal to the frequency-domain "
        f"½F_zo ω Z_o sin ε_z = {fd.power_input:.1f} W. The published 0.82 kW is that same formula with the published Z_o = 0.6327 m and ε_z = 0.2090 rad "
        f"({p_pub:.1f} W), which do not solve (2-67) with the table's own coefficients (see Table 4-1)"
    )
    tens_note = (
        f"the last full period of our 12-s run (6–12 s) gives {p_t:.1f} W, {float(_excitation(tens_long)):.1f} W at 120 s (not settled: see the audit). "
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


def _figure_4_9(out: Path, quick: bool) -> Section:

    pw = float(wave_power_deep(0.6, 6.0))
    n = 5 if quick else 9
    base = thesis_case("thesis_tensegrity", {"simulation.duration": 12.0, "simulation.time_step": 0.01})
    l0 = _quiet(sweep, base, [("mechanism.base_length", np.linspace(2.0, 10.0, n))])
    kk = _quiet(sweep, base, [("ties.stiffness", np.linspace(200.0, 2000.0, n))])
    long_base = thesis_case("thesis_tensegrity", {"simulation.duration": 120.0})
    l0_long = _quiet(sweep, long_base, [("mechanism.base_length", np.linspace(2.0, 10.0, n))])
    kk_long = _quiet(sweep, long_base, [("ties.stiffness", np.linspace(200.0, 2000.0, n))])
    for name, ds, ds_long, key, label, pub in (
        ("figure_4-9A", l0, l0_long, "mechanism.base_length", "L0 (m)", (28, 32)),
        ("figure_4-9B", kk, kk_long, "ties.stiffness", "kA, kB (N/m)", (29, 36)),
    ):
        fig = Figure(figsize=(5.5, 4))
        ax = fig.add_subplot()
        ax.plot(ds[key], 100 * _excitation(ds) / pw, "o-", label="last period of a 12-s run (the thesis's window)")
        ax.plot(ds_long[key], 100 * _excitation(ds_long) / pw, "s--", label="last period of a 120-s run")
        ax.axhspan(*pub, color="0.9", label="range of the thesis's axis")
        ax.set(
            xlabel=label,
            ylabel="$P_{ave}$ (%)",
            title=f"{name.replace('figure_', 'Figure ')}. Variation of $P_{{ave}}$ with {label.split(' (')[0]}",
        )
        ax.grid(True, lw=0.3)
        ax.legend(fontsize=7)
        save_figure(fig, out, name, ("png",))
    v = 100 * _excitation(l0).values / pw
    w = 100 * _excitation(kk).values / pw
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


def _iterate_linearised(case_name: str, base: dict, duration: float, iterations: int):
    """Linear viscous dampings from (2-61) at the system's own amplitudes, iterated to consistency."""

    rho, cd = 1030.0, 1.2
    omega = 2 * math.pi / 6.0
    bz_hat = drag_damping_coefficient(2.0, cd, rho)  # on A_wp (2-60)
    bx_hat = drag_damping_coefficient(0.25, cd, rho)  # on the frontal area B·d
    bz, bx = 702.0, 702.0
    history = []
    for _ in range(iterations):
        over = {**base, "coefficients.viscous_damping_heave": bz, "simulation.duration": duration}
        if case_name == "thesis_tensegrity":
            over["coefficients.viscous_damping_surge"] = bx
        ds = _quiet(simulate, thesis_case(case_name, over))
        ex = ds.excursion_per_period.isel(period_index=-1)
        zo = 0.5 * float(ex.sel(dof="heave"))
        new_bz = 8 / (3 * math.pi) * omega * zo * bz_hat  # (2-61)
        new_bx = bx
        if case_name == "thesis_tensegrity":
            xo = 0.5 * float(ex.sel(dof="surge"))
            new_bx = 8 / (3 * math.pi) * omega * xo * bx_hat
        history.append((bz, bx, float(_excitation(ds))))
        converged = abs(new_bz - bz) <= 1e-3 * bz and abs(new_bx - bx) <= 1e-2 * max(bx, 1.0)
        bz, bx = new_bz, new_bx
        if converged:
            break
    return ds, bz, bx, history


def _audit(out: Path, quick: bool, heave_long, tens_long, pto: dict) -> Section:

    pw = float(wave_power_deep(0.6, 6.0))
    dur = 300.0 if quick else 600.0
    quad = QUADRATIC
    heave_q = _quiet(simulate, thesis_case("thesis_heave", {**quad, "simulation.duration": dur}))
    tens_q = _quiet(simulate, thesis_case("thesis_tensegrity", {**quad, "simulation.duration": dur}))
    tens_l, bz_t, bx_t, hist = _iterate_linearised("thesis_tensegrity", {}, dur, 4 if quick else 8)
    heave_l = heave_long  # (2-61) at its own amplitude is already the default of the heave case
    variants = [
        ("as published (b_vz = 702 / 6.95 N·s/m), 120 s", heave_long, tens_long),
        (f"(2-61) at each system's own amplitude, {dur:g} s", heave_l, tens_l),
        (f"quadratic drag (2-52, N = 1) in both, {dur:g} s", heave_q, tens_q),
    ]
    rows = []
    for label, h, t in variants:
        ph, pt = float(_excitation(h)), float(_excitation(t))
        rows.append(
            compare(
                f"{label}: heaving float dissipated",
                "P_ave",
                "% of P",
                None,
                100 * ph / pw,
                f"settled: {bool(h.settled)}",
            )
        )
        rows.append(
            compare(
                f"{label}: tensegrity dissipated", "P_ave", "% of P", None, 100 * pt / pw, f"settled: {bool(t.settled)}"
            )
        )
        rows.append(
            compare(f"{label}: tensegrity advantage in share available", "Δ", "points", None, 100 * (ph - pt) / pw, "")
        )
    rows.append(
        compare(
            "tensegrity b_vz from (2-61) at its own heave amplitude",
            "b_vz",
            "N·s/m",
            None,
            bz_t,
            f"{len(hist)} iterations of {dur:g}-s runs",
        )
    )
    rows.append(
        compare(
            "tensegrity b_vx from (2-61) at its own surge amplitude (frontal area B·d)",
            "b_vx",
            "N·s/m",
            None,
            bx_t,
            "the published 6.95 N·s/m is 1/100 of the heave value",
        )
    )

    best_h = _absorbed(pto["heave"])
    best_t = max(_absorbed(pto["tensegrity"]), _absorbed(pto["tensegrity_per_generator"]))
    fig = Figure(figsize=(7, 4))
    ax = fig.add_subplot()
    for label, ds, style in (
        ("heave, as published", heave_long, "-"),
        ("tensegrity, as published", tens_long, "-"),
        ("heave, quadratic drag", heave_q, "--"),
        ("tensegrity, quadratic drag", tens_q, "--"),
    ):
        k = ds.period_index.values + 1
        ax.plot(k * 6.0, 100 * _per_period(ds) / pw, style, label=label)
    ax.set(
        xlabel="end of wave period (s)",
        ylabel="dissipated, % of wave power",
        ylim=(0, 60),
        title="Per-period mean power of the wave forces",
    )
    ax.grid(True, lw=0.3)
    ax.legend(fontsize=7)
    save_figure(fig, out, "audit_settling", ("png",))

    adv = [100 * (float(_excitation(h)) - float(_excitation(t))) / pw for _, h, t in variants]

    def drift(ds, n=10):
        pp = _per_period(ds).values[-n:]
        return 100 * (pp.max() - pp.min()) / abs(pp.mean())

    unsettled = [t for _, _, t in variants[1:] if not bool(t.settled)]
    settle_note = (
        f" At {dur:g} s the tensegrity runs of variants 2 and 3 are still flagged not settled (a slow change of the surge excursion), but their per-period mean power "
        f"changes by only {drift(variants[1][2]):.2f} % and {drift(variants[2][2]):.2f} % over the last ten periods, so the figures below stand to that precision."
        if unsettled
        else ""
    )
    if adv[1] > 0.5 and adv[2] > 0.5 and max(adv[1], adv[2]) < 0.5 * adv[0]:
        verdict_core = "The thesis's conclusion survives in direction but not in size: most of its advantage came from the different viscous damping."
    elif adv[1] <= 0.5 and adv[2] <= 0.5:
        verdict_core = "The thesis's conclusion does not survive: with the same hydrodynamics the tensegrity dissipates no less than the heaving float."
    else:
        verdict_core = "The thesis's conclusion survives."
    verdict = (
        f"With the same hydrodynamics for both systems the tensegrity's advantage in 'share available' is {adv[1]:.1f} points ((2-61) at each system's own amplitude) "
        f"and {adv[2]:.1f} points (quadratic drag in both), against {adv[0]:.1f} points with the published inputs (and 9.29 in the thesis). {verdict_core}{settle_note}"
    )
    a_h, a_t = pw - float(_excitation(heave_q)), pw - float(_excitation(tens_q))
    ranking = (
        f"With a PTO the ranking reverses: the heaving float absorbs more than the tensegrity ({best_h:.0f} W against {best_t:.0f} W)."
        if best_h > best_t
        else f"With a PTO the tensegrity absorbs more ({best_t:.0f} W against {best_h:.0f} W)."
    )
    text = f"""The thesis compares the two systems with different viscous damping: b_vz = 695.09 N·s/m for the heaving float and 6.95 N·s/m (in heave and surge) for the tensegrity, although both come from (2-61) for the same float in the same sea. Most of the 'advantage' of §4.5 is this hundredfold difference: the tensegrity's heave damping is b_rz + 6.95 ≈ 2045 N·s/m against ≈ 2740 N·s/m. We rerun the comparison with the same hydrodynamics for both, long enough to be past the start-up transient ({dur:g} s; the tensegrity with the published 6.95 N·s/m never settles, its surge growing by parametric resonance, docs/tensegrity-settling.md):

1. as published (120 s);
2. b_vz (and, for the tensegrity, b_vx on the frontal area B·d) from (2-61) at each system's own amplitude, iterated to consistency (b_vz = {bz_t:.1f} N·s/m, b_vx = {bx_t:.2f} N·s/m for the tensegrity);
3. the quadratic drag of (2-52) with N = 1 in both, C_d = 1.2, no linearisation.

{verdict}

**What 'dissipated' and 'available for take-off' mean here.** With no PTO, the mean power of the wave forces on the float is exactly what the float returns to the water as radiated waves (b_rz, b_rθ) and as viscous losses; in steady state nothing is stored. It is not a loss taken from a budget that a generator could otherwise have: a floating body absorbs wave power only by moving, and the motion, its radiation and its viscous losses all change when a PTO is added. 'Available for take-off' = wave power − dissipated power (4-3) is therefore not the power a generator can take. The next section shows it (same quadratic-drag model, each system with its optimal PTO): the best absorbed power is {best_h:.0f} W for the heaving float and {best_t:.0f} W for the tensegrity (the better of one common and one damping per generator), against 'available' estimates of {a_h:.0f} W and {a_t:.0f} W, so the estimate neither bounds nor predicts what a generator takes. {ranking} The inference of §4.3, that 61.4 % of the wave power can be harvested because 38.6 % is dissipated, does not hold, and the comparison of §4.5 has to be made on absorbed power with the PTO in the equations of motion, as the next section does, with the physical bounds of absorption. Note too that (2-63), as printed, tends to twice the Froude–Krylov force in long waves (docs/thesis-audit.md), which inflates every absorbed power of this model."""
    return Section(
        "audit", "Consistency audit: the §4.5 comparison with the same hydrodynamics", text, rows, ["audit_settling"]
    )


QUADRATIC = {
    "float.viscous": "quadratic",
    "coefficients.viscous_damping_heave": 0.0,
    "coefficients.viscous_damping_surge": 0.0,
}


def _optimal_ptos(quick: bool) -> dict:
    """Optimal PTO of both systems in the same (quadratic-drag) hydrodynamics."""

    dur = 120.0 if quick else 240.0
    n = 9 if quick else 17
    return {
        "heave": _quiet(
            optimize_pto, thesis_case("thesis_heave", {**QUADRATIC, "simulation.duration": dur}), "common", None, n
        ),
        "tensegrity": _quiet(
            optimize_pto, thesis_case("thesis_tensegrity", {**QUADRATIC, "simulation.duration": dur}), "common", None, n
        ),
        "tensegrity_per_generator": _quiet(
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


def _absorbed_figure(pto: dict, labels: dict):
    """Absorbed power against the PTO damping; each optimum on its curve and in the legend."""

    fig = Figure(figsize=(7.5, 5.2), layout="constrained")
    ax = fig.add_subplot()
    for key, color in (("heave", "tab:blue"), ("tensegrity", "tab:orange")):
        r = pto[key]
        od = float(r.optimal_damping)
        # The optimum comes from a refined search between grid points: put it into the curve so the marker lies on it.
        d = np.append(np.asarray(r.curve_damping, float), od)
        p = np.append(np.asarray(r.curve_power, float), _absorbed(r))
        order = np.argsort(d)
        ax.semilogx(d[order], p[order], "-", color=color, lw=1.5, label=labels[key])
        ax.semilogx(r.curve_damping, r.curve_power, "o", color=color, ms=3.5)
        flag = " (at the search bound)" if _search_bound_note([od], key) else ""
        ax.semilogx(
            [od],
            [_absorbed(r)],
            "*",
            color=color,
            mec="k",
            ms=14,
            zorder=5,
            label=f"optimum: {od:.4g} N·s/m, {_absorbed(r):.0f} W{flag}",
        )
    r = pto["tensegrity_per_generator"]
    c2, c5 = (float(x) for x in r.optimal_damping)
    flag = " (at the search bound)" if _search_bound_note([c2, c5], "tensegrity_per_generator") else ""
    ax.axhline(
        _absorbed(r),
        color="tab:green",
        ls=":",
        lw=1.5,
        label=f"{labels['tensegrity_per_generator']}: optimum c₂ = {c2:.3g}, c₅ = {c5:.3g} N·s/m, {_absorbed(r):.0f} W{flag}",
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


def _absorbed_comparison(out: Path, pto: dict) -> Section:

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
                f"{lab}: mean absorbed power", "P_pto", "W", None, _absorbed(r), "; ".join(r.bounds.flags) or "no flag"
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
    save_figure(_absorbed_figure(pto, labels), out, "absorbed_power_vs_damping", ("png",))
    h, t, tp = _absorbed(pto["heave"]), _absorbed(pto["tensegrity"]), _absorbed(pto["tensegrity_per_generator"])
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


# --------------------------------------------------------------------------- writing


def _write_csv(path: Path, rows: list[dict], columns=None) -> None:
    """Write ``rows`` as CSV atomically (a temporary file renamed over ``path``)."""
    columns = list(columns or COLUMNS)
    buf = io.StringIO(newline="")
    w = csv.DictWriter(buf, fieldnames=columns)
    w.writeheader()
    for r in rows:
        w.writerow({k: ("" if r[k] is None else r[k]) for k in columns})
    write_text(path, buf.getvalue())


def _cell(v) -> str:
    if v is None:
        return ""
    if isinstance(v, float):
        return f"{v:.6g}"
    return str(v)


def _rows_markdown(rows: list[dict]) -> str:
    head = "| quantity | symbol | unit | published | computed | rel. diff. | status | note |\n|---|---|---|---|---|---|---|---|\n"
    body = []
    for r in rows:
        rel = "" if r["relative_difference"] is None else f"{r['relative_difference']:+.2%}"
        note = (r["note"] or "").replace("|", "/")
        body.append(
            f"| {r['quantity']} | {r['symbol']} | {r['unit']} | {_cell(r['published'])} | {_cell(r['computed'])} | {rel} | {r['status']} | {note} |"
        )
    return head + "\n".join(body) + "\n"


def _fmt(v) -> str:
    if isinstance(v, float):
        return "" if not np.isfinite(v) else f"{v:.4g}"
    return str(v)


def _table_markdown(rows: list[dict]) -> str:
    cols = list(rows[0])
    return (
        "| "
        + " | ".join(cols)
        + " |\n|"
        + "---|" * len(cols)
        + "\n"
        + "\n".join("| " + " | ".join(_fmt(r[c]).replace("|", "/") for c in cols) + " |" for r in rows)
        + "\n"
    )


def _hydro_vs_bem(out: Path, quick: bool) -> list[Section]:
    """The thesis's hydrodynamics against Capytaine BEM, and §4.3–4.5 redone on BEM."""

    th, tt = thesis_case("thesis_heave"), thesis_case("thesis_tensegrity")
    bh, bt = thesis_case("bem_heave"), thesis_case("bem_tensegrity")
    rows, curves = hc.coefficient_table(th, bh)
    save_figure(hc.coefficient_figure(curves), out, "thesis_vs_bem_coefficients", ("png",))
    ratio = {r["quantity"]: [] for r in rows}
    for r in rows:
        ratio[r["quantity"]].append(r["thesis_over_bem"])
    fz = ratio["heave excitation |X_z|"]
    br = ratio["heave radiation damping b_rz"]
    bp = ratio["pitch radiation damping b_rθ"]
    cp = ratio["pitch restoring C (3-44) vs hydrostatics"][0]
    text1 = (
        "The same float (2 × 1 m box, draft 0.25 m, h = 30 m) in both models: the thesis's formulas of §2.6 and §3.4 (McCormick's strip estimates) and a "
        "3-D boundary-element solution by Capytaine on a panel mesh of the box, with a lid against irregular frequencies (docs/bem.md). Over T = 3–10 s "
        f"the thesis's heave excitation (2-63) is {min(fz):.2f}–{max(fz):.2f} times the BEM's: its factor (e^(−2πd/λ) + 1) doubles the Froude–Krylov force in "
        f"long waves; the pitch moment (2-65) carries the same factor. The heave radiation damping (2-58) is {min(br):.0f}–{max(br):.0f} times the BEM's and the "
        f"pitch damping (3-53) {min(bp):.0f}–{max(bp):.3g} times: they are 2-D strip results, while this body is small against the wavelength and radiates as a "
        f"3-D source. The pitch stiffness (3-44), g·I_y/d, is {cp:.3f} times the hydrostatic ρg(I_wp + V z_B) − m g z_G. The thesis has no surge excitation, "
        "which BEM finds of the order of the pitch moment per metre. Ratios are thesis / BEM."
    )
    s1 = Section(
        "thesis_vs_bem",
        "The thesis's hydrodynamics against BEM",
        text1,
        None,
        ["thesis_vs_bem_coefficients"],
        table=rows,
    )
    prow = hc.power_table(th, tt, bh, bt, 120.0 if quick else 240.0)
    get = {r["quantity"]: r for r in prow}
    hb = get["heaving float: optimal mean absorbed power (frequency domain)"]
    tb = get["tensegrity: optimal mean absorbed power (frequency domain)"]
    budal = get["Budal's upper bound (π/4) ρ g H V / T, V = L·B·Z"]["bem"]
    text2 = (
        "The comparison of §4.3–4.5 and the optimal-PTO powers, in the thesis's sea (H = 0.6 m, T = 6 s), on both hydrodynamic models. On BEM coefficients the "
        "equations of motion are coupled in surge, heave and pitch and the radiation has memory (the Cummins equation, its kernel fitted as modes inside the "
        f"integrator). The optimal absorbed power of the heaving float falls from {hb['thesis']:.0f} W (thesis) to {hb['bem']:.0f} W (BEM), "
        f"{'below' if hb['bem'] <= budal else 'above'} Budal's bound of {budal:.0f} W; the tensegrity's (one damping on both generators, linearised) from "
        f"{tb['thesis']:.0f} W to {tb['bem']:.0f} W."
    )
    s2 = Section("bem_powers", "§4.3–4.5 on BEM coefficients", text2, None, [], table=prow)
    return [s1, s2]


_MARKDOWN = MarkdownIt("commonmark", {"html": False, "typographer": False}).enable("table")

#: Each figure of the report: (label, caption). The caption says what the figure shows and which
#: figure of the thesis it corresponds to; the label is the thesis's number where there is one.
FIGURE_CAPTIONS = {
    "figure_2-4": (
        "Figure 2-4.",
        "Water particles of the §2.5 wave (H = 2 m, T = 3 s, h = 10 m) displaced from their rest positions at t = 0 by (2-36), and the closed orbit of one surface particle. The thesis's Figure 2-4, 'example water particles motion'.",
    ),
    "figure_4-2": (
        "Figure 4-2.",
        "Wave power per metre of crest (2-48) over wave heights 0.4–0.6 m and periods 4–6 s at the Isla Fuerte site (9.408° N, 76.180° W, h = 30 m). The thesis's Figure 4-2.",
    ),
    "figure_3-4": (
        "Figure 3-4.",
        "The X-frame (L = 3 m, L0 = 4.5 m, Lpxz = 1.5 m) in the last pose of the straight path of Table 3-2, with the desired path and the points the forward analysis returns from the reverse analysis's joint variables. The thesis's Figure 3-4.",
    ),
    "figure_3-5": (
        "Figure 3-5.",
        "The circle of §3.3.3 (radius 0.5 m about (2.5, 3) m, travelled in 5 s at φ = 190°): (A) the mechanism and the path of p; (B) the position and velocity of p along x and z. The thesis's Figure 3-5.",
    ),
    "figure_3-6": (
        "Figure 3-6.",
        "Along the same circle, the joint variables from the reverse position and screw-theory velocity analyses: (A) the generator lengths 1S2, 4S5 and their rates; (B) the angle 0θ1 and its rate 0ω1. The thesis's Figure 3-6.",
    ),
    "figure_4-3": (
        "Figure 4-3.",
        "Heaving float, first 12 s: the wave-induced heave force F_z(t) (2-62). The thesis's Figure 4-3.",
    ),
    "figure_4-4": (
        "Figure 4-4.",
        "Heaving float, first 12 s from rest: (A) heave displacement and velocity; (B) instantaneous power of the wave force (4-1). The thesis's Figure 4-4.",
    ),
    "figure_4-5": (
        "Figure 4-5.",
        "Tensegrity, first 12 s: the wave-induced heave force F_z(t) and pitch moment M_θ(t) (2-62, 2-64). The thesis's Figure 4-5.",
    ),
    "figure_4-6": (
        "Figure 4-6.",
        "Tensegrity, first 12 s from the rest pose: (A) surge, (B) heave and (C) pitch of the float, with their rates. The thesis's Figure 4-6.",
    ),
    "figure_4-7": (
        "Figure 4-7.",
        "Tensegrity, first 12 s: the instantaneous power of the wave forces (4-1), which the thesis calls 'instant dissipated power'. The thesis's Figure 4-7.",
    ),
    "figure_4-8": (
        "Figure 4-8.",
        "Tensegrity, first 12 s: (A) the generator lengths 1S2, 4S5 and their rates; (B) the tie lengths LA, LB with their free lengths LA0, LB0 (dashed); a tie shorter than its free length is slack. The thesis's Figure 4-8, 'motion in generators and springs'.",
    ),
    "figure_4-9A": (
        "Figure 4-9A.",
        "Mean power of the wave forces as a share of the wave power against the base length L0, over the thesis's 12-s window and after 120 s, with the range of the thesis's axis shaded. The thesis's Figure 4-9A.",
    ),
    "figure_4-9B": ("Figure 4-9B.", "The same share against the tie stiffness kA = kB. The thesis's Figure 4-9B."),
    "audit_settling": (
        "Audit figure.",
        "Per-period mean power of the wave forces (4-2) as a share of the wave power, heaving float and tensegrity, with the published viscous damping and with quadratic drag in both: whether and when each run settles. No counterpart in the thesis.",
    ),
    "absorbed_power_vs_damping": (
        "Absorbed-power figure.",
        "Mean power absorbed by the PTO against its damping (one damping on both generators for the tensegrity), in the same quadratic-drag hydrodynamics, with each optimum marked on its curve and Budal's upper bound. No counterpart in the thesis (§4.5 compares dissipated powers).",
    ),
    "thesis_vs_bem_coefficients": (
        "BEM figure.",
        "The thesis's hydrodynamic coefficients of the float (§2.6, §3.4) against a Capytaine boundary-element solution of the same box, over wave periods 3–10 s. No counterpart in the thesis.",
    ),
    "animation_tensegrity": (
        "Animation.",
        "The thesis's tensegrity harvester over one wave period, 6–12 s after starting from rest: the X-frame (base, generators 1S2 and 4S5 as prismatic joints, platform), the float, the free surface of the incident wave and the ties (dashed red when slack), with the time and the instantaneous power of the wave forces. Made by `wavegrity animate`; no counterpart in the thesis.",
    ),
}

#: The shipped cases the report is computed from.
INPUT_CASES = ("thesis_heave", "thesis_tensegrity", "bem_heave", "bem_tensegrity")

_CSS = """body{font-family:system-ui,sans-serif;max-width:1100px;margin:2em auto;padding:0 1em;line-height:1.45;color:#222}
table{border-collapse:collapse;font-size:0.85em;margin:1em 0}th,td{border:1px solid #ccc;padding:3px 6px;vertical-align:top}
th{background:#f0f0f0}tr.differs td:nth-child(7){color:#b00;font-weight:bold}tr.match td:nth-child(7){color:#070}
table.matrix td{text-align:right;font-variant-numeric:tabular-nums}table.matrix td.differs{color:#b00}
table.matrix caption{caption-side:top;text-align:left;font-weight:bold;padding-bottom:0.3em}
.scroll{overflow-x:auto}img{max-width:100%;height:auto;border:1px solid #ddd;margin:0.5em 0}figure{margin:1.5em 0}
figcaption{font-size:0.9em;color:#444}figcaption a.file{color:#777;font-size:0.9em}
nav#contents{background:#f7f7f7;border:1px solid #ddd;padding:0.3em 1em}
p.back{font-size:0.8em;text-align:right}p.csv{font-size:0.9em}footer{border-top:1px solid #ccc;margin-top:2em;font-size:0.9em}
footer dt{font-weight:bold;float:left;clear:left;width:9em}footer dd{margin-left:10em;overflow-wrap:anywhere}
@media (max-width:600px){footer dt{float:none;width:auto}footer dd{margin-left:1em}}"""

_ROW_COLUMNS = ("quantity", "symbol", "unit", "published", "computed", "rel. diff.", "status", "note")


def _markdown_html(text: str) -> Markup:
    """Markdown prose to HTML by markdown-it-py (CommonMark; raw HTML in the source is escaped)."""
    return Markup(_MARKDOWN.render(text.strip()))


def _rel(r) -> str:
    return "" if r["relative_difference"] is None else f"{r['relative_difference']:+.2%}"


def _row_view(r: dict) -> dict:
    return dict(
        quantity=r["quantity"],
        symbol=r["symbol"],
        unit=r["unit"],
        published=_cell(r["published"]),
        computed=_cell(r["computed"]),
        rel=_rel(r),
        status=r["status"],
        note=r["note"] or "",
    )


def _table_3_2_matrix() -> dict:
    """Table 3-2 laid out as in the thesis: one row per point of the path, with the original
    path, the reverse kinematics (1S2, 4S5, 0θ1) and the forward kinematics (xm, zm, φ)."""
    ds = table_3_2_data()
    groups = [
        {"title": "Original path", "span": 3},
        {"title": "Reverse kinematics", "span": 3},
        {"title": "Forward kinematics", "span": 3},
    ]
    columns = ["xmd (m)", "zmd (m)", "φd (deg)", "1S2 (m)", "4S5 (m)", "0θ1 (deg)", "xm (m)", "zm (m)", "φ (deg)"]
    rows, md_rows, n_diff = [], [], 0
    for i, (xd, zd, phid) in enumerate(TABLE_3_2_PATH):
        cells = [
            {"text": f"{xd:.2f}", "status": "", "title": "", "published": ""},
            {"text": f"{zd:.2f}", "status": "", "title": "", "published": ""},
            {"text": f"{phid:.0f}", "status": "", "title": "", "published": ""},
        ]
        published = [*TABLE_3_2_PUBLISHED[i], f"{xd:.4f}", f"{zd:.4f}", f"{phid:.4f}"]
        computed = [
            float(ds.s2[i]),
            float(ds.s5[i]),
            float(ds.theta1[i]),
            float(ds.x[i]),
            float(ds.z[i]),
            float(ds.phi[i]),
        ]
        for pub, val in zip(published, computed):
            status = compare("Table 3-2 cell", "", "", pub, val, "see table_3_2.csv")["status"]
            n_diff += status == "differs"
            cells.append(
                {
                    "text": f"{val:.4f}",
                    "status": status,
                    "title": f"thesis: {pub}",
                    "published": pub if status == "differs" else "",
                }
            )
        rows.append(cells)
        md_rows.append(
            "| "
            + " | ".join(c["text"] + (f" (thesis {c['published']})" if c["published"] else "") for c in cells)
            + " |"
        )
    note = (
        "Every computed value equals the thesis's at its printed precision (four decimals)."
        if n_diff == 0
        else f"{n_diff} computed values differ from the thesis's at its printed precision; the thesis's value is given with each."
    )
    head = [
        f"{g['title']}: {c}" if j == 0 else c
        for k, g in enumerate(groups)
        for j, c in enumerate(columns[3 * k : 3 * k + 3])
    ]
    caption = "Table 3-2. Position analysis numerical example results, computed"
    markdown = (
        f"{caption}.\n\n| "
        + " | ".join(head)
        + " |\n|"
        + "---:|" * len(columns)
        + "\n"
        + "\n".join(md_rows)
        + f"\n\n{note}"
    )
    return {
        "caption": caption + " (hover a cell for the thesis's value)",
        "groups": groups,
        "columns": columns,
        "rows": rows,
        "note": note,
        "markdown": markdown,
    }


def _image_size(path: Path) -> tuple[int, int] | None:
    """Width and height [px] of a PNG or GIF, from its header."""
    head = path.read_bytes()[:24]
    if head[:8] == b"\x89PNG\r\n\x1a\n":
        return int.from_bytes(head[16:20], "big"), int.from_bytes(head[20:24], "big")
    if head[:6] in (b"GIF87a", b"GIF89a"):
        return int.from_bytes(head[6:8], "little"), int.from_bytes(head[8:10], "little")
    return None


def _figure_view(out: Path, name: str) -> dict:
    path = next((out / f"{name}.{ext}" for ext in ("png", "gif") if (out / f"{name}.{ext}").exists()), None)
    if path is None:
        raise FileNotFoundError(f"figure {name} was not written to {out}")
    label, caption = FIGURE_CAPTIONS.get(name, (name.replace("_", " ") + ".", ""))
    mime = "image/gif" if path.suffix == ".gif" else "image/png"
    size = _image_size(path)
    return {
        "id": name,
        "file": path.name,
        "label": label,
        "caption": caption,
        "alt": f"{label} {caption.split(': ')[0].split('. ')[0]}",
        "src": f"data:{mime};base64," + base64.b64encode(path.read_bytes()).decode("ascii"),
        "width": size[0] if size else None,
        "height": size[1] if size else None,
    }


def _git_commit() -> str:
    """The commit of the checkout wavegrity runs from, or 'unknown' (an installed wheel, no git)."""
    here = Path(__file__).resolve().parent
    try:
        sha = subprocess.run(
            ["git", "-C", str(here), "rev-parse", "--short=12", "HEAD"], capture_output=True, text=True, timeout=10
        )
        if sha.returncode != 0 or not sha.stdout.strip():
            return "unknown"
        dirty = subprocess.run(
            ["git", "-C", str(here), "status", "--porcelain", "--untracked-files=no"],
            capture_output=True,
            text=True,
            timeout=10,
        )
        return sha.stdout.strip() + (
            " (with uncommitted changes)" if dirty.returncode == 0 and dirty.stdout.strip() else ""
        )
    except (OSError, subprocess.SubprocessError):
        return "unknown"


def _footer(elapsed: float, quick: bool) -> list[tuple[str, str]]:
    """Provenance: version, commit, date, machine, run time and the input cases (with digests)."""
    try:
        version = importlib.metadata.version("wavegrity")
    except importlib.metadata.PackageNotFoundError:
        version = "unknown"
    cases = []
    for name in INPUT_CASES:
        path = _examples_dir() / f"{name}.toml"
        digest = hashlib.sha256(path.read_bytes()).hexdigest()[:12] if path.exists() else "missing"
        cases.append(f"{path.name} (sha256 {digest})")
    machine = (
        f"{platform.node() or 'unknown host'}: {platform.system()} {platform.release()} {platform.machine()}, "
        f"{os.cpu_count()} CPUs, Python {platform.python_version()}"
    )
    return [
        ("wavegrity", version),
        ("commit", _git_commit()),
        ("date", time.strftime("%Y-%m-%d %H:%M %Z")),
        ("machine", machine),
        ("run time", f"{elapsed:.1f} s" + (" (quick: coarser sweeps, shorter audit runs)" if quick else "")),
        ("input cases", ", ".join(cases) + f", in {_examples_dir()}"),
    ]


def _write_report(out: Path, sections: list[Section], header: str, elapsed: float, quick: bool = False) -> None:
    """report.html (self-contained: figures embedded) and its twin report.md, from the Jinja2 templates."""
    views = []
    for s in sections:
        table = None
        if s.table:
            _write_csv(out / f"{s.key}_table.csv", s.table, list(s.table[0]))
            cols = list(s.table[0])
            table = {
                "columns": cols,
                "rows": [[_fmt(r[c]) for c in cols] for r in s.table],
                "markdown": _table_markdown(s.table),
            }
        views.append(
            {
                "key": s.key,
                "title": s.title,
                "text": s.text.strip(),
                "html": _markdown_html(s.text),
                "rows": [_row_view(r) for r in s.rows] if s.rows else None,
                "show_rows": s.show_rows,
                "rows_markdown": _rows_markdown(s.rows) if s.rows else "",
                "table": table,
                "matrix": s.matrix,
                "csvs": ([f"{s.key}.csv"] if s.rows else []) + ([f"{s.key}_table.csv"] if s.table else []),
                "figures": [_figure_view(out, f) for f in s.figures],
            }
        )
    title = "wavegrity: reproduction of the thesis"
    footer = _footer(elapsed, quick)
    env = jinja2.Environment(
        loader=jinja2.PackageLoader("wavegrity.studies", "templates"),
        autoescape=jinja2.select_autoescape(["html.j2"]),
        keep_trailing_newline=True,
        trim_blocks=True,
        lstrip_blocks=True,
        undefined=jinja2.StrictUndefined,
    )
    page = env.get_template("report.html.j2").render(
        title=title,
        header_html=_markdown_html(header),
        sections=views,
        footer=footer,
        css=Markup(_CSS),
        row_columns=_ROW_COLUMNS,
    )
    md = env.get_template("report.md.j2").render(title=title, header=header.strip(), sections=views, footer=footer)
    write_text(out / "report.html", page)  # atomic: an interrupted run leaves the previous report whole
    write_text(out / "report.md", re.sub(r"\n{3,}", "\n\n", md))


def reproduce(out_dir: str | Path = "reproduction", quick: bool = False, progress=None) -> list[Section]:
    """Regenerate the thesis into ``out_dir``: report.html (self-contained), report.md, figures (PNG), tables (CSV).

    ``quick``: coarser sweeps and shorter audit runs (all rows and figures still written).
    ``progress``: optional callable(step_name, i, n).
    """
    start = time.perf_counter()
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    steps = 7
    sections: list[Section] = []

    def tick(i, name):
        if progress:
            progress(name, i, steps)

    tick(0, "chapter 2: waves")
    sections += _chapter_2(out)
    tick(1, "chapter 3: mechanism")
    sections.append(_chapter_3(out))
    tick(2, "tables 4-1 and 4-2")
    sections.append(
        Section(
            "table_4_1",
            "Table 4-1: the direct-drive heaving float",
            "Km = 0.6737 from a_wz = 1.09e3 kg through (2-56); everything else computed.",
            table_4_1(),
        )
    )
    sections.append(
        Section(
            "table_4_2",
            "Table 4-2: the tensegrity harvester",
            "The coefficients of (3-55) for the float of §4.3 on the X-frame (L0 = 6 m, Lpxz = L/2, hm = 6 m).",
            _table_4_2(),
        )
    )
    tick(3, "simulations of §4.3 and §4.4")
    runs = _runs(out, quick)
    sections.append(_power_results(*runs))
    tick(4, "Figure 4-9 sweeps")
    sections.append(_figure_4_9(out, quick))
    tick(5, "consistency audit and optimal PTO")
    pto = _optimal_ptos(quick)
    sections.append(_audit(out, quick, runs[2], runs[3], pto))
    sections.append(_absorbed_comparison(out, pto))
    sections += _hydro_vs_bem(out, quick)
    tick(6, "writing the report")
    all_rows = []
    for s in sections:
        if s.rows:
            _write_csv(out / f"{s.key}.csv", s.rows)
            all_rows += s.rows
    _write_csv(out / "all_numbers.csv", all_rows)
    n_match = sum(r["status"] == "match" for r in all_rows)
    n_diff = sum(r["status"] == "differs" for r in all_rows)
    header = (
        "Every table and number of chapters 2–4 of *Analysis of a tensegrity system for ocean wave energy harvesting* (2011), recomputed from wavegrity's models. "
        f"Of {n_match + n_diff} published numbers, **{n_match} match** within the thesis's printed rounding and **{n_diff} differ**; each that differs says why. "
        "Computed numbers are never adjusted toward published ones. "
        + ("This is the quick version (coarser sweeps, shorter audit runs)." if quick else "")
    )
    _write_report(out, sections, header, time.perf_counter() - start, quick)
    tick(7, "done")
    return sections
