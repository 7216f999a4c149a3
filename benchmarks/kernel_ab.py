"""A/B of the compiled kernel's speed between two source trees, on the same inputs, in alternating runs.

The kernel's entry point, ``wavegrity.dynamics.integrators.integrate_batch``, takes flat arrays
(parameters, harmonics, modes, initial states, tolerances). This benchmark prepares those arrays
once, with the tree given by ``--prepare-with`` (default: this checkout), for batches of
configurations of several models, saves them, and then times ``integrate_batch`` on exactly those
arrays in fresh processes of each tree, the trees taking turns round after round (so a change of
the machine's load hits both alike). Each process first runs every batch once untimed (the
kernel's compilation or its load from numba's cache), then times ``--repeat`` calls of each batch
and reports its best. The trees must read the same parameter layout: each process checks the
arrays' widths, and the outputs of the two trees are compared (bit for bit, and the largest
relative difference where they are not).

Printed: the machine, then per model the configurations, the best time per configuration of each
tree over all rounds [ms], their ratio B/A, the per-round ratios' median and range, and whether the
outputs agree.

Each process runs the kernel on ``--threads`` numba threads (default 1: no scheduling between
threads in the figures) and times each call by the process's CPU time (``time.process_time``),
which a shared machine's other jobs disturb less than wall time; the wall times are printed too.

Run (the tree of another commit: ``git worktree add --detach /tmp/wg-base 1438e0c``)::

    .venv/bin/python benchmarks/kernel_ab.py --a /tmp/wg-base --b . [--rounds 5] [--repeat 3] [--n 40]
"""

from __future__ import annotations

import argparse
import json
import os
import pickle
import statistics
import subprocess
import sys
import tempfile
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).parent))
from _machine import describe  # noqa: E402

ROOT = Path(__file__).resolve().parent.parent
BOTH = {"hydro.hydrostatics": "nonlinear", "hydro.froude_krylov": "nonlinear"}
#: The models timed: (label, example, overrides, varied damping key).
MODELS = [
    ("tensegrity linear", "thesis_tensegrity", {"simulation.duration": 120.0}),
    ("heave linear", "thesis_heave", {"simulation.duration": 120.0}),
    ("tensegrity hs+fk", "thesis_tensegrity", {"simulation.duration": 120.0, **BOTH}),
    ("heave hs+fk", "thesis_heave", {"simulation.duration": 120.0, **BOTH}),
    ("heave irregular", "irregular_heave", {"simulation.duration": 300.0}),
    ("tensegrity BEM (Cummins)", "bem_tensegrity", {"simulation.duration": 60.0}),
]

_PREPARE = r"""
import pickle, sys, warnings
import numpy as np
import wavegrity
from wavegrity.api import load_case
try:
    from wavegrity.dynamics.run import prepare, error_scales
except ImportError:  # a tree before the dynamics layer's reshape
    from wavegrity.dynamics.simulate import _prepare as prepare, error_scales
models, n, out = pickle.loads(bytes.fromhex(sys.argv[1]))
batches = []
for label, example, over in models:
    cases = [load_case(example, {**over, "pto.damping": float(c)}) for c in np.geomspace(100.0, 4e3, n)]
    prep = [prepare(c) for c in cases]
    n_comp = max(p.params.harmonics.shape[0] for p in prep)
    n_modes = max(p.params.modes.shape[0] for p in prep)
    assert n_modes == prep[0].params.modes.shape[0] and n_comp == prep[0].params.harmonics.shape[0]
    sc = [error_scales(p.params, n_modes, p.tolerance, p.length, p.dt) for p in prep]
    batches.append(dict(
        label=label, system=prep[0].params.system,
        y0=np.stack([p.y0 for p in prep]), params=np.stack([p.params.vector for p in prep]),
        harm=np.stack([p.params.harmonics for p in prep]), modes=np.stack([p.params.modes for p in prep]),
        dt=np.array([p.dt for p in prep]), steps=np.array([p.n_steps for p in prep]),
        spp=np.array([p.steps_per_period for p in prep]), draft=np.array([p.params.draft for p in prep]),
        atol=np.stack([a for a, _ in sc]), rtol=np.stack([r for _, r in sc]), h0=np.array([p.first_step for p in prep]),
    ))
pickle.dump(batches, open(out, "wb"))
"""

