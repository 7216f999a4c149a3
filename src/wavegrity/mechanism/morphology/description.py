"""A morphology as data: bodies, nodes and members (docs/morphologies.md).

A harvester is described by

- **bodies**: ``float`` (a hull on the free surface), ``rigid`` (a submerged body such as a
  reaction plate or spar, with stated added mass and damping), ``point`` (a point mass with
  optional buoyancy, added mass and linear drag) and ``ground`` (the fixed seabed);
- **nodes**: points fixed on a body, given in the body's frame relative to its reference point;
- **members** between nodes of two different bodies: ``generator`` (a prismatic member with a
  linear damper, an optional spring and end stops along its line), ``string`` (tension only)
  and ``strut`` (pushes and pulls).

Each body moves in the degrees of freedom it is given: ``"free"`` (surge, sway, heave, roll,
pitch, yaw), ``"planar"`` (surge, heave, pitch), ``"fixed"``, or a list of dof names.

World frame: x along the direction the waves travel in (heading 0), y to port, z up, the
origin on the still-water surface. A body's pose is its displacement from the pose drawn in the
description: translation (x, y, z) [m] and the rotation R = R_z(yaw) R_y(pitch) R_x(roll) [rad]
about its reference point; pitch is positive about +y (the +x end goes down, as Capytaine's).

Everything is SI: lengths m, masses kg, inertias kg·m², stiffness N/m, damping N·s/m, forces N.
"""

from __future__ import annotations

import math
import tomllib
from dataclasses import dataclass, field, replace
from pathlib import Path

import numpy as np

from ...errors import InputError
from ...io import read_text

__all__ = [
    "DOF_NAMES",
    "BODY_KINDS",
    "MEMBER_KINDS",
    "Hull",
    "Body",
    "Node",
    "Member",
    "Water",
    "Morphology",
    "morphology_from_dict",
    "read_morphology",
    "read_table",
    "override",
]

#: The six rigid-body dofs, in the order of every 6-vector (Capytaine's names, lower case).
DOF_NAMES = ("surge", "sway", "heave", "roll", "pitch", "yaw")
#: Dof sets by name.
DOF_SETS = {"free": DOF_NAMES, "planar": ("surge", "heave", "pitch"), "fixed": ()}
BODY_KINDS = ("float", "rigid", "point", "ground")
MEMBER_KINDS = ("generator", "string", "strut")
HYDRO_MODELS = ("thesis", "capytaine")
#: The bundled examples (wavegrity/examples, where the shipped morphologies are).
EXAMPLES = Path(__file__).resolve().parents[2] / "examples"

_BODY_KEYS = {
    "float": {
        "kind",
        "dof",
        "position",
        "hull",
        "mass",
        "inertia",
        "cog",
        "hydro",
        "bem_omega",
        "bem_resolution",
        "viscous_damping",
    },
    "rigid": {"kind", "dof", "position", "mass", "inertia", "volume", "added_mass", "damping"},
    "point": {"kind", "dof", "position", "mass", "volume", "added_mass", "damping"},
    "ground": {"kind", "position"},
}
_HULL_KEYS = {"shape", "length", "beam", "height", "draft", "km", "ki"}
_MEMBER_KEYS = {
    "generator": {
        "kind",
        "nodes",
        "damping",
        "stiffness",
        "neutral_length",
        "stroke",
        "end_stop_stiffness",
        "end_stop_damping",
    },
    "string": {"kind", "nodes", "stiffness", "rest_length", "pretension", "damping", "breaking_load"},
    "strut": {"kind", "nodes", "stiffness", "rest_length", "damping"},
}
_NODE_KEYS = {"body", "at"}
_TOP_KEYS = {"name", "description", "source", "bodies", "nodes", "members", "water", "prestress"}


def _where(context: str, key: str) -> str:
    return f"{context}.{key}" if context else key


def _number(context: str, key: str, value, unit: str, *, minimum: float | None = None, strict: bool = False) -> float:
    name = _where(context, key)
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise InputError(f"{name} must be a number [{unit}], got {value!r}")
    v = float(value)
    if not math.isfinite(v):
        raise InputError(f"{name} must be finite [{unit}], got {value!r}")
    if minimum is not None and (v <= minimum if strict else v < minimum):
        raise InputError(f"{name} must be {'>' if strict else '>='} {minimum:g} {unit}, got {v:g}")
    return v


