"""Benchmark: what the morphology layer costs a user (docs/morphologies.md, docs/performance.md).

- a fresh `wavegrity morphology NAME --height 0.6 --period 6` process, for each shipped morphology
  (thesis hydro model): what a user waits for;
- in one process: the linear analysis (equilibrium, modes, response, flags) per configuration,
  the optimal PTO, and the reference time-domain run per simulated second and per right-hand side.

Run: .venv/bin/python benchmarks/bench_morphology.py
"""

import statistics
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
from _machine import describe
from bench_mechanism import best_of

from wavegrity.dynamics.morphology import load_morphology, still_water_equilibrium, water_system
from wavegrity.dynamics.morphology.timedomain import reference_run, right_hand_side
from wavegrity.harvest.morphology import analyse
from wavegrity.mechanism.morphology.members import rest_lengths

SHIPPED = ["xframe", "three_tether", "prism3", "float_and_plate", "two_tether"]
WAVEGRITY = str(Path(sys.executable).with_name("wavegrity"))


def main():
    print(f"machine: {describe()}")
    print("fresh process: wavegrity morphology NAME --height 0.6 --period 6 (median of 3) [s]")
    for name in SHIPPED:
        runs = []
        for _ in range(3):
            t = time.perf_counter()
            subprocess.run(
                [WAVEGRITY, "morphology", name, "--height", "0.6", "--period", "6"], check=True, capture_output=True
            )
            runs.append(time.perf_counter() - t)
        print(f"  {name:<16} {statistics.median(runs):.2f}")
    print("in one process (best of 5):")
    print(
        f"  {'morphology':<16} {'analyse [ms]':>13} {'+ optimal PTO [ms]':>19} {'rhs [us]':>9} {'TD per sim. s [s]':>18}"
    )
    for name in SHIPPED:
        morph = load_morphology(name)
        eq = still_water_equilibrium(morph)
        a = best_of(lambda: analyse(morph, height=0.6, period=6.0))
        o = best_of(lambda: analyse(morph, height=0.6, period=6.0, optimal=True), repeat=2)
        ws = water_system(morph, 2 * np.pi / 6.0)
        rhs = right_hand_side(morph, ws, rest_lengths(morph), lambda t: np.zeros(morph.n_coordinates))
        y = np.concatenate([eq.q, np.zeros(morph.n_coordinates + 4)])
        n = 2000
        r = best_of(lambda: [rhs(0.0, y) for _ in range(n)], repeat=3) / n
        td = (
            best_of(lambda: reference_run(morph, height=0.6, period=6.0, duration=30.0, q0=eq.q, periods=2), repeat=2)
            / 30.0
        )
        print(f"  {name:<16} {a * 1e3:13.1f} {o * 1e3:19.1f} {r * 1e6:9.0f} {td:18.3f}")


if __name__ == "__main__":
    main()
