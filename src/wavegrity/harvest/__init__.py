"""Power take-off, absorbed power, physical bounds of absorption, optimal PTO.

- :mod:`.bounds` — capture width, point-absorber limits, Budal's bound, linear-theory validity, flags.
- :mod:`.optimal` — optimal PTO damping: closed form for the heaving float, search for the tensegrity.
"""

from .bounds import PowerBounds, budal_upper_bound, capture_width, check_power, point_absorber_limit
from .optimal import OptimalPTO, optimal_heave_damping, optimize_pto

__all__ = [
    "PowerBounds",
    "budal_upper_bound",
    "capture_width",
    "check_power",
    "point_absorber_limit",
    "OptimalPTO",
    "optimal_heave_damping",
    "optimize_pto",
]
