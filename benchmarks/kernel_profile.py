"""Diagnostic: where the compiled kernel's time goes, by function, from a ``perf`` sampling profile.

``perf`` cannot name numba's JIT-compiled functions: their code lives in anonymous memory. This
script compiles the kernel afresh in a child process (an empty ``NUMBA_CACHE_DIR``, so that numba
keeps the compiled library and its function addresses; a kernel loaded from the cache has none),
writes the address of every function the kernel's library defines, runs ``run_kernel`` over a
batch of configurations under ``perf record``, and then counts the samples that fall in each
JIT function (up to the next one's address), in libm, and in numba's reference counting
(``NRT_incref``/``NRT_decref``). Only the samples of the timed passes count: perf's clock is
CLOCK_MONOTONIC and the child writes the passes' start and end on that clock, so the compilation
and the warm-up pass are left out. The passes' other samples (libc, the OS kernel, the
interpreter) are counted and reported, not attributed.

The shares are of the samples in compiled code and libm, so two models can be compared function
by function (``--model linear`` against ``hs+fk``): the cost of the large-motion terms is what
the nonlinear run adds, mostly ``nonlinear._box_regular`` and the part of ``equations.rhs`` that
waits for its result (docs/performance.md, "Large motions").

Run (perf must be installed; the first compilation takes about a minute):
    .venv/bin/python benchmarks/kernel_profile.py [--case thesis_tensegrity] [--model hs+fk|linear]
        [--height H] [--n 100] [--repeat 15]
"""

from __future__ import annotations

import argparse
import bisect
import os
import re
import shutil
import subprocess
import sys
import tempfile
import time
from collections import Counter
from pathlib import Path

sys.path.insert(0, str(Path(__file__).parent))
from _machine import describe  # noqa: E402

ROOT = Path(__file__).resolve().parent.parent
NONLINEAR = {"hydro.hydrostatics": "nonlinear", "hydro.froude_krylov": "nonlinear"}


def child(args) -> None:
    """Compile the kernel in this process, write its functions' addresses, run it ``repeat`` times
    and write the passes' start and end [s, CLOCK_MONOTONIC] next to the addresses."""
    import warnings

    import numba
    import numpy as np

    numba.set_num_threads(1)
    from wavegrity.cases import load_case
    from wavegrity.dynamics import integrators as ig
    from wavegrity.dynamics.run import NotSettledWarning, prepare, run_kernel

    warnings.simplefilter("ignore", NotSettledWarning)
    over = {"simulation.duration": args.duration}
    if args.height is not None:
        over["wave.height"] = args.height
    if args.model == "hs+fk":
        over.update(NONLINEAR)
    base = load_case(ROOT / "examples" / f"{args.case}.toml", over)
    prepared = [prepare(base.with_overrides({"pto.damping": float(c)})) for c in np.geomspace(100.0, 4e3, args.n)]
    run_kernel(prepared[:2])  # compiles
    with open(args.map, "w") as fh:
        for cres in ig._integrate.overloads.values():
            lib = cres.library
            # numba's private API (tested with numba 0.68): the JIT engine's address of each function
            for fn in lib.get_defined_functions():
                address = lib._codegen._engine.get_function_address(fn.name)
                if address:
                    fh.write(f"{address:x} {fn.name}\n")
    run_kernel(prepared)  # warm-up pass over the whole batch, not sampled
    t0 = time.clock_gettime(time.CLOCK_MONOTONIC)
    for _ in range(args.repeat):
        run_kernel(prepared)
    t1 = time.clock_gettime(time.CLOCK_MONOTONIC)
    Path(args.map + ".window").write_text(f"{t0!r} {t1!r}\n")
    print(f"{args.repeat} kernel passes over {args.n} configurations: {t1 - t0:.2f} s", file=sys.stderr)


def short(name: str) -> str:
    """module.function of a numba-mangled name (``_ZN9wavegrity5hydro9nonlinear12_box_regularB…``)."""
    if "parfor_gufunc" in name:
        return "integrators._integrate (its parallel loop's body)"
    if not name.startswith("_ZN"):
        return name[:60]
    rest, parts = name[3:], []
    while rest[:1].isdigit():
        m = re.match(r"\d+", rest)
        n = int(m.group())
        parts.append(rest[m.end() : m.end() + n])
        rest = rest[m.end() + n :]
    return ".".join(parts[-2:]) or name[:60]


