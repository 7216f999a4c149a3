"""Which morphology? The shipped morphologies against the heaving buoy of the same float.

For each morphology, and for a buoy made of its float alone, heaving on one vertical damper from
the seabed, the study finds with the linearised model (docs/morphologies.md):

- in a regular sea (default: the thesis's, H = 0.6 m, T = 6 s): the optimal resistive PTO, one
  damping for all generators and one per generator (:func:`wavegrity.harvest.morphology.optimal_damping`),
  with every flag of the optimum's motion and its bounds (Budal's, and J λ/2π or 3 J λ/2π for the
  modes the float has);
- over a scatter diagram (default: the illustrative Isla Fuerte one): the mean power of each bin
  (L3) with one damping optimised per bin, the annual energy, and the part of it from bins where
  the float's significant relative heave exceeds its draft (outside linear theory).

Floats differ in size, so a morphology is ranked by its power over that of the heaving buoy of its
own float, and only where neither result carries a flag: a flagged result is listed with its flags
and is never the best. The BEM is inviscid: no drag damping is added (the thesis model's
``viscous_damping`` override belongs to its formulas and is dropped), which favours resonant
devices. The orchestration is here; the physics is in :mod:`wavegrity.harvest.morphology`.
"""

from __future__ import annotations

import math
import tomllib
from dataclasses import replace

import numpy as np
import xarray as xr

from ..dynamics.morphology import load_morphology
from ..errors import InputError
from ..harvest.morphology import SpectralModel, analyse, hydrodynamic_gaps, sea_amplitudes_squared
from ..mechanism.morphology.description import DOF_NAMES, EXAMPLES, Body, Member, Morphology, Node
from ..waves.dispersion import group_velocity_factor, wavenumber
from .power_matrix import HOURS_PER_YEAR, read_scatter

__all__ = ["SHIPPED_MORPHOLOGIES", "morphology_with_hydro", "heaving_buoy_of", "rank_morphologies", "best_unflagged"]

SHIPPED_MORPHOLOGIES = ("xframe", "three_tether", "prism3", "float_and_plate", "two_tether")
#: The frequency grid of the irregular-sea powers [rad/s]: uniform, inside the BEM grid.
SEA_OMEGA = np.linspace(0.25, 4.0, 76)


def morphology_with_hydro(name: str, hydro: str) -> Morphology:
    """A shipped morphology with every float's hydro model set to ``hydro`` ("thesis" or "capytaine")."""
    if name not in SHIPPED_MORPHOLOGIES:
        raise InputError(f"unknown morphology {name!r} (shipped: {', '.join(SHIPPED_MORPHOLOGIES)})")
    doc = tomllib.loads((EXAMPLES / f"{name}.toml").read_text())["morphology"]
    for body in doc["bodies"].values():
        if body.get("kind") == "float":
            body["hydro"] = hydro
            if hydro != "thesis":
                body.pop("viscous_damping", None)  # the thesis's b_v override belongs to its formulas
    return load_morphology(doc)


def heaving_buoy_of(morph: Morphology) -> Morphology:
    """The first float of ``morph`` alone, heaving on one vertical damper from the seabed below it,
    at the same draft: with the mass it displaces (a tethered float may be lighter; alone it would
    rise), its inertia scaled with it."""
    floats = [b for b in morph.bodies.values() if b.kind == "float"]
    if not floats:
        raise InputError(f"morphology {morph.name!r} has no float")
    f = floats[0]
    depth = morph.water.depth if math.isfinite(morph.water.depth) else 100.0
    ground = Body("seabed", "ground", (), np.zeros(3))
    # floating at its draft on a damper that carries nothing at rest: the mass it displaces
    m = morph.water.rho * f.hull.volume
    scale = m / f.mass
    buoy = replace(f, dofs=(2,), name="buoy", mass=m, inertia=np.asarray(f.inertia) * scale)
    nodes = {
        "anchor": Node("anchor", "seabed", np.array([f.position[0], f.position[1], -depth])),
        "keel": Node("keel", "buoy", np.array([0.0, 0.0, -f.hull.draft])),
    }
    member = Member("pto", "generator", ("anchor", "keel"), damping=1.0e4)
    return Morphology(
        f"heaving buoy ({morph.name}'s float)",
        {"seabed": ground, "buoy": buoy},
        nodes,
        (member,),
        morph.water,
        f"the float of {morph.name} heaving alone on one damper",
        "reference device",
    )


