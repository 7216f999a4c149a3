"""A regular (monochromatic) Airy wave: its parameters, checked once.

:class:`RegularWave` holds H, T, h, ρ, g and derives ω, k, λ, c and c_g from
the exact dispersion relation (thesis §2.2). It adds no physics of its own:
every property is one call of :mod:`wavegrity.waves.dispersion`.

Breaking limits (checked at construction): the steepness limit H/λ ≤ 1/7
(Michell 1893) and the depth limit H ≤ 0.78 h (McCowan 1894). Past either,
:class:`~wavegrity.errors.InputError` is raised unless ``allow_breaking=True``,
in which case a :class:`~wavegrity.errors.BreakingWaveWarning` is issued.
"""

from __future__ import annotations

import math
import warnings
from dataclasses import dataclass, field
from functools import cached_property

from .._validation import positive
from ..constants import GRAVITY, RHO_SEAWATER
from ..errors import BreakingWaveWarning, InputError
from . import dispersion

__all__ = [
    "RegularWave",
    "check_breaking",
    "check_sea_breaking",
    "MAX_STEEPNESS",
    "MAX_HEIGHT_TO_DEPTH",
    "SEA_MAX_TO_HM0",
]

#: Limiting steepness H/λ of a progressive wave (Michell 1893).
MAX_STEEPNESS = 1.0 / 7.0
#: Limiting ratio H/h of a solitary/shallow wave (McCowan 1894).
MAX_HEIGHT_TO_DEPTH = 0.78


def check_breaking(height: float, wavelength: float, depth: float, allow_breaking: bool = False) -> None:
    """Raise (or warn, with ``allow_breaking``) if the wave is past a breaking limit.

    ``height`` H [m], ``wavelength`` λ [m], ``depth`` h [m].
    """
    problems = []
    if height / wavelength > MAX_STEEPNESS:
        problems.append(
            f"wave steepness H/λ = {height / wavelength:.4g} exceeds the breaking limit 1/7 "
            f"(height {height:g} m, wavelength {wavelength:.4g} m)"
        )
    if math.isfinite(depth) and height > MAX_HEIGHT_TO_DEPTH * depth:
        problems.append(
            f"height must be <= 0.78·depth = {MAX_HEIGHT_TO_DEPTH * depth:.4g} m (depth-induced breaking), got {height:g} m"
        )
    _breaking(
        problems,
        allow_breaking,
        "allow_breaking (a case: wave.allow_breaking = true; the wave commands: --allow-breaking)",
    )


def _breaking(problems: list[str], allow_breaking: bool, how: str) -> None:
    """Raise InputError on the breaking ``problems`` found, or warn with ``allow_breaking``;
    ``how`` names the switch that accepts them. The warning points at the checker's caller."""
    if not problems:
        return
    message = "; ".join(problems)
    if allow_breaking:
        warnings.warn(message + " (accepted: allow_breaking)", BreakingWaveWarning, stacklevel=4)
    else:
        raise InputError(message + f"; pass {how} to go past this check")


#: Most probable largest wave of a record of about 1000 waves relative to H_m0 (Rayleigh
#: heights: H_max/H_s = √(ln N / 2) = 1.86 for N = 1000; DNV-RP-C205 §3.5.11).
SEA_MAX_TO_HM0 = 1.86


def check_sea_breaking(hm0: float, tp: float, depth: float, g: float = GRAVITY, allow_breaking: bool = False) -> None:
    """Breaking limits of an irregular sea: those of :func:`check_breaking` for its largest wave.

    The regular limits (H/λ ≤ 1/7, H ≤ 0.78 h) applied to the most probable largest wave
    H_max = 1.86 H_m0 with the wavelength of the peak period: H_m0 ≤ 0.42 h and
    H_m0/λ_p ≤ 0.077. ``hm0`` [m], ``tp`` peak period [s], ``depth`` h [m] (inf: deep), ``g`` [m/s²].
    Raises InputError, or warns with ``allow_breaking``.
    """
    hm0 = positive("hm0", hm0, "m")
    tp = positive("tp", tp, "s")
    g = positive("g", g, "m/s^2")
    wavelength = 2.0 * math.pi / float(dispersion.wavenumber(2.0 * math.pi / tp, depth, g))
    hmax = SEA_MAX_TO_HM0 * hm0
    problems = []
    if hmax / wavelength > MAX_STEEPNESS:
        problems.append(
            f"the sea's largest wave (1.86 H_m0 = {hmax:.4g} m) is steeper than the breaking limit 1/7 at the peak wavelength {wavelength:.4g} m (hm0 {hm0:g} m, tp {tp:g} s)"
        )
    if math.isfinite(depth) and hmax > MAX_HEIGHT_TO_DEPTH * depth:
        problems.append(
            f"hm0 must be <= 0.78·depth/1.86 = {MAX_HEIGHT_TO_DEPTH * depth / SEA_MAX_TO_HM0:.4g} m (depth-induced breaking of the largest waves), got {hm0:g} m"
        )
    _breaking(problems, allow_breaking, "allow_breaking (wave.allow_breaking = true)")


@dataclass(frozen=True)
class RegularWave:
    """A regular, right-travelling Airy wave (thesis §2.1-2.2).

    Parameters
    ----------
    height : float
        Wave height H, trough to crest [m].
    period : float
        Wave period T [s].
    depth : float
        Water depth h [m]; ``math.inf`` for deep water.
    rho : float
        Water density ρ [kg/m³] (thesis: 1030).
    g : float
        Gravitational acceleration [m/s²] (thesis: 9.8).
    allow_breaking : bool
        Accept a wave past the breaking limits, with a warning.
    """

    height: float
    period: float
    depth: float
    rho: float = RHO_SEAWATER
    g: float = GRAVITY
    allow_breaking: bool = field(default=False, compare=False)

    def __post_init__(self) -> None:
        positive("height", self.height, "m")
        positive("period", self.period, "s")
        if not (isinstance(self.depth, (int, float)) and self.depth == math.inf):
            positive("depth", self.depth, "m")
        positive("rho", self.rho, "kg/m^3")
        positive("g", self.g, "m/s^2")
        for name in ("height", "period", "depth", "rho", "g"):
            object.__setattr__(self, name, float(getattr(self, name)))
        check_breaking(self.height, self.wavelength, self.depth, self.allow_breaking)

    @property
    def angular_frequency(self) -> float:
        """ω = 2π/T [rad/s] (2-21)."""
        return 2.0 * math.pi / self.period

    @property
    def frequency(self) -> float:
        """f = 1/T [Hz]."""
        return 1.0 / self.period

    @property
    def amplitude(self) -> float:
        """H/2 [m]."""
        return 0.5 * self.height

    @cached_property
    def wavenumber(self) -> float:
        """k [rad/m] from the exact dispersion relation (2-24)."""
        return float(dispersion.wavenumber(self.angular_frequency, self.depth, self.g))

    @property
    def wavelength(self) -> float:
        """λ = 2π/k [m] (2-20, 2-25)."""
        return 2.0 * math.pi / self.wavenumber

    @property
    def celerity(self) -> float:
        """c = λ/T [m/s] (2-22)."""
        return self.wavelength / self.period

    @property
    def group_velocity(self) -> float:
        """c_g = n·c [m/s]."""
        return float(dispersion.group_velocity(self.angular_frequency, self.depth, self.g))

    @property
    def regime(self) -> str:
        """'shallow', 'intermediate' or 'deep' by h/λ (§2.2)."""
        return dispersion.depth_regime(self.depth, self.wavelength)

    @property
    def steepness(self) -> float:
        """H/λ [-]."""
        return self.height / self.wavelength
