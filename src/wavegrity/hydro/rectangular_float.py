"""Hydrodynamics of a floating rectangular body (thesis §2.6, §3.4; after McCormick).

The float has length L along the wave direction [m], beam B across it [m],
height Z [m] and draft d [m]. Formulas are McCormick's strip-type estimates
as the thesis uses them; every function takes SI floats (or numpy arrays) and
returns SI values. ρ [kg/m³], g [m/s²], ω [rad/s], H [m], λ [m].

Added mass in heave and pitch depends on the coefficients Km(B/d), KI(L/d) of
Figure 2-8 (see :mod:`.added_mass_coefficients`); pass ``km``/``ki`` to
override the tabulated values.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .._validation import non_negative, positive
from ..constants import GRAVITY, RHO_SEAWATER
from ..errors import InputError
from .added_mass_coefficients import heave_added_mass_coefficient, pitch_added_inertia_coefficient

__all__ = [
    "RectangularFloat",
    "DRAG_COEFFICIENT_HEAVE",
    "waterplane_area",
    "float_mass",
    "heave_added_mass",
    "surge_added_mass",
    "pitch_added_inertia",
    "pitch_inertia",
    "pitch_restoring_constant",
    "heave_restoring_constant",
    "radiated_wave_amplitude_ratio",
    "radiation_damping_per_length",
    "radiation_damping_heave",
    "radiation_damping_pitch",
    "drag_damping_coefficient",
    "linearised_viscous_damping",
    "heave_excitation_amplitude",
    "pitch_excitation_amplitude",
]

#: Drag coefficient of a rectangular body heaving in laminar flow, Cd = 1.2 (thesis §2.6.2.2, [103]).
DRAG_COEFFICIENT_HEAVE = 1.2


@dataclass(frozen=True)
class RectangularFloat:
    """Geometry of the rectangular float, checked once.

    Parameters
    ----------
    length : float
        L, along the wave direction [m].
    beam : float
        B, across the wave direction (crest-wise) [m].
    height : float
        Z, overall height [m].
    draft : float
        d, immersed depth at rest [m], 0 < d <= Z.
    """

    length: float
    beam: float
    height: float
    draft: float

    def __post_init__(self) -> None:
        for name, unit in (("length", "m"), ("beam", "m"), ("height", "m"), ("draft", "m")):
            object.__setattr__(self, name, float(positive(name, getattr(self, name), unit)))
        if self.draft > self.height:
            raise InputError(f"draft must be <= height = {self.height:g} m, got {self.draft:g} m")

    @property
    def freeboard(self) -> float:
        """Z − d [m]."""
        return self.height - self.draft

    @property
    def waterplane_area(self) -> float:
        """A_wp = L B [m²] (2-55)."""
        return waterplane_area(self.length, self.beam)

    @property
    def volume(self) -> float:
        """Displaced volume L B d [m³]."""
        return self.length * self.beam * self.draft

    def km(self) -> float:
        """Tabulated Km(B/d) [-] (Figure 2-8A)."""
        return heave_added_mass_coefficient(self.beam / self.draft)

    def ki(self) -> float:
        """Tabulated KI(L/d) [-] (Figure 2-8B)."""
        return pitch_added_inertia_coefficient(self.length / self.draft)


def waterplane_area(length, beam):
    """Waterplane area A_wp = L·B [m²] (thesis eq. 2-55); L, B [m]."""
    return positive("length", length, "m") * positive("beam", beam, "m")  # (2-55)


def float_mass(length, beam, draft, rho=RHO_SEAWATER):
    """Mass of a freely floating float = displaced mass, m = ρ d A_wp [kg] (thesis eq. 2-54)."""
    return rho * positive("draft", draft, "m") * waterplane_area(length, beam)  # (2-54)


def heave_restoring_constant(length, beam, rho=RHO_SEAWATER, g=GRAVITY):
    """Hydrostatic heave stiffness ρ g A_wp [N/m] (thesis eq. 2-53)."""
    return rho * g * waterplane_area(length, beam)  # (2-53)


def heave_added_mass(length, beam, km, rho=RHO_SEAWATER):
    """Heave added mass a_wz = Km π ρ L B² / 4 [kg] (thesis eq. 2-56).

    ``km`` Km [-] from Figure 2-8A (see :func:`heave_added_mass_coefficient`).
    """
    km = positive("km", km)
    return km * np.pi * rho * positive("length", length, "m") * positive("beam", beam, "m") ** 2 / 4.0  # (2-56)


def surge_added_mass(beam, draft, rho=RHO_SEAWATER):
    """Surge added mass a_wx = ¼ ρ π d² B [kg] (thesis §3.4.2, after eq. 3-37)."""
    return 0.25 * rho * np.pi * positive("draft", draft, "m") ** 2 * positive("beam", beam, "m")  # (3-37)


def pitch_added_inertia(length, beam, ki, rho=RHO_SEAWATER):
    """Pitch added moment of inertia A_w = KI π ρ L⁴ B / 16 [kg·m²] (thesis eq. 2-57).

    ``ki`` KI [-] from Figure 2-8B (see :func:`pitch_added_inertia_coefficient`).
    """
    ki = positive("ki", ki)
    return ki * np.pi * rho * positive("length", length, "m") ** 4 * positive("beam", beam, "m") / 16.0  # (2-57)


def pitch_inertia(mass, length, height):
    """Mass moment of inertia in pitch I_y = m (L² + Z²)/12 [kg·m²] (thesis eq. 3-37)."""
    return (
        positive("mass", mass, "kg")
        * (positive("length", length, "m") ** 2 + positive("height", height, "m") ** 2)
        / 12.0
    )  # (3-37)


def pitch_restoring_constant(pitch_inertia_, draft, g=GRAVITY):
    """Pitch restoring constant C = g I_y / d [N·m/rad] (thesis eq. 3-44).

    As the thesis defines it, for a flat-bottomed body, from the pitch inertia
    I_y [kg·m²] and the draft d [m].
    """
    return g * positive("pitch_inertia", pitch_inertia_, "kg*m^2") / positive("draft", draft, "m")  # (3-44)


def radiated_wave_amplitude_ratio(omega, beam, draft, g=GRAVITY):
    """R_Z = 2 e^{−ω² d / g} sin(ω² B / (2g)) [-] (thesis eq. 2-59).

    Ratio of the radiated-wave amplitude to the heave amplitude; ω [rad/s], B, d [m].
    """
    nu = positive("omega", omega, "rad/s") ** 2 / g  # deep-water wavenumber ω²/g
    return 2.0 * np.exp(-nu * positive("draft", draft, "m")) * np.sin(nu * positive("beam", beam, "m") / 2.0)  # (2-59)


def radiation_damping_per_length(omega, beam, draft, rho=RHO_SEAWATER, g=GRAVITY):
    """b'_r = ρ g² R_Z² / ω³ [N·s/m²] (thesis eq. 2-58), per metre of float length."""
    rz = radiated_wave_amplitude_ratio(omega, beam, draft, g)
    return rho * g**2 / np.asarray(omega, float) ** 3 * rz**2  # (2-58)


