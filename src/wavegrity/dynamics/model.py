"""From a case to the parameters of the equations of motion (no integration here).

:func:`system_parameters` takes the case's hydrodynamic model (``[hydro]
model``: the thesis's formulas, a Capytaine BEM run, or a Capytaine file;
:func:`case_hydro_dataset`), forms the matrices of :mod:`.equations` in the
thesis's coordinates (x, z, θ), applies the case's explicit
``[coefficients]`` overrides, and packs the parameter vector, the
excitation components and, with radiation memory (Cummins), the fitted
radiation modes. :func:`initial_state` gives the rest pose (or the static
equilibrium).

Two radiation treatments:

- ``memory = "constant"`` (the thesis's, and the only one for the thesis
  model): A(ω) and B(ω) held at the wave frequency (T_p for irregular
  seas). Exact for the steady state in a regular wave.
- ``memory = "cummins"`` (default for BEM models): M + A∞ and the
  convolution of K(t) with the velocity, through a fitted sum of modes
  (:mod:`wavegrity.hydro.radiation`); right for transients and irregular
  seas.

Large motions (docs/large-motions.md): ``[hydro] hydrostatics = "nonlinear"``
zeroes the hydrostatic stiffness (mooring lines stay) and sets the box, its
centre of gravity and mass for the body-exact hydrostatics and the weight;
``froude_krylov = "nonlinear"`` leaves only the diffraction force in the
excitation components (BEM: the dataset's ``diffraction_force``; thesis:
its excitation minus the box's linear Froude–Krylov force,
:func:`wavegrity.hydro.nonlinear.linear_froude_krylov`). Generator (or heave)
end stops and tie breaking loads come from ``[pto]`` and ``[ties]``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from functools import lru_cache

import numpy as np
import xarray as xr

from ..cases import Case
from ..errors import InputError, SolutionError
from ..hydro import RectangularFloat, bem, float_coefficients
from ..hydro.dataset import (
    THESIS_SIGN,
    ModelMatrices,
    _interp_omega,
    coefficients_at,
    model_matrices,
    read_hydro_file,
    thesis_dataset,
)
from ..hydro.nonlinear import linear_froude_krylov, subdivisions
from ..hydro.radiation import fit_radiation_modes
from ..hydro.rectangular_float import drag_damping_coefficient, linearised_viscous_damping
from ..mechanism import XFrame, reverse_position
from ..waves import RegularWave, spectra
from ..waves.dispersion import group_velocity, wavenumber
from ..waves.irregular import components_from_spectrum
from ..waves.regular import check_sea_breaking
from . import equations as eq
from .heave_steady_state import heave_steady_state

__all__ = [
    "ModelParameters",
    "IrregularSea",
    "sea_state",
    "system_parameters",
    "initial_state",
    "static_equilibrium",
    "DOFS",
    "case_hydro_dataset",
    "LOCKED",
]

#: Names of the degrees of freedom of each system (as reported in results).
DOFS = {"heave": ("heave",), "float": ("surge", "heave", "pitch"), "tensegrity": ("surge", "heave", "pitch")}
#: Which of (x, z, θ) each system integrates.
ACTIVE = {"heave": (1,), "float": (0, 1, 2), "tensegrity": (0, 1, 2)}
LOCKED = {k: tuple(i for i in range(3) if i not in v) for k, v in ACTIVE.items()}


@dataclass(frozen=True)
class ModelParameters:
    """Everything the kernel needs for one configuration, and what it was computed from.

    ``vector`` follows :data:`.equations.PARAMS`; ``harmonics`` (n_comp, 9) the excitation
    components; ``modes`` (n_modes, 6) the radiation modes (none without memory);
    ``coefficients`` names the hydrodynamic coefficients at the wave frequency (SI) and
    ``overridden`` those the case set explicitly; ``matrices`` the model-coordinate matrices.
    """

    system: str
    vector: np.ndarray
    harmonics: np.ndarray
    modes: np.ndarray
    wave: RegularWave
    coefficients: dict
    overridden: tuple
    sea: object = None  # IrregularSea, for irregular waves
    hydro_model: str = "thesis"
    memory: bool = False
    matrices: ModelMatrices | None = None
    radiation: dict = field(default_factory=dict)
    draft: float = float("inf")

    def named(self) -> dict:
        return dict(zip(eq.PARAMS, map(float, self.vector)))

    @property
    def n_state(self) -> int:
        return eq.n_state(self.modes.shape[0])


@dataclass(frozen=True)
class IrregularSea:
    """An irregular sea: its spectrum and its discrete components (the excitation of each is formed
    from the hydrodynamic model's X(ω) by :func:`system_parameters`)."""

    frequency: np.ndarray  # [Hz]
    density: np.ndarray  # [m²/Hz]
    components: object  # WaveComponents
    hm0: float
    tp: float
    te: float
    energy_flux: float  # J at the depth [W/m]


def sea_state(case: Case):
    """(wave, sea): the regular wave of the case, or for an irregular sea the equivalent regular wave
    (T = T_p, H = H_m0/√2, the regular wave of the same energy) at which the frequency-dependent
    coefficients are evaluated, and the :class:`IrregularSea`."""

    w = case["wave"]
    if w["type"] == "regular":
        return RegularWave(
            w["height"], w["period"], w["depth"], w["rho"], w["g"], allow_breaking=w["allow_breaking"]
        ), None
    if w["type"] == "spectrum_file":
        f, dens = spectra.read_spectrum_csv(w["spectrum_file"])
        tp = spectra.peak_period(f, dens)
        if w["fmin"] is not None or w["fmax"] is not None or f.size > 1:
            lo = w["fmin"] if w["fmin"] is not None else f[0]
            hi = w["fmax"] if w["fmax"] is not None else f[-1]
            if f.size > 1 and not np.allclose(np.diff(f), np.diff(f).mean(), rtol=1e-9):
                grid = np.linspace(lo, hi, w["n_frequencies"])
                dens = np.interp(grid, f, dens, left=0.0, right=0.0)
                f = grid
        df = None if f.size > 1 else (w["fmax"] - w["fmin"] if (w["fmin"] and w["fmax"]) else None)
        if f.size == 1 and df is None:
            raise InputError("a one-line spectrum file needs wave.fmin and wave.fmax around its line (the bin edges)")
        # the breaking limits of a parametric sea, for the file's H_m0 and T_p (docs/irregular-seas.md)
        hm0 = 4.0 * math.sqrt(dens[0] * df) if f.size == 1 else float(spectra.significant_height(f, dens))
        if hm0 > 0.0:
            check_sea_breaking(hm0, tp, w["depth"], w["g"], w["allow_breaking"])
    else:
        gamma = w["gamma"] if w["type"] == "jonswap" else 1.0
        tp = w["tp"] if w["tp"] is not None else float(spectra.peak_period_from_energy_period(w["te"], gamma))
        lo = w["fmin"] if w["fmin"] is not None else 0.5 / tp
        hi = w["fmax"] if w["fmax"] is not None else 3.0 / tp
        # Whole multiples of Δf, so that the synthesised series repeats exactly after 1/Δf.
        df_grid = (hi - lo) / max(w["n_frequencies"] - 1, 1)
        f = (round(lo / df_grid) + np.arange(w["n_frequencies"])) * df_grid
        dens = (
            spectra.jonswap(f, w["hm0"], tp, gamma)
            if w["type"] == "jonswap"
            else spectra.pierson_moskowitz(f, w["hm0"], tp)
        )
        df = None
    comps = components_from_spectrum(f, dens, w["seed"], df=df)
    m0 = float(np.sum(dens) * comps.df)
    hm0 = 4 * math.sqrt(m0)
    te = float(np.sum(dens / f) * comps.df) / m0 if m0 > 0 else float("nan")
    if not m0 > 0:
        raise InputError("the spectrum has no energy (all densities zero)")
    wave = RegularWave(hm0 / math.sqrt(2.0), tp, w["depth"], w["rho"], w["g"], allow_breaking=True)

    flux = float(
        w["rho"] * w["g"] * np.sum(dens * group_velocity(comps.omega, w["depth"], w["g"])) * comps.df
    )  # J = ρ g Σ S c_g Δf
    return wave, IrregularSea(f, dens, comps, hm0, tp, te, flux)


def _compute_hydro(case: Case, pto_damping: float):
    w, f = case["wave"], case["float"]
    wave, sea = sea_state(case)
    body = RectangularFloat(f["length"], f["beam"], f["height"], f["draft"])
    fc = float_coefficients(body, wave, km=f["km"], ki=f["ki"], cd=f["cd"])
    coeffs = fc.as_dict()
    over = {k: v for k, v in case["coefficients"].items() if v is not None}
    coeffs.update(over)
    quadratic = f["viscous"] == "quadratic"
    coeffs.setdefault("drag_heave", fc.drag_coefficient_heave if quadratic else 0.0)  # (2-60)
    coeffs.setdefault(
        "drag_surge", drag_damping_coefficient(f["beam"] * f["draft"], f["cd_surge"], w["rho"]) if quadratic else 0.0
    )
    if quadratic:
        # The drag is in the equations themselves (2-52, N = 1): no linearised term on top.
        coeffs.setdefault("viscous_damping_heave", 0.0)
        coeffs.setdefault("viscous_damping_surge", 0.0)
    if "viscous_damping_heave" not in coeffs:
        # (2-61) needs the heave amplitude: take the frequency-domain steady state of the float
        # in heave alone (2-67 with 2-61), with the coefficients as overridden.
        fc2 = type(fc)(**{k: coeffs[k] for k in fc.as_dict()})
        steady = heave_steady_state(
            fc2,
            wave.height,
            wave.depth,
            body.beam,
            pto_damping=pto_damping,
            n_lines=case["mooring"]["lines"],
            mooring_stiffness=case["mooring"]["stiffness"],
            rho=wave.rho,
            g=wave.g,
        )
        coeffs["viscous_damping_heave"] = float(
            linearised_viscous_damping(fc.drag_coefficient_heave, wave.angular_frequency, steady.amplitude)
        )
    if "viscous_damping_surge" not in coeffs:
        coeffs["viscous_damping_surge"] = coeffs["viscous_damping_heave"]  # as Table 4-2 sets b_vx = b_vz
    return wave, body, coeffs, tuple(sorted(over)), sea


# ---------------------------------------------------------------- hydrodynamic datasets

_DATASETS: dict = {}
_FITS: dict = {}


def _geometry_key(case: Case) -> tuple:
    f, w, h = case["float"], case["wave"], case["hydro"]
    return (
        f["length"],
        f["beam"],
        f["height"],
        f["draft"],
        w["depth"],
        w["rho"],
        w["g"],
        _center_x(case),
        h["cog_z"],
        h["model"],
        h["file"],
        h["mesh_file"],
        h["mesh_resolution"],
        h["omega_min"],
        h["omega_max"],
        h["n_frequencies"],
        case["coefficients"]["pitch_inertia"],
        case["coefficients"]["mass"],
    )


def _center_x(case: Case) -> float:
    """x of the float's waterplane centre from the reference point [m] (tensegrity: p, offset by Lpxz − L/2)."""
    if case.system != "tensegrity":
        return 0.0
    lp = case["mechanism"]["point_offset"]
    return 0.0 if lp is None else lp - 0.5 * case["float"]["length"]


def frequency_grid(case: Case) -> np.ndarray:
    """The case's BEM frequency grid [rad/s] (``[hydro] omega_min, omega_max, n_frequencies``)."""
    h = case["hydro"]
    return np.linspace(h["omega_min"], h["omega_max"], h["n_frequencies"])


def _with_frequency(case: Case, ds, omega: float):
    """``ds`` with the exact BEM solution at ``omega`` [rad/s] merged in (a one-frequency run,
    cached like any other), so that a regular wave never relies on interpolation."""
    om = ds.omega.values
    if np.any(np.isclose(om, omega, rtol=1e-12)) or case["hydro"]["model"] != "capytaine" or not om[0] < omega < om[-1]:
        return ds

    one = case_hydro_dataset(case, [omega])
    keep = [v for v in ds.data_vars if "omega" in ds[v].dims]
    merged = xr.concat([ds[keep], one[keep]], dim="omega").sortby("omega")
    out = ds.drop_dims("omega").merge(merged, compat="override", join="outer")
    out.attrs = dict(ds.attrs)
    return out


def case_hydro_dataset(case: Case, omega=None):
    """The hydrodynamic dataset of the case's model (see :mod:`wavegrity.hydro.dataset`).

    ``thesis``: the formulas on ``omega`` (default: the case's grid); ``capytaine``: a BEM
    run on ``omega`` or the case's grid (cached on disk); ``file``: the file's own grid.
    Memoised in the process on everything that determines it.
    """
    h, f, w = case["hydro"], case["float"], case["wave"]
    model = h["model"]
    if model == "thesis":
        om = frequency_grid(case) if omega is None else np.atleast_1d(np.asarray(omega, float))
        body = RectangularFloat(f["length"], f["beam"], f["height"], f["draft"])
        km = f["km"] if f["km"] is not None else body.km()
        ki = f["ki"] if f["ki"] is not None else body.ki()
        return thesis_dataset(f["length"], f["beam"], f["height"], f["draft"], om, w["depth"], km, ki, w["rho"], w["g"])
    om_req = None if omega is None or model == "file" else tuple(np.atleast_1d(np.asarray(omega, float)).tolist())
    key = _geometry_key(case) + (om_req,)
    ds = _DATASETS.get(key)
    if ds is None:
        if model == "capytaine":
            mass = case["coefficients"]["mass"]
            iy = case["coefficients"]["pitch_inertia"]
            m = mass if mass is not None else w["rho"] * f["length"] * f["beam"] * f["draft"]
            ig = iy if iy is not None else None
            ds = bem.bem_dataset(
                f["length"],
                f["beam"],
                f["height"],
                f["draft"],
                frequency_grid(case) if om_req is None else np.array(om_req),
                w["depth"],
                rho=w["rho"],
                g=w["g"],
                center_x=_center_x(case),
                cog_z=h["cog_z"],
                mass=m,
                pitch_inertia_cog=ig,
                **({"resolution": h["mesh_resolution"]} if h["mesh_resolution"] is not None else {}),
                mesh_file=h["mesh_file"],
            )
        else:
            ds = read_hydro_file(h["file"])
            for name, val in (("rho", w["rho"]), ("g", w["g"])):
                have = float(ds.coords[name]) if name in ds.coords else float(ds.attrs.get(name, val))
                if not math.isclose(have, val, rel_tol=1e-6):
                    raise InputError(
                        f"hydro.file {h['file']} was computed with {name} = {have:g}, the case has wave.{name} = {val:g}"
                    )
            depth = (
                float(ds.coords["water_depth"])
                if "water_depth" in ds.coords
                else float(ds.attrs.get("water_depth", np.inf))
            )
            if not (
                math.isclose(depth, w["depth"], rel_tol=1e-6)
                or (np.isinf(depth) and w["depth"] > 0.5 * 9.8 * 20**2 / (2 * np.pi))
            ):
                raise InputError(
                    f"hydro.file {h['file']} was computed for water_depth = {depth:g} m, the case has wave.depth = {w['depth']:g} m"
                )
        if len(_DATASETS) > 64:
            _DATASETS.clear()
        _DATASETS[key] = ds
    return ds


def _memory(case: Case) -> bool:
    h = case["hydro"]
    if h["model"] == "thesis":
        if h["memory"] == "cummins":
            raise InputError(
                "hydro.memory = 'cummins' needs a BEM model (hydro.model = 'capytaine' or 'file'); the thesis's coefficients are constant"
            )
        return False
    return (h["memory"] or "cummins") == "cummins"


def _radiation_modes(case: Case, ds, active: tuple) -> tuple[np.ndarray, dict]:
    """Fitted radiation modes in model coordinates for the active dofs, memoised per dataset."""
    key = (_geometry_key(case), active, case["hydro"]["memory_tolerance"])
    if key not in _FITS:
        t = np.outer(THESIS_SIGN, THESIS_SIGN)
        om = ds.omega.values
        b = np.transpose(ds.radiation_damping.values, (0, 2, 1)) * t  # [ω, influenced, radiating], model signs
        a = np.transpose(ds.added_mass.values, (0, 2, 1)) * t
        ainf = ds.infinite_frequency_added_mass.values.T * t
        idx = np.array(active)
        sub = np.ix_(np.arange(om.size), idx, idx)
        bs = b[sub]
        # Couplings the body's symmetry cancels (heave–surge, heave–pitch of a box centred on the
        # rotation axis) are BEM noise of order 1e-4 of the diagonal: fit only those above 1e-3.
        peak = np.max(np.abs(bs), axis=0)
        diag = np.sqrt(np.outer(np.diag(peak), np.diag(peak)))
        pairs = [(i, j) for i in range(idx.size) for j in range(idx.size) if peak[i, j] >= 1e-3 * diag[i, j]]
        fit = fit_radiation_modes(
            om, bs, a[sub], ainf[np.ix_(idx, idx)], tol=case["hydro"]["memory_tolerance"], pairs=pairs
        )
        arr = fit.as_arrays().copy()
        if arr.size:
            arr[:, 4] = idx[arr[:, 4].astype(int)]
            arr[:, 5] = idx[arr[:, 5].astype(int)]
        fitted = fit.order > 0
        info = {
            "radiation_modes": int(arr.shape[0]),
            "radiation_pairs": ", ".join(f"{'xzt'[idx[i]]}{'xzt'[idx[j]]}" for i, j in zip(*np.nonzero(fitted))),
            "radiation_fit_error": float(np.max(fit.fit_error[fitted])) if fitted.any() else 0.0,
            "radiation_impedance_error": float(np.max(fit.impedance_error[fitted])) if fitted.any() else 0.0,
            "radiation_passivity_margin": float(fit.passivity_margin(om)),
        }
        if len(_FITS) > 64:
            _FITS.clear()
        _FITS[key] = (arr.reshape(-1, 6), info)
    arr, info = _FITS[key]
    return arr, dict(info)


# ---------------------------------------------------------------- coefficients at the wave frequency

#: [coefficients] names → (matrix, row, column) in model coordinates.
_ENTRIES = {
    "added_mass_surge": ("a", 0, 0),
    "added_mass_heave": ("a", 1, 1),
    "added_inertia_pitch": ("a", 2, 2),
    "radiation_damping_heave": ("b", 1, 1),
    "radiation_damping_pitch": ("b", 2, 2),
    "restoring_heave": ("c", 1, 1),
    "restoring_pitch": ("c", 2, 2),
    "pitch_inertia": ("m", 2, 2),
}


def _bem_coefficients(case: Case, pto_damping: float):
    """Coefficient dict (thesis names plus the couplings) and matrices at the wave frequency, for BEM models."""
    w, f = case["wave"], case["float"]
    wave, sea = sea_state(case)
    ds = case_hydro_dataset(case)
    if sea is None:
        ds = _with_frequency(case, ds, wave.angular_frequency)
    mm = model_matrices(ds, wave.angular_frequency)
    amp = 0.5 * wave.height
    c = {
        "mass": float(mm.mass[1, 1]),
        "pitch_inertia": float(mm.mass[2, 2]),
        "waterplane_area": f["length"] * f["beam"],
        "added_mass_surge": float(mm.added_mass[0, 0]),
        "added_mass_heave": float(mm.added_mass[1, 1]),
        "added_inertia_pitch": float(mm.added_mass[2, 2]),
        "added_mass_surge_pitch": float(mm.added_mass[0, 2]),
        "radiation_damping_surge": float(mm.damping[0, 0]),
        "radiation_damping_heave": float(mm.damping[1, 1]),
        "radiation_damping_pitch": float(mm.damping[2, 2]),
        "radiation_damping_surge_pitch": float(mm.damping[0, 2]),
        "restoring_heave": float(mm.stiffness[1, 1]),
        "restoring_pitch": float(mm.stiffness[2, 2]),
        "surge_force_amplitude": float(abs(mm.excitation[0]) * amp),
        "heave_force_amplitude": float(abs(mm.excitation[1]) * amp),
        "pitch_moment_amplitude": float(abs(mm.excitation[2]) * amp),
        "drag_coefficient_heave": drag_damping_coefficient(f["length"] * f["beam"], f["cd"], w["rho"]),
        "omega": wave.angular_frequency,
        "wavelength": wave.wavelength,
    }
    over = {k: v for k, v in case["coefficients"].items() if v is not None}
    c.update(over)
    quadratic = f["viscous"] == "quadratic"
    c.setdefault("drag_heave", c["drag_coefficient_heave"] if quadratic else 0.0)
    c.setdefault(
        "drag_surge", drag_damping_coefficient(f["beam"] * f["draft"], f["cd_surge"], w["rho"]) if quadratic else 0.0
    )
    if quadratic:
        c.setdefault("viscous_damping_heave", 0.0)
        c.setdefault("viscous_damping_surge", 0.0)
    if "viscous_damping_heave" not in c:
        # (2-61) at the heave amplitude of the float in heave alone on these coefficients (fixed point).
        m = case["mooring"]
        k = (
            c["restoring_heave"]
            + m["lines"] * m["stiffness"]
            + (case["pto"]["stiffness"] if case.system == "heave" else 0.0)
        )
        om = wave.angular_frequency
        bv = 0.0
        for _ in range(200):
            z = (
                abs(mm.excitation[1])
                * amp
                / abs(
                    -(om**2) * (c["mass"] + c["added_mass_heave"])
                    - 1j * om * (c["radiation_damping_heave"] + bv + pto_damping)
                    + k
                )
            )
            new = float(linearised_viscous_damping(c["drag_coefficient_heave"], om, z))
            if abs(new - bv) <= 1e-12 * max(new, 1.0):
                break
            bv = new
        c["viscous_damping_heave"] = new
    c.setdefault("viscous_damping_surge", c["viscous_damping_heave"])
    return wave, ds, mm, c, tuple(sorted(over)), sea


def _hydro(case: Case):
    """(wave, body, coefficient dict, overridden names, sea, dataset-or-None, matrices-or-None), memoised."""
    pto_damping = case["pto"]["damping"] if case.system == "heave" else 0.0
    key = tuple(tuple(sorted(case[s].items())) for s in ("wave", "float", "coefficients", "mooring", "hydro")) + (
        pto_damping,
        case.system,
        _center_x(case),
    )
    cached = _HYDRO_CACHE.get(key)
    if cached is None:
        if len(_HYDRO_CACHE) > 4096:
            _HYDRO_CACHE.clear()
        if case["hydro"]["model"] == "thesis":
            wave, body, coeffs, over, sea = _compute_hydro(case, pto_damping)
            cached = (wave, coeffs, over, sea, None, None)
        else:
            wave, ds, mm, coeffs, over, sea = _bem_coefficients(case, pto_damping)
            cached = (wave, coeffs, over, sea, ds, mm)
        _HYDRO_CACHE[key] = cached
    wave, coeffs, over, sea, ds, mm = cached
    return wave, dict(coeffs), over, sea, ds, mm


_HYDRO_CACHE: dict = {}


def _thesis_matrices(c: dict, wave) -> ModelMatrices:
    """The thesis's diagonal model (3-40, 3-52, 3-42 to 3-44, 3-54) from its coefficient dict."""
    m = np.diag([c["mass"], c["mass"], c["pitch_inertia"]])
    a = np.diag([c["added_mass_surge"], c["added_mass_heave"], c["added_inertia_pitch"]])
    b = np.diag([0.0, c["radiation_damping_heave"], c["radiation_damping_pitch"]])
    k = np.diag([0.0, c["restoring_heave"], c["restoring_pitch"]])
    amp = 0.5 * wave.height
    x = np.array(
        [0.0, c["heave_force_amplitude"] / amp, 1j * c["pitch_moment_amplitude"] / amp]
    )  # F_z cos ωt, M_θ sin ωt
    return ModelMatrices(wave.angular_frequency, m, a, a, b, k, x)


def _apply_overrides(mm: ModelMatrices, c: dict, over: tuple, wave) -> ModelMatrices:
    m, a, b, k, x = (
        np.array(v, dtype=v.dtype) for v in (mm.mass, mm.added_mass, mm.damping, mm.stiffness, mm.excitation)
    )
    mats = {"m": m, "a": a, "b": b, "c": k}
    for name in over:
        if name in _ENTRIES:
            which, i, j = _ENTRIES[name]
            mats[which][i, j] = c[name]
        elif name == "mass":
            m[0, 0] = m[1, 1] = c[name]
    amp = 0.5 * wave.height
    for name, i in (("surge_force_amplitude", 0), ("heave_force_amplitude", 1), ("pitch_moment_amplitude", 2)):
        if name in over:
            phase = x[i] / abs(x[i]) if abs(x[i]) > 0 else (1.0 if i < 2 else 1j)
            x[i] = phase * c[name] / amp
    return ModelMatrices(mm.omega, m, a, mm.added_mass_inf, b, k, x)


def _wavenumbers(case: Case, om) -> np.ndarray:
    """Wavenumbers [rad/m] of the angular frequencies ``om`` [rad/s] in the case's depth (2-22),
    memoised: a sweep over design keys asks for the same sea thousands of times."""

    w = case["wave"]
    om = np.atleast_1d(np.asarray(om, float))
    key = (om.tobytes(), float(w["depth"]), float(w["g"]))
    k = _WAVENUMBER_CACHE.get(key)
    if k is None:
        if len(_WAVENUMBER_CACHE) > 4096:
            _WAVENUMBER_CACHE.clear()
        k = np.atleast_1d(np.asarray(wavenumber(om, w["depth"], w["g"]), float))
        k.setflags(write=False)
        _WAVENUMBER_CACHE[key] = k
    return k


_WAVENUMBER_CACHE: dict = {}


def _diffraction(case: Case, ds, om, x_model) -> np.ndarray:
    """The diffraction part of the excitation (n, 3) per metre of amplitude in model coordinates:
    the BEM dataset's ``diffraction_force`` (or excitation − Froude_Krylov_force); for the thesis
    model (``ds`` None) its excitation ``x_model`` minus the box's linear Froude–Krylov force."""
    om = np.atleast_1d(np.asarray(om, float))
    if ds is None:
        fl, w = case["float"], case["wave"]
        fk = linear_froude_krylov(
            _wavenumbers(case, om), w["depth"], fl["length"], fl["beam"], fl["draft"], _center_x(case), w["rho"], w["g"]
        )
        return np.asarray(x_model, complex).reshape(om.size, 3) - fk

    model = ds.attrs.get("model", "?")
    if "diffraction_force" in ds:
        d = np.stack([_interp_omega(ds, "diffraction_force", float(x), model)[0] for x in om])
    elif "Froude_Krylov_force" in ds:
        d = np.stack(
            [
                _interp_omega(ds, "excitation_force", float(x), model)[0]
                - _interp_omega(ds, "Froude_Krylov_force", float(x), model)[0]
                for x in om
            ]
        )
    else:
        raise InputError(
            "hydro.froude_krylov = 'nonlinear' needs the dataset's diffraction_force (or Froude_Krylov_force); "
            f"the {model} dataset has neither"
        )
    return d * THESIS_SIGN


def _excitation_components(case: Case, ds, mm: ModelMatrices, wave, sea, nonlinear_fk: bool = False) -> np.ndarray:
    """Rows (ω, a, b per dof, a, b of η, k, e^{−2kh}) with F_i(t) = Σ a cos ωt + b sin ωt (model
    coordinates): the excitation, or with ``nonlinear_fk`` its diffraction part only."""
    depth = case["wave"]["depth"]
    if sea is None:
        amp = 0.5 * wave.height
        om = np.array([wave.angular_frequency])
        x = mm.excitation.reshape(1, 3)
        cpx = np.array([amp], complex)
    else:
        comps = sea.components
        keep = comps.amplitude > 0
        om = comps.omega[keep]
        cpx = comps.amplitude[keep] * np.exp(-1j * comps.phase[keep])  # η = Σ Re(c e^{−iωt}) = Σ a cos(ωt + φ)
        if ds is None:  # the thesis's formulas at every component's frequency (2-63, 2-65)
            w, fl = case["wave"], case["float"]
            body = RectangularFloat(fl["length"], fl["beam"], fl["height"], fl["draft"])
            tds = thesis_dataset(
                fl["length"],
                fl["beam"],
                fl["height"],
                fl["draft"],
                om,
                w["depth"],
                fl["km"] if fl["km"] is not None else body.km(),
                fl["ki"] if fl["ki"] is not None else body.ki(),
                w["rho"],
                w["g"],
            )
            x = tds.excitation_force.values[:, 0, :] * THESIS_SIGN
        else:
            x = coefficients_at(ds, om)["excitation_force"] * THESIS_SIGN
    if nonlinear_fk:
        x = (
            _diffraction(case, ds, om, x)
            if (ds is None or sea is not None)
            else _diffraction(case, _with_frequency(case, ds, float(om[0])), om, x)
        )
    k = _wavenumbers(case, om)
    f = x * cpx[:, None]
    rows = np.empty((om.size, eq.N_HARM))
    rows[:, 0] = om
    for i in range(3):
        rows[:, 1 + 2 * i] = f[:, i].real
        rows[:, 2 + 2 * i] = f[:, i].imag
    rows[:, 7] = cpx.real
    rows[:, 8] = cpx.imag
    rows[:, 9] = k
    rows[:, 10] = np.exp(-2.0 * k * depth)
    return rows


def _large_motion_block(case: Case, mm: ModelMatrices, harmonics: np.ndarray) -> dict:
    """The HYDRO_PARAMS entries of the parameter vector (:mod:`.equations`)."""
    h, fl, w = case["hydro"], case["float"], case["wave"]
    k_max = float(np.max(harmonics[:, 9])) if harmonics.size else 0.0
    cx = _center_x(case)
    pto = case["pto"]
    # F⁰ at the rest pose (θ = 0): the buoyancy of the box's part below Z = 0, d high (0 < d ≤ Z by the
    # case's validation), and its moment about the reference point, at ξ = ξ_c (equations.wave_work_offset)
    rest_z = w["rho"] * w["g"] * fl["beam"] * fl["length"] * fl["draft"]
    return {
        "hydrostatics_nonlinear": 1.0 if h["hydrostatics"] == "nonlinear" else 0.0,
        "froude_krylov_nonlinear": 1.0 if h["froude_krylov"] == "nonlinear" else 0.0,
        "box_length": fl["length"],
        "box_beam": fl["beam"],
        "box_height": fl["height"],
        "box_draft": fl["draft"],
        "box_center_x": cx,
        "cog_x": cx,
        "cog_z": h["cog_z"] if h["cog_z"] is not None else 0.5 * fl["height"] - fl["draft"],
        "body_mass": float(mm.mass[1, 1]),
        "rho": w["rho"],
        "g": w["g"],
        "subdivisions_length": subdivisions(fl["length"], k_max),
        "subdivisions_height": subdivisions(fl["height"], k_max),
        "stroke_min_heave": pto["stroke_min"] if pto["stroke_min"] is not None else -np.inf,
        "stroke_max_heave": pto["stroke_max"] if pto["stroke_max"] is not None else np.inf,
        "rest_buoyancy_x": 0.0,
        "rest_buoyancy_z": rest_z,
        "rest_buoyancy_theta": rest_z * cx,
    }


def _end_stops(case: Case, neutral_2: float, neutral_5: float) -> dict:
    """Generator end stops as absolute joint lengths [m] (the case gives them relative to the rest-pose lengths)."""
    pto = case["pto"]

    def lim(key, common, default, neutral):
        v = pto[key] if pto[key] is not None else pto[common]
        return neutral + v if v is not None else default

    return {
        "stroke_min_2": lim("stroke_min_2", "stroke_min", -np.inf, neutral_2),
        "stroke_max_2": lim("stroke_max_2", "stroke_max", np.inf, neutral_2),
        "stroke_min_5": lim("stroke_min_5", "stroke_min", -np.inf, neutral_5),
        "stroke_max_5": lim("stroke_max_5", "stroke_max", np.inf, neutral_5),
    }


def system_parameters(case: Case) -> ModelParameters:
    """Parameters of the equations of motion (:mod:`.equations`) for ``case``."""
    wave, c, overridden, sea, ds, mm = _hydro(case)
    system = case.system
    memory = _memory(case)
    mm = _thesis_matrices(c, wave) if ds is None else mm
    mm = _apply_overrides(mm, c, overridden, wave)
    active = ACTIVE[system]
    # Potential-flow added mass is symmetric; a BEM's is so to discretisation error. The kinetic
    # energy ½ q̇ᵀ(M + A)q̇ needs the symmetric part (else the energy balance drifts).
    a = mm.added_mass_inf if memory else mm.added_mass
    a = 0.5 * (a + a.T)
    b = np.zeros((3, 3)) if memory else mm.damping.copy()
    b[0, 0] += c["viscous_damping_surge"]
    b[1, 1] += c["viscous_damping_heave"]
    k = mm.stiffness.copy()
    if case["hydro"]["hydrostatics"] == "nonlinear":
        k[:] = 0.0  # replaced by the body-exact hydrostatics and the weight (equations, (2))
    if system == "heave":
        m = case["mooring"]
        k[1, 1] += m["lines"] * m["stiffness"]  # (2-53)
    mass = mm.mass + a
    lock = np.zeros((3, 3))
    idx = np.array(active)
    lock[np.ix_(idx, idx)] = 1.0
    mass = mass * lock
    minv = np.zeros((3, 3))
    try:
        minv[np.ix_(idx, idx)] = np.linalg.inv(mass[np.ix_(idx, idx)])
    except np.linalg.LinAlgError:
        raise InputError(
            "the mass matrix M + A is singular; check [coefficients] mass, added masses and pitch_inertia"
        ) from None
    if system == "heave":  # the thesis's heave equation (2-53) divides by m + a_wz: keep it exact
        minv[1, 1] = 1.0 / mass[1, 1]
    v = np.zeros(eq.N_PARAMS)
    v[eq.MINV : eq.MINV + 9] = minv.ravel()
    v[eq.MASS : eq.MASS + 9] = mass.ravel()
    v[eq.DAMP : eq.DAMP + 9] = b.ravel()
    v[eq.STIFF : eq.STIFF + 9] = k.ravel()
    v[eq.DRAG : eq.DRAG + 3] = (c["drag_surge"], c["drag_heave"], 0.0)
    v[eq.RAMP] = case["wave"]["ramp"]
    pto = case["pto"]
    harmonics = _excitation_components(case, ds, mm, wave, sea, case["hydro"]["froude_krylov"] == "nonlinear")
    for name, val in _large_motion_block(case, mm, harmonics).items():
        v[eq.IDX[name]] = val
    v[eq.IDX["end_stop_stiffness"]] = pto["end_stop_stiffness"] or 0.0
    v[eq.IDX["end_stop_damping"]] = pto["end_stop_damping"]
    if system == "heave":
        v[eq.HPTO] = pto["damping"]
        v[eq.HPTOK] = pto["stiffness"]
    elif system == "tensegrity":
        mech, ties = case["mechanism"], case["ties"]
        length = case["float"]["length"]
        lp = mech["point_offset"] if mech["point_offset"] is not None else 0.5 * length
        neutral_2, neutral_5 = _rest_generator_lengths(length, mech["base_length"], lp, mech["base_depth"])

        def pick(key, both):
            return pto[key] if pto[key] is not None else pto[both]

        def ti(key):
            return ties[key] if ties[key] is not None else ties["stiffness"]

        def tb(key):
            if ties[key] is not None:
                return ties[key]
            return ties["breaking_tension"] if ties["breaking_tension"] is not None else np.inf

        v[eq.QR : eq.QR + 3] = (0.5 * mech["base_length"], mech["base_depth"], 0.0)
        vals = {
            "platform_length": length,
            "base_length": mech["base_length"],
            "point_offset": lp,
            "k_a": ti("stiffness_a"),
            "k_b": ti("stiffness_b"),
            "free_length_a": ties["free_length_a"],
            "free_length_b": ties["free_length_b"],
            "pto_2": pick("damping_2", "damping"),
            "pto_5": pick("damping_5", "damping"),
            "pto_stiffness_2": pick("stiffness_2", "stiffness"),
            "pto_stiffness_5": pick("stiffness_5", "stiffness"),
            "neutral_2": neutral_2,
            "neutral_5": neutral_5,
            **_end_stops(case, neutral_2, neutral_5),
            "breaking_tension_a": tb("breaking_tension_a"),
            "breaking_tension_b": tb("breaking_tension_b"),
        }
        for name, val in vals.items():
            v[eq.IDX[name]] = val
    modes = np.zeros((0, 6))
    info = {}
    if memory:
        modes, info = _radiation_modes(case, ds, active)
    return ModelParameters(
        system,
        v,
        harmonics,
        modes,
        wave,
        c,
        overridden,
        sea,
        case["hydro"]["model"],
        memory,
        mm,
        info,
        case["float"]["draft"],
    )


@lru_cache(maxsize=4096)
def _rest_generator_lengths(
    length: float, base_length: float, point_offset: float, base_depth: float
) -> tuple[float, float]:
    """(1S2, 4S5) [m] at the rest pose p = (L0/2, hm), θ = 0, which validates the mechanism and its assembly there.

    Memoised: a sweep over ties, PTO or sea reuses it.
    """
    frame = XFrame(length, base_length, point_offset)
    try:
        rest = reverse_position(frame, 0.5 * base_length, base_depth, math.pi)  # φ = θ + π
    except InputError as exc:
        raise InputError(f"the mechanism cannot be assembled at the rest pose: {exc}") from None
    return float(rest.s2), float(rest.s5)


def rest_pose(params: ModelParameters) -> np.ndarray:
    """q at rest: heave and free float at the origin; tensegrity p = (L0/2, hm), θ = 0 (docs/conventions.md)."""
    return params.vector[eq.QR : eq.QR + 3].copy()


def static_equilibrium(params: ModelParameters) -> np.ndarray:
    """q where the conservative forces vanish without waves, by scipy's ``fsolve`` from the rest pose."""
    q0 = rest_pose(params)
    nonlinear_hs = params.vector[eq.HSNL] != 0.0
    if params.system != "tensegrity" and not nonlinear_hs:
        return q0  # the linear hydrostatics are about the rest pose, which is their equilibrium
    code = eq.SYSTEMS[params.system]
    idx = list(ACTIVE[params.system])

    def residual(qa):
        q = q0.copy()
        q[idx] = qa
        return -eq.conservative_forces(code, q, params.vector)[idx]

    from scipy.optimize import fsolve  # 0.2 s of every command's start: imported where used

    sol, info, ier, msg = fsolve(residual, q0[idx], full_output=True, xtol=1e-13)
    if ier != 1:
        raise SolutionError(f"no static equilibrium found near the rest pose: {msg}")
    q = q0.copy()
    q[idx] = sol
    return q


def initial_state(params: ModelParameters, start: str = "rest") -> np.ndarray:
    """y0 = (q, q̇ = 0, radiation states 0, zeroed energy integrals), at the rest pose or the static equilibrium."""
    q = rest_pose(params) if start == "rest" else static_equilibrium(params)
    if params.system == "tensegrity" and start != "rest":  # the rest pose was checked by system_parameters
        n = params.named()
        frame = XFrame(n["platform_length"], n["base_length"], n["point_offset"])
        try:
            reverse_position(frame, q[0], q[1], q[2] + math.pi)
        except InputError as exc:
            raise InputError(f"the mechanism cannot be assembled at the {start} pose: {exc}") from None
    y0 = np.zeros(params.n_state)
    y0[:3] = q
    return y0
