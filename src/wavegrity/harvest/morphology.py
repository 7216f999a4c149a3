"""What a morphology harvests: one call for the analysis with its bounds and flags, and the optimal resistive PTO.

:func:`analyse` finds the still-water equilibrium (S1) and its stability (S2), the natural
periods, and in a regular wave of height H and period T the linear response (L1): the mean
power each generator absorbs (L2), the amplitudes of the member lengths and tensions, and the
flags that say where the linear result does not hold or is above a physical bound:

- ``above_point_absorber_limit``: above J λ/2π (heave only) or 3 J λ/2π (surge, heave, pitch);
- ``above_budal_bound``: above (π/4) ρ g H V / T, V the floats' total volume;
- ``leaves_water`` / ``submerged``: a float's heave amplitude relative to the wave above its
  draft / freeboard;
- ``slack_tie``: a string slack at the equilibrium, or whose tension amplitude exceeds its mean
  (it would go slack in the motion: the linearisation does not hold);
- ``tie_breaking_load``: mean plus amplitude above a string's breaking load;
- ``end_stop_contact``: a generator's length leaves its stroke;
- ``incomplete_hydrodynamics``: a body moves in a dof its hydro model gives no coefficients for.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace

import numpy as np

from .. import flags as _flags
from ..dynamics.morphology import LinearResponse, Modes, linear_response, member_damping, natural_modes, water_system
from ..dynamics.morphology.linear import impedance
from ..errors import InputError
from ..mechanism.morphology.description import DOF_NAMES, Morphology
from ..mechanism.morphology.kinematics import member_geometry
from ..mechanism.morphology.statics import Equilibrium, equilibrium
from ..waves.dispersion import wavelength, wavenumber
from ..waves.energy import wave_power
from ..waves.regular import check_breaking
from ..waves.spectra import jonswap, peak_period_from_energy_period
from .bounds import budal_upper_bound, point_absorber_limit

__all__ = [
    "MorphologyAnalysis",
    "analyse",
    "OptimalDamping",
    "optimal_damping",
    "SpectralModel",
    "sea_amplitudes_squared",
    "hydrodynamic_gaps",
]


@dataclass(frozen=True)
class MorphologyAnalysis:
    """The result of :func:`analyse` (SI). ``flags`` is a list of ``{"code", "message"}``."""

    morphology: Morphology
    equilibrium: Equilibrium
    modes: Modes
    response: LinearResponse | None = None
    wave: dict = field(default_factory=dict)
    bounds: dict = field(default_factory=dict)
    member_amplitude: dict = field(default_factory=dict)
    tension_amplitude: dict = field(default_factory=dict)
    absorbed_by_member: dict = field(default_factory=dict)
    flags: list = field(default_factory=list)
    optimal: dict = field(default_factory=dict)

    def as_dict(self) -> dict:
        """Plain numbers, for JSON (SI; keys carry their units)."""
        out = {
            "morphology": self.morphology.name,
            "coordinates": list(self.equilibrium.coordinates),
            "equilibrium": self.equilibrium.as_dict(),
            "natural_periods_s": dict(
                zip([f"mode {i + 1} ({d})" for i, d in enumerate(self.modes.dominant)], self.modes.period.tolist())
            ),
            "flags": self.flags,
        }
        # the modes whose dominant dof has no added mass in the hydro model (sway, roll, yaw)
        bare = [
            f"mode {i + 1} ({d})"
            for i, d in enumerate(self.modes.dominant)
            if d.split(".")[1] in ("sway", "roll", "yaw")
        ]
        if bare:
            out["natural_periods_without_added_mass"] = bare
        if self.response is not None:
            out.update(
                {
                    "wave": self.wave,
                    "mean_absorbed_power": float(self.response.absorbed_power[0]),
                    "mean_absorbed_power_by_member": self.absorbed_by_member,
                    "mean_excitation_power": float(self.response.excitation_power[0]),
                    "bounds_W": self.bounds,
                    "motion_amplitude": {
                        c: float(abs(a))
                        for c, a in zip(self.response.coordinates, self.response.rao[0] * self.response.amplitude)
                    },
                    "member_length_amplitude_m": self.member_amplitude,
                    "member_tension_amplitude_N": self.tension_amplitude,
                }
            )
        if self.optimal:
            out["optimal_resistive_pto"] = self.optimal
        out["units"] = {
            "mean_absorbed_power": "W",
            "mean_absorbed_power_by_member": "W",
            "mean_excitation_power": "W",
            "motion_amplitude": "m (translations), rad (rotations)",
        }
        return out


def _wave_bounds(morph: Morphology, height: float, period: float, modes_present: set) -> dict:
    w = morph.water
    depth = w.depth if math.isfinite(w.depth) else 1e4
    lam = float(wavelength(period, depth, w.g))
    j = float(wave_power(height, period, depth, w.rho, w.g))
    volume = sum(b.hull.length * b.hull.beam * b.hull.height for b in morph.bodies.values() if b.hull is not None)
    kind = "heave" if modes_present <= {"heave"} else "all"
    out = {
        "wave_power_per_metre_W_per_m": j,
        "wavelength_m": lam,
        "point_absorber_limit": float(point_absorber_limit(j, lam, kind)),
        "point_absorber_modes": "heave" if kind == "heave" else "surge, heave, pitch",
    }
    if volume > 0:
        out["budal_bound"] = float(budal_upper_bound(height, period, volume, w.rho, w.g))
    return out


#: The largest heave offset of a float's equilibrium from its drawn draft, as a fraction of the draft.
DRAFT_TOLERANCE = 0.1


def _equilibrium_flags(morph: Morphology, eq) -> list:
    """Slack strings at rest, and floats whose equilibrium is not at the draft they are described at."""
    flags = []
    if eq.slack:
        flags.append(_flags.flag("slack_tie", f"slack at the equilibrium: {', '.join(eq.slack)}"))
    coords = list(eq.coordinates)
    for b in morph.moving_bodies:
        if b.kind != "float" or 2 not in b.dofs:
            continue
        dz = float(eq.q[coords.index(f"{b.name}.heave")])
        h = b.hull
        if abs(dz) > DRAFT_TOLERANCE * h.draft:
            flags.append(
                _flags.flag(
                    "draft_mismatch",
                    f"float {b.name}: at rest {abs(dz):.3g} m {'above' if dz > 0 else 'below'} its described draft of {h.draft:g} m",
                )
            )
        if dz > h.draft:
            flags.append(_flags.flag("leaves_water", f"float {b.name}: out of the water at rest (heave {dz:.3g} m)"))
        if -dz > h.height - h.draft:
            flags.append(_flags.flag("submerged", f"float {b.name}: under water at rest (heave {dz:.3g} m)"))
    return flags


def hydrodynamic_gaps(morph: Morphology, missing, motion, coords) -> list:
    """The entries of ``missing`` that matter for this response: a float's dof without coefficients
    counts only if it moves (a morphology symmetric about the x-z plane in head seas keeps its
    sway, roll and yaw at rest, and the result is then complete); any other gap always counts."""
    scale = float(np.max(np.abs(motion))) if motion.size else 0.0
    out = []
    for entry in missing:
        body, _, what = entry.partition(": ")
        dof = what.split(" ")[0]
        name = f"{body}.{dof}"
        if dof in DOF_NAMES and name in coords and abs(motion[coords.index(name)]) <= 1e-9 * scale:
            continue
        out.append(entry)
    return out


def analyse(
    morph: Morphology,
    *,
    height: float | None = None,
    period: float | None = None,
    heading: float = 0.0,
    matrices=None,
    optimal: bool = False,
    allow_breaking: bool = False,
) -> MorphologyAnalysis:
    """Equilibrium, stability, modes and (with ``height`` H [m] and ``period`` T [s]) the linear
    response in a regular wave from ``heading`` [rad], with bounds and flags. With ``optimal``,
    also the optimal resistive PTO (:func:`.linear.optimal_damping`), one damping for all
    generators and one per generator, each with its own flags (bounds, search bound). A wave past
    a breaking limit is refused unless ``allow_breaking`` (:func:`wavegrity.waves.regular.check_breaking`)."""
    if (height is None) != (period is None):
        raise InputError("give both height and period for a wave, or neither")
    eq = equilibrium(morph, loads=water_system(morph, None, matrices=matrices))
    modes = natural_modes(morph, eq, heading=heading, matrices=matrices)
    flags = _equilibrium_flags(morph, eq)
    if height is None:
        return MorphologyAnalysis(morph, eq, modes, flags=flags)
    for name, value in (("height", height), ("period", period)):
        if not (isinstance(value, (int, float)) and math.isfinite(value) and value > 0):
            raise InputError(f"{name} must be > 0, got {value!r}")
    depth = morph.water.depth if math.isfinite(morph.water.depth) else 1e4
    check_breaking(float(height), float(wavelength(period, depth, morph.water.g)), morph.water.depth, allow_breaking)
    omega = 2 * math.pi / period
    amp = 0.5 * height
    resp = linear_response(morph, eq, [omega], amp, heading=heading, matrices=matrices)
    motion = resp.rao[0] * amp
    geo = member_geometry(morph, eq.q)
    dl = geo.jacobian @ motion  # complex member length amplitudes
    by_member, amp_l, amp_t = {}, {}, {}
    for i, m in enumerate(morph.members):
        amp_l[m.name] = float(abs(dl[i]))
        taut = not (m.kind == "string" and m.name in eq.slack)
        dt = (m.stiffness - 1j * omega * m.damping) * dl[i] if taut else 0.0
        amp_t[m.name] = float(abs(dt))
        if m.kind == "generator":
            by_member[m.name] = float(0.5 * omega**2 * m.damping * abs(dl[i]) ** 2)
        mean_t = eq.tension[m.name]
        if m.kind == "string" and taut and amp_t[m.name] > mean_t:
            flags.append(
                _flags.flag(
                    "slack_tie",
                    f"string {m.name}: tension amplitude {amp_t[m.name]:.4g} N above its mean {mean_t:.4g} N: "
                    "it goes slack in the motion (the linear response does not hold)",
                )
            )
        if m.kind == "string" and mean_t + amp_t[m.name] > m.breaking_load:
            flags.append(
                _flags.flag(
                    "tie_breaking_load",
                    f"string {m.name}: peak tension {mean_t + amp_t[m.name]:.4g} N above its breaking load {m.breaking_load:.4g} N",
                )
            )
        if m.kind == "generator" and m.end_stop_stiffness > 0:
            lo, hi = m.stroke
            ln = eq.length[m.name]
            if ln - amp_l[m.name] < lo or ln + amp_l[m.name] > hi:
                flags.append(
                    _flags.flag(
                        "end_stop_contact",
                        f"generator {m.name}: length {ln:.4g} ± {amp_l[m.name]:.3g} m leaves its stroke [{lo:g}, {hi:g}] m",
                    )
                )
    # floats: heave relative to the incident wave at the reference point
    w = morph.water
    depth = w.depth if math.isfinite(w.depth) else 1e4
    k = float(wavenumber(omega, depth, w.g))
    coords = list(eq.coordinates)
    modes_present = set()
    for b in morph.moving_bodies:
        if b.kind != "float":
            continue
        modes_present |= {DOF_NAMES[d] for d in b.dofs if d in (0, 2, 4)}
        if 2 not in b.dofs:
            continue
        z = motion[coords.index(f"{b.name}.heave")]
        eta = amp * np.exp(1j * k * (b.position[0] * math.cos(heading) + b.position[1] * math.sin(heading)))
        rel = float(abs(z - eta))
        h = b.hull
        if rel > h.draft:
            flags.append(
                _flags.flag("leaves_water", f"float {b.name}: relative heave {rel:.3g} m above its draft {h.draft:g} m")
            )
        if rel > h.height - h.draft:
            flags.append(
                _flags.flag(
                    "submerged",
                    f"float {b.name}: relative heave {rel:.3g} m above its freeboard {h.height - h.draft:g} m",
                )
            )
    bounds = _wave_bounds(morph, height, period, modes_present or {"heave"})
    p = float(resp.absorbed_power[0])
    if p > bounds["point_absorber_limit"]:
        flags.append(
            _flags.flag(
                "above_point_absorber_limit",
                f"{p:.4g} W above the point-absorber limit {bounds['point_absorber_limit']:.4g} W ({bounds['point_absorber_modes']})",
            )
        )
    if "budal_bound" in bounds and p > bounds["budal_bound"]:
        flags.append(_flags.flag("above_budal_bound", f"{p:.4g} W above Budal's bound {bounds['budal_bound']:.4g} W"))
    gaps = hydrodynamic_gaps(morph, resp.missing, motion, list(eq.coordinates))
    if gaps:
        flags.append(_flags.flag("incomplete_hydrodynamics", "no coefficients for " + "; ".join(gaps)))
    wave = {"height_m": float(height), "period_s": float(period), "heading_rad": float(heading)}
    best = {}
    if optimal:
        for label, common in (("common", True), ("per_generator", False)):
            o = optimal_damping(morph, eq, omega, amp, common=common, heading=heading, matrices=matrices)
            tuned = morph.with_members(**{k: replace(morph.member(k), damping=v) for k, v in o.damping.items()})
            # the optimum's own motion flags (leaves the water, slack strings, strokes, bounds)
            fl = analyse(
                tuned, height=height, period=period, heading=heading, matrices=matrices, allow_breaking=allow_breaking
            ).flags
            if o.at_bound:
                fl.append(
                    _flags.flag(
                        "optimum_at_search_bound",
                        f"the damping of {', '.join(o.at_bound)} lies at the search bound {o.bounds} N·s/m",
                    )
                )
            best[label] = {"damping_N_s_per_m": o.damping, "mean_absorbed_power": o.absorbed_power, "flags": fl}
    return MorphologyAnalysis(morph, eq, modes, resp, wave, bounds, amp_l, amp_t, by_member, flags, best)


@dataclass(frozen=True)
class OptimalDamping:
    """The resistive PTO (a damper on each generator) that maximises (L2) at one frequency:
    ``damping`` per generator [N·s/m], ``absorbed_power`` [W], ``at_bound`` the generators whose
    optimum lies on the search bound (the true optimum may lie outside), ``common`` whether one
    damping was shared by all generators."""

    damping: dict
    absorbed_power: float
    at_bound: tuple
    common: bool
    bounds: tuple


def optimal_damping(
    morph: Morphology,
    equilibrium,
    omega: float,
    amplitude: float,
    *,
    common: bool = False,
    bounds: tuple = (10.0, 1e7),
    heading: float = 0.0,
    matrices=None,
) -> OptimalDamping:
    """Maximise the linear absorbed power (L2) over the generators' dampers at ``omega`` [rad/s]
    for a wave of ``amplitude`` [m]: one damping per generator, or one for all (``common``),
    searched on log c in ``bounds`` [N·s/m] by scipy's L-BFGS-B from several starts.

    The stiffness, mass and excitation do not depend on the dampers; the members' other damping
    (strings, struts) is kept as described.
    """
    from scipy.optimize import minimize  # scipy.optimize: 0.2 s of import, only where used

    lo, hi = (float(b) for b in bounds)
    if not (0 < lo < hi and math.isfinite(hi)):
        raise InputError(f"bounds must be 0 < low < high [N·s/m], got {bounds!r}")
    gens = list(morph.of_kind("generator"))
    if not gens:
        raise InputError(f"morphology {morph.name!r} has no generator to optimise")
    # one frequency, one component: (L3) is (L2) of this wave
    model = SpectralModel(morph, equilibrium, [float(omega)], heading=heading, matrices=matrices)
    a2 = np.array([float(amplitude) ** 2])
    scale = max(1.0, float(np.max(np.abs(amplitude * model.excitation))))

    def power(c):
        return model.power(c, a2)

    n = 1 if common else len(gens)

    def expand(x):
        c = 10.0 ** np.asarray(x, float)
        return np.full(len(gens), c[0]) if common else c

    box = [(math.log10(lo), math.log10(hi))] * n
    best = None
    for start in np.linspace(math.log10(lo) + 0.5, math.log10(hi) - 0.5, 5):
        res = minimize(lambda x: -power(expand(x)) / scale, np.full(n, start), bounds=box, method="L-BFGS-B")
        if best is None or res.fun < best.fun:
            best = res
    c = expand(best.x)
    edge = [
        morph.members[g].name
        for g, x in zip(gens, np.broadcast_to(best.x, (len(gens),)))
        if x <= box[0][0] + 1e-3 or x >= box[0][1] - 1e-3
    ]
    return OptimalDamping(
        {morph.members[g].name: float(v) for g, v in zip(gens, c)}, power(c), tuple(edge), bool(common), (lo, hi)
    )


class SpectralModel:
    """The linearised morphology (L1) tabulated on a frequency grid, for powers in irregular seas.

    Built once per morphology and equilibrium: per ω_k of ``omega`` [rad/s] the impedance without
    the generators' dampers, the excitation per metre of amplitude, the generators' Jacobian
    rows. A sea of component amplitudes a_k then gives, for dampers c_g,

        P = Σ_k ½ ω_k² a_k² Σ_g c_g |∂l_g/∂q · ξ̂_k|²,  ξ̂_k = Z(ω_k, c)⁻¹ X(ω_k)              (L3)

    (linear superposition of (L2); a_k² = 2 S(f_k) Δf).
    """

    def __init__(self, morph: Morphology, equilibrium, omega, *, heading: float = 0.0, matrices=None):
        self.morph = morph
        self.omega = np.asarray(omega, float)
        geo = member_geometry(morph, equilibrium.q)
        gens = list(morph.of_kind("generator"))
        if not gens:
            raise InputError(f"morphology {morph.name!r} has no generator")
        self.generators = tuple(morph.members[g].name for g in gens)
        self.rows = geo.jacobian[gens]
        b_members = member_damping(morph, equilibrium.q, equilibrium.slack, generators=False)
        n = morph.n_coordinates
        self.base = np.empty((self.omega.size, n, n), complex)
        self.excitation = np.empty((self.omega.size, n), complex)
        missing = set()
        for k, w in enumerate(self.omega):
            ws = water_system(morph, float(w), heading, matrices)
            missing.update(ws.missing)
            self.base[k] = impedance(ws, float(w), equilibrium.stiffness, b_members)
            self.excitation[k] = ws.excitation
        self.missing = tuple(sorted(missing))

    def unit_response(self, damping) -> np.ndarray:
        """ξ̂ (ω, n) per metre of amplitude with generator dampers ``damping`` (g,) [N·s/m]."""
        c = np.asarray(damping, float)
        z = self.base - 1j * self.omega[:, None, None] * (self.rows.T @ (c[:, None] * self.rows))[None]
        return np.linalg.solve(z, self.excitation[..., None])[..., 0]

    def power(self, damping, amplitude_squared) -> float:
        """(L3) [W] for dampers ``damping`` [N·s/m] and component amplitudes² a_k² [m²]."""
        c = np.asarray(damping, float)
        xi = self.unit_response(c)
        per = 0.5 * self.omega**2 * np.sum(c[None] * np.abs(xi @ self.rows.T) ** 2, axis=1)
        return float(np.sum(per * amplitude_squared))

    def optimal_common(self, amplitude_squared, bounds=(10.0, 1e7)) -> tuple[float, float, bool]:
        """The one damping for every generator that maximises (L3): (c [N·s/m], P [W], at bound)."""
        from scipy.optimize import minimize_scalar  # scipy.optimize: 0.2 s of import, only where used

        g = len(self.generators)
        lo, hi = math.log10(bounds[0]), math.log10(bounds[1])
        res = minimize_scalar(
            lambda x: -self.power(np.full(g, 10.0**x), amplitude_squared), bounds=(lo, hi), method="bounded"
        )
        c = 10.0 ** float(res.x)
        return c, self.power(np.full(g, c), amplitude_squared), bool(res.x <= lo + 1e-3 or res.x >= hi - 1e-3)


def sea_amplitudes_squared(omega, hm0: float, te: float, gamma: float = 1.0) -> np.ndarray:
    """a_k² = 2 S(f_k) Δf [m²] of a JONSWAP sea (γ = 1: Pierson–Moskowitz) with significant height
    ``hm0`` [m] and energy period ``te`` [s] on the frequency grid ``omega`` [rad/s] (uniform)."""
    omega = np.asarray(omega, float)
    f = omega / (2 * math.pi)
    df = float(f[1] - f[0])
    tp = float(peak_period_from_energy_period(te, gamma))
    s = jonswap(f, hm0, tp, gamma)
    return 2.0 * np.asarray(s, float) * df
