"""The thesis's hydrodynamics against a 3-D BEM of the same float (a section of the report).

Orchestration only: coefficients from :func:`wavegrity.dynamics.hydrodynamics.case_hydro_dataset`
(the ``thesis`` producer, §2.6 and §3.4, and the ``capytaine`` producer), powers from
:mod:`wavegrity.dynamics.frequency_domain` and :func:`wavegrity.dynamics.run.simulate`
(the Cummins equation). Nothing is fitted to anything.
"""

from __future__ import annotations

import warnings

import numpy as np
from matplotlib.figure import Figure

from ..cases import Case
from ..dynamics.frequency_domain import complex_conjugate_power, linear_system, optimal_linear_pto
from ..dynamics.hydrodynamics import case_hydro_dataset
from ..dynamics.run import NotSettledWarning, simulate
from ..harvest.bounds import budal_upper_bound, point_absorber_limit
from ..hydro.dataset import coefficients_at
from ..waves import RegularWave, wave_power

__all__ = ["PERIODS", "coefficient_table", "power_table", "coefficient_figure"]

#: Periods of the comparison [s].
PERIODS = (3.0, 4.0, 5.0, 6.0, 8.0, 10.0)

_QUANTITIES = (
    # (label, unit, extractor on (A, B, X) in Capytaine's dofs)
    ("heave excitation |X_z|", "N/m", lambda a, b, x: np.abs(x[:, 1])),
    ("pitch excitation |X_θ|", "N·m/m", lambda a, b, x: np.abs(x[:, 2])),
    ("surge excitation |X_x|", "N/m", lambda a, b, x: np.abs(x[:, 0])),
    ("heave radiation damping b_rz", "N·s/m", lambda a, b, x: b[:, 1, 1]),
    ("pitch radiation damping b_rθ", "N·m·s/rad", lambda a, b, x: b[:, 2, 2]),
    ("heave added mass a_wz", "kg", lambda a, b, x: a[:, 1, 1]),
    ("pitch added inertia A_w", "kg·m²", lambda a, b, x: a[:, 2, 2]),
    ("surge added mass a_wx", "kg", lambda a, b, x: a[:, 0, 0]),
)


def _coefficients(case: Case, periods) -> tuple:
    om = 2 * np.pi / np.asarray(periods, float)
    ds = case_hydro_dataset(case, np.unique(om))
    co = coefficients_at(ds, om)
    return co["added_mass"], co["radiation_damping"], co["excitation_force"], ds


def coefficient_table(thesis_case: Case, bem_case: Case, periods=PERIODS) -> tuple[list[dict], dict]:
    """Rows (quantity, unit, period, thesis, bem, ratio) and the arrays for the figure."""
    ta, tb, tx, tds = _coefficients(thesis_case, periods)
    ba, bb, bx, bds = _coefficients(bem_case, periods)
    rows, curves = [], {}
    for label, unit, get in _QUANTITIES:
        t, b = get(ta, tb, tx), get(ba, bb, bx)
        curves[label] = (t, b)
        for p, tv, bv in zip(periods, t, b):
            rows.append(
                {
                    "quantity": label,
                    "unit": unit,
                    "period_s": p,
                    "thesis": float(tv),
                    "bem": float(bv),
                    "thesis_over_bem": float(tv / bv) if bv else float("nan"),
                }
            )
    # Pitch restoring: (3-44) against the hydrostatic ρg(I_wp + V z_B) − m g z_G (no frequency).
    c_t = float(tds.hydrostatic_stiffness.sel(influenced_dof="Pitch", radiating_dof="Pitch"))
    c_b = float(bds.hydrostatic_stiffness.sel(influenced_dof="Pitch", radiating_dof="Pitch"))
    rows.append(
        {
            "quantity": "pitch restoring C (3-44) vs hydrostatics",
            "unit": "N·m/rad",
            "period_s": float("nan"),
            "thesis": c_t,
            "bem": c_b,
            "thesis_over_bem": c_t / c_b,
        }
    )
    return rows, curves


