"""Morphologies (docs/morphologies.md): the general form against the X-frame's closed forms and
compiled kernel, an independent sympy derivation, identities (energy balance, statics as a fixed
point of the dynamics), time domain against frequency domain, symmetry, and the errors."""

import json
import math
from dataclasses import replace

import numpy as np
import pytest

from wavegrity.cases import load_case
from wavegrity.dynamics.morphology import (
    linear_response,
    load_morphology,
    natural_modes,
    still_water_equilibrium,
    water_system,
)
from wavegrity.dynamics.morphology.timedomain import reference_run, right_hand_side
from wavegrity.dynamics.morphology.xframe_case import xframe_from_case
from wavegrity.errors import InputError, SolutionError, WavegrityError
from wavegrity.harvest.morphology import analyse
from wavegrity.mechanism.morphology import (
    forward_kinematics,
    inverse_kinematics,
    length_jacobian,
    member_geometry,
    solve_prestress,
    static_force,
    tangent_stiffness,
    workspace,
)
from wavegrity.mechanism.morphology.members import member_forces, rest_lengths
from wavegrity.mechanism.morphology.xframe import general_coordinates, thesis_coordinates

SHIPPED = ["xframe", "three_tether", "prism3", "float_and_plate", "two_tether"]
SIGN = np.array([1.0, 1.0, -1.0])


def _case(**over):
    return load_case("examples/thesis_tensegrity.toml", {k.replace("__", "."): v for k, v in over.items()})


# ------------------------------------------------------------------ the X-frame through the general path


def test_vectorised_force_laws_equal_the_member_by_member_ones():
    from wavegrity.mechanism.morphology.members import member_forces_reference

    morph, _, _ = xframe_from_case(_case(pto__damping=900.0, pto__stroke_min=-0.2, pto__end_stop_stiffness=1e5))
    rng = np.random.default_rng(1)
    for _ in range(100):
        q, v = rng.normal(0, 0.6, 3), rng.normal(0, 1, 3)
        geo = member_geometry(morph, q)
        a = member_forces(morph, geo, v, rest_lengths(morph))
        b = member_forces_reference(morph, geo, v, rest_lengths(morph))
        for name in ("tension", "elastic", "rate", "absorbed", "dissipated", "slack", "end_stop", "broken"):
            np.testing.assert_allclose(getattr(a, name), getattr(b, name), rtol=1e-14, atol=1e-9, err_msg=name)
        # the vectorised geometry against the one that also gives the Hessians
        g2 = member_geometry(morph, q, second=True)
        np.testing.assert_allclose(geo.jacobian, g2.jacobian, rtol=1e-13, atol=1e-15)


def test_xframe_kinematics_equal_the_closed_forms():
    from wavegrity.mechanism import XFrame, forward_position, jacobian, reverse_position

    morph, _, params = xframe_from_case(_case())
    rest = np.array(params.kernel.rest_pose)
    frame = XFrame(2.0, 6.0, 1.0)
    rng = np.random.default_rng(3)
    for _ in range(20):
        qt = rest + rng.normal(0, [0.5, 0.5, 0.2])
        st = reverse_position(frame, qt[0], qt[1], qt[2] + math.pi)  # φ = θ + π (§3.2.1)
        q = general_coordinates(qt, rest)
        lengths = inverse_kinematics(morph, q)
        np.testing.assert_allclose(
            [lengths["1S2"], lengths["4S5"], lengths["A"], lengths["B"]], [st.s2, st.s5, st.la, st.lb], rtol=1e-13
        )
        # the generator rows of the length Jacobian (K2) are the screw-theory Jacobian's (3-29 to 3-32)
        jt = jacobian(frame, st)[:2]  # ∂(1S2, 4S5)/∂(xm, zm, φ)
        np.testing.assert_allclose(length_jacobian(morph, q)[:2], jt * SIGN, rtol=1e-10, atol=1e-12)
        # forward kinematics from 1S2, 4S5 and tie B (which fixes 0θ1) against (3-1 to 3-9)
        qf = forward_kinematics(morph, {"1S2": st.s2, "4S5": st.s5, "B": st.lb})
        pose = forward_position(frame, st.s2, st.s5, st.theta1)
        np.testing.assert_allclose(thesis_coordinates(qf, rest)[:2], [pose.x, pose.z], rtol=1e-10)
        assert math.isclose(
            math.remainder(thesis_coordinates(qf, rest)[2] + math.pi - pose.phi, 2 * math.pi), 0.0, abs_tol=1e-10
        )


def test_xframe_toml_is_the_thesis_case():
    case = _case()
    from_case, mats, params = xframe_from_case(case)
    shipped = load_morphology("xframe")
    om = params.wave.angular_frequency
    a, b = water_system(from_case, om, matrices=mats), water_system(shipped, om)
    for name in (
        "mass",
        "added_mass",
        "radiation_damping",
        "viscous_damping",
        "stiffness",
        "static_force",
        "excitation",
    ):
        np.testing.assert_allclose(getattr(b, name), getattr(a, name), rtol=1e-12, atol=1e-9, err_msg=name)
    np.testing.assert_allclose(rest_lengths(shipped), rest_lengths(from_case), rtol=1e-15)
    np.testing.assert_allclose(
        still_water_equilibrium(shipped).q, still_water_equilibrium(from_case, matrices=mats).q, atol=1e-14
    )


