"""Benchmark: the Capytaine BEM producer (wavegrity.hydro.bem) for the thesis float.

Measures:
- (a) a cold run (empty cache): the 2 m × 1 m × 0.25 m draft float in 30 m of water,
  the default mesh, 30 frequencies, Surge/Heave/Pitch radiation + diffraction + the
  ω = ∞ solve, in this process (Capytaine imported beforehand, not timed);
- (b) the cached second call in a fresh process (a subprocess): the import of
  wavegrity.hydro.bem, the call (a cache hit), and the whole process;
- optionally (--convergence) the mesh-convergence table of docs/bem.md at 5, 10 and
  20 panels per metre, T = 3..10 s (several minutes: the 20 /m mesh has 2200 panels);
- optionally (--thesis) the thesis / BEM ratios of docs/bem.md at T = 3..10 s.

The cache goes to a temporary directory (removed at the end) unless --cache-dir is given.

Run: .venv/bin/python benchmarks/bench_bem.py [--n 30] [--resolution 10] [--convergence] [--thesis]
"""

from __future__ import annotations

import argparse
import json
import os
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).parent))
from _machine import describe  # noqa: E402

FLOAT = dict(length=2.0, beam=1.0, height=0.5, draft=0.25)
DEPTH = 30.0
PERIODS = np.arange(10.0, 2.5, -1.0)  # 10, 9, ..., 3 s

HIT_SNIPPET = r"""
import json, sys, time
t0 = time.perf_counter()
import numpy as np
from wavegrity.hydro.bem import bem_dataset
t1 = time.perf_counter()
args = json.loads(sys.argv[1])
ds = bem_dataset(**args["float"], omega=np.array(args["omega"]), depth=args["depth"], resolution=args["resolution"], cache_dir=args["cache_dir"])
t2 = time.perf_counter()
print(json.dumps({"import": t1 - t0, "call": t2 - t1, "cache": ds.attrs["cache"], "capytaine_imported": "capytaine" in sys.modules}))
"""


def omega_grid(n: int) -> np.ndarray:
    """n angular frequencies, evenly spaced from T = 12 s to T = 2.5 s [rad/s]."""
    return np.linspace(2 * np.pi / 12.0, 2 * np.pi / 2.5, n)


def convergence(cache_dir: str) -> None:
    from wavegrity.hydro.bem import bem_dataset

    omega = 2 * np.pi / PERIODS
    runs, times = {}, {}
    for res in (5.0, 10.0, 20.0):
        t0 = time.perf_counter()
        runs[res] = bem_dataset(**FLOAT, omega=omega, depth=DEPTH, resolution=res, cache_dir=cache_dir)
        times[res] = time.perf_counter() - t0
    print(
        "\nmesh convergence, T = 3..10 s (8 periods), depth 30 m; change = max over T of |Δ| / max over T of |value at 20 /m|"
    )
    print("| resolution [1/m] | hull + lid panels | time [s] |")
    print("|---|---|---|")
    for res, ds in runs.items():
        print(
            f"| {res:g} | {ds.attrs['n_panels']} + {ds.attrs['n_lid_panels']} | {times[res]:.1f} ({ds.attrs['cache']}) |"
        )

    def coef(ds):
        a = np.einsum("wii->wi", ds.added_mass.values)
        b = np.einsum("wii->wi", ds.radiation_damping.values)
        x = np.abs(ds.excitation_force.values[:, 0, :])
        ainf = np.diag(ds.infinite_frequency_added_mass.values)[None, :]
        return {"A": a, "B": b, "abs(X)": x, "A_inf": ainf}

    c = {r: coef(ds) for r, ds in runs.items()}
    print("| coefficient | 5 → 10 /m | 10 → 20 /m | value at 20 /m, T = 10 s | T = 3 s |")
    print("|---|---|---|---|---|")
    for name in ("A", "B", "abs(X)", "A_inf"):
        for i, dof in enumerate(("Surge", "Heave", "Pitch")):
            v = [c[r][name][:, i] for r in (5.0, 10.0, 20.0)]
            scale = np.abs(v[2]).max()
            d1 = np.abs(v[1] - v[0]).max() / scale
            d2 = np.abs(v[2] - v[1]).max() / scale
            print(f"| {name} {dof} | {100 * d1:.2f} % | {100 * d2:.2f} % | {v[2][0]:.4g} | {v[2][-1]:.4g} |")