_TIME = r"""
import json, pickle, sys, time
import numpy as np
import wavegrity
from wavegrity.dynamics.integrators import integrate_batch
batches, repeat, out = pickle.load(open(sys.argv[1], "rb")), int(sys.argv[2]), sys.argv[3]

def call(b):
    return integrate_batch(b["system"], b["y0"], b["params"], b["harm"], b["modes"], b["dt"], b["steps"], 1, b["spp"],
                           store=False, draft=b["draft"], atol=b["atol"], rtol=b["rtol"], first_step=b["h0"])

res = {"file": wavegrity.__file__, "best": {}, "wall": {}, "outputs": {}}
for b in batches:
    call(b)  # compilation, or the load from numba's cache
for b in batches:
    ts, ws = [], []
    for _ in range(repeat):
        t, w = time.process_time(), time.perf_counter()
        o = call(b)
        ts.append(time.process_time() - t)
        ws.append(time.perf_counter() - w)
    res["best"][b["label"]] = min(ts) / b["y0"].shape[0]
    res["wall"][b["label"]] = min(ws) / b["y0"].shape[0]
    res["outputs"][b["label"]] = {k: v for k, v in o.items() if isinstance(v, np.ndarray)}
pickle.dump(res, open(out, "wb"))
"""


def _run(tree: Path, code: str, *args: str, threads: int = 1) -> None:
    env = {k: v for k, v in os.environ.items() if k != "NUMBA_CACHE_DIR"}
    env["PYTHONPATH"] = str(tree / "src")
    env["NUMBA_NUM_THREADS"] = str(threads)
    subprocess.run([sys.executable, "-c", code, *args], env=env, check=True)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--a", type=Path, required=True, help="tree A (its src/ is imported)")
    ap.add_argument("--b", type=Path, required=True, help="tree B")
    ap.add_argument("--prepare-with", type=Path, default=ROOT, help="the tree that prepares the inputs")
    ap.add_argument("--rounds", type=int, default=5, help="rounds, the trees alternating (>= 1)")
    ap.add_argument("--repeat", type=int, default=3, help="timed calls of each batch in a process (>= 1)")
    ap.add_argument("--n", type=int, default=40, help="configurations per batch (>= 1)")
    ap.add_argument("--threads", type=int, default=1, help="numba threads of each process (>= 1)")
    ap.add_argument("--models", default="", help="only the models whose label contains this text")
    args = ap.parse_args()
    for name in ("rounds", "repeat", "n", "threads"):
        if getattr(args, name) < 1:
            ap.error(f"--{name} must be >= 1, got {getattr(args, name)}")
    trees = {"A": args.a.resolve(), "B": args.b.resolve()}
    print(describe())
    print(f"A = {trees['A']}, B = {trees['B']}; inputs prepared by {args.prepare_with.resolve()}")
    with tempfile.TemporaryDirectory() as tmp:
        inputs = Path(tmp) / "inputs.pkl"
        models = [m for m in MODELS if args.models in m[0]]
        if not models:
            ap.error(f"--models {args.models!r} selects none of {', '.join(m[0] for m in MODELS)}")
        _run(args.prepare_with.resolve(), _PREPARE, pickle.dumps((models, args.n, str(inputs))).hex())
        per_round = {t: [] for t in trees}
        walls = {t: [] for t in trees}
        outputs = {}
        for r in range(args.rounds):
            for t in ("A", "B") if r % 2 == 0 else ("B", "A"):
                out = Path(tmp) / f"{t}{r}.pkl"
                _run(trees[t], _TIME, str(inputs), str(args.repeat), str(out), threads=args.threads)
                res = pickle.load(open(out, "rb"))
                assert str(trees[t]) in res["file"], f"tree {t} imported {res['file']}"
                per_round[t].append(res["best"])
                walls[t].append(res["wall"])
                outputs[t] = res["outputs"]
    rows = []
    print(
        f"{'model':28s} {'A ms/config':>12s} {'B ms/config':>12s} {'B/A best':>9s} {'B/A per round: median [min, max]':>34s}  outputs"
    )
    for label, *_ in models:
        a = min(rd[label] for rd in per_round["A"])
        b = min(rd[label] for rd in per_round["B"])
        wa = min(rd[label] for rd in walls["A"])
        wb = min(rd[label] for rd in walls["B"])
        ratios = [rb[label] / ra[label] for ra, rb in zip(per_round["A"], per_round["B"])]
        same, worst = True, 0.0
        for k, va in outputs["A"][label].items():
            vb = outputs["B"][label][k]
            if not np.array_equal(va, vb, equal_nan=True):
                same = False
                m = np.isfinite(va) & np.isfinite(vb)
                worst = max(worst, float(np.max(np.abs(va - vb)[m] / np.maximum(np.abs(va)[m], 1e-300))))
        agree = "bit for bit" if same else f"differ (max rel {worst:.1e})"
        print(
            f"{label:28s} {1e3 * a:9.3f} ({1e3 * wa:6.3f}) {1e3 * b:9.3f} ({1e3 * wb:6.3f}) {b / a:9.3f} "
            f"{statistics.median(ratios):12.3f} [{min(ratios):.3f}, {max(ratios):.3f}]{'':>9s}  {agree}"
        )
        rows.append({"model": label, "a_ms": 1e3 * a, "b_ms": 1e3 * b, "ratio": b / a, "outputs": agree})
    print(
        json.dumps({"rounds": args.rounds, "repeat": args.repeat, "n": args.n, "threads": args.threads, "rows": rows})
    )


if __name__ == "__main__":
    main()