def _sympy_model(morph):
    """q̈(q, q̇, F) of the morphology from a Lagrangian written here with sympy: kinetic energy
    ½ q̇ᵀ(M + A)q̇, potential ½ qᵀCq − F⁰·q + Σ ½ k (l − l₀)², Rayleigh dissipation
    ½ q̇ᵀ(B + B_v)q̇ + Σ ½ c l̇², lengths from rotation matrices built here."""
    import sympy as sp

    ws = water_system(morph, 2 * math.pi / 6.0)
    n = morph.n_coordinates
    q = sp.symbols(f"q0:{n}")
    v = sp.symbols(f"v0:{n}")
    f = sp.symbols(f"f0:{n}")
    i = 0
    pose = {}
    for b in morph.bodies.values():
        p = [sp.Integer(0)] * 6
        for d in b.dofs:
            p[d] = q[i]
            i += 1
        pose[b.name] = p

    def rot(p):
        a, bb, g = p[3], p[4], p[5]
        rx = sp.Matrix([[1, 0, 0], [0, sp.cos(a), -sp.sin(a)], [0, sp.sin(a), sp.cos(a)]])
        ry = sp.Matrix([[sp.cos(bb), 0, sp.sin(bb)], [0, 1, 0], [-sp.sin(bb), 0, sp.cos(bb)]])
        rz = sp.Matrix([[sp.cos(g), -sp.sin(g), 0], [sp.sin(g), sp.cos(g), 0], [0, 0, 1]])
        return rz * ry * rx

    def node(name):
        nd = morph.nodes[name]
        b = morph.bodies[nd.body]
        p = pose[b.name]
        return sp.Matrix(b.position.tolist()) + sp.Matrix(p[:3]) + rot(p) * sp.Matrix(nd.at.tolist())

    rest = rest_lengths(morph)
    qv = sp.Matrix(q)
    vv = sp.Matrix(v)
    c = sp.Matrix(ws.stiffness)
    potential = (qv.T * c * qv)[0] / 2 - (sp.Matrix(ws.static_force).T * qv)[0]
    rayleigh = (vv.T * sp.Matrix(ws.radiation_damping + ws.viscous_damping) * vv)[0] / 2
    for m, r0 in zip(morph.members, rest):
        d = node(m.nodes[1]) - node(m.nodes[0])
        length = sp.sqrt((d.T * d)[0])
        potential += sp.Rational(1, 2) * m.stiffness * (length - r0) ** 2  # strings taut in these states
        ldot = sum(sp.diff(length, qk) * vk for qk, vk in zip(q, v))
        rayleigh += sp.Rational(1, 2) * m.damping * ldot**2
    generalized = [-sp.diff(potential, qk) - sp.diff(rayleigh, vk) + fk for qk, vk, fk in zip(q, v, f)]
    mass = ws.mass + 0.5 * (ws.added_mass + ws.added_mass.T)
    fun = sp.lambdify((q, v, f), generalized, "numpy")
    return ws, lambda qq, vv_, ff: np.linalg.solve(mass, np.array(fun(qq, vv_, ff), float))


@pytest.mark.parametrize("name", ["three_tether", "prism3"])
def test_right_hand_side_equals_an_independent_sympy_derivation(name):
    morph = load_morphology(name)
    ws, accel = _sympy_model(morph)
    n = morph.n_coordinates
    rng = np.random.default_rng(11)
    forcing = rng.normal(0, 1e4, n)
    rhs = right_hand_side(morph, ws, rest_lengths(morph), lambda t: forcing)
    for _ in range(10):
        q = rng.normal(0, [0.2, 0.2, 0.1, 0.05, 0.05, 0.05])
        v = rng.normal(0, [0.5, 0.5, 0.5, 0.1, 0.1, 0.1])
        geo = member_geometry(morph, q)
        assert not np.any(member_forces(morph, geo, v, rest_lengths(morph)).slack)  # the smooth branch
        y = np.concatenate([q, v, np.zeros(4)])
        mine = rhs(0.0, y)[n : 2 * n]
        ref = accel(q, v, forcing)
        np.testing.assert_allclose(mine, ref, rtol=1e-10, atol=1e-10 * np.max(np.abs(ref)))


@pytest.mark.parametrize("name", SHIPPED)
def test_tangent_stiffness_is_the_derivative_of_the_static_force(name):
    morph = load_morphology(name)
    rng = np.random.default_rng(5)
    q = rng.normal(0, 0.02, morph.n_coordinates)
    loads = water_system(morph, None)
    k = tangent_stiffness(morph, q, loads=loads)
    h = 1e-6
    fd = np.empty_like(k)
    for j in range(morph.n_coordinates):
        dq = np.zeros(morph.n_coordinates)
        dq[j] = h
        fd[:, j] = -(static_force(morph, q + dq, loads=loads) - static_force(morph, q - dq, loads=loads)) / (2 * h)
    np.testing.assert_allclose(k, fd, rtol=1e-6, atol=1e-6 * np.max(np.abs(k)))


# ------------------------------------------------------------------ statics, prestress, stability


