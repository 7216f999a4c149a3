"""Accuracy under control (issue 15): the step-controlled kernel against a converged reference.

The reference is scipy's solve_ivp (DOP853, rtol = atol = 1e-11) over the same compiled
right-hand side (an independent integrator and step control). The cases are those where
the fixed RK4 step of v0.1 went wrong silently: stiff ties that are slack at rest, heavy
quadratic drag, heavy PTO damping, stiff end stops; and the large-motion example. At the
default settings every mean power must be within ACCURACY of the reference, and within
the run's own error bound; a run that cannot meet its tolerance is refused, not printed.
"""

import warnings

import numpy as np
import pytest

from wavegrity.cases import load_case
from wavegrity.dynamics.run import NotSettledWarning, SimulationError, simulate
from wavegrity.dynamics.run import reference_powers as reference_of_case
from wavegrity.flags import RUN_FLAG_BITS as FLAGS
from wavegrity.harvest.evaluation import evaluate_batch

HEAVE = "examples/thesis_heave.toml"
TENS = "examples/thesis_tensegrity.toml"
#: The accuracy docs/integrators.md states for mean powers at the default tolerance (relative).
ACCURACY = 1e-3
STIFF_SLACK = {"ties.free_length_a": 6.4, "ties.free_length_b": 6.4, "ties.stiffness": 1e6}

CASES = {
    "stiff slack ties, PTO": (TENS, {**STIFF_SLACK, "pto.damping": 5000.0}),
    "quadratic drag": (HEAVE, {"float.viscous": "quadratic", "float.cd": 300.0, "pto.damping": 5000.0}),
    "heavy PTO damping": (HEAVE, {"pto.damping": 1e5}),
    "stiff end stops": (
        HEAVE,
        {
            "pto.damping": 2000.0,
            "pto.stroke_max": 0.1,
            "pto.stroke_min": -0.1,
            "pto.end_stop_stiffness": 1e7,
            "pto.end_stop_damping": 2e4,
        },
    ),
    "large motions": ("examples/large_motion_tensegrity.toml", {}),
}


def run(path, over):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", NotSettledWarning)
        return simulate(load_case(path, over))


def reference_powers(path, over, first_period=False):
    """Mean excitation and absorbed power [W] over the last (or first) wave period, by solve_ivp."""
    return reference_of_case(load_case(path, over), first_period)


@pytest.mark.parametrize("name", sorted(CASES))
def test_default_settings_meet_the_stated_accuracy(name):
    path, over = CASES[name]
    over = {"simulation.duration": 30.0, **over}
    ds = run(path, over)
    exc_ref, abs_ref = reference_powers(path, over)
    for key, ref, bound in (
        ("mean_excitation_power", exc_ref, "excitation_power_error"),
        ("mean_absorbed_power", abs_ref, "absorbed_power_error"),
    ):
        got = float(ds[key])
        assert got == pytest.approx(ref, rel=ACCURACY, abs=1e-6), key
        assert np.isfinite(float(ds[bound])) and float(ds[bound]) >= 0.0
    if int(ds.rejected_steps) > 0.005 * int(ds.accepted_steps):  # the global check ran: its estimate holds
        assert float(ds.power_error) <= float(load_case(path, over)["simulation"]["power_tolerance"])
    assert float(ds.energy_balance_residual) <= float(load_case(path, over)["simulation"]["energy_tolerance"])
    assert int(ds.accepted_steps) >= ds.mean_excitation_power_per_period.size * int(ds.attrs["steps_per_period"])


def test_stiff_slack_ties_without_damping_are_refused():
    # Without PTO damping the motion with 1e6 N/m ties that are slack at rest is sensitive to any
    # perturbation: solve_ivp itself spreads by ~15 % in the last period between rtol 1e-9 and
    # 1e-13 (docs/integrators.md). Its mean power changes with the tolerance beyond
    # power_tolerance even after two refinements: refused with that reason, never printed.
    over = {"simulation.duration": 30.0, **STIFF_SLACK}
    with pytest.raises(
        SimulationError,
        match=r"refused: the mean power changes by .* above simulation.power_tolerance = 0.001: the motion is sensitive",
    ) as err:
        run(TENS, over)
    part = err.value.partial
    assert float(part.tolerance) == pytest.approx(1e-6) and int(part.rejected_steps) > 0
    # Asked for 20 % instead, the run is accepted, with its estimated error.
    ds = run(TENS, {**over, "simulation.power_tolerance": 0.2})
    assert 0 < float(ds.power_error) <= 0.2


def test_a_run_that_cannot_meet_its_energy_tolerance_is_refused():
    # An energy balance demanded beyond what the tolerance (even refined twice) gives: an error
    # with the reason, the part computed kept; in a batch, flagged and its powers withheld.
    over = {"simulation.duration": 12.0, "pto.damping": 2000.0, "simulation.energy_tolerance": 1e-14}
    with pytest.raises(
        SimulationError, match=r"refused: the energy balance closes only to .*simulation.energy_tolerance = 1e-14"
    ) as err:
        run(HEAVE, over)
    assert err.value.partial is not None and np.isfinite(err.value.partial.position.values).all()
    assert float(err.value.partial.tolerance) == pytest.approx(1e-6)  # 1e-4 refined twice by 10
    ds = evaluate_batch([load_case(HEAVE, over), load_case(HEAVE, {**over, "simulation.energy_tolerance": 1e-4})])
    assert ds.failed.values.tolist() == [True, False]
    assert int(ds.flags[0]) & FLAGS["inaccurate"] and not int(ds.flags[1]) & FLAGS["inaccurate"]
    assert np.isnan(float(ds.mean_absorbed_power[0])) and np.isfinite(float(ds.mean_absorbed_power[1]))
    assert "refused" in str(ds.failure.values[0])


def test_a_run_too_stiff_for_the_step_control_is_refused():
    # End stops of 1e16 N/m would need steps of ~1e-7 s: refused with the cause (the step control
    # or the energy balance, whichever gives up first), not integrated wrongly.
    over = {
        "simulation.duration": 12.0,
        "pto.stroke_max": 0.01,
        "pto.stroke_min": -0.01,
        "pto.end_stop_stiffness": 1e16,
    }
    with pytest.raises(
        SimulationError, match=r"^refused: the (step control could not meet|energy balance closes only to)"
    ):
        run(HEAVE, over)
    ds = evaluate_batch([load_case(HEAVE, over)])
    assert (
        bool(ds.failed[0]) and int(ds.flags[0]) & FLAGS["inaccurate"] and np.isnan(float(ds.mean_excitation_power[0]))
    )


def test_the_error_bound_shrinks_with_the_tolerance():
    # Fourth-order steps: a 100-fold tighter tolerance shrinks the bound by well over 10.
    over = {"simulation.duration": 30.0, "pto.damping": 5000.0, "float.viscous": "quadratic", "float.cd": 300.0}
    loose = run(HEAVE, {**over, "simulation.tolerance": 1e-4})
    tight = run(HEAVE, {**over, "simulation.tolerance": 1e-6})
    assert float(tight.absorbed_power_error) < 0.1 * float(loose.absorbed_power_error)
    assert int(tight.accepted_steps) > int(loose.accepted_steps)