def radiation_damping_heave(omega, length, beam, draft, rho=RHO_SEAWATER, g=GRAVITY):
    """Heave radiation damping b_rz = b'_r L [N·s/m] (thesis eq. 2-58)."""
    return radiation_damping_per_length(omega, beam, draft, rho, g) * positive("length", length, "m")  # (2-58)


def radiation_damping_pitch(omega, length, beam, draft, rho=RHO_SEAWATER, g=GRAVITY):
    """Pitch radiation damping b_rθ = b'_r L³ / 12 [N·m·s/rad] (thesis eq. 3-53)."""
    return (
        radiation_damping_per_length(omega, beam, draft, rho, g) * positive("length", length, "m") ** 3 / 12.0
    )  # (3-53)


def drag_damping_coefficient(projected_area, cd=DRAG_COEFFICIENT_HEAVE, rho=RHO_SEAWATER):
    """Quadratic (nonlinear) viscous damping b_vz ≈ ½ ρ C_d A_d [N·s²/m²] (thesis eq. 2-60).

    ``projected_area`` A_d [m²] (A_wp for heave); ``cd`` C_d [-], 1.2 for a
    rectangular body heaving in laminar flow (§2.6.2.2). The drag force is
    b_vz · ż |ż|.
    """
    return 0.5 * rho * positive("cd", cd) * positive("projected_area", projected_area, "m^2")  # (2-60)


def linearised_viscous_damping(drag_coefficient_, omega, amplitude):
    """Linear viscous damping equivalent to the quadratic drag, b_v = (8/3π) ω Z_o b_vz [N·s/m] (thesis eq. 2-61).

    Lorentz's equal-dissipation linearisation over one cycle of harmonic
    motion of amplitude Z_o [m] at ω [rad/s]; ``drag_coefficient_`` is b_vz of (2-60) [N·s²/m²].
    """
    return (
        8.0
        / (3.0 * np.pi)
        * positive("omega", omega, "rad/s")
        * non_negative("amplitude", amplitude, "m")
        * drag_coefficient_
    )  # (2-61)


def _depth_factor(draft, wavelength):
    return np.exp(-2.0 * np.pi * draft / wavelength) + 1.0


def heave_excitation_amplitude(wave_height, wavelength, length, beam, draft, rho=RHO_SEAWATER, g=GRAVITY):
    """Amplitude of the wave-induced heave force F_zo [N] (thesis eq. 2-63).

    F_zo = ρ g H B λ / (2π) · (e^{−2πd/λ} + 1) · sin(π L / λ); the force is
    F_z(t) = F_zo cos(ωt) (2-62), in phase with the wave at the float's centre
    (α_z = 0 for a symmetric body). H, λ, L, B, d [m].
    """
    h = positive("wave_height", wave_height, "m")
    lam = positive("wavelength", wavelength, "m")
    return (
        rho
        * g
        * h
        * positive("beam", beam, "m")
        * lam
        / (2.0 * np.pi)
        * _depth_factor(draft, lam)
        * np.sin(np.pi * positive("length", length, "m") / lam)
    )  # (2-63)


def pitch_excitation_amplitude(wave_height, wavelength, length, beam, draft, rho=RHO_SEAWATER, g=GRAVITY):
    """Amplitude of the wave-induced pitch moment M_θo [N·m] (thesis eq. 2-65).

    M_θo = ρ g H B λ / (4π) · (e^{−2πd/λ} + 1) · [λ/π sin(πL/λ) − L cos(πL/λ)];
    the moment is M_θ(t) = M_θo sin(ωt) (2-64). For L ≪ λ the bracket is a
    near-cancellation of order (πL/λ)²·L/3, so M_θo is sensitive to λ.
    """
    h = positive("wave_height", wave_height, "m")
    lam = positive("wavelength", wavelength, "m")
    length = positive("length", length, "m")
    x = np.pi * length / lam
    # λ/π sin x − L cos x = L (sin x / x − cos x); the series avoids cancellation for small x.
    bracket_over_l = np.where(x < 1e-3, x**2 / 3.0 - x**4 / 30.0, np.sin(x) / np.where(x < 1e-3, 1.0, x) - np.cos(x))
    return (
        rho
        * g
        * h
        * positive("beam", beam, "m")
        * lam
        / (4.0 * np.pi)
        * _depth_factor(draft, lam)
        * length
        * bracket_over_l
    )  # (2-65)