@pytest.mark.parametrize("name", SHIPPED)
def test_equilibrium_is_a_fixed_point_of_the_dynamics(name):
    """A still-water run started at the static equilibrium stays there."""
    morph = load_morphology(name)
    eq = still_water_equilibrium(morph)
    assert eq.stable and eq.residual < 1e-6
    run = reference_run(morph, height=1.0, period=6.0, duration=30.0, q0=eq.q, components=[], periods=1)
    assert np.max(np.abs(run.q - eq.q)) < 1e-9


@pytest.mark.parametrize("name", ["three_tether", "prism3", "float_and_plate", "two_tether"])
def test_prestress_tensions_are_the_member_forces_at_the_pose(name):
    raw = load_morphology(name, prestress=False)
    solved = solve_prestress(raw, loads=water_system(raw, None))
    ready = load_morphology(name)
    geo = member_geometry(ready, np.zeros(ready.n_coordinates))
    f = member_forces(ready, geo, np.zeros(ready.n_coordinates), rest_lengths(ready))
    for k, m in enumerate(ready.members):
        assert math.isclose(f.tension[k], solved.tension[m.name], rel_tol=1e-12, abs_tol=1e-6)
    # ... and they hold the drawn pose: it is the equilibrium
    assert np.max(np.abs(static_force(ready, np.zeros(ready.n_coordinates), loads=water_system(ready, None)))) < 1e-6
    assert np.max(np.abs(still_water_equilibrium(ready).q)) < 1e-9


def test_three_tether_pretension_is_the_net_buoyancy():
    morph = load_morphology("three_tether")
    eq = still_water_equilibrium(morph)
    buoy = morph.bodies["buoy"]
    net = morph.water.rho * buoy.volume * morph.water.g - buoy.mass * morph.water.g  # N
    geo = member_geometry(morph, eq.q)
    vertical = sum(eq.tension[m.name] * abs(geo.direction[i][2]) for i, m in enumerate(morph.members))
    assert math.isclose(vertical, net, rel_tol=1e-12)
    assert len({round(t, 6) for t in eq.tension.values()}) == 1  # three equal tensions (symmetry)


def test_snelson_prism_has_its_self_stress_at_150_degrees():
    """The three-bar prism with equal triangles is prestressable at a twist of 150° (and only
    there, near it): one state of self-stress, bars in compression and strings in tension."""
    import tomllib

    from wavegrity.mechanism.morphology.description import EXAMPLES

    doc = tomllib.loads((EXAMPLES / "prism3.toml").read_text())["morphology"]

    def prism(twist_deg):
        d = json.loads(json.dumps(doc))
        d["bodies"]["float"]["mass"] = 1030.0 * 64.0  # no net load: only self-stress remains
        for i in range(3):
            th = 2 * math.pi * i / 3 + math.radians(twist_deg)
            d["nodes"][f"t{i + 1}"]["at"] = [3 * math.cos(th), 3 * math.sin(th), -1.0]
        return load_morphology(d, prestress=False)

    def solve(m):
        return solve_prestress(m, loads=water_system(m, None))

    at150 = solve(prism(150.0))
    assert at150.self_stress == 1
    for twist in (140.0, 160.0):
        assert solve(prism(twist)).self_stress == 0
    # the self-stress state itself: the null space of the equilibrium matrix at 150°
    m = prism(150.0)
    j = member_geometry(m, np.zeros(6)).jacobian
    null = np.linalg.svd(j.T)[2][-1]
    null = null / null[3]  # strings positive
    assert np.all(null[:3] < 0) and np.all(null[3:] > 0)


def test_statics_refuses_a_morphology_that_cannot_stand():
    base = {
        "water": {"depth": 20.0},
        "bodies": {
            "seabed": {"kind": "ground"},
            "mass": {"kind": "point", "mass": 100.0, "position": [0, 0, -10.0]},
        },
        "nodes": {"a": {"body": "seabed", "at": [0, 0, -20.0]}, "m": {"body": "mass", "at": [0, 0, 0]}},
        "members": [{"name": "post", "kind": "strut", "nodes": ["a", "m"], "stiffness": 1e5}],
    }
    # an inverted pendulum: a mass on a strut has no stable equilibrium
    with pytest.raises(SolutionError, match="no stable equilibrium"):
        still_water_equilibrium(load_morphology(base))


# ------------------------------------------------------------------ identities of the time domain


@pytest.mark.parametrize("name", SHIPPED)
def test_energy_balance_regular_and_irregular(name):
    morph = load_morphology(name)
    eq = still_water_equilibrium(morph)
    reg = reference_run(morph, height=0.4, period=6.0, duration=24.0, q0=eq.q, ramp=6.0, periods=2)
    assert reg.relative_residual < 1e-8 and reg.energies["wave_work"] > 0
    rng = np.random.default_rng(2)
    comps = [(w, a, p) for w, a, p in zip(np.linspace(0.8, 1.4, 7), rng.uniform(0.02, 0.1, 7), rng.uniform(0, 6.28, 7))]
    irr = reference_run(morph, height=0.4, period=6.0, duration=24.0, q0=eq.q, components=comps, periods=2)
    assert irr.relative_residual < 1e-8