def _codes(flags) -> list:
    return sorted({f["code"] for f in flags})


def _annual(morph: Morphology, eq, scatter, progress=None) -> dict:
    """Annual energy over ``scatter`` with one damping optimised per bin (L3), each bin with its
    flags: ``leaves_water`` (a float's significant relative heave 2σ above its draft),
    ``above_point_absorber_limit`` (above Σ_k J_k/k_k, times 3 for a float that also surges and
    pitches: the limit of (L3)'s components, J_k = ½ ρ g a_k² c_g,k), ``optimum_at_search_bound``,
    and ``incomplete_hydrodynamics`` where a dof without coefficients moves."""
    model = SpectralModel(morph, eq, SEA_OMEGA)
    floats = [b for b in morph.moving_bodies if b.kind == "float" and 2 in b.dofs]
    coords = list(eq.coordinates)
    w = morph.water
    k = np.array([float(wavenumber(om, w.depth, w.g)) for om in SEA_OMEGA])
    depth = w.depth if math.isfinite(w.depth) else 1e4
    cg = SEA_OMEGA / k * group_velocity_factor(k * depth)
    modes = {DOF_NAMES[d] for b in morph.moving_bodies if b.kind == "float" for d in b.dofs}
    factor = 1.0 if modes <= {"heave"} else 3.0
    energy = flagged = 0.0
    bins = []
    for i, hm0 in enumerate(scatter.hm0.values):
        for j, te in enumerate(scatter.te.values):
            p_ij = float(scatter.values[i, j])
            if p_ij <= 0:
                continue
            a2 = sea_amplitudes_squared(SEA_OMEGA, float(hm0), float(te))
            c, power, edge = model.optimal_common(a2)
            xi = model.unit_response(np.full(len(model.generators), c))
            codes = set()
            for b in floats:  # significant relative heave 2σ, σ² = Σ ½ a_k² |ξ̂_z − e^{ikx}|²
                z = xi[:, coords.index(f"{b.name}.heave")]
                rel = z - np.exp(1j * k * b.position[0])
                if 2.0 * math.sqrt(float(np.sum(0.5 * a2 * np.abs(rel) ** 2))) > b.hull.draft:
                    codes.add("leaves_water")
            limit = factor * float(np.sum(0.5 * w.rho * w.g * a2 * cg / k))
            if power > limit:
                codes.add("above_point_absorber_limit")
            if edge:
                codes.add("optimum_at_search_bound")
            rms = np.sqrt(np.sum(0.5 * a2[:, None] * np.abs(xi) ** 2, axis=0))
            if hydrodynamic_gaps(morph, model.missing, rms, coords):
                codes.add("incomplete_hydrodynamics")
            e = power * p_ij * HOURS_PER_YEAR
            energy += e
            flagged += e if codes else 0.0
            bins.append(
                {
                    "hm0_m": float(hm0),
                    "te_s": float(te),
                    "damping_N_s_per_m": c,
                    "power_W": power,
                    "point_absorber_limit_W": limit,
                    "flags": sorted(codes),
                }
            )
            if progress is not None:
                progress()
    return {
        "annual_energy_Wh": energy,
        "annual_energy_from_flagged_bins_Wh": flagged,
        "annual_energy_unflagged_Wh": energy - flagged,
        "flags": sorted({c for b in bins for c in b["flags"]}),
        "bins": bins,
    }


def _device(morph: Morphology, height: float, period: float, scatter, progress) -> dict:
    res = analyse(morph, height=height, period=period, optimal=True)
    row = {
        "device": morph.name,
        "generators": len(morph.of_kind("generator")),
        "coordinates": morph.n_coordinates,
        "bounds_W": {k: v for k, v in res.bounds.items() if k in ("point_absorber_limit", "budal_bound")},
        "point_absorber_modes": res.bounds["point_absorber_modes"],
    }
    for label, o in res.optimal.items():
        row[label] = {
            "mean_absorbed_power": o["mean_absorbed_power"],
            "damping_N_s_per_m": o["damping_N_s_per_m"],
            "flags": _codes(o["flags"]),
        }
    if scatter is not None:
        row["scatter"] = _annual(morph, res.equilibrium, scatter, progress)
    return row