def _vector(context: str, key: str, value, n: int, unit: str) -> np.ndarray:
    name = _where(context, key)
    if not isinstance(value, (list, tuple)) or len(value) != n:
        raise InputError(f"{name} must be a list of {n} numbers [{unit}], got {value!r}")
    return np.array([_number(context, f"{key}[{i}]", v, unit) for i, v in enumerate(value)])


def _unknown_keys(context: str, table: dict, allowed: set) -> None:
    extra = sorted(set(table) - allowed)
    if extra:
        raise InputError(f"{_where(context, extra[0])}: unknown key (expected one of {', '.join(sorted(allowed))})")


@dataclass(frozen=True)
class Water:
    """The water the harvester stands in: depth [m] (inf for deep water), ρ [kg/m³], g [m/s²]."""

    depth: float = math.inf
    rho: float = 1030.0
    g: float = 9.8


@dataclass(frozen=True)
class Hull:
    """A box hull (the thesis's float): length along x, beam along y, height, draft [m]; Km, KI
    override the tabulated added-mass coefficients of the thesis's Figure 2-8 (None: tabulated)."""

    length: float
    beam: float
    height: float
    draft: float
    km: float | None = None
    ki: float | None = None

    @property
    def volume(self) -> float:
        """Displaced volume at the draft [m³]."""
        return self.length * self.beam * self.draft

    @property
    def waterplane_area(self) -> float:
        """A_wp = L B [m²]."""
        return self.length * self.beam


@dataclass(frozen=True)
class Body:
    """One body: its kind, its dofs (indices into :data:`DOF_NAMES`), its reference point at rest
    (world frame, [m]), its mass [kg], its inertia (Ixx, Iyy, Izz) about its centre of gravity
    [kg·m²] and that centre ``cog`` from the reference point [m] (None: a float's box centre, a
    rigid body's or point's reference point), and what the water does to it.

    ``volume`` [m³] is the displaced volume (buoyancy ρ g V up); ``added_mass`` and ``damping``
    (6 numbers, diagonal, SI per dof) are the stated hydrodynamics of ``rigid`` and ``point``
    bodies; a ``float`` gets its added mass, radiation damping, excitation and hydrostatics from
    its ``hull`` and ``hydro`` model (``"thesis"`` or ``"capytaine"``, the BEM solved on the
    frequency grid ``bem_omega`` = (ω_min, ω_max, n) [rad/s] with ``bem_resolution`` panels per
    metre), plus ``viscous_damping`` (6 numbers) if given.
    """

    name: str
    kind: str
    dofs: tuple
    position: np.ndarray
    mass: float = 0.0
    inertia: np.ndarray = field(default_factory=lambda: np.zeros(3))
    volume: float = 0.0
    added_mass: np.ndarray = field(default_factory=lambda: np.zeros(6))
    damping: np.ndarray = field(default_factory=lambda: np.zeros(6))
    hull: Hull | None = None
    hydro: str = "thesis"
    cog: np.ndarray | None = None
    bem_omega: tuple | None = None
    bem_resolution: float | None = None

    @property
    def fixed(self) -> bool:
        """True for the ground and for a body with no dof."""
        return not self.dofs


@dataclass(frozen=True)
class Node:
    """A point ``at`` [m] fixed on ``body``, in the body's frame relative to its reference point."""

    name: str
    body: str
    at: np.ndarray


@dataclass(frozen=True)
class Member:
    """A member between ``nodes`` (two node names, of different bodies).

    - generator: force along the line f = c l̇ + k (l − l_n) + end stops (tension positive);
      ``damping`` c [N·s/m], ``stiffness`` k [N/m], ``neutral_length`` l_n [m] (default: its
      length at rest), ``stroke`` (l_min, l_max) [m] outside which end stops of
      ``end_stop_stiffness`` [N/m] and ``end_stop_damping`` [N·s/m] push back;
    - string: f = max(k (l − l_0) + c l̇, 0) while l > l_0, else 0 (tension only); ``rest_length``
      l_0 [m], or ``pretension`` T_0 [N] at rest (l_0 = l_rest − T_0/k); ``breaking_load`` [N];
    - strut: f = k (l − l_0) + c l̇ (pushes and pulls), ``rest_length`` default its length at rest.
    """

    name: str
    kind: str
    nodes: tuple
    stiffness: float = 0.0
    damping: float = 0.0
    rest_length: float | None = None
    pretension: float | None = None
    breaking_load: float = math.inf
    stroke: tuple = (-math.inf, math.inf)
    end_stop_stiffness: float = 0.0
    end_stop_damping: float = 0.0


