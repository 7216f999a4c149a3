"""The tensegrity mechanisms: the thesis's X-frame (ch. 3), and any morphology of bodies, nodes and members.

- :mod:`.xframe` — :class:`XFrame`, the constant parameters (Table 3-1), and the frame conventions.
- :mod:`.position` — forward and reverse position analysis (3-1 to 3-15).
- :mod:`.screws` — Plücker coordinates of the joint axes (3-16 to 3-23).
- :mod:`.velocity` — screw-theory velocity analysis and the Jacobian (3-24 to 3-32).
- :mod:`.drawing` — the mechanism drawn in a pose.
- :mod:`.morphology` — any harvester from bodies, nodes and members (the X-frame among them).
"""

from .drawing import draw_xframe, tie_polyline
from .position import THESIS_BRANCH, JointState, Pose, assembly_branch, forward_position, reverse_position
from .screws import joint_screws, prismatic_screw, revolute_screw
from .velocity import (
    MAX_CONDITION,
    JointRates,
    PlatformVelocity,
    forward_velocity,
    jacobian,
    joint_state_from_joints,
    reverse_velocity,
)
from .xframe import XFrame

__all__ = [
    "XFrame",
    "draw_xframe",
    "tie_polyline",
    "Pose",
    "JointState",
    "THESIS_BRANCH",
    "reverse_position",
    "forward_position",
    "assembly_branch",
    "joint_screws",
    "revolute_screw",
    "prismatic_screw",
    "forward_velocity",
    "reverse_velocity",
    "jacobian",
    "joint_state_from_joints",
    "JointRates",
    "PlatformVelocity",
    "MAX_CONDITION",
]
