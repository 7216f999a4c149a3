"""Benchmark: how well ``power_error`` estimates the actual error of a mean power (docs/integrators.md).

The body-exact thesis sea (both large-motion models nonlinear, H = 0.6 m, T = 6 s, 120 s),
PTO damping 100–4000 N·s/m, for the heaving float and the tensegrity. For each configuration:

- the run at the defaults (``run_prepared``: the accuracy checks included), its ``power_error``;
- the actual error of its accepted mean powers (excitation and absorbed, last wave period,
  relative to the larger) against the same kernel at tolerance 1e-8;
- the estimate a looser run gives (tolerance × 10, the change / 9, which ``power_error`` is) and
  the one a tighter run would give (tolerance / 10, the change × 10/9), from single kernel passes.

Run: .venv/bin/python benchmarks/power_error_estimate.py [--n 12]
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
BOTH = {"hydro.hydrostatics": "nonlinear", "hydro.froude_krylov": "nonlinear"}


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--n", type=int, default=12, help="configurations per system")
    args = ap.parse_args()
    warnings.simplefilter("ignore")
    from wavegrity.cases import load_case
    from wavegrity.dynamics import kernel_interface as ki
    from wavegrity.dynamics.run import prepare, run_kernel, run_prepared
    from wavegrity.dynamics.statistics import window_powers

    print(f"machine: {describe()}")
    print(f"date: {time.strftime('%Y-%m-%d %H:%M')}")
    print(
        f"{'system':10s} {'PTO':>6s} {'rejected':>8s} {'power_error':>11s} {'actual':>8s} {'ratio':>6s} {'loose':>8s} {'tight':>8s}"
    )
    worst = 1.0
    for name in ("thesis_heave", "thesis_tensegrity"):
        cases = [
            load_case(ROOT / f"examples/{name}.toml", {**BOTH, "pto.damping": float(d)})
            for d in np.linspace(100, 4000, args.n)
        ]
        prep = [prepare(c) for c in cases]
        out = run_prepared(prep)
        tol = prep[0].tolerance
        passes = {t: run_kernel([p._replace(tolerance=t) for p in prep]) for t in (tol * 10, tol, tol / 10, 1e-8)}
        for i, p in enumerate(prep):
            period = p.params.wave.period

            def powers(o, i=i, period=period):
                return np.asarray(window_powers(o["boundaries"][i], period, False))

            ref = powers(passes[1e-8])
            scale = max(abs(ref[0]), abs(ref[1]))
            actual = float(np.max(np.abs(powers(out) - ref))) / scale
            loose = float(np.max(np.abs(powers(passes[tol * 10]) - powers(passes[tol])))) / 9 / scale
            tight = float(np.max(np.abs(powers(passes[tol]) - powers(passes[tol / 10])))) * 10 / 9 / scale
            est = float(out["power_error"][i])
            st = ki.STEP_STATS.view(out["step_stats"][i])
            ratio = actual / est if est > 0 else float("nan")
            worst = max(worst, ratio) if np.isfinite(ratio) else worst
            print(
                f"{name[7:]:10s} {cases[i]['pto']['damping']:6.0f} {st.rejected_steps / st.accepted_steps * 100:7.1f}% {est:11.1e} "
                f"{actual:8.1e} {ratio:6.1f} {loose:8.1e} {tight:8.1e}"
            )
    print(f"largest actual / power_error: {worst:.0f}")


if __name__ == "__main__":
    main()