@dataclass(frozen=True)
class Morphology:
    """A harvester described by bodies, nodes and members (checked on construction by
    :func:`morphology_from_dict`). ``prestress`` maps member names to a target tension [N] at the
    drawn pose or to ``"solve"`` (the tension that holds the pose), turned into rest lengths by
    :func:`.statics.apply_prestress`."""

    name: str
    bodies: dict
    nodes: dict
    members: tuple
    water: Water = Water()
    description: str = ""
    source: str = ""
    prestress: dict = field(default_factory=dict)
    _derived: dict = field(default_factory=dict, init=False, compare=False, repr=False)

    def derived(self, name: str, build):
        """``build(self)``, computed once per morphology (index arrays of the fast paths); a copy
        made by :func:`dataclasses.replace` starts with none."""
        if name not in self._derived:
            self._derived[name] = build(self)
        return self._derived[name]

    @property
    def moving_bodies(self) -> tuple:
        """Bodies with at least one dof, in description order."""
        return tuple(b for b in self.bodies.values() if b.dofs)

    @property
    def coordinates(self) -> tuple:
        """The generalized coordinates: (body name, dof name) per coordinate, in order."""
        return tuple((b.name, DOF_NAMES[d]) for b in self.moving_bodies for d in b.dofs)

    @property
    def n_coordinates(self) -> int:
        """Number of generalized coordinates."""
        return len(self.coordinates)

    @property
    def planar(self) -> bool:
        """True when every moving body is restricted to surge, heave and pitch (the x-z plane)."""
        return all(set(b.dofs) <= {0, 2, 4} for b in self.moving_bodies)

    def member(self, name: str) -> Member:
        """The member called ``name``."""
        for m in self.members:
            if m.name == name:
                return m
        raise InputError(f"no member {name!r} in morphology {self.name!r} (members: {', '.join(self.member_names)})")

    @property
    def member_names(self) -> tuple:
        """Member names, in order."""
        return tuple(m.name for m in self.members)

    def of_kind(self, kind: str) -> tuple:
        """Indices of the members of ``kind``."""
        return tuple(i for i, m in enumerate(self.members) if m.kind == kind)

    def with_members(self, **changes) -> "Morphology":
        """A copy with members replaced: ``name=Member`` pairs."""
        members = tuple(changes.get(m.name, m) for m in self.members)
        return replace(self, members=members)


# ---------------------------------------------------------------- parsing


def _dofs(context: str, value) -> tuple:
    if isinstance(value, str):
        if value not in DOF_SETS:
            raise InputError(f"{context}.dof must be 'free', 'planar', 'fixed' or a list of dof names, got {value!r}")
        names = DOF_SETS[value]
    elif isinstance(value, (list, tuple)):
        names = tuple(value)
        for n in names:
            if n not in DOF_NAMES:
                raise InputError(f"{context}.dof: unknown dof {n!r} (expected {', '.join(DOF_NAMES)})")
        if len(set(names)) != len(names):
            raise InputError(f"{context}.dof lists a dof twice: {list(names)!r}")
    else:
        raise InputError(f"{context}.dof must be 'free', 'planar', 'fixed' or a list of dof names, got {value!r}")
    return tuple(sorted(DOF_NAMES.index(n) for n in names))


def _hull(context: str, table) -> Hull:
    if not isinstance(table, dict):
        raise InputError(f"{context}.hull must be a table, got {table!r}")
    _unknown_keys(f"{context}.hull", table, _HULL_KEYS)
    shape = table.get("shape", "box")
    if shape != "box":
        raise InputError(f"{context}.hull.shape: only 'box' is available so far, got {shape!r}")
    vals = {}
    for key in ("length", "beam", "height", "draft"):
        if key not in table:
            raise InputError(f"{context}.hull.{key} is required [m]")
        vals[key] = _number(f"{context}.hull", key, table[key], "m", minimum=0.0, strict=True)
    if not vals["draft"] < vals["height"]:
        raise InputError(
            f"{context}.hull.draft must be < height = {vals['height']:g} m (a floating hull), got {vals['draft']:g} m"
        )
    for key in ("km", "ki"):
        if key in table:
            vals[key] = _number(f"{context}.hull", key, table[key], "-", minimum=0.0, strict=True)
    return Hull(**vals)


