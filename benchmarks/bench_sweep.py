"""Benchmark: the thesis tensegrity case, 120 s, swept over 1,000 tie stiffnesses (200 to 2000 N/m).

Measures (issue: dynamics, performance):
- the batched RK4 sweep (numba, all configurations in one batch, 2 threads): the one sweep of
  wavegrity (``wavegrity.studies.sweep.sweep``), with its bounds and flags;
- the baseline: a loop of solve_ivp(method="RK45", rtol=1e-6, atol=1e-9) over the
  same right-hand side run as plain Python (numba's JIT disabled in a subprocess),
  timed on a sample of configurations and reported per configuration;
- the accuracy: the worst relative error of each mean power (last full wave
  period, 4-2) against solve_ivp(DOP853, rtol=1e-10, atol=1e-12);
- the peak memory (max RSS) of this process.

Run: .venv/bin/python benchmarks/bench_sweep.py [--n 1000] [--check N] [--baseline N]
"""

from __future__ import annotations

import argparse
import json
import os
import resource
import subprocess
import sys
import time
import warnings
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).parent))
from _machine import describe  # noqa: E402

CASE = Path(__file__).resolve().parent.parent / "examples" / "thesis_tensegrity.toml"

BASELINE_SNIPPET = r"""
import json, sys, time
import numpy as np
from scipy.integrate import solve_ivp
from wavegrity.cases import load_case
from wavegrity.dynamics import kernel_interface as ki
from wavegrity.dynamics.model import system_parameters, initial_state
from wavegrity.dynamics.integrators import plain_rhs
stiff = json.loads(sys.argv[1]); duration = float(sys.argv[2]); path = sys.argv[3]
times = []; powers = []
for k in stiff:
    params = system_parameters(load_case(path, {"ties.stiffness": k}))
    y0 = initial_state(params)
    fun = plain_rhs("tensegrity", params.vector, params.harmonics, params.modes)  # plain Python: NUMBA_DISABLE_JIT=1
    t0 = time.perf_counter()
    sol = solve_ivp(fun, (0.0, duration), y0, method="RK45", rtol=1e-6, atol=1e-9, t_eval=[duration - 6.0, duration])
    times.append(time.perf_counter() - t0)
    work = ki.ENERGIES.view(sol.y[-ki.N_ENERGY :].T).wave_work
    powers.append((work[1] - work[0]) / 6.0)
print(json.dumps({"times": times, "powers": powers}))
"""


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--n", type=int, default=1000, help="number of tie stiffnesses")
    ap.add_argument("--duration", type=float, default=120.0)
    ap.add_argument(
        "--check", type=int, default=1000, help="configurations checked against the tight reference (evenly spaced)"
    )
    ap.add_argument(
        "--baseline", type=int, default=10, help="configurations timed with the plain-Python solve_ivp loop"
    )
    ap.add_argument(
        "--time-step", type=float, default=None, help="override simulation.time_step [s] (default: the case's)"
    )
    args = ap.parse_args()

    from wavegrity.cases import load_case
    from wavegrity.dynamics import kernel_interface as ki
    from wavegrity.dynamics.integrators import reference_solution
    from wavegrity.dynamics.model import initial_state, system_parameters
    from wavegrity.dynamics.run import NotSettledWarning
    from wavegrity.studies.sweep import sweep

    print(f"machine: {describe()}")
    print(f"date: {time.strftime('%Y-%m-%d')}")
    import numba

    print(f"numba {numba.__version__}, threads {numba.get_num_threads()}")
    over = {"simulation.duration": args.duration}
    if args.time_step is not None:
        over["simulation.time_step"] = args.time_step
    case = load_case(CASE, over)
    stiff = np.linspace(200.0, 2000.0, args.n)
    warnings.simplefilter("ignore", NotSettledWarning)
    # Warm-up (JIT compile or cache load), not timed.
    sweep(case.with_overrides({"simulation.duration": 6.0}), [("ties.stiffness", stiff[:2])])
    t0 = time.perf_counter()
    ds = sweep(case, [("ties.stiffness", stiff)])
    t_batch = time.perf_counter() - t0
    per_config = t_batch / args.n
    print(
        f"batched RK4 sweep: {args.n} configurations in {t_batch:.3f} s = {per_config * 1e3:.3f} ms per configuration "
        f"(dt = {6.0 / int(np.ceil(6.0 / case['simulation']['time_step'])):.4g} s)"
    )

    idx = np.unique(np.linspace(0, args.n - 1, min(args.check, args.n)).round().astype(int))
    worst, worst_k = 0.0, None
    t0 = time.perf_counter()
    for i in idx:
        c = case.with_overrides({"ties.stiffness": float(stiff[i])})
        params = system_parameters(c)
        T = params.wave.period
        n_periods = int(np.floor(args.duration / T + 1e-9))
        ref = reference_solution(
            "tensegrity",
            initial_state(params),
            params.vector,
            params.harmonics,
            params.modes,
            n_periods * T,
            t_eval=[(n_periods - 1) * T, n_periods * T],
            rtol=1e-10,
            atol=1e-12,
        )
        work = ki.ENERGIES.view(ref.y[-ki.N_ENERGY :].T).wave_work
        p_ref = (work[1] - work[0]) / T
        err = abs(float(ds.mean_excitation_power.values[i]) - p_ref) / abs(p_ref)
        if err > worst:
            worst, worst_k = err, float(stiff[i])
    t_ref = time.perf_counter() - t0
    print(
        f"accuracy: worst relative error of the mean power {worst:.2e} (at k = {worst_k:.1f} N/m) over {idx.size} configurations "
        f"checked against solve_ivp DOP853 rtol=1e-10 ({t_ref:.0f} s)"
    )

    sample = [float(stiff[i]) for i in np.linspace(0, args.n - 1, args.baseline).round().astype(int)]
    env = dict(os.environ, NUMBA_DISABLE_JIT="1")
    proc = subprocess.run(
        [sys.executable, "-c", BASELINE_SNIPPET, json.dumps(sample), str(args.duration), str(CASE)],
        capture_output=True,
        text=True,
        env=env,
        check=True,
    )
    base = json.loads(proc.stdout)
    t_base = float(np.mean(base["times"]))
    print(
        f"baseline: solve_ivp RK45 rtol=1e-6 atol=1e-9, plain-Python right-hand side: {t_base:.3f} s per configuration (mean of {len(sample)})"
    )
    print(f"speed-up per configuration: {t_base / per_config:.0f}x")
    rss = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
    print(f"peak memory (max RSS of this process): {rss:.0f} MiB")


if __name__ == "__main__":
    main()