def coefficient_figure(curves: dict, periods=PERIODS):
    """Thesis/BEM ratio of each coefficient against the period (log scale)."""

    fig = Figure(figsize=(7.5, 4.6), layout="constrained")
    ax = fig.add_subplot()
    for label, (t, b) in curves.items():
        with np.errstate(divide="ignore", invalid="ignore"):
            ratio = np.where(b > 0, t / b, np.nan)
        if np.all(~np.isfinite(ratio) | (ratio == 0)):
            continue
        ax.semilogy(periods, ratio, "o-", ms=4, label=label)
    ax.axhline(1.0, color="k", lw=0.8)
    ax.set(
        xlabel="wave period T (s)",
        ylabel="thesis formula / BEM",
        title="The thesis's coefficients against Capytaine BEM (2 × 1 × 0.25 m box, h = 30 m)",
    )
    ax.grid(True, which="both", lw=0.3)
    ax.legend(fontsize=8, loc="upper left", ncols=2)
    return fig


def power_table(
    thesis_heave: Case, thesis_tens: Case, bem_heave: Case, bem_tens: Case, duration: float = 240.0
) -> list[dict]:
    """The §4.3–4.5 comparison on both hydrodynamic models, in the thesis's sea (H = 0.6 m, T = 6 s).

    Rows (quantity, unit, thesis, bem, note): the mean excitation power of each system without PTO
    (time domain), the optimal resistive absorbed power of each (frequency domain; BEM heave also
    by a Cummins time-domain run at that damping), the complex-conjugate reference, and the bounds.
    """
    w = RegularWave(0.6, 6.0, 30.0)
    j = float(wave_power(0.6, 6.0, 30.0))
    budal = budal_upper_bound(0.6, 6.0, 2.0 * 1.0 * 0.5)
    rows = []

    def run(case):
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", NotSettledWarning)
            return simulate(case.with_overrides({"simulation.duration": duration}))

    for name, tc, bc in (("heaving float", thesis_heave, bem_heave), ("tensegrity", thesis_tens, bem_tens)):
        t_run, b_run = run(tc), run(bc)
        rows.append(
            {
                "quantity": f"{name}, no PTO: mean excitation power (time domain)",
                "unit": "W",
                "thesis": float(t_run.mean_excitation_power),
                "bem": float(b_run.mean_excitation_power),
                "note": "the thesis's tensegrity never settles (surge grows); BEM's surge excitation and coupling act"
                if name == "tensegrity"
                else "linearised viscous damping (2-61) in both",
            }
        )
        t_opt, b_opt = optimal_linear_pto(tc), optimal_linear_pto(bc)
        rows.append(
            {
                "quantity": f"{name}: optimal resistive PTO damping",
                "unit": "N·s/m",
                "thesis": t_opt.damping[0],
                "bem": b_opt.damping[0],
                "note": "one damping on every generator"
                if name == "tensegrity"
                else "b_pz = the modulus of Z(ω), the intrinsic impedance",
            }
        )
        rows.append(
            {
                "quantity": f"{name}: optimal mean absorbed power (frequency domain)",
                "unit": "W",
                "thesis": t_opt.mean_absorbed_power,
                "bem": b_opt.mean_absorbed_power,
                "note": "linearised about the rest pose" if name == "tensegrity" else "closed form",
            }
        )
        if name == "heaving float":
            td = run(bc.with_overrides({"pto.damping": b_opt.damping[0]}))
            rows.append(
                {
                    "quantity": "heaving float: optimal absorbed power, Cummins time domain",
                    "unit": "W",
                    "thesis": float("nan"),
                    "bem": float(td.mean_absorbed_power),
                    "note": f"radiation memory by {td.attrs.get('radiation_modes', 0)} fitted modes; checks the frequency-domain value",
                }
            )
        rows.append(
            {
                "quantity": f"{name}: complex-conjugate optimum of the body (reference)",
                "unit": "W",
                "thesis": float(complex_conjugate_power(linear_system(tc))[0]),
                "bem": float(complex_conjugate_power(linear_system(bc))[0]),
                "note": "⅛ Xᴴ B⁻¹ X A², B radiation + viscous",
            }
        )
    rows.append(
        {
            "quantity": "Budal's upper bound (π/4) ρ g H V / T, V = L·B·Z",
            "unit": "W",
            "thesis": budal,
            "bem": budal,
            "note": "the same for both",
        }
    )
    rows.append(
        {
            "quantity": "point-absorber limit in heave, J λ/2π",
            "unit": "W",
            "thesis": point_absorber_limit(j, w.wavelength, "heave"),
            "bem": point_absorber_limit(j, w.wavelength, "heave"),
            "note": f"J = {j:.0f} W/m",
        }
    )
    return rows
