"""Morphologies: any tensegrity harvester from bodies, nodes and members, planar or spatial.

The mechanism's part, which knows nothing of water (docs/morphologies.md):

- :mod:`.description` — the data: :class:`Morphology`, :func:`read_morphology` (TOML), checks.
- :mod:`.kinematics` — node positions, member lengths, the length Jacobian, forward and inverse
  kinematics, workspace and singularities.
- :mod:`.members` — the force laws of generators, strings and struts.
- :mod:`.statics` — equilibrium under given loads, prestress, tangent stiffness and stability.
- :mod:`.xframe` — the thesis's X-frame in the general form.
- :mod:`.drawing` — the morphology drawn in 2-D or 3-D, strings coloured by tension.

The water's part is :mod:`wavegrity.hydro.body_loads`; in waves, :mod:`wavegrity.dynamics.morphology`;
bounds, flags and the optimal PTO, :mod:`wavegrity.harvest.morphology`.
"""

from .description import DOF_NAMES, Body, Hull, Member, Morphology, Node, Water, morphology_from_dict, read_morphology
from .kinematics import (
    forward_kinematics,
    inverse_kinematics,
    length_jacobian,
    member_geometry,
    member_lengths,
    node_positions,
    workspace,
)
from .statics import (
    Equilibrium,
    ExternalLoads,
    apply_prestress,
    equilibrium,
    linearisation_at,
    solve_prestress,
    static_force,
    tangent_stiffness,
)
from .xframe import general_coordinates, thesis_coordinates, xframe_morphology

__all__ = [
    "DOF_NAMES",
    "Body",
    "Hull",
    "Member",
    "Morphology",
    "Node",
    "Water",
    "read_morphology",
    "morphology_from_dict",
    "node_positions",
    "member_lengths",
    "member_geometry",
    "length_jacobian",
    "inverse_kinematics",
    "forward_kinematics",
    "workspace",
    "ExternalLoads",
    "Equilibrium",
    "static_force",
    "tangent_stiffness",
    "equilibrium",
    "linearisation_at",
    "solve_prestress",
    "apply_prestress",
    "xframe_morphology",
    "thesis_coordinates",
    "general_coordinates",
]
