"""Equations of motion and their solutions (docs/dynamics.md).

- :mod:`.heave_steady_state` — the heaving float's frequency-domain steady state (§2.6.4).
- :mod:`.systems` — the model classes of the systems, chosen once from the case.
- :mod:`.hydrodynamics` — the case's hydrodynamics at its wave, one route for every producer.
- :mod:`.model` — the kernel's parameters of one configuration.
- :mod:`.kernel_interface` — every array layout of the compiled kernel, from named fields.
- :mod:`.equations`, :mod:`.tensegrity`, :mod:`.integrators` — the compiled kernel.
- :mod:`.run` — the one run path; :mod:`.statistics` and :mod:`.results` — what a run reports.
- :mod:`.frequency_domain` — RAOs and the optimal linear PTO.
"""

from .heave_steady_state import (
    HeaveSteadyState,
    critical_damping,
    heave_steady_state,
    max_pto_damping,
    natural_frequency,
)

__all__ = ["HeaveSteadyState", "heave_steady_state", "natural_frequency", "critical_damping", "max_pto_damping"]
