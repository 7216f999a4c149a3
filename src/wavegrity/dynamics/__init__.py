"""Equations of motion and their solutions.

- :mod:`.heave_steady_state` — the heaving float's frequency-domain steady state (§2.6.4).
"""

from .heave_steady_state import (
    HeaveSteadyState,
    critical_damping,
    heave_steady_state,
    max_pto_damping,
    natural_frequency,
)

__all__ = ["HeaveSteadyState", "heave_steady_state", "natural_frequency", "critical_damping", "max_pto_damping"]
