"""Benchmark: what a user gets from the command line, each run a fresh process (warm install).

- `wavegrity --help`;
- `wavegrity simulate examples/thesis_tensegrity.toml --duration 120`;
- `wavegrity sweep examples/thesis_tensegrity.toml --vary ties.stiffness=200:2000:N` (N = 1000);
- the baseline: one process running N plain `solve_ivp(RK45, rtol=1e-6, atol=1e-9)` integrations of
  the same right-hand side as plain Python (numba disabled), timed on a sample and scaled to N,
  plus that process's own start.

Each command runs once untimed first (so numba's on-disk cache is warm), then `--repeat` times;
the best and the median wall times are printed.

Run: .venv/bin/python benchmarks/bench_cli.py [--n 1000] [--repeat 5] [--baseline 5]
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).parent))
from _machine import describe  # noqa: E402

ROOT = Path(__file__).resolve().parent.parent
EXE = str(Path(sys.executable).with_name("wavegrity"))

BASELINE = r"""
import json, sys, time
t_start = time.perf_counter()
import numpy as np
from scipy.integrate import solve_ivp
from wavegrity.cases import load_case
from wavegrity.dynamics.integrators import plain_rhs
from wavegrity.dynamics.model import initial_state, system_parameters
t_import = time.perf_counter() - t_start
stiff = json.loads(sys.argv[1]); path = sys.argv[2]
times = []
for k in stiff:
    p = system_parameters(load_case(path, {"ties.stiffness": k}))
    t0 = time.perf_counter()
    solve_ivp(plain_rhs("tensegrity", p.vector, p.harmonics, p.modes), (0.0, 120.0), initial_state(p), method="RK45", rtol=1e-6, atol=1e-9)
    times.append(time.perf_counter() - t0)
print(json.dumps({"per_run": sum(times) / len(times), "import": t_import}))
"""


#: What a user's installation has: Python's bytecode cache. This sandbox sets PYTHONDONTWRITEBYTECODE=1,
#: which makes every process recompile every module it imports (about +0.5 s a command).
USER_ENV = {k: v for k, v in os.environ.items() if k != "PYTHONDONTWRITEBYTECODE"}


def timed(cmd, repeat, env=None):
    env = env or USER_ENV
    subprocess.run(cmd, capture_output=True, check=True, cwd=ROOT, env=env)  # warm the cache
    walls = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        subprocess.run(cmd, capture_output=True, check=True, cwd=ROOT, env=env)
        walls.append(time.perf_counter() - t0)
    return min(walls), statistics.median(walls)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--n", type=int, default=1000)
    ap.add_argument("--repeat", type=int, default=5)
    ap.add_argument("--baseline", type=int, default=5, help="solve_ivp runs timed for the baseline")
    args = ap.parse_args()
    print(f"machine: {describe()}")
    print(f"date: {time.strftime('%Y-%m-%d %H:%M')}, load average {os.getloadavg()[0]:.2f}")
    rows = {
        "wavegrity --help": [EXE, "--help"],
        "simulate thesis_tensegrity, 120 s": [EXE, "simulate", "examples/thesis_tensegrity.toml", "--duration", "120"],
        f"sweep thesis_tensegrity, {args.n} configurations of 120 s": [
            EXE,
            "sweep",
            "examples/thesis_tensegrity.toml",
            "--vary",
            f"ties.stiffness=200:2000:{args.n}",
            "--json",
        ],
    }
    res = {}
    for label, cmd in rows.items():
        best, med = timed(cmd, args.repeat)
        res[label] = best
        print(f"{label}: best {best:.3f} s, median {med:.3f} s (wall, fresh process)")
    import numpy as np

    sample = [float(k) for k in np.linspace(200.0, 2000.0, args.baseline)]
    env = dict(USER_ENV, NUMBA_DISABLE_JIT="1")
    t0 = time.perf_counter()
    out = subprocess.run(
        [sys.executable, "-c", BASELINE, json.dumps(sample), str(ROOT / "examples" / "thesis_tensegrity.toml")],
        capture_output=True,
        text=True,
        check=True,
        env=env,
    )
    wall = time.perf_counter() - t0
    base = json.loads(out.stdout)
    start = wall - base["per_run"] * len(sample)
    total = start + base["per_run"] * args.n
    sweep = res[f"sweep thesis_tensegrity, {args.n} configurations of 120 s"]
    print(
        f"baseline: solve_ivp RK45 rtol=1e-6, plain Python: {base['per_run']:.3f} s per run (mean of {len(sample)}), process start and imports {start:.2f} s"
    )
    print(
        f"baseline for {args.n} runs, process start included: {total:.1f} s; CLI sweep {sweep:.2f} s: {total / sweep:.0f}x"
    )


if __name__ == "__main__":
    main()
