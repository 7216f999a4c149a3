"""The consistency audit of the report: the §4.5 comparison rerun with the same hydrodynamics for both systems."""

from __future__ import annotations

import math
from pathlib import Path

from matplotlib.figure import Figure

from ...dynamics.run import simulate
from ...hydro.rectangular_float import drag_damping_coefficient, linearised_viscous_damping
from ...plots import save_figure
from ...waves import wave_power_deep
from ..comparison import compare
from .common import (
    Section,
    mean_absorbed_power,
    mean_excitation_power,
    mean_excitation_power_per_period,
    quiet,
    thesis_case,
)

__all__ = ["QUADRATIC", "consistency_audit"]


#: The case overrides of the audit's common hydrodynamics: the quadratic drag of (2-52) with N = 1
#: (C_d of the case, 1.2) and no linear viscous damping [N·s/m] in heave or surge.
QUADRATIC = {
    "float.viscous": "quadratic",
    "coefficients.viscous_damping_heave": 0.0,
    "coefficients.viscous_damping_surge": 0.0,
}


def _iterate_linearised(case_name: str, base: dict, duration: float, iterations: int):
    """Linear viscous dampings from (2-61) at the system's own amplitudes, iterated to consistency.

    ρ, C_d (heave, surge), ω and the areas come from the case each iteration runs: b̂_vz on the
    waterplane area L·B, b̂_vx on the frontal area B·d (2-60).
    """

    bz, bx = 702.0, 702.0
    history = []
    for _ in range(iterations):
        over = {**base, "coefficients.viscous_damping_heave": bz, "simulation.duration": duration}
        if case_name == "thesis_tensegrity":
            over["coefficients.viscous_damping_surge"] = bx
        case = thesis_case(case_name, over)
        wave, body = case["wave"], case["float"]
        omega = 2 * math.pi / wave["period"]
        bz_hat = drag_damping_coefficient(body["length"] * body["beam"], body["cd"], wave["rho"])  # on A_wp (2-60)
        bx_hat = drag_damping_coefficient(body["beam"] * body["draft"], body["cd_surge"], wave["rho"])  # on B·d
        ds = quiet(simulate, case)
        ex = ds.excursion_per_period.isel(period_index=-1)
        zo = 0.5 * float(ex.sel(dof="heave"))
        new_bz = linearised_viscous_damping(bz_hat, omega, zo)  # (2-61)
        new_bx = bx
        if case_name == "thesis_tensegrity":
            xo = 0.5 * float(ex.sel(dof="surge"))
            new_bx = linearised_viscous_damping(bx_hat, omega, xo)
        history.append((bz, bx, float(mean_excitation_power(ds))))
        converged = abs(new_bz - bz) <= 1e-3 * bz and abs(new_bx - bx) <= 1e-2 * max(bx, 1.0)
        bz, bx = new_bz, new_bx
        if converged:
            break
    return ds, bz, bx, history


def consistency_audit(out: Path, quick: bool, heave_long, tens_long, pto: dict) -> Section:
    """The report's consistency audit: the §4.5 comparison with the same hydrodynamics for both systems.

    Parameters
    ----------
    out : pathlib.Path
        The report's folder; ``audit_settling.png`` is written there.
    quick : bool
        300-s runs and 4 iterations of (2-61) instead of 600 s and 8.
    heave_long, tens_long : xarray.Dataset
        The 120-s runs of the shipped cases as published (:func:`.time_domain.thesis_runs`).
    pto : dict
        The optimal PTOs of :func:`.optimal_pto.optimal_ptos`, for the absorbed powers [W] the
        text compares with the 'available' ones.

    Returns
    -------
    Section
        Key ``audit``: dissipated shares [% of P], advantages [points] and the self-consistent
        viscous dampings b_vz, b_vx [N·s/m].
    """
    pw = float(wave_power_deep(0.6, 6.0))
    dur = 300.0 if quick else 600.0
    quad = QUADRATIC
    heave_q = quiet(simulate, thesis_case("thesis_heave", {**quad, "simulation.duration": dur}))
    tens_q = quiet(simulate, thesis_case("thesis_tensegrity", {**quad, "simulation.duration": dur}))
    tens_l, bz_t, bx_t, hist = _iterate_linearised("thesis_tensegrity", {}, dur, 4 if quick else 8)
    heave_l = heave_long  # (2-61) at its own amplitude is already the default of the heave case
    variants = [
        ("as published (b_vz = 702 / 6.95 N·s/m), 120 s", heave_long, tens_long),
        (f"(2-61) at each system's own amplitude, {dur:g} s", heave_l, tens_l),
        (f"quadratic drag (2-52, N = 1) in both, {dur:g} s", heave_q, tens_q),
    ]
    rows = []
    for label, h, t in variants:
        ph, pt = float(mean_excitation_power(h)), float(mean_excitation_power(t))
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

    best_h = mean_absorbed_power(pto["heave"])
    best_t = max(mean_absorbed_power(pto["tensegrity"]), mean_absorbed_power(pto["tensegrity_per_generator"]))
    fig = Figure(figsize=(7, 4))
    ax = fig.add_subplot()
    for label, ds, style in (
        ("heave, as published", heave_long, "-"),
        ("tensegrity, as published", tens_long, "-"),
        ("heave, quadratic drag", heave_q, "--"),
        ("tensegrity, quadratic drag", tens_q, "--"),
    ):
        k = ds.period_index.values + 1
        ax.plot(k * 6.0, 100 * mean_excitation_power_per_period(ds) / pw, style, label=label)
    ax.set(
        xlabel="end of wave period (s)",
        ylabel="dissipated, % of wave power",
        ylim=(0, 60),
        title="Per-period mean power of the wave forces",
    )
    ax.grid(True, lw=0.3)
    ax.legend(fontsize=7)
    save_figure(fig, out, "audit_settling", ("png",))

    adv = [100 * (float(mean_excitation_power(h)) - float(mean_excitation_power(t))) / pw for _, h, t in variants]

    def drift(ds, n=10):
        pp = mean_excitation_power_per_period(ds).values[-n:]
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
    a_h, a_t = pw - float(mean_excitation_power(heave_q)), pw - float(mean_excitation_power(tens_q))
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