def attribute(data: Path, mapfile: Path) -> tuple[Counter, int]:
    """Samples of the timed passes by function (JIT functions by the address map, libm by symbol),
    and the number of the passes' other samples. Exits 1 when perf cannot read its data."""
    rows = sorted((int(a, 16), n) for a, n in (line.split(" ", 1) for line in mapfile.read_text().splitlines()))
    starts = [a for a, _ in rows]
    t0, t1 = (float(x) for x in Path(str(mapfile) + ".window").read_text().split())
    script = subprocess.run(
        ["perf", "script", "-i", str(data), "-F", "time,ip,sym,dso"], capture_output=True, text=True
    )
    if script.returncode != 0:
        print(f"kernel_profile.py: perf script failed: {script.stderr.strip()[:300]}", file=sys.stderr)
        sys.exit(1)
    counts: Counter = Counter()
    other = 0
    for line in script.stdout.splitlines():
        parts = line.split()
        try:
            t = float(parts[0].rstrip(":"))
            ip = int(parts[1], 16)
        except (ValueError, IndexError):
            continue
        if not t0 <= t <= t1:
            continue
        i = bisect.bisect_right(starts, ip) - 1
        if "[unknown]" in line and i >= 0 and ip - starts[i] < 1 << 20:
            name = rows[i][1]
            counts["NRT " + name if name.startswith("NRT_") else short(name)] += 1
        elif "libm" in line:
            counts["libm " + (parts[2] if len(parts) > 3 else "?")] += 1
        else:
            other += 1
    return counts, other


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--case", default="thesis_tensegrity", help="an example case (examples/<case>.toml)")
    ap.add_argument("--model", choices=("linear", "hs+fk"), default="hs+fk")
    ap.add_argument("--height", type=float, default=None, help="wave.height [m] (default: the case's)")
    ap.add_argument("--duration", type=float, default=120.0, help="simulation.duration [s]")
    ap.add_argument("--n", type=int, default=100, help="configurations (PTO dampings 100–4000 N·s/m)")
    ap.add_argument("--repeat", type=int, default=15, help="kernel passes sampled")
    ap.add_argument("--child", action="store_true", help=argparse.SUPPRESS)
    ap.add_argument("--map", default="", help=argparse.SUPPRESS)
    args = ap.parse_args()
    for name, value in (("--n", args.n), ("--repeat", args.repeat)):
        if value < 1:
            print(f"kernel_profile.py: {name} must be at least 1, got {value}", file=sys.stderr)
            sys.exit(2)
    if not (ROOT / "examples" / f"{args.case}.toml").is_file():
        print(f"kernel_profile.py: no example case {args.case!r} in {ROOT / 'examples'}", file=sys.stderr)
        sys.exit(2)
    if args.height is not None and not args.height > 0:
        print(f"kernel_profile.py: --height must be > 0 m, got {args.height}", file=sys.stderr)
        sys.exit(2)
    if args.child:
        child(args)
        return
    if shutil.which("perf") is None:
        print("kernel_profile.py: needs perf (Debian: apt-get install linux-perf)", file=sys.stderr)
        sys.exit(2)
    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        mapfile, data = tmp / "functions.txt", tmp / "perf.data"
        env = {**os.environ, "NUMBA_CACHE_DIR": str(tmp / "numba")}
        cmd = [sys.executable, __file__, "--child", "--map", str(mapfile)]
        cmd += ["--case", args.case, "--model", args.model, "--duration", str(args.duration)]
        cmd += ["--n", str(args.n), "--repeat", str(args.repeat)]
        cmd += ["--height", str(args.height)] if args.height is not None else []
        record = ["perf", "record", "-q", "-k", "CLOCK_MONOTONIC", "-F", "2000", "-o", str(data), "--"]
        rec = subprocess.run(record + cmd, env=env)
        if rec.returncode != 0 or not mapfile.is_file():
            print(f"kernel_profile.py: the profiled run failed (exit {rec.returncode})", file=sys.stderr)
            sys.exit(1)
        counts, other = attribute(data, mapfile)
    total = sum(counts.values())
    if total == 0:
        print("kernel_profile.py: no sample of the timed passes fell in compiled code or libm", file=sys.stderr)
        sys.exit(1)
    print(describe())
    height = f"{args.height:g} m" if args.height is not None else "of the case"
    print(
        f"{args.case}, {args.model}, wave height {height}, {args.n} configurations of "
        f"{args.duration:g} s, {args.repeat} passes, one thread; {time.strftime('%Y-%m-%d %H:%M')}"
    )
    print(
        f"{total} samples of the timed passes in compiled code and libm (2 kHz), {other} more elsewhere "
        f"(libc, the OS, the interpreter: not in the shares)\n\n{'share':>7s}  {'samples':>7s}  function"
    )
    for name, c in counts.most_common(16):
        print(f"{100 * c / total:6.1f} %  {c:7d}  {name}")


if __name__ == "__main__":
    main()