@pytest.mark.parametrize("name", ["two_tether", "float_and_plate", "three_tether"])
def test_time_domain_agrees_with_frequency_domain_in_small_waves(name):
    """Springs and dampers along straight members: linear up to the geometry, so in a 2-cm wave
    the time domain's amplitudes, phases and absorbed power are the linear response's (L1, L2)."""
    morph = load_morphology(name)
    eq = still_water_equilibrium(morph)
    period, height = 6.0, 0.02
    omega = 2 * math.pi / period
    lin = linear_response(morph, eq, [omega], height / 2)
    run = reference_run(morph, height=height, period=period, duration=24 * period, q0=eq.q, ramp=2 * period, periods=8)
    t = run.time
    last = t >= t[-1] - 8 * period
    basis = np.exp(-1j * omega * t[last])
    for k, coord in enumerate(run.coordinates):
        # complex amplitude by projection over whole periods: Re(ξ e^{−iωt}) → ξ
        xi = 2 * np.mean((run.q[last, k] - eq.q[k]) * np.conj(basis))
        target = lin.rao[0, k] * height / 2
        if abs(target) > 1e-3 * np.max(np.abs(lin.rao[0] * height / 2)):
            assert abs(xi - target) < 0.01 * abs(target), coord
    assert math.isclose(run.mean_absorbed_power, lin.absorbed_power[0], rel_tol=0.01)


def test_symmetric_morphology_in_head_seas_stays_in_its_plane():
    morph = load_morphology("three_tether")
    eq = still_water_equilibrium(morph)
    run = reference_run(morph, height=1.0, period=7.0, duration=35.0, q0=eq.q, ramp=7.0, periods=2)
    out = [run.coordinates.index(f"buoy.{d}") for d in ("sway", "roll", "yaw")]
    assert np.max(np.abs(run.q[:, out])) < 1e-9
    assert np.max(np.abs(run.q[:, run.coordinates.index("buoy.heave")])) > 0.05


def test_xframe_in_six_dof_gives_the_planar_run():
    import tomllib

    from wavegrity.mechanism.morphology.description import EXAMPLES

    doc = tomllib.loads((EXAMPLES / "xframe.toml").read_text())["morphology"]
    for m in doc["members"]:
        if m["kind"] == "generator":
            m["damping"] = 3000.0  # a PTO, so that the runs absorb
    planar = load_morphology(doc)
    doc["bodies"]["float"]["dof"] = "free"
    spatial = load_morphology(doc)
    e2, e6 = still_water_equilibrium(planar), still_water_equilibrium(spatial)
    assert e6.stable
    kw = dict(height=0.6, period=6.0, duration=30.0, ramp=6.0, periods=2)
    r2 = reference_run(planar, q0=e2.q, **kw)
    r6 = reference_run(spatial, q0=e6.q, **kw)
    inplane = [r6.coordinates.index(f"float.{d}") for d in ("surge", "heave", "pitch")]
    np.testing.assert_allclose(r6.q[:, inplane], r2.q, atol=1e-9)
    assert r2.mean_absorbed_power > 100.0
    assert math.isclose(r6.mean_absorbed_power, r2.mean_absorbed_power, rel_tol=1e-9)
    np.testing.assert_allclose(r6.tension, r2.tension, rtol=1e-8, atol=1e-6)


# ------------------------------------------------------------------ analysis, bounds and flags


def _heaving_float(**generator):
    """The thesis's float in heave alone on one vertical generator from the seabed."""
    hull = {"length": 2.0, "beam": 1.0, "height": 0.5, "draft": 0.25}
    return load_morphology(
        {
            "water": {"depth": 30.0},
            "bodies": {"seabed": {"kind": "ground"}, "buoy": {"kind": "float", "dof": ["heave"], "hull": hull}},
            "nodes": {"a": {"body": "seabed", "at": [0, 0, -30.0]}, "b": {"body": "buoy", "at": [0, 0, -0.25]}},
            "members": [{"name": "pto", "kind": "generator", "nodes": ["a", "b"], **generator}],
        }
    )


def test_modes_of_a_heaving_float_are_the_closed_form():
    """A float in heave on a vertical generator spring: ω_n² = (ρ g A_wp + k)/(m + a_wz)."""
    morph = _heaving_float(stiffness=5000.0, damping=1000.0)
    eq = still_water_equilibrium(morph)
    ws = water_system(morph, 1.0)
    k = 1030.0 * 9.8 * 2.0 + 5000.0
    m = ws.mass[0, 0] + ws.added_mass[0, 0]
    modes = natural_modes(morph, eq)
    assert math.isclose(modes.omega[0], math.sqrt(k / m), rel_tol=1e-12)
    # and its linear power is the heaving float's closed form ½ ω² c |ξ|² with ξ = X/Z
    om = 2 * math.pi / 6.0
    ws = water_system(morph, om)
    z = -(om**2) * m - 1j * om * (ws.radiation_damping[0, 0] + 1000.0) + k
    xi = ws.excitation[0] * 0.3 / z
    lin = linear_response(morph, eq, [om], 0.3)
    assert math.isclose(lin.absorbed_power[0], 0.5 * om**2 * 1000.0 * abs(xi) ** 2, rel_tol=1e-12)


