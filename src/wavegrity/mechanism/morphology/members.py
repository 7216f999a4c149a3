"""Force laws of the members and their generalized forces (docs/morphologies.md, "Members").

Every member pulls its two nodes together with a tension f (negative: it pushes them apart).
By virtual work its generalized force is

    Q_m = −f ∂l/∂q                                                            (M1)

and, for the elastic part f_e = ∂E/∂l of a stored energy E(l), Q = −∂E/∂q.

- string (tension only):  f = max(k (l − l₀) + c l̇, 0) while l > l₀, else 0;  E = ½ k ⟨l − l₀⟩²
- strut (pushes and pulls): f = k (l − l₀) + c l̇;                             E = ½ k (l − l₀)²
- generator: f = c l̇ + k (l − l_n) + f_stop, with end stops outside [l_min, l_max] that push
  back (k_s, c_s) and never pull — the thesis's PTO on 1S2 and 4S5 (§3.4) in the general form;
  E = ½ k (l − l_n)² + ½ k_s ⟨l_min − l⟩² + ½ k_s ⟨l − l_max⟩².

The power the generator's damper absorbs is c l̇² [W]; every other non-elastic power
(f − f_e) l̇ is dissipated (member damping, end stops).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .description import Morphology
from .kinematics import MemberGeometry, member_lengths

__all__ = ["rest_lengths", "MemberForces", "member_forces", "elastic_energy", "generalized_member_forces"]


def rest_lengths(morph: Morphology) -> np.ndarray:
    """The rest (strings, struts) or neutral (generators) length of every member [m]: as given,
    or from the pretension at the drawn pose (l₀ = l_rest − T₀/k), or the length at rest."""
    at_rest = member_lengths(morph, np.zeros(morph.n_coordinates))
    out = np.empty(len(morph.members))
    for i, m in enumerate(morph.members):
        if m.rest_length is not None:
            out[i] = m.rest_length
        elif m.pretension is not None and m.stiffness > 0:
            out[i] = at_rest[i] - m.pretension / m.stiffness
        else:
            out[i] = at_rest[i]
    return out


@dataclass(frozen=True)
class MemberForces:
    """Per member: tension ``tension`` [N] (positive pulls), its elastic part ``elastic`` [N],
    ``rate`` l̇ [m/s], ``absorbed`` power c l̇² of a generator's damper [W], ``dissipated`` power
    of member damping and end stops [W], ``slack`` (strings at or below rest length),
    ``end_stop`` (generators outside their stroke), ``broken`` (strings above their breaking
    load)."""

    tension: np.ndarray
    elastic: np.ndarray
    rate: np.ndarray
    absorbed: np.ndarray
    dissipated: np.ndarray
    slack: np.ndarray
    end_stop: np.ndarray
    broken: np.ndarray


class _Laws:
    """The members' parameters as arrays, for the vectorised force laws."""

    def __init__(self, morph: Morphology):
        ms = morph.members
        self.string = np.array([m.kind == "string" for m in ms])
        self.generator = np.array([m.kind == "generator" for m in ms])
        self.k = np.array([m.stiffness for m in ms])
        self.c = np.array([m.damping for m in ms])
        self.ks = np.array([m.end_stop_stiffness if m.kind == "generator" else 0.0 for m in ms])
        # the stroke where a stop exists (elsewhere never used: 0 keeps the arithmetic finite)
        self.lo = np.array([m.stroke[0] for m in ms])
        self.hi = np.array([m.stroke[1] for m in ms])
        self.lo = np.where(self.ks > 0, self.lo, 0.0)
        self.hi = np.where(self.ks > 0, self.hi, 0.0)
        self.cs = np.array([m.end_stop_damping for m in ms])
        self.breaking = np.array([m.breaking_load for m in ms])
        self.stops = bool(np.any(self.ks > 0))


