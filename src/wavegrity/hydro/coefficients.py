"""Every hydrodynamic coefficient of one rectangular float in one regular sea state.

:func:`float_coefficients` wires the formulas of :mod:`.rectangular_float`
together (no physics of its own) and returns a :class:`FloatCoefficients`,
the one data object later layers (steady state, dynamics, PTO) consume.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass

from ..waves.regular import RegularWave
from . import rectangular_float as rf
from .rectangular_float import RectangularFloat

__all__ = ["FloatCoefficients", "float_coefficients", "UNITS"]

#: Units of each field of :class:`FloatCoefficients`.
UNITS = {
    "mass": "kg",
    "waterplane_area": "m^2",
    "km": "1",
    "ki": "1",
    "added_mass_heave": "kg",
    "added_mass_surge": "kg",
    "added_inertia_pitch": "kg*m^2",
    "pitch_inertia": "kg*m^2",
    "restoring_heave": "N/m",
    "restoring_pitch": "N*m/rad",
    "radiation_damping_heave": "N*s/m",
    "radiation_damping_pitch": "N*m*s/rad",
    "drag_coefficient_heave": "N*s^2/m^2",
    "heave_force_amplitude": "N",
    "pitch_moment_amplitude": "N*m",
    "omega": "rad/s",
    "wavelength": "m",
}


@dataclass(frozen=True)
class FloatCoefficients:
    """Coefficients of the rectangular float in a regular wave (thesis Tables 4-1, 4-2).

    All SI; see :data:`UNITS`. ``drag_coefficient_heave`` is the quadratic
    b_vz of (2-60); its linearisation (2-61) depends on the motion amplitude and
    is formed where the amplitude is known.
    """

    mass: float
    waterplane_area: float
    km: float
    ki: float
    added_mass_heave: float
    added_mass_surge: float
    added_inertia_pitch: float
    pitch_inertia: float
    restoring_heave: float
    restoring_pitch: float
    radiation_damping_heave: float
    radiation_damping_pitch: float
    drag_coefficient_heave: float
    heave_force_amplitude: float
    pitch_moment_amplitude: float
    omega: float
    wavelength: float

    def as_dict(self) -> dict[str, float]:
        """Plain dict of the fields (SI)."""
        return asdict(self)


def float_coefficients(
    body: RectangularFloat,
    wave: RegularWave,
    km: float | None = None,
    ki: float | None = None,
    cd: float = rf.DRAG_COEFFICIENT_HEAVE,
) -> FloatCoefficients:
    """Compute every coefficient of ``body`` in ``wave`` (thesis §2.6, §3.4).

    Parameters
    ----------
    body : RectangularFloat
        Geometry L, B, Z, d [m].
    wave : RegularWave
        The sea state (H, T, h, ρ, g); λ comes from the exact dispersion relation.
    km, ki : float, optional
        Added-mass coefficients [-]; default: the tables of Figure 2-8
        (:mod:`wavegrity.hydro.added_mass_coefficients`).
    cd : float
        Drag coefficient in heave [-] (thesis: 1.2).
    """
    rho, g = wave.rho, wave.g
    L, B, Z, d = body.length, body.beam, body.height, body.draft
    km = body.km() if km is None else float(km)
    ki = body.ki() if ki is None else float(ki)
    omega, lam = wave.angular_frequency, wave.wavelength
    mass = rf.float_mass(L, B, d, rho)  # (2-54)
    iy = rf.pitch_inertia(mass, L, Z)  # (3-37)
    return FloatCoefficients(
        mass=mass,
        waterplane_area=rf.waterplane_area(L, B),  # (2-55)
        km=km,
        ki=ki,
        added_mass_heave=rf.heave_added_mass(L, B, km, rho),  # (2-56)
        added_mass_surge=rf.surge_added_mass(B, d, rho),  # (3-37)
        added_inertia_pitch=rf.pitch_added_inertia(L, B, ki, rho),  # (2-57)
        pitch_inertia=iy,
        restoring_heave=rf.heave_restoring_constant(L, B, rho, g),  # (2-53)
        restoring_pitch=rf.pitch_restoring_constant(iy, d, g),  # (3-44)
        radiation_damping_heave=float(rf.radiation_damping_heave(omega, L, B, d, rho, g)),  # (2-58)
        radiation_damping_pitch=float(rf.radiation_damping_pitch(omega, L, B, d, rho, g)),  # (3-53)
        drag_coefficient_heave=rf.drag_damping_coefficient(rf.waterplane_area(L, B), cd, rho),  # (2-60)
        heave_force_amplitude=float(rf.heave_excitation_amplitude(wave.height, lam, L, B, d, rho, g)),  # (2-63)
        pitch_moment_amplitude=float(rf.pitch_excitation_amplitude(wave.height, lam, L, B, d, rho, g)),  # (2-65)
        omega=omega,
        wavelength=lam,
    )