def _body(name: str, table, water: Water) -> Body:
    context = f"bodies.{name}"
    if not isinstance(table, dict):
        raise InputError(f"{context} must be a table, got {table!r}")
    kind = table.get("kind")
    if kind not in BODY_KINDS:
        raise InputError(f"{context}.kind must be one of {', '.join(BODY_KINDS)}, got {kind!r}")
    _unknown_keys(context, table, _BODY_KEYS[kind])
    position = _vector(context, "position", table.get("position", [0.0, 0.0, 0.0]), 3, "m")
    if kind == "ground":
        return Body(name, kind, (), position)
    dofs = _dofs(context, table.get("dof", "free" if kind != "point" else ["surge", "sway", "heave"]))
    if kind == "point" and set(dofs) - {0, 1, 2}:
        raise InputError(f"{context}.dof: a point mass has no rotation, got {[DOF_NAMES[d] for d in dofs]!r}")
    kw = {}
    if kind == "float":
        if "hull" not in table:
            raise InputError(f"{context}.hull is required for a float")
        hull = _hull(context, table["hull"])
        hydro = table.get("hydro", "thesis")
        if hydro not in HYDRO_MODELS:
            raise InputError(f"{context}.hydro must be one of {', '.join(HYDRO_MODELS)}, got {hydro!r}")
        kw.update(hull=hull, hydro=hydro, volume=hull.volume)
        if "bem_omega" in table:
            if hydro != "capytaine":
                raise InputError(f"{context}.bem_omega is for hydro = 'capytaine', got hydro = {hydro!r}")
            grid = table["bem_omega"]
            if not (isinstance(grid, list) and len(grid) == 3):
                raise InputError(
                    f"{context}.bem_omega must be [omega_min, omega_max, n] [rad/s, rad/s, -], got {grid!r}"
                )
            lo = _number(context, "bem_omega[0]", grid[0], "rad/s", minimum=0.0, strict=True)
            hi = _number(context, "bem_omega[1]", grid[1], "rad/s", minimum=lo)
            n = grid[2]
            if isinstance(n, bool) or not isinstance(n, int) or not 1 <= n <= 200:
                raise InputError(f"{context}.bem_omega[2] must be a whole number of frequencies in 1..200, got {n!r}")
            if (n == 1) != (hi == lo):
                raise InputError(f"{context}.bem_omega: one frequency needs omega_min = omega_max, got {grid!r}")
            kw["bem_omega"] = (lo, hi, n)
        if "bem_resolution" in table:
            if hydro != "capytaine":
                raise InputError(f"{context}.bem_resolution is for hydro = 'capytaine', got hydro = {hydro!r}")
            res = _number(context, "bem_resolution", table["bem_resolution"], "panels/m", minimum=0.0, strict=True)
            if res > 40:
                raise InputError(
                    f"{context}.bem_resolution must be <= 40 panels/m (the BEM's cost grows as its cube), got {res:g}"
                )
            kw["bem_resolution"] = res
        default_mass = water.rho * hull.volume  # floats at its draft
        mass = _number(context, "mass", table.get("mass", default_mass), "kg", minimum=0.0, strict=True)
        # a uniform solid box about its centre: I = m (b² + c²)/12 (the thesis's I_y = m(L² + Z²)/12, 3-37)
        h, b, ln = hull.height, hull.beam, hull.length
        default_inertia = [mass * (b * b + h * h) / 12, mass * (ln * ln + h * h) / 12, mass * (ln * ln + b * b) / 12]
        if "cog" in table:
            kw["cog"] = _vector(context, "cog", table["cog"], 3, "m")
        if "viscous_damping" in table:
            kw["damping"] = _vector(context, "viscous_damping", table["viscous_damping"], 6, "SI")
            if np.any(kw["damping"] < 0):
                raise InputError(f"{context}.viscous_damping must be >= 0, got {list(kw['damping'])}")
    else:
        if "mass" not in table:
            raise InputError(f"{context}.mass is required [kg]")
        mass = _number(context, "mass", table["mass"], "kg", minimum=0.0, strict=True)
        default_inertia = [0.0, 0.0, 0.0]
        kw["volume"] = _number(context, "volume", table.get("volume", 0.0), "m^3", minimum=0.0)
        for key in ("added_mass", "damping"):
            if key in table:
                v = table[key]
                n = 3 if kind == "point" else 6
                vec = _vector(context, key, v, n, "SI")
                if np.any(vec < 0):
                    raise InputError(f"{context}.{key} must be >= 0, got {list(vec)}")
                kw[key] = np.concatenate([vec, np.zeros(6 - n)])
    inertia = _vector(context, "inertia", table.get("inertia", default_inertia), 3, "kg m^2")
    if np.any(inertia < 0):
        raise InputError(f"{context}.inertia must be >= 0 kg m^2, got {list(inertia)}")
    for d in dofs:
        if d >= 3 and inertia[d - 3] + (kw.get("added_mass", np.zeros(6))[d]) <= 0:
            raise InputError(f"{context}: dof {DOF_NAMES[d]} has no inertia (inertia[{d - 3}] = 0)")
    return Body(name, kind, dofs, position, mass, inertia, **kw)


