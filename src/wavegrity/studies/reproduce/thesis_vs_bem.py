"""The thesis's hydrodynamics against BEM, and §4.3–4.5 on BEM coefficients (two sections of the report)."""

from __future__ import annotations

from pathlib import Path

from ...plots import save_figure
from .. import hydro_comparison as hc
from .common import Section, thesis_case

__all__ = ["thesis_vs_bem"]


def thesis_vs_bem(out: Path, quick: bool) -> list[Section]:
    """The thesis's hydrodynamics against Capytaine BEM, and §4.3–4.5 redone on BEM.

    Parameters
    ----------
    out : pathlib.Path
        The report's folder; ``thesis_vs_bem_coefficients.png`` is written there.
    quick : bool
        120-s time-domain runs on BEM coefficients instead of 240 s.

    Returns
    -------
    list of Section
        ``thesis_vs_bem`` (the coefficients over T = 3–10 s, thesis / BEM) and ``bem_powers``
        (the powers [W] on both models), each with a free-form table.
    """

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
