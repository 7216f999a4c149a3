"""Morphologies in waves: the bodies' water loads assembled, modes, RAOs, a reference time domain.

- :mod:`.linear` — :func:`water_system` (the bodies' matrices over the coordinates), the
  undamped modes with added mass, the linear response (L1) and its absorbed power (L2).
- :mod:`.timedomain` — a reference time-domain run (scipy DOP853) with its energy balance.
- :mod:`.xframe_case` — a tensegrity case's X-frame in the general form, with the case's loads.

:func:`load_morphology` reads a description (:func:`wavegrity.mechanism.morphology.read_morphology`)
and solves its prestress table under the water's loads, so that the drawn pose is the
equilibrium it describes; :func:`still_water_equilibrium` is the equilibrium in still water.
"""

from __future__ import annotations

from ...mechanism.morphology.description import Morphology, read_morphology
from ...mechanism.morphology.statics import Equilibrium, apply_prestress, equilibrium
from .linear import LinearResponse, Modes, WaterSystem, linear_response, member_damping, natural_modes, water_system
from .timedomain import ReferenceRun, reference_run, right_hand_side

# .xframe_case (the bridge to a tensegrity case) is imported from its module: it loads the compiled
# kernel's parameters (numba), 0.3 s that an analysis of a morphology does not need.

__all__ = [
    "load_morphology",
    "still_water_equilibrium",
    "WaterSystem",
    "water_system",
    "Modes",
    "natural_modes",
    "LinearResponse",
    "linear_response",
    "member_damping",
    "ReferenceRun",
    "reference_run",
    "right_hand_side",
]


def load_morphology(source, overrides: dict | None = None, *, prestress: bool = True) -> Morphology:
    """A morphology ready for analysis: read (a TOML file, a shipped name such as ``"prism3"``, or
    a dict; ``overrides`` ``{path: value}`` as :func:`wavegrity.mechanism.morphology.description.override`
    takes them) and, with ``prestress`` and a ``prestress`` table, its rest lengths solved under
    buoyancy, weight and hydrostatics at the drawn pose (:func:`.statics.apply_prestress`)."""
    morph = read_morphology(source, overrides)
    if not (prestress and morph.prestress):
        return morph
    return apply_prestress(morph, loads=water_system(morph, None))


def still_water_equilibrium(morph: Morphology, q0=None, *, matrices=None, require_stable: bool = True) -> Equilibrium:
    """The equilibrium of ``morph`` in still water (buoyancy, weight, hydrostatics, members)."""
    return equilibrium(morph, q0, loads=water_system(morph, None, matrices=matrices), require_stable=require_stable)
