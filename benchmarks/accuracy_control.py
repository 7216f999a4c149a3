"""Accuracy under control: the step-controlled kernel at its defaults against a converged reference.

For the cases where a fixed RK4 step went wrong silently (stiff ties slack at rest, heavy
quadratic drag, heavy PTO damping, stiff end stops) and the large-motion example: the mean
excitation and absorbed powers of the last wave period of a 30-s run against
solve_ivp(DOP853, rtol = atol = 1e-11) on the same right-hand side; the steps taken, the
rejections, the run's own estimates and whether it was refined or refused.

Run: .venv/bin/python benchmarks/accuracy_control.py [--duration 30]
"""

from __future__ import annotations

import argparse
import sys
import time
import warnings
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).parent))
from _machine import describe  # noqa: E402

ROOT = Path(__file__).resolve().parent.parent
STIFF = {"ties.free_length_a": 6.4, "ties.free_length_b": 6.4, "ties.stiffness": 1e6}
CASES = [
    ("thesis heave (§4.3)", "thesis_heave.toml", {}),
    ("thesis tensegrity (§4.4)", "thesis_tensegrity.toml", {}),
    ("stiff slack ties, no PTO", "thesis_tensegrity.toml", STIFF),
    ("stiff slack ties, PTO 5000", "thesis_tensegrity.toml", {**STIFF, "pto.damping": 5000.0}),
    (
        "quadratic drag cd 300, PTO 5000",
        "thesis_heave.toml",
        {"float.viscous": "quadratic", "float.cd": 300.0, "pto.damping": 5000.0},
    ),
    ("heave PTO 1e5", "thesis_heave.toml", {"pto.damping": 1e5}),
    (
        "end stops 1e7 N/m",
        "thesis_heave.toml",
        {
            "pto.damping": 2000.0,
            "pto.stroke_max": 0.1,
            "pto.stroke_min": -0.1,
            "pto.end_stop_stiffness": 1e7,
            "pto.end_stop_damping": 2e4,
        },
    ),
    ("large motions example", "large_motion_tensegrity.toml", {}),
    ("BEM tensegrity (Cummins)", "bem_tensegrity.toml", {}),
]


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--duration", type=float, default=30.0)
    args = ap.parse_args()
    from wavegrity.cases import load_case
    from wavegrity.dynamics.run import NotSettledWarning, SimulationError, reference_powers, simulate

    print(describe())
    print(f"{args.duration:g}-s runs, last wave period; reference solve_ivp DOP853 rtol = atol = 1e-11\n")
    print(
        "| case | steps (rejected) | tolerance used | P_exc error | P_abs error | power_error estimate | energy residual | result |"
    )
    print("|---|---|---|---|---|---|---|---|")
    for label, name, over in CASES:
        over = {"simulation.duration": args.duration, **over}
        case = load_case(ROOT / "examples" / name, over)
        ref = reference_powers(case)
        t0 = time.perf_counter()
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", NotSettledWarning)
            try:
                ds, verdict = simulate(case), "accepted"
            except SimulationError as err:
                ds, verdict = err.partial, "refused (" + str(err).split(":")[1].strip()[:40] + "…)"
        wall = time.perf_counter() - t0
        rel = [
            abs(float(ds[k]) - r) / abs(r) if r else abs(float(ds[k]))
            for k, r in zip(("mean_excitation_power", "mean_absorbed_power"), ref)
        ]
        pe = float(ds.power_error)
        print(
            f"| {label} | {int(ds.accepted_steps)} ({int(ds.rejected_steps)}) | {float(ds.tolerance):g} | {rel[0]:.1e} | {rel[1]:.1e} | "
            f"{'—' if not np.isfinite(pe) else f'{pe:.1e}'} | {float(ds.energy_balance_residual):.1e} | {verdict}, {wall:.2f} s |"
        )


if __name__ == "__main__":
    main()
