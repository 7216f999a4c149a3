"""Physical bounds of wave-power absorption, reported with every power result.

- Incident wave power per metre of crest J [W/m] (thesis eq. 2-47).
- Capture width P/J [m] and capture-width ratio P/(J·B) [-].
- Point-absorber limits (Budal & Falnes 1975; Evans 1976; Newman 1976): an
  axisymmetric body oscillating in heave alone absorbs at most J·λ/(2π); in
  heave, surge and pitch together at most J·3λ/(2π). We apply them to this
  non-axisymmetric float as the classical reference values, as is usual for
  point absorbers.
- Budal's upper bound (Budal & Falnes 1980, as given by Falnes 2002, *Ocean
  Waves and Oscillating Systems*, ch. 6): a heaving body of volume V in a
  wave of height H and period T absorbs at most P_B = (π/4) ρ g H V / T. The
  definition we use: V is the total volume of the float, L·B·Z, the largest
  volume whose buoyancy the heave force can swing (Falnes' "volume of the
  oscillating body").
- Linear-theory validity of the motion: the amplitude of the heave motion
  relative to the wave at the float, |z − η|, must stay below the draft d
  (else the float's bottom leaves the water) and below the freeboard Z − d
  (else it is submerged).

A result above a bound or outside validity is *flagged*, never hidden: a
flag is information about the model.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, field

from .._validation import non_negative, positive
from ..constants import GRAVITY, RHO_SEAWATER
from ..dynamics.systems import system_model
from ..flags import merge
from ..waves import incident_wave_power as incident_wave_power_of
from ..waves import sea_state

__all__ = [
    "PowerBounds",
    "capture_width",
    "point_absorber_limit",
    "budal_upper_bound",
    "above_bounds",
    "outside_linear_theory",
    "strokes_above_limit",
    "check_power",
    "run_bounds",
]


def capture_width(power, wave_power_per_metre):
    """Capture width P / J [m]; ``power`` [W], ``wave_power_per_metre`` J [W/m]."""
    return non_negative("power", power, "W") / positive("wave_power_per_metre", wave_power_per_metre, "W/m")


def point_absorber_limit(wave_power_per_metre, wavelength, modes: str = "heave"):
    """Maximum absorbed power of a point absorber [W]: J λ/(2π) in heave, J 3λ/(2π) in heave, surge and pitch."""
    factor = {"heave": 1.0, "all": 3.0}[modes]
    return (
        factor
        * positive("wave_power_per_metre", wave_power_per_metre, "W/m")
        * positive("wavelength", wavelength, "m")
        / (2 * math.pi)
    )


def budal_upper_bound(wave_height, period, volume, rho=RHO_SEAWATER, g=GRAVITY):
    """Budal's upper bound P_B = (π/4) ρ g H V / T [W] (Falnes 2002, after Budal & Falnes 1980).

    ``wave_height`` H [m], ``period`` T [s], ``volume`` V [m³] (the float's total volume).
    """
    return (
        math.pi
        / 4
        * rho
        * g
        * positive("wave_height", wave_height, "m")
        * positive("volume", volume, "m^3")
        / positive("period", period, "s")
    )


def above_bounds(absorbed_power: float, point_absorber: float, budal: float) -> tuple[bool, bool]:
    """(above the point-absorber limit, above Budal's bound) of a mean absorbed power [W] (NaN: neither)."""
    return bool(absorbed_power > point_absorber), bool(absorbed_power > budal)


def outside_linear_theory(relative_heave_amplitude: float, draft: float, freeboard: float) -> tuple[bool, bool]:
    """(leaves the water, goes under): the heave amplitude relative to the wave |z − η| [m] above
    the draft d [m], above the freeboard Z − d [m] (linear theory assumes neither)."""
    return bool(relative_heave_amplitude > draft), bool(relative_heave_amplitude > freeboard)


def strokes_above_limit(strokes: dict[str, float] | None, stroke_limit: float | None) -> dict[str, float]:
    """The generators whose peak-to-peak stroke [m] exceeds ``stroke_limit`` [m] (None: no limit)."""
    return {name: s for name, s in (strokes or {}).items() if stroke_limit is not None and s > stroke_limit}


@dataclass(frozen=True)
class PowerBounds:
    """A power result with its bounds and flags (SI: W, W/m, m)."""

    absorbed_power: float
    incident_wave_power: float  # J [W/m]
    capture_width: float
    capture_width_ratio: float
    point_absorber_heave: float
    point_absorber_all_modes: float
    budal: float
    relative_heave_amplitude: float
    draft: float
    freeboard: float
    flags: list[str] = field(default_factory=list)
    flag_codes: list[str] = field(default_factory=list)  # one code (wavegrity.flags.CODES) per message of ``flags``

    def flag_list(self) -> list[dict]:
        """The flags as ``[{"code", "message"}]`` (wavegrity.flags)."""

        return merge([{"code": c, "message": m} for c, m in zip(self.flag_codes, self.flags)])

    def bounds_dict(self) -> dict[str, float]:
        """Each bound in W (and the incident power per metre in W/m)."""
        return {
            "incident_wave_power_per_metre": self.incident_wave_power,
            "point_absorber_heave": self.point_absorber_heave,
            "point_absorber_all_modes": self.point_absorber_all_modes,
            "budal": self.budal,
        }

    def as_dict(self) -> dict:
        return asdict(self)


def check_power(
    absorbed_power: float,
    wave,
    beam: float,
    volume: float,
    draft: float,
    freeboard: float,
    relative_heave_amplitude: float,
    modes: str = "heave",
    strokes: dict[str, float] | None = None,
    stroke_limit: float | None = None,
    incident_wave_power: float | None = None,
) -> PowerBounds:
    """Bounds and flags for an absorbed power in a regular wave.

    Parameters
    ----------
    absorbed_power : float
        Mean absorbed (PTO) power [W].
    wave : RegularWave
        The sea state.
    beam : float
        Float beam B [m], for the capture-width ratio.
    volume : float
        Float volume L·B·Z [m³], for Budal's bound.
    draft, freeboard : float
        d and Z − d [m].
    relative_heave_amplitude : float
        Amplitude of z − η at the float [m].
    modes : {'heave', 'all'}
        Which point-absorber limit the device is held to: 'heave' for the
        heaving float, 'all' (heave, surge, pitch) for the tensegrity.
    strokes : dict, optional
        Peak-to-peak stroke of each generator [m], flagged above ``stroke_limit``.
    incident_wave_power : float, optional
        J [W/m] if not that of ``wave`` by (2-47) (an irregular sea's energy flux).
    """

    j = incident_wave_power_of(wave) if incident_wave_power is None else float(incident_wave_power)  # (2-47)
    cw = capture_width(max(absorbed_power, 0.0), j)
    pa_h = point_absorber_limit(j, wave.wavelength, "heave")
    pa_all = point_absorber_limit(j, wave.wavelength, "all")
    pb = budal_upper_bound(wave.height, wave.period, volume, wave.rho, wave.g)
    flags, codes = [], []
    limit = pa_h if modes == "heave" else pa_all
    above_limit, above_budal = above_bounds(absorbed_power, limit, pb)
    if above_limit:
        what = "heave" if modes == "heave" else "heave, surge and pitch"
        flags.append(
            f"absorbed power {absorbed_power:.4g} W exceeds the point-absorber limit in {what} ({limit:.4g} W)"
        )
        codes.append("above_point_absorber_limit")
    if above_budal:
        flags.append(f"absorbed power {absorbed_power:.4g} W exceeds Budal's upper bound ({pb:.4g} W)")
        codes.append("above_budal_bound")
    leaves, under = outside_linear_theory(relative_heave_amplitude, draft, freeboard)
    if leaves and under:  # one amplitude, one flag
        flags.append(
            f"heave amplitude relative to the wave {relative_heave_amplitude:.3g} m exceeds the draft {draft:.3g} m and the freeboard {freeboard:.3g} m: the float leaves the water and goes under (outside linear theory)"
        )
        codes.append("leaves_water_and_submerged")
    elif leaves:
        flags.append(
            f"heave amplitude relative to the wave {relative_heave_amplitude:.3g} m exceeds the draft {draft:.3g} m: the float leaves the water (outside linear theory)"
        )
        codes.append("leaves_water")
    elif under:
        flags.append(
            f"heave amplitude relative to the wave {relative_heave_amplitude:.3g} m exceeds the freeboard {freeboard:.3g} m: the float is submerged (outside linear theory)"
        )
        codes.append("submerged")
    over = strokes_above_limit(strokes, stroke_limit)
    if over:  # one flag for the generators past the limit
        flags.append(
            "stroke of generator "
            + " and ".join(f"{name} {stroke:.3g} m" for name, stroke in over.items())
            + f" exceeds the limit {stroke_limit:.3g} m"
        )
        codes.append("stroke_above_limit")
    return PowerBounds(
        absorbed_power=float(absorbed_power),
        incident_wave_power=j,
        capture_width=float(cw),
        capture_width_ratio=float(cw / beam),
        point_absorber_heave=pa_h,
        point_absorber_all_modes=pa_all,
        budal=pb,
        relative_heave_amplitude=float(relative_heave_amplitude),
        draft=float(draft),
        freeboard=float(freeboard),
        flags=flags,
        flag_codes=codes,
    )


def run_bounds(ds, case) -> PowerBounds:
    """Bounds and flags of a simulated run (a Dataset of :func:`wavegrity.dynamics.run.simulate`).

    For an irregular sea, J is the sea's energy flux, and the point-absorber
    limits and Budal's bound use its equivalent regular wave (T_p, H_m0/√2).
    """

    wave, sea = sea_state(case["wave"])
    model = system_model(case)
    f = case["float"]
    return check_power(
        max(float(ds.mean_absorbed_power), 0.0),
        wave,
        f["beam"],
        f["length"] * f["beam"] * f["height"],
        f["draft"],
        f["height"] - f["draft"],
        float(ds.relative_heave_amplitude),
        modes=model.point_absorber_modes,
        strokes=model.strokes(ds, case),
        stroke_limit=case["pto"]["stroke_limit"],
        incident_wave_power=float(ds.wave_power),
    )
