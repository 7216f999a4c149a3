"""The X-frame through the general form of morphologies against the compiled kernel's physics
(dynamics.tensegrity's forces, the static equilibrium, frequency_domain, a simulate run).

Kept apart from test_morphology.py, which needs no compiled kernel (it runs while the kernel
compiles in a fresh checkout: tests/conftest.py)."""

import math

import numpy as np
import pytest

from wavegrity.cases import load_case
from wavegrity.dynamics.morphology import linear_response, still_water_equilibrium, water_system
from wavegrity.dynamics.morphology.timedomain import reference_run
from wavegrity.dynamics.morphology.xframe_case import xframe_from_case
from wavegrity.mechanism.morphology import general_coordinates, member_geometry, thesis_coordinates
from wavegrity.mechanism.morphology.members import generalized_member_forces, member_forces, rest_lengths

SIGN = np.array([1.0, 1.0, -1.0])


def _case(**over):
    return load_case("examples/thesis_tensegrity.toml", {k.replace("__", "."): v for k, v in over.items()})


def test_xframe_member_forces_equal_the_compiled_kernel():
    """Ties, generator dampers, springs and end stops: the general force laws (M1) give the
    compiled kernel's generalized forces (dynamics.tensegrity) to rounding, at random states."""
    from wavegrity.dynamics import kernel_interface as ki
    from wavegrity.dynamics import tensegrity

    case = _case(
        pto__damping_2=3000.0,
        pto__damping_5=1800.0,
        pto__stiffness=60.0,
        pto__stroke_min=-0.3,
        pto__stroke_max=0.3,
        pto__end_stop_stiffness=2e5,
        pto__end_stop_damping=500.0,
    )
    morph, _, params = xframe_from_case(case)
    rest = np.array(params.kernel.rest_pose)
    rl = rest_lengths(morph)
    rng = np.random.default_rng(7)
    seen_stop = seen_slack = False
    for _ in range(200):
        qt = rest + rng.normal(0, [0.6, 0.8, 0.3])
        vt = rng.normal(0, 1.0, 3)
        out = np.zeros(ki.N_WORK)
        tensegrity.generalized_forces(*qt, *vt, params.vector, out, True)
        w = ki.WORK.view(out)
        ref = w.mechanism_force + w.pto_force
        geo = member_geometry(morph, general_coordinates(qt, rest))
        f = member_forces(morph, geo, SIGN * vt, rl)
        q = generalized_member_forces(geo, f) * SIGN
        np.testing.assert_allclose(q, ref, rtol=1e-12, atol=1e-12 * np.max(np.abs(ref)))
        np.testing.assert_allclose(f.tension[2:], w.tie_tension, rtol=1e-12, atol=1e-9)
        np.testing.assert_allclose(geo.length[:2], w.generator_length, rtol=1e-13)
        seen_stop |= bool(np.any(f.end_stop))
        seen_slack |= bool(np.any(f.slack))
    assert seen_stop and seen_slack  # the random states reached both regimes


def test_xframe_statics_and_linear_response_equal_todays():
    from wavegrity.dynamics.frequency_domain import response
    from wavegrity.dynamics.model import static_equilibrium

    for over in ({"pto__damping": 3000.0}, {"pto__damping": 2500.0, "pto__stiffness": 80.0, "wave__period": 4.5}):
        case = _case(**over)
        morph, mats, params = xframe_from_case(case)
        rest = np.array(params.kernel.rest_pose)
        eq = still_water_equilibrium(morph, matrices=mats)
        np.testing.assert_allclose(thesis_coordinates(eq.q, rest), static_equilibrium(params), rtol=1e-10, atol=1e-12)
        # frequency_domain linearises at the rest pose: the general form there gives its RAOs and power
        om = [params.wave.angular_frequency]
        mine = linear_response(morph, np.zeros(3), om, case["wave"]["height"] / 2, matrices=mats)
        ref = response(case)
        # (its stiffness is a central difference with h = 1e-6: agreement to ~1e-9, not to rounding)
        np.testing.assert_allclose(mine.rao[0] * SIGN, ref.rao.values[0], rtol=2e-9)
        assert math.isclose(mine.absorbed_power[0], float(ref.mean_absorbed_power[0]), rel_tol=2e-9)


def test_xframe_reference_run_follows_the_compiled_kernel():
    """The general equations integrated by scipy (DOP853, rtol 1e-10) and the compiled RK4 kernel
    at 0.01 s give the same trajectory: the difference shrinks as the kernel's step does."""
    import wavegrity

    errs = []
    for dt in (0.04, 0.01):
        case = _case(pto__damping=3000.0, simulation__duration=24.0, simulation__time_step=dt)
        morph, mats, params = xframe_from_case(case)
        with pytest.warns(Warning):  # 24 s has not settled: the kernel's run says so
            ds = wavegrity.simulate(case)
        t = ds.time.values
        ref = reference_run(morph, height=0.6, period=6.0, duration=24.0, matrices=mats, periods=2, times=t)
        rest = np.array(params.kernel.rest_pose)
        mine = np.array([thesis_coordinates(q, rest) for q in ref.q])
        errs.append(float(np.max(np.abs(mine - ds.position.values))))
        assert math.isclose(ref.energies["absorbed"], float(ds.absorbed[-1]), rel_tol=5e-5)
    assert errs[1] < 1e-7 and errs[1] < errs[0] / 50  # RK4: error ∝ dt⁴ (4⁴ = 256)


# ------------------------------------------------------------------ an independent derivation (sympy)


def test_xframe_optimal_damping_equals_todays_optimal_linear_pto():
    """Linearised at the rest pose as frequency_domain is, the general optimum is today's, with
    one damping and with one per generator (then at the search bound, flagged by both)."""
    from wavegrity.dynamics.frequency_domain import optimal_linear_pto
    from wavegrity.harvest.morphology import optimal_damping
    from wavegrity.mechanism.morphology.statics import linearisation_at

    case = _case()
    morph, mats, params = xframe_from_case(case)
    at_rest = linearisation_at(morph, np.zeros(3), loads=water_system(morph, None, matrices=mats))
    om = params.wave.angular_frequency
    for mode, common in (("common", True), ("per_generator", False)):
        ref = optimal_linear_pto(case, mode)
        mine = optimal_damping(morph, at_rest, om, 0.3, common=common, bounds=(10.0, 1e7), matrices=mats)
        assert math.isclose(mine.absorbed_power, ref.mean_absorbed_power, rel_tol=1e-6)
        assert bool(mine.at_bound) == ref.at_bound