def best_unflagged(rows: list, key: str = "per_generator") -> dict | None:
    """The morphology that gains most over the heaving buoy of its own float at ``key`` ("common"
    or "per_generator"), among those whose result and whose buoy's carry no flag (floats differ in
    size, so powers are compared through that ratio); None when none qualifies."""
    clean = [
        r
        for r in rows
        if r.get("kind") == "morphology" and "ratio_to_heaving_buoy" in r[key] and not r[key]["ratio_flags"]
    ]
    return max(clean, key=lambda r: r[key]["ratio_to_heaving_buoy"]) if clean else None


def rank_morphologies(
    names=SHIPPED_MORPHOLOGIES,
    *,
    hydro: str = "capytaine",
    height: float = 0.6,
    period: float = 6.0,
    scatter=None,
    progress=None,
) -> dict:
    """Rank ``names`` (shipped names, whose floats get ``hydro``, or :class:`Morphology` objects
    taken as they are) against the heaving buoys of their floats (module docstring).

    ``scatter``: a path to a scatter CSV (``"isla_fuerte"``: the bundled one), the probabilities
    :func:`wavegrity.studies.power_matrix.read_scatter` gives, or None for none.
    ``progress()``: called once per device and per scatter bin. Returns ``{"devices": [...],
    "best": {...}, "hydro", "sea"}`` with every number's flags; SI units in the keys.
    """
    if hydro not in ("thesis", "capytaine"):
        raise InputError(f"hydro must be 'thesis' or 'capytaine', got {hydro!r}")
    for name, value in (("height", height), ("period", period)):
        if not (isinstance(value, (int, float)) and math.isfinite(value) and value > 0):
            raise InputError(f"{name} must be > 0, got {value!r}")
    if isinstance(scatter, str) and scatter == "isla_fuerte":
        scatter = EXAMPLES / "isla_fuerte_scatter.csv"
    sc = scatter if scatter is None or isinstance(scatter, xr.DataArray) else read_scatter(scatter)
    rows = []
    for name in names:
        morph = name if isinstance(name, Morphology) else morphology_with_hydro(name, hydro)
        name = morph.name
        for device in (morph, heaving_buoy_of(morph)):
            row = _device(device, height, period, sc, progress)
            row["morphology"] = name
            row["kind"] = "morphology" if device is morph else "heaving buoy"
            rows.append(row)
            if progress is not None:
                progress()
    for i in range(0, len(rows), 2):  # a morphology against the heaving buoy of its float
        morph_row, buoy_row = rows[i], rows[i + 1]
        for key in ("common", "per_generator"):
            p_m, p_b = morph_row[key]["mean_absorbed_power"], buoy_row[key]["mean_absorbed_power"]
            morph_row[key]["ratio_to_heaving_buoy"] = p_m / p_b if p_b > 0 else math.nan
            morph_row[key]["ratio_flags"] = sorted(set(morph_row[key]["flags"]) | set(buoy_row[key]["flags"]))
        if "scatter" in morph_row:
            sm, sb = morph_row["scatter"], buoy_row["scatter"]
            e_m, e_b = sm["annual_energy_Wh"], sb["annual_energy_Wh"]
            sm["ratio_to_heaving_buoy"] = e_m / e_b if e_b > 0 else math.nan
            sm["ratio_flags"] = sorted(set(sm["flags"]) | set(sb["flags"]))
    best = {key: best_unflagged(rows, key) for key in ("common", "per_generator")}
    return {
        "hydro": hydro,
        "sea": {
            "height_m": height,
            "period_s": period,
            "scatter": None if sc is None else sc.attrs.get("source", "given"),
        },
        "devices": rows,
        "best_unflagged": {k: (None if v is None else v["device"]) for k, v in best.items()},
        "units": {"mean_absorbed_power": "W", "damping_N_s_per_m": "N*s/m", "ratio_to_heaving_buoy": "1"},
    }
