"""Benchmark: the cost of radiation memory (the Cummins equation) in the batched kernel.

The same configurations with ``hydro.memory = "cummins"`` (M + A∞ and the fitted radiation modes
as extra states) and ``"constant"`` (A, B at the wave frequency): BEM heaving float and BEM
tensegrity, 120 s regular wave, a batch of PTO dampings. Prints the modes, the time per
configuration (best of --repeat, after a warm-up) and the ratio (goal: at most 2x).

Run: .venv/bin/python benchmarks/bench_cummins.py [--n 200] [--repeat 5]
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


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--n", type=int, default=200)
    ap.add_argument("--repeat", type=int, default=5)
    args = ap.parse_args()
    from wavegrity.cases import load_case
    from wavegrity.dynamics.run import NotSettledWarning, prepare, run_prepared

    warnings.simplefilter("ignore", NotSettledWarning)
    print(f"machine: {describe()}")
    print(f"date: {time.strftime('%Y-%m-%d')}")
    for name in ("bem_heave", "bem_tensegrity"):
        base = load_case(ROOT / "examples" / f"{name}.toml", {"simulation.duration": 120.0})
        times = {}
        for memory in ("constant", "cummins"):
            cases = [
                base.with_overrides({"hydro.memory": memory, "pto.damping": float(c)})
                for c in np.geomspace(100.0, 4e3, args.n)
            ]
            prepared = [prepare(c) for c in cases]
            run_prepared(prepared[:2])
            best = np.inf
            for _ in range(args.repeat):
                t0 = time.perf_counter()
                run_prepared(prepared)
                best = min(best, time.perf_counter() - t0)
            times[memory] = best / args.n
            p = prepared[0].params
            print(
                f"{name}, memory = {memory}: {p.modes.shape[0]} radiation modes ({p.n_state} states), {times[memory] * 1e3:.3f} ms per configuration"
                + (f", fit error {p.radiation.get('radiation_fit_error', 0):.3g}" if memory == "cummins" else "")
            )
        print(f"{name}: Cummins / constant = {times['cummins'] / times['constant']:.2f}")


if __name__ == "__main__":
    main()
