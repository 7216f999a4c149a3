"""A reference time-domain run of any morphology, by scipy's DOP853, with its energy balance.

The equations (the thesis's model of §3.4 in the general form: frequency-domain coefficients at
the wave frequency, exact member geometry):

    (M + A) q̈ = F(t) − (B + B_v) q̇ − C q + F⁰ − Σ_m f_m(l, l̇) ∂l_m/∂q                 (T1)
    F(t) = r(t) Σ_k Re(a_k X e^{−i(ω_k t + φ_k)}),  r(t) = ½(1 − cos(π t/t_r)) for t < t_r

with the members' force laws of :mod:`.members`. The energy integrals run with the state, so

    W_wave = E_absorbed + E_dissipated + E_radiated + ΔE_stored                          (T2)

(E_stored = ½ q̇ᵀ(M + A) q̇ + ½ qᵀ C q − F⁰·q + the members' elastic energy) holds to the
integrator's tolerance: its residual is reported with every run.

This is the independent reference for morphologies other than the X-frame; the compiled kernel
(:mod:`wavegrity.dynamics.integrators`) runs the X-frame with radiation memory, accuracy control and large
motions. It is a Python loop: seconds per run, not a tool for studies.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ... import flags as _flags
from ...errors import InputError, SolutionError
from ...mechanism.morphology.description import Morphology
from ...mechanism.morphology.kinematics import coordinate_names, coordinate_units, member_geometry
from ...mechanism.morphology.members import elastic_energy, member_forces, rest_lengths
from .linear import WaterSystem, water_system

__all__ = ["ReferenceRun", "reference_run", "right_hand_side", "MAX_PERIODS"]

#: The longest reference run, in wave periods (at about 0.04 s of a core per simulated second,
#: 2000 periods of 6 s take some 8 minutes): longer runs are refused before any work.
MAX_PERIODS = 2000

_N_ENERGY = 4  # wave work, absorbed, dissipated, radiated


def right_hand_side(morph: Morphology, ws: WaterSystem, rest, force_of_t):
    """f(t, y) of (T1) with y = (q, q̇, W_wave, E_abs, E_diss, E_rad); ``force_of_t(t)`` → F(t)."""
    n = morph.n_coordinates
    m_total = ws.mass + 0.5 * (ws.added_mass + ws.added_mass.T)
    lu = np.linalg.inv(m_total)
    b_rad, b_v, c, f0 = ws.radiation_damping, ws.viscous_damping, ws.stiffness, ws.static_force

    def rhs(t, y):
        q, v = y[:n], y[n : 2 * n]
        geo = member_geometry(morph, q)
        f = member_forces(morph, geo, v, rest)
        fw = force_of_t(t)
        total = fw - (b_rad + b_v) @ v - c @ q + f0 - f.tension @ geo.jacobian
        out = np.empty_like(y)
        out[:n] = v
        out[n : 2 * n] = lu @ total
        out[2 * n] = fw @ v
        out[2 * n + 1] = float(np.sum(f.absorbed))
        out[2 * n + 2] = float(v @ b_v @ v + np.sum(f.dissipated))
        out[2 * n + 3] = float(v @ b_rad @ v)
        return out

    return rhs


def _stored(morph, ws, rest, q, v) -> float:
    m_total = ws.mass + 0.5 * (ws.added_mass + ws.added_mass.T)
    geo = member_geometry(morph, q)
    return float(
        0.5 * v @ m_total @ v
        + 0.5 * q @ ws.stiffness @ q
        - ws.static_force @ q
        + elastic_energy(morph, geo.length, rest)
    )


@dataclass(frozen=True)
class ReferenceRun:
    """A reference run: ``time`` [s], ``q`` (t, n) [m, rad], ``tension`` and ``length`` (t, members)
    [N, m], mean powers over the last ``periods`` wave periods [W], the energy-balance
    ``residual`` of (T2) [J] and its ``relative_residual`` (of the wave work), and the events seen:
    ``slack`` (strings that went slack), ``end_stop`` (generators that met a stop), ``broken``;
    ``flags`` (``{"code", "message"}``): ``not_settled`` when the mean absorbed power of the last
    window differs from the window before by more than 1 % (or the run is too short to hold two),
    ``slack_tie``, ``end_stop_contact``, ``tie_breaking_load``."""

    time: np.ndarray
    q: np.ndarray
    tension: np.ndarray
    length: np.ndarray
    mean_absorbed_power: float
    mean_absorbed_power_by_member: dict
    mean_excitation_power: float
    energies: dict
    residual: float
    relative_residual: float
    slack: tuple
    end_stop: tuple
    broken: tuple
    coordinates: tuple
    units: tuple
    members: tuple
    flags: list = ()

    def to_dataset(self):
        """The run as a labelled ``xarray.Dataset`` (dims ``time``, ``coordinate``, ``member``;
        SI units on every variable; the scalars and flags in the attributes)."""
        import xarray as xr  # xarray: heavy, only when a run is written

        units = "; ".join(f"{c} [{u}]" for c, u in zip(self.coordinates, self.units))
        return xr.Dataset(
            {
                "position": (
                    ("time", "coordinate"),
                    self.q,
                    {"long_name": "generalized coordinates, offset from the drawn pose", "units": units},
                ),
                "tension": (
                    ("time", "member"),
                    self.tension,
                    {"long_name": "member tension (negative: pushes)", "units": "N"},
                ),
                "length": (("time", "member"), self.length, {"long_name": "member length", "units": "m"}),
            },
            coords={
                "time": ("time", self.time, {"units": "s", "standard_name": "time"}),
                "coordinate": list(self.coordinates),
                "member": list(self.members),
            },
            attrs={
                "Conventions": "CF-1.10",
                "title": "wavegrity morphology reference run (scipy DOP853)",
                "mean_absorbed_power_W": self.mean_absorbed_power,
                "mean_excitation_power_W": self.mean_excitation_power,
                "energy_balance_relative_residual": self.relative_residual,
                "flag_codes": " ".join(f["code"] for f in self.flags),
                "flag_messages": " | ".join(f["message"] for f in self.flags),
            },
        )

    def as_dict(self) -> dict:
        """The scalars, for JSON (SI)."""
        return {
            "mean_absorbed_power": self.mean_absorbed_power,
            "mean_absorbed_power_by_member": self.mean_absorbed_power_by_member,
            "mean_excitation_power": self.mean_excitation_power,
            "energy_balance_residual_J": self.residual,
            "energy_balance_relative_residual": self.relative_residual,
            "slack": list(self.slack),
            "end_stop": list(self.end_stop),
            "broken": list(self.broken),
            "flags": list(self.flags),
            "units": {
                "mean_absorbed_power": "W",
                "mean_absorbed_power_by_member": "W",
                "mean_excitation_power": "W",
            },
        }


def reference_run(
    morph: Morphology,
    *,
    height: float,
    period: float,
    duration: float,
    ramp: float = 0.0,
    q0=None,
    heading: float = 0.0,
    matrices=None,
    components=None,
    periods: int = 5,
    samples_per_period: int = 40,
    times=None,
    rtol: float = 1e-10,
) -> ReferenceRun:
    """Integrate (T1) in a regular wave of ``height`` H [m] and ``period`` T [s] for ``duration``
    [s] (or in ``components``: a list of (ω [rad/s], amplitude [m], phase [rad]) with the
    coefficients at 2π/``period``), from ``q0`` at rest (default: the drawn pose).

    Mean powers are averaged over the last ``periods`` periods (a whole number of them). The
    series are sampled ``samples_per_period`` times a period, or at ``times`` [s] (increasing,
    from 0 to ``duration``).
    """
    from scipy.integrate import solve_ivp  # scipy.integrate: imported where used (the CLI's start-up)

    for name, value in (("height", height), ("period", period), ("duration", duration)):
        if not (isinstance(value, (int, float)) and math.isfinite(value) and value > 0):
            raise InputError(f"{name} must be > 0, got {value!r}")
    if not (math.isfinite(ramp) and ramp >= 0):
        raise InputError(f"ramp must be >= 0 s, got {ramp!r}")
    omega = 2 * math.pi / period
    if duration > MAX_PERIODS * period:
        raise InputError(
            f"duration = {duration:g} s is {duration / period:.4g} wave periods, more than the reference run's "
            f"{MAX_PERIODS} (a Python integrator, meant as a check)"
        )
    if not (isinstance(samples_per_period, int) and 1 <= samples_per_period <= 1000):
        raise InputError(f"samples_per_period must be a whole number in 1..1000, got {samples_per_period!r}")
    if duration < periods * period:
        raise InputError(
            f"duration = {duration:g} s is shorter than the {periods} periods averaged ({periods * period:g} s)"
        )
    ws = water_system(morph, omega, heading, matrices)
    rest = rest_lengths(morph)
    n = morph.n_coordinates
    comps = [(omega, 0.5 * height, 0.0)] if components is None else [tuple(map(float, c)) for c in components]
    x = ws.excitation

    def force(t):
        r = 1.0 if t >= ramp or ramp == 0 else 0.5 * (1 - math.cos(math.pi * t / ramp))
        total = np.zeros(n)
        for w, a, ph in comps:
            total += np.real(a * x * np.exp(-1j * (w * t + ph)))
        return r * total

    rhs = right_hand_side(morph, ws, rest, force)
    y0 = np.zeros(2 * n + _N_ENERGY)
    if q0 is not None:
        y0[:n] = np.asarray(q0, float)
    window = periods * period
    if times is None:
        t_eval = np.linspace(0.0, duration, int(round(duration / period * samples_per_period)) + 1)
        # the two averaging windows start exactly on a sample: whole periods
        extra = [t for t in (duration - window, duration - 2 * window) if t > 0]
        t_eval = np.unique(np.concatenate([t_eval, extra]))
    else:
        t_eval = np.asarray(times, float)
        if (
            t_eval.ndim != 1
            or t_eval[0] != 0.0
            or not np.all(np.diff(t_eval) > 0)
            or t_eval[-1] > duration * (1 + 1e-12)
        ):
            raise InputError("times must increase from 0 to at most the duration [s]")
        t_eval = np.minimum(t_eval, duration)
    sol = solve_ivp(rhs, (0.0, duration), y0, method="DOP853", t_eval=t_eval, rtol=rtol, atol=rtol * 1e-2)
    if not sol.success:
        raise SolutionError(f"the reference run of {morph.name!r} failed at t = {sol.t[-1]:.4g} s: {sol.message}")
    y = sol.y.T
    if not np.all(np.isfinite(y)):
        raise SolutionError(f"the reference run of {morph.name!r} diverged")
    q, v = y[:, :n], y[:, n : 2 * n]
    e = y[:, 2 * n :]
    tension = np.empty((y.shape[0], len(morph.members)))
    length = np.empty_like(tension)
    absorbed = np.empty_like(tension)
    slack, stop, broken = set(), set(), set()
    for i in range(y.shape[0]):
        geo = member_geometry(morph, q[i])
        f = member_forces(morph, geo, v[i], rest)
        tension[i], length[i], absorbed[i] = f.tension, geo.length, f.absorbed
        names = morph.member_names
        slack.update(nm for nm, s in zip(names, f.slack) if s)
        stop.update(nm for nm, s in zip(names, f.end_stop) if s)
        broken.update(nm for nm, s in zip(names, f.broken) if s)
    stored0 = _stored(morph, ws, rest, q[0], v[0])
    stored1 = _stored(morph, ws, rest, q[-1], v[-1])
    w_wave, e_abs, e_diss, e_rad = e[-1]
    residual = float(w_wave - e_abs - e_diss - e_rad - (stored1 - stored0))
    scale = max(abs(w_wave), 1e-300)
    # mean powers from the energy integrals over the last whole periods
    j = int(np.searchsorted(sol.t, duration - window - 1e-9 * duration))
    span = sol.t[-1] - sol.t[j]
    p_abs = float((e[-1, 1] - e[j, 1]) / span)
    p_exc = float((e[-1, 0] - e[j, 0]) / span)
    flags = []
    if duration >= 2 * window:
        i0 = int(np.searchsorted(sol.t, duration - 2 * window - 1e-9 * duration))
        before = float((e[j, 1] - e[i0, 1]) / (sol.t[j] - sol.t[i0]))
        change = abs(p_abs - before) / max(abs(p_abs), 1e-300)
        if change > 0.01:
            flags.append(
                _flags.flag(
                    "not_settled",
                    f"the mean absorbed power of the last {periods} periods differs by {100 * change:.2g} % from the "
                    f"{periods} before: run longer",
                )
            )
    else:
        flags.append(
            _flags.flag(
                "not_settled", f"the run holds fewer than two windows of {periods} periods: settling not checked"
            )
        )
    by_member = {}
    for k in morph.of_kind("generator"):
        by_member[morph.members[k].name] = float(np.trapezoid(absorbed[j:, k], sol.t[j:]) / span)
    return ReferenceRun(
        sol.t,
        q,
        tension,
        length,
        p_abs,
        by_member,
        p_exc,
        {
            "wave_work": float(w_wave),
            "absorbed": float(e_abs),
            "dissipated": float(e_diss),
            "radiated": float(e_rad),
            "stored_change": float(stored1 - stored0),
        },
        residual,
        abs(residual) / scale,
        tuple(sorted(slack)),
        tuple(sorted(stop)),
        tuple(sorted(broken)),
        tuple(coordinate_names(morph)),
        tuple(coordinate_units(morph)),
        morph.member_names,
        flags + _event_flags(slack, stop, broken),
    )


def _event_flags(slack, stop, broken) -> list:
    out = []
    if slack:
        out.append(_flags.flag("slack_tie", f"went slack: {', '.join(sorted(slack))}"))
    if stop:
        out.append(_flags.flag("end_stop_contact", f"met an end stop: {', '.join(sorted(stop))}"))
    if broken:
        out.append(_flags.flag("tie_breaking_load", f"above the breaking load: {', '.join(sorted(broken))}"))
    return out
