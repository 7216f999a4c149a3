"""The X-frame tensegrity mechanism (thesis §3.1, Figures 3-2 and 3-3, Table 3-1).

Planar, in the x-z plane: the origin O is the left base joint (joint 1) and
the base a6 runs along +x to the right base joint R = (L0, 0) (joint 6);
z points up. The chain (Table 3-1) is

    O --(0θ1, revolute)-- generator 1S2 (prismatic) --(2θ3)-- platform a3 = L
      --(3θ4)-- generator 4S5 (prismatic) --(5θ6)-- R --(base a6 = L0)-- O

The generator 1S2 runs from O to the platform joint P1 (joint 3); the
platform a3 runs from P1 to P2 (joint 4), at angle φ from +x toward +z; the
generator 4S5 runs from P2 to R. The two elastic ties close the X: tie A
from O to P2 (length LA), tie B from R to P1 (length LB). The platform's
reference point p lies on the platform at distance Lpxz from P1 (3-9).

All revolute axes are parallel to −y (s1 = s3 = s4 = s6 = [0, −1, 0], §3.3),
so a positive joint rate turns a link counter-clockwise in the x-z view, the
sense of φ.
"""

from __future__ import annotations

from dataclasses import dataclass

from .._validation import positive
from ..errors import InputError

__all__ = ["XFrame"]


@dataclass(frozen=True)
class XFrame:
    """Constant parameters of the X-frame (Table 3-1).

    Parameters
    ----------
    platform_length : float
        a3 = L, length of the top platform between its joints P1 and P2 [m].
    base_length : float
        a6 = L0, distance between the base joints O and R [m].
    point_offset : float
        Lpxz, distance from P1 to the platform point p along the platform [m],
        0 < Lpxz < L (Lpxz = L/2: p at mid-platform).
    """

    platform_length: float
    base_length: float
    point_offset: float

    def __post_init__(self) -> None:
        object.__setattr__(self, "platform_length", float(positive("platform_length", self.platform_length, "m")))
        object.__setattr__(self, "base_length", float(positive("base_length", self.base_length, "m")))
        object.__setattr__(self, "point_offset", float(positive("point_offset", self.point_offset, "m")))
        if not self.point_offset < self.platform_length:
            raise InputError(
                f"point_offset must be < platform_length = {self.platform_length:g} m (p on the platform), got {self.point_offset:g} m"
            )

    @classmethod
    def centred(cls, platform_length: float, base_length: float) -> "XFrame":
        """An X-frame with p at mid-platform, Lpxz = L/2 (as in §3.4 and §4.4)."""
        return cls(platform_length, base_length, 0.5 * float(platform_length))