def thesis(cache_dir: str, resolution: float) -> None:
    from wavegrity.hydro.bem import bem_dataset
    from wavegrity.hydro.dataset import thesis_dataset

    omega = 2 * np.pi / PERIODS
    b = bem_dataset(**FLOAT, omega=omega, depth=DEPTH, resolution=resolution, cache_dir=cache_dir)
    t = thesis_dataset(2, 1, 0.5, 0.25, omega, DEPTH, km=0.6737044, ki=0.0743084)
    print(f"\nthesis (strip theory) / BEM ({resolution:g} /m), depth 30 m")
    print(
        "| T [s] | abs(X3) thesis [N/m] | abs(X3) BEM | ratio | B33 thesis [N s/m] | B33 BEM | ratio | A33 ratio | abs(X5) ratio | A55 ratio | B55 ratio |"
    )
    print("|---|---|---|---|---|---|---|---|---|---|---|")
    for i, period in enumerate(PERIODS):
        xt, xb = abs(t.excitation_force.values[i, 0, 1]), abs(b.excitation_force.values[i, 0, 1])
        bt, bb = t.radiation_damping.values[i, 1, 1], b.radiation_damping.values[i, 1, 1]
        at, ab = t.added_mass.values[i, 1, 1], b.added_mass.values[i, 1, 1]
        x5 = abs(t.excitation_force.values[i, 0, 2]) / abs(b.excitation_force.values[i, 0, 2])
        a5 = t.added_mass.values[i, 2, 2] / b.added_mass.values[i, 2, 2]
        b5 = t.radiation_damping.values[i, 2, 2] / b.radiation_damping.values[i, 2, 2]
        print(
            f"| {period:g} | {xt:.0f} | {xb:.0f} | {xt / xb:.2f} | {bt:.0f} | {bb:.1f} | {bt / bb:.1f} | {at / ab:.2f} | {x5:.2f} | {a5:.2f} | {b5:.3g} |"
        )


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--n", type=int, default=30, help="number of frequencies of the cold run")
    ap.add_argument("--resolution", type=float, default=None, help="panels per metre (default: the module's default)")
    ap.add_argument("--cache-dir", default=None, help="cache directory (default: a temporary one, removed at the end)")
    ap.add_argument("--convergence", action="store_true", help="also print the mesh-convergence table (slow)")
    ap.add_argument("--thesis", action="store_true", help="also print the thesis / BEM table")
    args = ap.parse_args()

    import capytaine

    from wavegrity.hydro import bem

    resolution = bem.DEFAULT_RESOLUTION if args.resolution is None else args.resolution
    print(f"machine: {describe()}")
    print(f"date: {time.strftime('%Y-%m-%d')}")
    try:
        print(f"load average (1, 5, 15 min): {', '.join(f'{x:.2f}' for x in os.getloadavg())}")
    except OSError:
        pass
    print(f"capytaine {capytaine.__version__}, OMP_NUM_THREADS={os.environ.get('OMP_NUM_THREADS', '(unset)')}")

    tmp = None
    cache_dir = args.cache_dir
    if cache_dir is None:
        tmp = tempfile.mkdtemp(prefix="wavegrity-bench-bem-")
        cache_dir = tmp
    try:
        omega = omega_grid(args.n)
        hull, lid = bem.box_mesh(FLOAT["length"], FLOAT["beam"], FLOAT["draft"], 0.0, resolution)
        print(
            f"mesh: {resolution:g} panels/m, {hull.nb_faces} hull + {lid.nb_faces} lid panels; "
            f"{args.n} frequencies {omega[0]:.3f}..{omega[-1]:.3f} rad/s (T = 12..2.5 s), depth {DEPTH:g} m"
        )
        t0 = time.perf_counter()
        ds = bem.bem_dataset(**FLOAT, omega=omega, depth=DEPTH, resolution=resolution, cache_dir=cache_dir)
        t_cold = time.perf_counter() - t0
        print(
            f"(a) cold run ({ds.attrs['cache']}): {t_cold:.1f} s = {t_cold / args.n:.2f} s per frequency "
            f"(3 radiation + 1 diffraction problems each, plus the omega = inf solve)"
        )

        payload = json.dumps(
            {"float": FLOAT, "omega": omega.tolist(), "depth": DEPTH, "resolution": resolution, "cache_dir": cache_dir}
        )
        t0 = time.perf_counter()
        proc = subprocess.run([sys.executable, "-c", HIT_SNIPPET, payload], capture_output=True, text=True, check=True)
        t_proc = time.perf_counter() - t0
        hit = json.loads(proc.stdout.strip().splitlines()[-1])
        print(
            f"(b) cached call in a fresh process ({hit['cache']}): call {hit['call'] * 1e3:.0f} ms; "
            f"import of wavegrity.hydro.bem {hit['import']:.2f} s; whole process {t_proc:.2f} s; "
            f"capytaine imported: {hit['capytaine_imported']}"
        )
        if args.thesis:
            thesis(cache_dir, resolution)
        if args.convergence:
            convergence(cache_dir)
    finally:
        if tmp is not None:
            shutil.rmtree(tmp, ignore_errors=True)


if __name__ == "__main__":
    main()