def member_forces(morph: Morphology, geometry: MemberGeometry, qdot, rest: np.ndarray) -> MemberForces:
    """The force laws (M-module docstring) at the geometry ``geometry`` and rates ``qdot``."""
    law = morph.derived("laws", _Laws)
    ldot = geometry.jacobian @ np.asarray(qdot, float)
    ln = geometry.length
    e = ln - rest
    slack = law.string & ~(e > 0)
    fe = np.where(slack, 0.0, law.k * e)
    f = np.where(slack, 0.0, fe + law.c * ldot)
    f = np.where(law.string, np.maximum(f, 0.0), f)
    absorbed = np.where(law.generator, law.c * ldot * ldot, 0.0)
    stop = np.zeros(ln.shape, bool)
    if law.stops:
        below = (law.ks > 0) & (ln < law.lo)
        above = (law.ks > 0) & (ln > law.hi)
        stop = below | above
        fs_e = np.where(below, -law.ks * (law.lo - ln), np.where(above, law.ks * (ln - law.hi), 0.0))
        fs = np.where(
            below, np.minimum(fs_e + law.cs * ldot, 0.0), np.where(above, np.maximum(fs_e + law.cs * ldot, 0.0), 0.0)
        )
        fe = fe + fs_e
        f = f + fs
    broken = law.string & (fe > law.breaking)
    dissipated = (f - fe) * ldot - absorbed
    return MemberForces(f, fe, ldot, absorbed, dissipated, slack, stop, broken)


def member_forces_reference(morph: Morphology, geometry: MemberGeometry, qdot, rest: np.ndarray) -> MemberForces:
    """The force laws written member by member (the readable form; a test keeps
    :func:`member_forces`, its vectorised twin, equal to it)."""
    qdot = np.asarray(qdot, float)
    lengths = geometry.length
    ldot = geometry.jacobian @ qdot
    m = len(morph.members)
    f = np.zeros(m)
    fe = np.zeros(m)
    absorbed = np.zeros(m)
    slack = np.zeros(m, bool)
    stop = np.zeros(m, bool)
    broken = np.zeros(m, bool)
    for i, mem in enumerate(morph.members):
        k, c, e = mem.stiffness, mem.damping, lengths[i] - rest[i]
        if mem.kind == "string":
            if e > 0:
                fe[i] = k * e
                f[i] = max(fe[i] + c * ldot[i], 0.0)
            else:
                slack[i] = True
            broken[i] = fe[i] > mem.breaking_load
        elif mem.kind == "strut":
            fe[i] = k * e
            f[i] = fe[i] + c * ldot[i]
        else:  # generator
            fe[i] = k * e
            f[i] = fe[i] + c * ldot[i]
            absorbed[i] = c * ldot[i] ** 2
            lo, hi = mem.stroke
            ks, cs = mem.end_stop_stiffness, mem.end_stop_damping
            if ks > 0 and (lengths[i] < lo or lengths[i] > hi):
                stop[i] = True
                if lengths[i] < lo:  # pushes the nodes apart: negative tension, never positive
                    fs_e = -ks * (lo - lengths[i])
                    fs = min(fs_e + cs * ldot[i], 0.0)
                else:
                    fs_e = ks * (lengths[i] - hi)
                    fs = max(fs_e + cs * ldot[i], 0.0)
                fe[i] += fs_e
                f[i] += fs
    # every non-elastic power not absorbed by a generator's damper is dissipated
    dissipated = (f - fe) * ldot - absorbed
    return MemberForces(f, fe, ldot, absorbed, dissipated, slack, stop, broken)


def elastic_energy(morph: Morphology, lengths, rest: np.ndarray) -> float:
    """Energy stored in the members [J] at member ``lengths`` [m]."""
    total = 0.0
    for mem, ln, r in zip(morph.members, np.asarray(lengths, float), rest):
        e = ln - r
        if mem.kind == "string":
            total += 0.5 * mem.stiffness * max(e, 0.0) ** 2
        else:
            total += 0.5 * mem.stiffness * e * e
            if mem.kind == "generator" and mem.end_stop_stiffness > 0:
                lo, hi = mem.stroke
                total += 0.5 * mem.end_stop_stiffness * (max(lo - ln, 0.0) ** 2 + max(ln - hi, 0.0) ** 2)
    return total


def generalized_member_forces(geometry: MemberGeometry, forces: MemberForces) -> np.ndarray:
    """Q = −Σ_m f_m ∂l_m/∂q over the coordinates [N or N·m] (M1)."""
    return -(forces.tension @ geometry.jacobian)