def _member(i: int, table, nodes: dict) -> Member:
    if not isinstance(table, dict):
        raise InputError(f"members[{i}] must be a table, got {table!r}")
    name = table.get("name")
    if not isinstance(name, str) or not name:
        raise InputError(f"members[{i}].name must be a non-empty string, got {name!r}")
    context = f"members.{name}"
    kind = table.get("kind")
    if kind not in MEMBER_KINDS:
        raise InputError(f"{context}.kind must be one of {', '.join(MEMBER_KINDS)}, got {kind!r}")
    _unknown_keys(context, {k: v for k, v in table.items() if k != "name"}, _MEMBER_KEYS[kind])
    ends = table.get("nodes")
    if not isinstance(ends, (list, tuple)) or len(ends) != 2 or not all(isinstance(e, str) for e in ends):
        raise InputError(f"{context}.nodes must be two node names, got {ends!r}")
    for e in ends:
        if e not in nodes:
            raise InputError(f"{context}: unknown node {e!r} (nodes: {', '.join(nodes)})")
    a, b = (nodes[e] for e in ends)
    if a.body == b.body:
        raise InputError(f"{context}: both nodes {ends[0]!r} and {ends[1]!r} are on body {a.body!r}")
    kw = {}
    kw["stiffness"] = _number(context, "stiffness", table.get("stiffness", 0.0), "N/m", minimum=0.0)
    kw["damping"] = _number(context, "damping", table.get("damping", 0.0), "N s/m", minimum=0.0)
    if kind in ("string", "strut") and kw["stiffness"] <= 0:
        raise InputError(f"{context}.stiffness must be > 0 N/m for a {kind}, got {kw['stiffness']:g}")
    if "rest_length" in table:
        kw["rest_length"] = _number(context, "rest_length", table["rest_length"], "m", minimum=0.0, strict=True)
    if "neutral_length" in table:
        kw["rest_length"] = _number(context, "neutral_length", table["neutral_length"], "m", minimum=0.0, strict=True)
    if "pretension" in table:
        if "rest_length" in table:
            raise InputError(f"{context}: give rest_length or pretension, not both")
        kw["pretension"] = _number(context, "pretension", table["pretension"], "N", minimum=0.0)
    if "breaking_load" in table:
        kw["breaking_load"] = _number(context, "breaking_load", table["breaking_load"], "N", minimum=0.0, strict=True)
    if "stroke" in table:
        s = _vector(context, "stroke", table["stroke"], 2, "m")
        if not 0 <= s[0] < s[1]:
            raise InputError(
                f"{context}.stroke must be [l_min, l_max] with 0 <= l_min < l_max m, got {[float(v) for v in s]}"
            )
        kw["stroke"] = (float(s[0]), float(s[1]))
    for key in ("end_stop_stiffness", "end_stop_damping"):
        if key in table:
            kw[key] = _number(context, key, table[key], "SI", minimum=0.0)
    return Member(name, kind, tuple(ends), **kw)