def test_analysis_carries_bounds_and_flags():
    res = analyse(load_morphology("prism3"), height=0.6, period=6.0)
    d = res.as_dict()
    assert d["mean_absorbed_power"] > 0
    assert math.isclose(sum(d["mean_absorbed_power_by_member"].values()), d["mean_absorbed_power"], rel_tol=1e-12)
    assert {"point_absorber_limit", "budal_bound"} <= set(d["bounds_W"])
    codes = [f["code"] for f in d["flags"]]
    assert "incomplete_hydrodynamics" in codes  # no sway/roll/yaw coefficients in the thesis model
    big = analyse(load_morphology("xframe"), height=2.0, period=6.0)
    assert {"leaves_water", "submerged"} <= {f["code"] for f in big.flags}
    # a power above a bound is flagged, never silent
    for r in (res, big):
        p = r.response.absorbed_power[0]
        for key, code in (("point_absorber_limit", "above_point_absorber_limit"), ("budal_bound", "above_budal_bound")):
            assert (p > r.bounds[key]) == (code in {f["code"] for f in r.flags})


def test_workspace_rank_and_condition():
    morph = load_morphology("xframe")
    grid = {"float.surge": np.linspace(-1, 1, 5), "float.heave": np.linspace(-1, 0.5, 4)}
    ws = workspace(morph, grid)
    assert ws.rank.shape == (5, 4) and np.all(ws.rank == 2) and not np.any(ws.singular)
    j = length_jacobian(morph, np.array([grid["float.surge"][1], grid["float.heave"][2], 0.0]))[:2]
    s = np.linalg.svd(j, compute_uv=False)
    assert math.isclose(ws.condition[1, 2], s[0] / s[-1], rel_tol=1e-12)


# ------------------------------------------------------------------ errors


def _doc(**changes):
    doc = {
        "bodies": {
            "seabed": {"kind": "ground"},
            "buoy": {"kind": "float", "hull": {"length": 2, "beam": 2, "height": 1, "draft": 0.5}},
        },
        "nodes": {"a": {"body": "seabed", "at": [0, 0, -10]}, "b": {"body": "buoy", "at": [0, 0, -0.5]}},
        "members": [{"name": "t", "kind": "string", "nodes": ["a", "b"], "stiffness": 1e3}],
    }
    for path, value in changes.items():
        keys = path.split("__")
        d = doc
        for k in keys[:-1]:
            d = d[k] if not isinstance(d, list) else d[int(k)]
        if isinstance(d, list):
            d[int(keys[-1])] = value
        else:
            d[keys[-1]] = value
    return doc


@pytest.mark.parametrize(
    "changes, message",
    [
        ({"nodes__c": {"body": "buoy", "at": [1, 0, 0]}, "members__0__nodes": ["b", "c"]}, "members.t: both nodes"),
        ({"nodes__b": {"body": "ship", "at": [0, 0, 0]}}, "nodes.b: unknown body 'ship'"),
        ({"members__0__nodes": ["a", "zz"]}, "members.t: unknown node 'zz'"),
        ({"nodes__b": {"body": "buoy", "at": [0, 0, -10]}, "bodies__buoy__position": [0, 0, 0]}, None),
        ({"members__0__kind": "rope"}, "members.t.kind"),
        ({"members__0__stiffness": -1.0}, "members.t.stiffness must be >= 0"),
        ({"bodies__buoy__dof": ["heave", "spin"]}, "bodies.buoy.dof: unknown dof 'spin'"),
        (
            {"bodies__buoy__hull": {"length": 2, "beam": 2, "height": 1, "draft": 1.5}},
            "bodies.buoy.hull.draft must be <",
        ),
        (
            {"members__0__kind": "generator", "members__0__stroke": [2, 1]},
            r"members.t.stroke must be \[l_min, l_max\].*got \[2.0, 1.0\]",
        ),
        ({"members__0__stroke": [2, 3]}, "members.t: unknown key 'stroke'|members.t.stroke: unknown key"),
        ({"bodies__buoy__position": [0, 0, -5]}, "bodies.buoy.position: a float's reference point is on still water"),
        ({"water": {"depth": 0.1}}, r"bodies.buoy.hull.draft 0.5 m must be < water.depth = 0.1 m"),
        ({"water": {"depth": 5.0}}, "nodes.a: at z = -10 m, below the seabed"),
        ({"prestress": {"nope": "solve"}}, "prestress.nope: unknown member 'nope'"),
        ({"members__0__pretension": 1e9}, "pretension"),
    ],
)
def test_bad_descriptions_get_one_line_errors(changes, message):
    doc = _doc(**changes)
    if message is None:  # zero length: the nodes coincide
        doc["nodes"]["a"]["at"] = [0, 0, -10.5]
        doc["nodes"]["b"]["at"] = [0, 0, -10.5]
        doc["bodies"]["buoy"]["position"] = [0, 0, 0]
        doc["nodes"]["a"]["at"] = [0, 0, -10.5]
        doc["nodes"]["b"] = {"body": "buoy", "at": [0, 0, -10.5]}
        message = "members.t: zero length"
    with pytest.raises(InputError, match=message) as info:
        load_morphology(doc)
    assert "\n" not in str(info.value)


