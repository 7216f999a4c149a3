"""What the water does to a body (thesis §2.6, §3.4).

- :mod:`.rectangular_float` — McCormick-type coefficients of a rectangular float.
- :mod:`.added_mass_coefficients` — Km(B/d), KI(L/d) of Figure 2-8.
- :mod:`.coefficients` — :class:`FloatCoefficients`, every coefficient of one float in one sea state.
"""

from .added_mass_coefficients import heave_added_mass_coefficient, pitch_added_inertia_coefficient
from .coefficients import FloatCoefficients, float_coefficients
from .rectangular_float import *  # noqa: F403
from .rectangular_float import __all__ as _rf_all

__all__ = [
    "heave_added_mass_coefficient",
    "pitch_added_inertia_coefficient",
    "FloatCoefficients",
    "float_coefficients",
    *_rf_all,
]