def morphology_from_dict(table: dict, *, name: str = "morphology") -> Morphology:
    """Check a ``[morphology]`` table (as parsed from TOML) and build the :class:`Morphology`.

    Every error is one line naming the body, node or member: an unknown kind or key, a node on an
    unknown body, a member between two nodes of one body, a member of zero length, a body with
    nothing holding it (a moving body with no member and no hydrostatics), ...
    """
    if not isinstance(table, dict):
        raise InputError(f"morphology must be a table, got {table!r}")
    _unknown_keys("morphology", table, _TOP_KEYS)
    water_t = table.get("water", {})
    if not isinstance(water_t, dict):
        raise InputError(f"morphology.water must be a table, got {water_t!r}")
    _unknown_keys("water", water_t, {"depth", "rho", "g"})
    depth = water_t.get("depth", math.inf)
    water = Water(
        math.inf
        if depth == "inf" or depth == math.inf
        else _number("water", "depth", depth, "m", minimum=0, strict=True),
        _number("water", "rho", water_t.get("rho", 1030.0), "kg/m^3", minimum=0, strict=True),
        _number("water", "g", water_t.get("g", 9.8), "m/s^2", minimum=0, strict=True),
    )
    bodies_t = table.get("bodies")
    if not isinstance(bodies_t, dict) or not bodies_t:
        raise InputError("morphology.bodies must be a table of bodies, got none")
    bodies = {n: _body(n, t, water) for n, t in bodies_t.items()}
    nodes_t = table.get("nodes")
    if not isinstance(nodes_t, dict) or not nodes_t:
        raise InputError("morphology.nodes must be a table of nodes, got none")
    nodes = {}
    for n, t in nodes_t.items():
        if not isinstance(t, dict):
            raise InputError(f"nodes.{n} must be a table {{body = ..., at = [x, y, z]}}, got {t!r}")
        _unknown_keys(f"nodes.{n}", t, _NODE_KEYS)
        body = t.get("body")
        if body not in bodies:
            raise InputError(f"nodes.{n}: unknown body {body!r} (bodies: {', '.join(bodies)})")
        nodes[n] = Node(n, body, _vector(f"nodes.{n}", "at", t.get("at"), 3, "m"))
    members_t = table.get("members")
    if not isinstance(members_t, list) or not members_t:
        raise InputError("morphology.members must be an array of member tables ([[morphology.members]]), got none")
    members = tuple(_member(i, t, nodes) for i, t in enumerate(members_t))
    names = [m.name for m in members]
    for m in names:
        if names.count(m) > 1:
            raise InputError(f"members.{m}: two members have this name")
    if not any(b.dofs for b in bodies.values()):
        raise InputError("morphology: no body moves (every body is fixed or ground)")
    for b in bodies.values():
        if b.kind == "float":
            if b.position[2] != 0.0:
                raise InputError(
                    f"bodies.{b.name}.position: a float's reference point is on still water (z = 0), got z = {b.position[2]:g} m"
                )
            if not b.hull.draft < water.depth:
                raise InputError(
                    f"bodies.{b.name}.hull.draft {b.hull.draft:g} m must be < water.depth = {water.depth:g} m"
                )
    for n in nodes.values():
        z = bodies[n.body].position[2] + n.at[2]
        if z < -water.depth * (1 + 1e-12):
            raise InputError(f"nodes.{n.name}: at z = {z:g} m, below the seabed (water.depth = {water.depth:g} m)")
    prestress = table.get("prestress", {})
    if not isinstance(prestress, dict):
        raise InputError(f"morphology.prestress must be a table of member = tension [N], got {prestress!r}")
    morph = Morphology(
        str(table.get("name", name)),
        bodies,
        nodes,
        members,
        water,
        str(table.get("description", "")),
        str(table.get("source", "")),
        {},
    )
    checked = {}
    for key, value in prestress.items():
        if key not in morph.member_names:
            raise InputError(f"prestress.{key}: unknown member {key!r} (members: {', '.join(morph.member_names)})")
        m = morph.member(key)
        if m.stiffness <= 0:
            raise InputError(f"prestress.{key}: a member without stiffness cannot be prestressed (stiffness = 0)")
        if value == "solve":
            checked[key] = "solve"
            continue
        checked[key] = _number("prestress", key, value, "N")
        if m.kind == "string" and checked[key] < 0:
            raise InputError(f"prestress.{key}: a string cannot push, got a tension of {checked[key]:g} N")
    morph = replace(morph, prestress=checked)
    _check_geometry(morph)
    return morph