def test_cli_morphology(tmp_path, capsys):
    from wavegrity.cli import main

    fig = tmp_path / "prism.png"
    assert main(["morphology", "prism3", "--height", "0.6", "--period", "6", "--json", "--figure", str(fig)]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["mean_absorbed_power"] > 0 and out["equilibrium"]["stable"] is True
    assert any(f["code"] == "incomplete_hydrodynamics" for f in out["flags"])
    assert any("roll" in m for m in out["natural_periods_without_added_mass"])
    assert fig.stat().st_size > 10_000
    assert main(["morphology", "two_tether", "--height", "0.6", "--period", "6"]) == 0
    text = capsys.readouterr().out
    assert "mean absorbed power" in text and "point-absorber limit" in text
    assert (
        "incomplete_hydrodynamics: no coefficients for buoy: surge excitation" in text
    )  # the thesis model's gap, said
    bad = tmp_path / "bad.toml"
    bad.write_text(
        '[morphology]\n[morphology.bodies.g]\nkind = "ground"\n[morphology.bodies.b]\nkind = "point"\nmass = 1.0\n'
        '[morphology.nodes]\nn1 = { body = "g", at = [0, 0, 0] }\nn2 = { body = "g", at = [1, 0, 0] }\n'
        '[[morphology.members]]\nname = "s"\nkind = "strut"\nnodes = ["n1", "n2"]\nstiffness = 1.0\n'
    )
    assert main(["morphology", str(bad)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "members.s: both nodes 'n1' and 'n2' are on body 'g'" in err[0]
    assert main(["morphology", "prism3", "--run", "10"]) == 2


@pytest.mark.parametrize("name", SHIPPED)
def test_shipped_morphologies_draw(name, tmp_path):
    from wavegrity.io import write_figure
    from wavegrity.mechanism.morphology.drawing import draw_morphology

    morph = load_morphology(name)
    ax = draw_morphology(morph, still_water_equilibrium(morph).q)
    path = write_figure(ax.figure, tmp_path / f"{name}.png")
    assert path.stat().st_size > 10_000
    assert len(ax.lines) >= len(morph.members)


def test_errors_are_wavegrity_errors():
    with pytest.raises(WavegrityError):
        load_morphology("no_such_morphology")


def test_optimal_damping_of_a_heaving_float_is_its_intrinsic_impedance():
    """One float in heave on one damper: the optimal resistive damping is |Z_i(ω)| (Falnes 2002,
    §6.2), Z_i = B − i(ω(m + a) − K/ω), and the search reaches it."""
    from wavegrity.harvest.morphology import optimal_damping

    morph = _heaving_float(damping=100.0)
    eq = still_water_equilibrium(morph)
    om = 2 * math.pi / 6.0
    ws = water_system(morph, om)
    zi = ws.radiation_damping[0, 0] - 1j * (om * (ws.mass[0, 0] + ws.added_mass[0, 0]) - ws.stiffness[0, 0] / om)
    best = optimal_damping(morph, eq, om, 0.3)
    assert math.isclose(best.damping["pto"], abs(zi), rel_tol=1e-4)
    xi = ws.excitation[0] * 0.3 / (-1j * om * (abs(zi) + zi))  # (L1) with c = |Z_i|
    assert math.isclose(best.absorbed_power, 0.5 * om**2 * abs(zi) * abs(xi) ** 2, rel_tol=1e-8)
    assert best.at_bound == ()


def test_bodies_are_excited_with_their_relative_phases():
    """Two equal floats a quarter wavelength apart, each on its own generator: the second's
    excitation is the first's times e^{ikλ/4} = i (the incident wave Re(A e^{i(kx − ωt)}) arrives
    a quarter period later), and so is its motion."""
    from wavegrity.waves.dispersion import wavelength

    lam = float(wavelength(6.0, 30.0, 9.8))
    hull = {"length": 2.0, "beam": 1.0, "height": 0.5, "draft": 0.25}
    doc = {
        "water": {"depth": 30.0},
        "bodies": {
            "seabed": {"kind": "ground"},
            "one": {"kind": "float", "dof": ["heave"], "hull": hull},
            "two": {"kind": "float", "dof": ["heave"], "hull": hull, "position": [lam / 4, 0.0, 0.0]},
        },
        "nodes": {
            "a1": {"body": "seabed", "at": [0, 0, -30.0]},
            "a2": {"body": "seabed", "at": [lam / 4, 0, -30.0]},
            "b1": {"body": "one", "at": [0, 0, -0.25]},
            "b2": {"body": "two", "at": [0, 0, -0.25]},
        },
        "members": [
            {"name": "g1", "kind": "generator", "nodes": ["a1", "b1"], "damping": 3000.0},
            {"name": "g2", "kind": "generator", "nodes": ["a2", "b2"], "damping": 3000.0},
        ],
    }
    morph = load_morphology(doc)
    ws = water_system(morph, 2 * math.pi / 6.0)
    assert abs(ws.excitation[1] - 1j * ws.excitation[0]) < 1e-9 * abs(ws.excitation[0])
    lin = linear_response(morph, still_water_equilibrium(morph), [2 * math.pi / 6.0], 0.3)
    assert abs(lin.rao[0, 1] - 1j * lin.rao[0, 0]) < 1e-9 * abs(
        lin.rao[0, 0]
    )  # the same motion, a quarter period later


def test_bem_float_in_a_morphology_is_the_bem_closed_form():
    """A float in heave on one damper with ``hydro = "capytaine"``: its linear power is the
    closed form ½ c ω² |X/(−ω²(m + A) − iω(B + c) + C)|² on the BEM coefficients of
    :func:`wavegrity.hydro.bem.bem_dataset` (the same solve, cached), and its resistive optimum
    stays below J λ/2π, as BEM coefficients must (Haskind's relation)."""
    from wavegrity.harvest.bounds import point_absorber_limit
    from wavegrity.harvest.morphology import optimal_damping
    from wavegrity.hydro.bem import bem_dataset
    from wavegrity.waves.dispersion import wavelength
    from wavegrity.waves.energy import wave_power

    hull = {"length": 2.0, "beam": 1.0, "height": 0.5, "draft": 0.25}
    morph = load_morphology(
        {
            "water": {"depth": 30.0},
            "bodies": {
                "seabed": {"kind": "ground"},
                "buoy": {
                    "kind": "float",
                    "dof": ["heave"],
                    "hull": hull,
                    "hydro": "capytaine",
                    "bem_omega": [1.0, 1.0, 1],
                },
            },
            "nodes": {"a": {"body": "seabed", "at": [0, 0, -30.0]}, "b": {"body": "buoy", "at": [0, 0, -0.25]}},
            "members": [{"name": "pto", "kind": "generator", "nodes": ["a", "b"], "damping": 5000.0}],
        }
    )
    eq = still_water_equilibrium(morph)
    om, amp, c = 1.0, 0.3, 5000.0
    m = 1030.0 * 2.0 * 1.0 * 0.25
    ds = bem_dataset(
        2.0, 1.0, 0.5, 0.25, [om], 30.0, rho=1030.0, g=9.8, mass=m, pitch_inertia_cog=m * (4.0 + 0.25) / 12
    )
    assert ds.attrs["cache"] == "hit"  # the morphology's body solved the same problem
    a = float(ds.added_mass.sel(radiating_dof="Heave", influenced_dof="Heave")[0])
    b = float(ds.radiation_damping.sel(radiating_dof="Heave", influenced_dof="Heave")[0])
    x = complex(ds.excitation_force.sel(influenced_dof="Heave")[0, 0])
    k33 = float(ds.hydrostatic_stiffness.sel(influenced_dof="Heave", radiating_dof="Heave"))
    xi = amp * x / (-(om**2) * (m + a) - 1j * om * (b + c) + k33)
    mine = linear_response(morph, eq, [om], amp)
    assert math.isclose(mine.absorbed_power[0], 0.5 * c * om**2 * abs(xi) ** 2, rel_tol=1e-10)
    t = 2 * math.pi / om
    limit = point_absorber_limit(wave_power(2 * amp, t, 30.0, 1030.0, 9.8), wavelength(t, 30.0, 9.8), "heave")
    assert optimal_damping(morph, eq, om, amp).absorbed_power < limit


# ------------------------------------------------------------------ which morphology? (thesis hydro: fast)


def test_spectral_power_of_one_component_is_the_regular_power():
    """(L3) with a single component of amplitude a at ω_k is (L2) in that regular wave."""
    from wavegrity.harvest.morphology import SpectralModel

    morph = load_morphology("two_tether")
    eq = still_water_equilibrium(morph)
    omega = np.linspace(0.5, 2.0, 7)
    model = SpectralModel(morph, eq, omega)
    c = [m.damping for m in morph.members]
    for k in (1, 4):
        a2 = np.zeros(omega.size)
        a2[k] = 0.3**2
        lin = linear_response(morph, eq, [omega[k]], 0.3)
        assert math.isclose(model.power(c, a2), lin.absorbed_power[0], rel_tol=1e-12)


def test_ranking_never_calls_a_flagged_result_the_best():
    from wavegrity.studies.morphology_ranking import best_unflagged, rank_morphologies

    # the shipped ones on the thesis's formulas: every ratio flagged (no surge force; the X-frame
    # and its buoy above Budal's bound), so none is the best
    r = rank_morphologies(["xframe", "two_tether"], hydro="thesis", scatter="isla_fuerte")
    rows = r["devices"]
    assert [x["kind"] for x in rows] == ["morphology", "heaving buoy"] * 2
    assert "above_budal_bound" in rows[0]["common"]["flags"] and "above_budal_bound" in rows[1]["common"]["flags"]
    assert r["best_unflagged"] == {"common": None, "per_generator": None}
    for row in rows:
        sc = row["scatter"]
        assert math.isclose(
            sc["annual_energy_unflagged_Wh"] + sc["annual_energy_from_flagged_bins_Wh"], sc["annual_energy_Wh"]
        )
        assert sc["annual_energy_Wh"] > 0 and len(sc["bins"]) > 10
        assert all(set(b["flags"]) <= set(sc["flags"]) for b in sc["bins"])
    assert "leaves_water" in rows[0]["scatter"]["flags"]  # the thesis float leaves the water in some bins
    # two heave-only harvesters (complete on the thesis model) in a small wave: ranked by their gain
    free = _heaving_float(damping=1000.0)
    free = replace(free, name="free")
    sprung = replace(_heaving_float(damping=1000.0, stiffness=8000.0), name="sprung")
    r = rank_morphologies([free, sprung], height=0.2, period=6.0)
    rows = r["devices"]
    assert math.isclose(rows[0]["common"]["ratio_to_heaving_buoy"], 1.0, rel_tol=1e-6)  # it is its own buoy
    assert rows[2]["common"]["ratio_to_heaving_buoy"] < 1.0  # a spring detunes it further from T = 6 s
    for key in ("common", "per_generator"):
        best = best_unflagged(rows, key)
        assert best is not None and best["device"] == "free" and not best[key]["ratio_flags"]
    assert best_unflagged(rows[1::2], "common") is None  # a heaving buoy is never the best morphology


def test_cli_rank_morphologies(tmp_path, capsys):
    from wavegrity.cli import main

    assert main(["rank-morphologies", "--hydro", "thesis", "--scatter", "none", "--out", str(tmp_path)]) == 0
    text = capsys.readouterr().out
    assert "best unflagged" in text and "heaving buoy (prism3's float)" in text
    data = json.loads((tmp_path / "ranking.json").read_text())
    assert len(data["devices"]) == 10 and (tmp_path / "ranking.png").stat().st_size > 10_000
    assert main(["rank-morphologies", "--height", "-1", "--hydro", "thesis", "--scatter", "none"]) == 2
    # the default scatter (the bundled one), read once by the command and handed on
    assert main(["rank-morphologies", "--hydro", "thesis", "--json"]) == 0
    data = json.loads(capsys.readouterr().out)
    assert data["sea"]["scatter"].endswith("isla_fuerte_scatter.csv") and "scatter" in data["devices"][0]


def test_morphology_keys_can_be_set_and_varied(capsys):
    """Node coordinates, member settings and hull sizes are keys a study can vary (--set, --vary)."""
    from wavegrity.cli import main
    from wavegrity.mechanism.morphology.description import override

    base = load_morphology("two_tether")
    over = {"nodes.tip_fore.x": 1.2, "nodes.tip_aft.x": -1.2, "members.fore.damping": 5e4, "bodies.buoy.mass": 9000.0}
    moved = load_morphology("two_tether", over)
    assert moved.nodes["tip_fore"].at[0] == 1.2 and base.nodes["tip_fore"].at[0] == 1.5
    assert moved.member("fore").damping == 5e4 and moved.bodies["buoy"].mass == 9000.0
    # the prestress is solved again for the changed morphology: the drawn pose is still its equilibrium
    assert np.max(np.abs(still_water_equilibrium(moved).q)) < 1e-9
    with pytest.raises(InputError, match="members.T9.damping: unknown member 'T9'"):
        override({"members": [{"name": "T1"}]}, "members.T9.damping", 1.0)

    def vary(spec):
        args = ["morphology", "three_tether", "--height", "0.6", "--period", "6", "--vary", spec, "--json"]
        assert main(args) == 0
        return json.loads(capsys.readouterr().out)["rows"]

    rows = vary("members.T1.damping=1e4:4e4:3")
    powers = [r["mean_absorbed_power"] for r in rows]
    assert len(rows) == 3 and powers[0] < powers[1] < powers[2]  # below the optimum (~1e5 N·s/m) power grows
    # a value that cannot stand is reported in its row, and the others still run
    rows = vary("bodies.buoy.hull.draft=0.6:1.0:2")
    assert "no stable equilibrium" in rows[0]["error"] and rows[1]["mean_absorbed_power"] > 0
    assert main(["morphology", "three_tether", "--set", "nodes.nope.x=1"]) == 2
    assert "nodes.nope.x: unknown node 'nope'" in capsys.readouterr().err


def test_a_run_is_written_and_animated(tmp_path, capsys):
    from PIL import Image

    from wavegrity.cli import main
    from wavegrity.io import read_netcdf
    from wavegrity.plots.morphologies import write_run_animation

    out = tmp_path / "run.nc"
    assert (
        main(
            ["morphology", "two_tether", "--height", "0.6", "--period", "6", "--run", "12", "--out", str(out), "--json"]
        )
        == 0
    )
    printed = json.loads(capsys.readouterr().out)["time_domain"]
    ds = read_netcdf(out)
    assert (
        list(ds.coordinate.values) == ["buoy.surge", "buoy.heave", "buoy.pitch"]
        and ds.attrs["Conventions"] == "CF-1.10"
    )
    assert math.isclose(ds.attrs["mean_absorbed_power_W"], printed["mean_absorbed_power"], rel_tol=1e-12)
    assert "not_settled" in ds.attrs["flag_codes"]  # 12 s holds one window of 2 periods: said, in the file too
    morph = load_morphology("two_tether")
    run = reference_run(
        morph, height=0.6, period=6.0, duration=12.0, q0=still_water_equilibrium(morph).q, ramp=12.0, periods=2
    )
    np.testing.assert_allclose(ds.position.values, run.q, rtol=1e-12, atol=1e-12)  # the file holds the run
    gif = tmp_path / "run.gif"
    gif.write_bytes(b"old")
    write_run_animation(morph, run, gif, max_frames=4)
    assert Image.open(gif).n_frames == 4
    assert main(["morphology", "two_tether", "--animate", str(tmp_path / "x.gif")]) == 2
    assert "give --run DURATION" in capsys.readouterr().err
