"""Benchmark: the cost of the large-motion terms in the batched kernel (docs/large-motions.md).

The same batch of configurations (PTO dampings 100–4000 N·s/m, 120-s regular wave, the case's
output step) of the thesis tensegrity and the thesis heaving float, with

- ``linear``: linear hydrostatics and Froude–Krylov force (the thesis model);
- ``hs``: ``hydro.hydrostatics = "nonlinear"`` (the box clipped at the still-water plane, the
  weight explicit);
- ``hs+fk``: both nonlinear (the incident-wave pressure on the wetted surface under the wave);
- ``linear+stops`` and ``hs+fk+stops``: the same with generator (heave: stroke) end stops.

For each: the time per configuration of one kernel pass (``run_kernel``: the compiled kernel
alone, no refinement) and of ``run_prepared`` (the kernel plus the accuracy checks and any
refinement runs, what ``simulate``/``sweep`` pay), best of --repeat rounds after one untimed
warm-up call, the variants taking turns in each round; the ratio to ``linear``; the accepted and rejected steps per configuration
(``STEP_STATS`` accepted_steps and rejected_steps: the step control may take more steps for the nonlinear model, and does
for the end stops); and the kernel cost per attempted step, which separates the cost of the
terms from the number of steps. The goal: the nonlinear terms cost at most 2× the
linear run.

Run: .venv/bin/python benchmarks/bench_large_motions.py [--n 200] [--repeat 3] [--duration 120] [--height H] [--threads 1]
"""

from __future__ import annotations

import argparse
import os
import sys
import time
import warnings
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).parent))
from _machine import describe  # noqa: E402

ROOT = Path(__file__).resolve().parent.parent

NONLINEAR_HS = {"hydro.hydrostatics": "nonlinear"}
NONLINEAR_BOTH = {"hydro.hydrostatics": "nonlinear", "hydro.froude_krylov": "nonlinear"}
STOPS = {
    "thesis_tensegrity": {
        "pto.stroke_min": -0.4,
        "pto.stroke_max": 0.4,
        "pto.end_stop_stiffness": 2e4,
        "pto.end_stop_damping": 800.0,
    },
    "thesis_heave": {
        "pto.stroke_min": -0.2,
        "pto.stroke_max": 0.2,
        "pto.end_stop_stiffness": 5e4,
        "pto.end_stop_damping": 1000.0,
    },
}


def interleaved_best(fns, repeat):
    """Best time of each callable over ``repeat`` rounds, the callables taking turns within each
    round (so a change of the machine's load hits every variant alike), after one untimed call
    of each (warm: the compiled kernel loaded, caches filled). Returns (best times, last results)."""
    results = {k: fn() for k, fn in fns.items()}
    best = dict.fromkeys(fns, np.inf)
    for _ in range(repeat):
        for k, fn in fns.items():
            t0 = time.perf_counter()
            results[k] = fn()
            best[k] = min(best[k], time.perf_counter() - t0)
    return best, results


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--n", type=int, default=200)
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--duration", type=float, default=120.0)
    ap.add_argument("--height", type=float, default=None, help="wave height [m] (default: the cases' 0.6 m)")
    ap.add_argument(
        "--threads",
        type=int,
        default=None,
        help="numba threads (default: all cores; 1 is steadier on a shared machine)",
    )
    args = ap.parse_args()
    if args.threads:
        import numba

        numba.set_num_threads(args.threads)
    from wavegrity.cases import load_case
    from wavegrity.dynamics import kernel_interface as ki
    from wavegrity.dynamics.run import NotSettledWarning, prepare, run_kernel, run_prepared

    warnings.simplefilter("ignore", NotSettledWarning)
    print(f"machine: {describe()}")
    print(f"date: {time.strftime('%Y-%m-%d %H:%M')}, load average {' '.join(f'{x:.2f}' for x in os.getloadavg())}")
    print(
        f"{args.n} configurations of {args.duration:g} s, wave height {args.height or 'of the case'}, best of {args.repeat}, "
        f"{args.threads or 'all'} thread(s)\n"
    )
    header = f"{'case':18s} {'model':12s} {'kernel ms':>9s} {'ratio':>6s} {'run ms':>8s} {'ratio':>6s} {'accepted':>9s} {'rejected':>9s} {'µs/step':>8s} {'ratio':>6s} {'refined':>7s} {'failed':>6s}"
    print(header)
    for name in ("thesis_tensegrity", "thesis_heave"):
        over0 = {"simulation.duration": args.duration, **({"wave.height": args.height} if args.height else {})}
        base = load_case(ROOT / "examples" / f"{name}.toml", over0)
        variants = {
            "linear": {},
            "hs": NONLINEAR_HS,
            "hs+fk": NONLINEAR_BOTH,
            "linear+stops": STOPS[name],
            "hs+fk+stops": {**NONLINEAR_BOTH, **STOPS[name]},
        }
        prepared = {}
        for model, over in variants.items():
            cases = [base.with_overrides({**over, "pto.damping": float(c)}) for c in np.geomspace(100.0, 4e3, args.n)]
            prepared[model] = [prepare(c) for c in cases]
        t_kernel, out_kernel = interleaved_best(
            {m: (lambda p=p: run_kernel(p)) for m, p in prepared.items()}, args.repeat
        )
        t_run, out_run = interleaved_best({m: (lambda p=p: run_prepared(p)) for m, p in prepared.items()}, args.repeat)
        ref = None
        for model in variants:
            out_k, out_r = out_kernel[model], out_run[model]
            st = ki.STEP_STATS.view(out_k["step_stats"])
            acc = float(np.mean(st.accepted_steps))
            rej = float(np.mean(st.rejected_steps))
            per_cfg = t_kernel[model] / args.n
            per_step = per_cfg / (acc + rej)
            run_cfg = t_run[model] / args.n
            refined = int(np.count_nonzero(out_r["refinements"]))
            refused = sum(1 for r in out_r["refusal"] if r)
            failed = int(np.count_nonzero(out_k["fail_step"] >= 0))  # stopped early (diverged): fewer steps
            if ref is None:
                ref = (per_cfg, run_cfg, per_step)
            print(
                f"{name:18s} {model:12s} {per_cfg * 1e3:9.3f} {per_cfg / ref[0]:6.2f} {run_cfg * 1e3:8.3f} {run_cfg / ref[1]:6.2f} "
                f"{acc:9.0f} {rej:9.1f} {per_step * 1e6:8.3f} {per_step / ref[2]:6.2f} {refined:7d} {failed:6d}"
                + (f"  ({refused} refused)" if refused else "")
            )
    print(f"\nload average at the end: {' '.join(f'{x:.2f}' for x in os.getloadavg())}")
    print(
        "kernel ms: one run_kernel pass per configuration; run ms: run_prepared (checks and refinements);"
        " µs/step: kernel time per attempted (accepted + rejected) step; refined: configurations run again by the checks;"
        " failed: configurations the kernel stopped (the motion diverged), whose time covers only the steps before"
    )


if __name__ == "__main__":
    main()