def _check_geometry(morph: Morphology) -> None:
    """Zero-length members, and moving bodies that nothing holds."""
    # at the drawn pose a node is at its body's position plus its offset (K1 with t = 0, R = I)
    at = {n.name: morph.bodies[n.body].position + n.at for n in morph.nodes.values()}
    lengths = [float(np.linalg.norm(at[m.nodes[1]] - at[m.nodes[0]])) for m in morph.members]
    held = set()
    for m, length in zip(morph.members, lengths):
        if not length > 1e-9:
            raise InputError(
                f"members.{m.name}: zero length at rest (nodes {m.nodes[0]!r} and {m.nodes[1]!r} coincide)"
            )
        held.update(morph.nodes[n].body for n in m.nodes)
        if m.rest_length is None and m.pretension is not None and m.stiffness > 0:
            if not m.pretension / m.stiffness < length:
                raise InputError(
                    f"members.{m.name}.pretension {m.pretension:g} N at stiffness {m.stiffness:g} N/m needs a rest "
                    f"length <= 0 (length at rest {length:.6g} m)"
                )
    for b in morph.moving_bodies:
        if b.name not in held and b.kind != "float":
            raise InputError(f"bodies.{b.name}: a moving body with no member attached and no hydrostatics")


def override(table: dict, path: str, value) -> dict:
    """A copy of a ``[morphology]`` table with one key set (the keys a study varies).

    ``path``: ``water.depth``; ``bodies.<body>.<key>`` (``bodies.buoy.mass``,
    ``bodies.buoy.hull.draft``); ``nodes.<node>.at`` or one of its coordinates
    ``nodes.<node>.x|y|z`` [m]; ``members.<member>.<key>`` (``members.T1.damping``);
    ``prestress.<member>``. An unknown body, node or member is refused in one line; the value is
    checked when the morphology is built.
    """
    import copy

    out = copy.deepcopy(table)
    parts = path.split(".")
    head = parts[0]
    if head == "water" and len(parts) == 2:
        out.setdefault("water", {})[parts[1]] = value
        return out
    if head == "prestress" and len(parts) == 2:
        out.setdefault("prestress", {})[parts[1]] = value
        return out
    if head in ("bodies", "nodes") and len(parts) >= 3:
        group = out.get(head, {})
        if parts[1] not in group:
            raise InputError(
                f"{path}: unknown {head[:-1] if head == 'nodes' else 'body'} {parts[1]!r} (known: {', '.join(group)})"
            )
        item = group[parts[1]]
        if head == "nodes" and len(parts) == 3 and parts[2] in ("x", "y", "z"):
            at = list(item.get("at", [0.0, 0.0, 0.0]))
            at["xyz".index(parts[2])] = value
            item["at"] = at
            return out
        for key in parts[2:-1]:
            item = item.setdefault(key, {})
        item[parts[-1]] = value
        return out
    if head == "members" and len(parts) == 3:
        for m in out.get("members", []):
            if m.get("name") == parts[1]:
                m[parts[2]] = value
                return out
        names = ", ".join(str(m.get("name")) for m in out.get("members", []))
        raise InputError(f"{path}: unknown member {parts[1]!r} (members: {names})")
    raise InputError(
        f"{path}: not a morphology key (water.KEY, bodies.BODY.KEY, nodes.NODE.at|x|y|z, members.MEMBER.KEY, prestress.MEMBER)"
    )


def read_table(source) -> tuple[dict, str]:
    """The ``[morphology]`` table of ``source`` (a TOML file, a shipped name, or a dict) and its name."""
    if isinstance(source, dict):
        return source.get("morphology", source), str(source.get("name", "morphology"))
    path = Path(source)
    if not path.exists() and path.suffix in ("", ".toml") and path.parent == Path("."):
        shipped = EXAMPLES / (path.name if path.suffix else f"{path.name}.toml")
        if shipped.is_file():
            path = shipped
    text = read_text(path, "morphology file")  # one line if missing, a directory, or not UTF-8
    try:
        doc = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise InputError(f"{path} is not valid TOML: {exc}") from None
    if "morphology" not in doc:
        raise InputError(f"{path} has no [morphology] table")
    return doc["morphology"], path.stem


def read_morphology(source, overrides: dict | None = None) -> Morphology:
    """A morphology as described: from a TOML file (its ``[morphology]`` table), a shipped
    example's name (``"prism3"``), or an already-parsed table.

    ``overrides``: ``{path: value}`` set first (:func:`override`). The description's
    ``prestress`` table is kept, not solved: it needs the water's loads (buoyancy, hydrostatics),
    which :func:`wavegrity.dynamics.morphology.load_morphology` adds.
    """
    table, name = read_table(source)
    for path, value in (overrides or {}).items():
        table = override(table, path, value)
    return morphology_from_dict(table, name=name)
