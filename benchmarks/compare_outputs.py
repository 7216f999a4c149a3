"""Every output a user gets, run at one commit and compared with another: the refactor guard.

Two subcommands:

``run --commit REV --out DIR [--quick]``
    Runs, into DIR, the commands of :func:`command_list`: the README's command block (its command
    lines as written, `explore` left out: a server; `reproduce` as the mode asks), ``simulate
    CASE --json`` of every case in examples/ (not the ``study_*.toml`` files) with its own
    duration, a sweep of the thesis case (README) and of an irregular sea, the power matrix,
    optimize-pto, rao, hydro, the study (in process, and on a 2-worker Dask cluster as the README
    runs it), both design optimisations with their output folders, the whole thesis reproduction
    (``reproduce --out reproduction``, as ``make demo`` runs it) and the tutorials of
    docs/tutorials/ (run as tests/test_tutorials.py runs them, with and without
    ``WAVEGRITY_TUTORIAL_QUICK=1``). The cheap commands of the README (wave, float, xframe,
    spectrum) run twice, as a table and with ``--json``. ``DIR/manifest.json`` records the
    commit, the machine, and per command its line, exit code, wall time [s] and where its stdout
    and stderr went; a refused command (exit 2) is an output like any other and the run goes on.

    REV is ``WORKTREE`` (the checkout this script lives in, uncommitted changes included) or any
    git revision: that one is checked out with ``git worktree add --detach
    /tmp/wavegrity-compare-<shortsha> <sha>`` (reused when it exists at that commit and is clean)
    and its own code runs, never the main checkout's. Each command is a fresh process of the
    venv's python with ``PYTHONPATH=DIR/_probe:<tree>/src`` and ``MPLBACKEND=Agg``, in DIR, where
    ``DIR/examples`` links to ``<tree>/examples`` so that the README's relative paths work
    verbatim. The venv holds an editable install of /work/main (a ``.pth`` path entry, which
    PYTHONPATH precedes); that PYTHONPATH wins is checked, not assumed, twice: the command's
    driver compares ``wavegrity.__file__`` with ``<tree>/src`` before it calls the CLI, and
    ``DIR/_probe/sitecustomize.py`` logs where every process that imports wavegrity (Dask
    workers included) finds it; the run stops with an error (exit 3) if one finds it elsewhere.
    numba's cache stays the default, ``__pycache__`` next to each tree's sources
    (``NUMBA_CACHE_DIR`` is removed from the environment), so two trees never share a compiled
    kernel; the BEM cache (``WAVEGRITY_CACHE_DIR``) is ``DIR/_cache/bem``, empty at the start, so
    each run solves its own BEM problems (``--bem-cache`` shares one between runs, faster, but then
    a change of the BEM code would not show). Any other ``WAVEGRITY_*`` variable of the caller is
    removed.

    Capytaine's finite-depth Green function fits a Prony decomposition on a domain stretched by a
    random 0-1 % (``capytaine/tools/prony_decomposition.py``: ``RNG = np.random.default_rng()``,
    unseeded, drawn once per fit), so that two processes solving the same BEM problem differ by up
    to 6e-6 relative in the coefficients (measured here: hydro, rao, every bem_* run, the report's
    BEM section and figure). The runs seed it: the probe replaces that module's ``RNG`` by
    ``np.random.default_rng(0)`` when it is imported (recorded per command in the manifest; a
    module without a numpy Generator ``RNG`` stops the run). Seeded, the BEM outputs of two runs
    are bit for bit the same; a change of the order or number of finite-depth solves in one
    process would change them at that 1e-6 level again. ``--no-capytaine-seed`` leaves it as a
    user gets it.

    ``--quick`` shortens the work, the same list in every quick run: ``--duration 60`` on simulate
    where the case's duration is longer (an irregular sea gets its ``simulation.discard`` + 60 s,
    120 s for the examples: a window of 60 s after the discard), the irregular sweep on 2 dampings
    over 120 s, the power matrix over 120-s runs, 3 generations of each optimisation,
    ``reproduce --quick``, the tutorials in their quick mode only, the 2-worker study and the
    README's table version of the power matrix left out. The manifest records the mode; outputs
    of a quick and a full run are not comparable.

``compare DIR_A DIR_B [--rtol 1e-12] [--expect NAME:VAR ...]``
    Every output of A against B, file by file (``*.zarr`` folders as one output each):

    - NetCDF (``*.nc``) and Zarr: read by xarray without CF decoding (``decode_cf=False``: the
      values as stored); the same variables, dims and sizes, coords, dtypes and attributes
      (global and per variable), and the values;
    - JSON: key by key (the order of a dict's keys is not compared); numbers within rtol, an int
      against a float differs, everything else equal; a stdout that is not JSON (a refused
      command prints nothing) is compared as text;
    - CSV: cell by cell, numeric cells within rtol, other cells as text;
    - text (stdout, stderr, ``*.md``, ``*.html``, ``*.svg``, ``*.txt``): line by line, the text
      between numbers equal and the numbers within rtol;
    - anything else (PNG, GIF): byte for byte.

    Numbers: equal, or ``|a - b| <= rtol * max(|a|, |b|, s)``. The floor s = 1e-3 x M, with M the
    largest finite |value| of the same variable (array, JSON list, CSV column) in A and B, so that
    at the default rtol an element near zero may move by 1e-15 x M, about 4.5 ulp of the
    variable's largest value: the round-off of a re-ordered sum of terms of that size, which a
    pure relative test would call a difference wherever a time series crosses zero. A scalar has
    M = max(|a|, |b|), so it is compared purely relatively; ``--rtol 0`` asks for bit equality. NaN
    equals NaN at the same places, infinities must match in place and sign, -0.0 equals 0.0 but is
    not "identical". "max rel diff" is the largest |a - b| / max(|a|, |b|, s).

    Ignored, because they must differ between two runs (and only these; each is masked in A and
    B alike before comparing, and the output then says which masks applied):

    - the absolute paths of the two runs' trees, output folders and venv (from each manifest),
      replaced by <TREE>, <OUT>, <VENV> in every text, JSON string and dataset attribute;
    - timings: ``elapsed_s`` in JSON (study, optimize and optimize's result.json) and in the
      study's table, the run time in ``reproduce``'s stdout and in the report's provenance;
    - dates: the report's provenance date and ``<dc:date>`` in matplotlib's SVGs;
    - the git commit in the report's provenance; the host name at the start of its machine line;
    - matplotlib's SVG ids: without ``svg.hashsalt`` every id (clip paths, markers) is a hash
      salted with a fresh uuid4 per id, different in every run; each SVG's ids are renamed
      ``id1, id2, ...`` in order of first definition, references (``#id``) alike. Nothing else of
      an SVG is masked: its coordinates are compared as numbers.

    ``--expect NAME:VAR`` (repeatable) marks a known intended difference: NAME is a glob over the
    output's path in DIR (e.g. ``sweep_irregular.nc``, ``*matrix*``); VAR a glob over the
    variable, key or column, matching it and everything under it (``flags`` covers ``flags[3]``,
    ``flags@flag_meanings`` and ``flags.code``); in text outputs the keys are ``line N``, so VAR
    ``*`` marks the whole output. Differences that all match print as ``expected difference`` and
    do not fail. Global attributes are ``@NAME``.

    Prints one line per output (``identical``, ``within rtol (max rel diff X at VAR)``,
    ``expected difference``, ``DIFFERS`` with the first differences indented below it), then the
    summary. Exit 0 when nothing differs beyond tolerance and no output is only in A or only in
    B, 1 otherwise. The manifest is compared too: the modes, the Capytaine seed, the command
    lines, the exit codes.

Nondeterminism found by two runs of the same commit (1438e0c, full and quick): only Capytaine's
RNG above. Everything else was bit for bit the same once the volatile fields were masked (188
outputs of a full run, 169 of a quick one): the kernel compiled afresh against numba's cached
one, the study in process and on a 2-worker Dask cluster (the two stores are identical too), the
optimisations, the reproduction (PNG, GIF and CSV included), without fixing PYTHONHASHSEED.

Run (from the repository's root). Measured 2026-12-21 on a 2-core AMD EPYC shared with other
jobs: a full run 9.2-9.5 min at a load average of 2-4 (17.4 min at 8-10), a quick one 4.7-5.4
min (13.7 min at 8-10); a first run after numba's cache of the tree was emptied, about 3 min more
(the compilation); about 1 min of each run is BEM solves (hydro, rao), which ``--bem-cache DIR``
saves from the second run on; ``compare`` 7-25 s:

    .venv/bin/python benchmarks/compare_outputs.py run --commit 1438e0c --out /tmp/compare/base
    .venv/bin/python benchmarks/compare_outputs.py run --commit WORKTREE --out /tmp/compare/new
    .venv/bin/python benchmarks/compare_outputs.py compare /tmp/compare/base /tmp/compare/new

With the refactor's intended change (unsettled irregular-sea configurations flagged
``not_settled`` in sweeps, power matrices and studies: ``settled``, ``flags``, the global
``flag_codes``, the warning on stderr, the tables and the study's flag counts):

    .venv/bin/python benchmarks/compare_outputs.py compare /tmp/compare/base /tmp/compare/new \\
        --expect 'sweep_irregular.*:settled' --expect 'sweep_irregular.*:flags' \\
        --expect 'sweep_irregular.nc:@flag_codes' --expect 'streams/sweep_irregular.stderr.txt:*' \\
        --expect 'matrix*:settled' --expect 'matrix*:flags' --expect 'matrix*.nc:@flag_codes' \\
        --expect 'streams/power_matrix*:*' --expect '*.zarr:settled' --expect '*.zarr:flags' \\
        --expect 'streams/study.stdout.json:flag_counts' --expect 'streams/study*.txt:*'
"""

from __future__ import annotations

import argparse
import csv
import fnmatch
import hashlib
import io
import json
import os
import re
import shlex
import shutil
import socket
import subprocess
import sys
import time
import tomllib
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).parent))
from _machine import describe  # noqa: E402

ROOT = Path(__file__).resolve().parent.parent
MANIFEST = "manifest.json"
MANIFEST_FORMAT = "wavegrity-compare-outputs-1"
#: Entries of DIR that are not outputs: the inputs link, the probe, the BEM cache, the manifest.
NOT_OUTPUTS = {"examples", "_probe", "_cache", MANIFEST}
#: The floor of the relative test, as a fraction of the variable's largest |value| (module docstring).
SCALE_FLOOR = 1e-3
TINY = 1e-300
#: Exit code of a process that imported wavegrity from outside the tree it should run.
WRONG_TREE = 97
COMMAND_TIMEOUT = 7200.0  # s

#: The CLI as a user runs it (`wavegrity ARGS`, prog name "wavegrity"), after checking where wavegrity comes from.
CLI_DRIVER = r"""
import os, sys
src = os.path.realpath(os.environ["WAVEGRITY_COMPARE_SRC"])
import wavegrity
where = os.path.realpath(wavegrity.__file__)
if os.path.commonpath([where, src]) != src:
    sys.stderr.write(f"compare_outputs: wavegrity imported from {where}, not from {src}\n")
    os._exit(97)
from wavegrity.cli import main
sys.exit(main(sys.argv[1:]))
"""

#: A script as `python SCRIPT ARGS` runs it (sys.argv, sys.path[0] = its folder), after the same check.
SCRIPT_DRIVER = r"""
import os, runpy, sys
src = os.path.realpath(os.environ["WAVEGRITY_COMPARE_SRC"])
import wavegrity
where = os.path.realpath(wavegrity.__file__)
if os.path.commonpath([where, src]) != src:
    sys.stderr.write(f"compare_outputs: wavegrity imported from {where}, not from {src}\n")
    os._exit(97)
script = os.path.abspath(sys.argv[1])
sys.argv = sys.argv[1:]
sys.path[0] = os.path.dirname(script)
runpy.run_path(script, run_name="__main__")
"""

#: The seed given to Capytaine's Prony-decomposition RNG (module docstring); None leaves it unseeded.
CAPYTAINE_SEED = 0
PRONY_MODULE = "capytaine.tools.prony_decomposition"

#: DIR/_probe/sitecustomize.py: logs where each process finds wavegrity, and stops one that finds it elsewhere;
#: seeds Capytaine's Prony RNG when WAVEGRITY_COMPARE_CAPYTAINE_SEED is set.
PROBE = r'''"""compare_outputs.py's probe: where does this process import wavegrity from? (and Capytaine's seed)"""
import json
import os
import sys


def _install():
    log = os.environ.get("WAVEGRITY_COMPARE_PROBE")
    src = os.environ.get("WAVEGRITY_COMPARE_SRC")
    seed = os.environ.get("WAVEGRITY_COMPARE_CAPYTAINE_SEED")
    if not log or not src:
        return
    src = os.path.realpath(src)
    import importlib.machinery

    def note(entry):
        with open(log, "a") as fh:
            fh.write(json.dumps({"pid": os.getpid(), "argv": getattr(sys, "argv", [])[:2], **entry}) + "\n")

    class WavegrityProbe:
        @staticmethod
        def find_spec(name, path=None, target=None):
            if name == "capytaine.tools.prony_decomposition" and seed:
                spec = importlib.machinery.PathFinder.find_spec(name, path)
                if spec is None or not hasattr(spec.loader, "exec_module"):
                    return spec
                run = spec.loader.exec_module

                def exec_module(module):
                    run(module)
                    import numpy as np

                    if not isinstance(getattr(module, "RNG", None), np.random.Generator):
                        sys.stderr.write(f"compare_outputs probe: {name}.RNG is not a numpy Generator\n")
                        os._exit(97)
                    module.RNG = np.random.default_rng(int(seed))
                    note({"seeded": name + ".RNG", "seed": int(seed)})

                spec.loader.exec_module = exec_module
                return spec
            if name != "wavegrity":
                return None
            spec = importlib.machinery.PathFinder.find_spec(name, path)
            origin = os.path.realpath(spec.origin) if spec is not None and spec.origin else None
            ok = origin is not None and os.path.commonpath([origin, src]) == src
            note({"file": origin, "ok": ok})
            if not ok:
                sys.stderr.write(f"compare_outputs probe: wavegrity found at {origin}, not in {src}\n")
                os._exit(97)
            return spec

    sys.meta_path.insert(0, WavegrityProbe)


_install()
'''


# --------------------------------------------------------------------------------------------
# run
# --------------------------------------------------------------------------------------------


@dataclass
class Command:
    """One process: `wavegrity ARGS` (kind "cli") or `python SCRIPT ARGS` (kind "script")."""

    name: str
    phase: str
    args: list[str]
    kind: str = "cli"
    cwd: str = "."  # relative to DIR
    env: dict = field(default_factory=dict)
    stdout: str = ""  # relative to DIR; default streams/<name>.stdout.{json,txt}
    note: str = ""

    def __post_init__(self):
        if not self.stdout:
            ext = "json" if "--json" in self.args else "txt"
            if ext == "json" and "--out" in self.args and self.args[self.args.index("--out") + 1].endswith(".nc"):
                self.stdout = self.args[self.args.index("--out") + 1][: -len(".nc")] + ".json"  # beside the file
            else:
                self.stdout = f"streams/{self.name}.stdout.{ext}"

    @property
    def stderr(self) -> str:
        return f"streams/{self.name}.stderr.txt"

    def display(self) -> str:
        if self.kind == "cli":
            return shlex.join(["wavegrity", *self.args])
        env = " ".join(f"{k}={v}" for k, v in self.env.items())
        return (env + " " if env else "") + shlex.join(["python", *self.args])


def _case_files(tree: Path) -> list[Path]:
    """The example cases of a tree: examples/*.toml but the study files."""
    return sorted(p for p in (tree / "examples").glob("*.toml") if not p.name.startswith("study_"))


def _quick_duration(case: Path) -> float | None:
    """The --duration of a quick run, or None to keep the case's own (module docstring)."""
    sim = tomllib.loads(case.read_text()).get("simulation", {})
    duration, discard = float(sim.get("duration", 0.0)), float(sim.get("discard", 0.0))
    quick = max(60.0, discard + 60.0)
    return quick if duration > quick else None


def command_list(tree: Path, quick: bool) -> list[Command]:
    """Every command of a run, in order (later ones read files earlier ones wrote)."""
    frame = ["--platform-length", "3", "--base-length", "4.5", "--point-offset", "1.5"]
    cheap = {  # README, as written; each also with --json
        "wave": ["wave", "--height", "2", "--period", "3", "--depth", "10"],
        "float": "float --length 2 --beam 1 --height 0.5 --draft 0.25 --wave-height 0.6 --period 6 --depth 30 --km 0.6737".split(),
        "xframe_reverse": ["xframe", "reverse", *frame, "--x", "1.5", "--z", "2", "--phi", "170"],
        "xframe_forward": ["xframe", "forward", *frame, "--s2", "3.4482", "--s5", "5.0155", "--theta1", "30.2969"],
        "xframe_reverse_velocity": ["xframe", "reverse-velocity", *frame]
        + "--x 1.5 --z 2 --phi 170 --xdot 0.1 --zdot 0 --phidot 0".split(),
        "xframe_forward_velocity": ["xframe", "forward-velocity", *frame]
        + "--s2 3.4482 --s5 5.0155 --theta1 30.2969 --v2 0.1 --v5 0 --omega1 0".split(),
        "demo": ["demo"],
        "spectrum": "spectrum --type jonswap --hm0 0.6 --tp 6 --fmin 0.05 --fmax 0.6 --n 200 --depth 30".split(),
    }
    cmds = []
    for name, args in cheap.items():
        cmds.append(Command(name, "cheap commands", args))
        cmds.append(Command(name + "_json", "cheap commands", [*args, "--json"]))
    readme = "README"
    cmds += [
        Command("xframe_examples", readme, "xframe examples --out xframe-examples".split()),
        Command(
            "simulate_run",
            readme,
            "simulate examples/thesis_tensegrity.toml --duration 120 --out run.nc --json".split(),
        ),
        Command(
            "sweep",
            readme,
            "sweep examples/thesis_tensegrity.toml --vary ties.stiffness=200:2000:10 --out sweep.nc".split(),
        ),
        Command("plot_run", readme, "plot run.nc --out figures".split()),
        Command("animate_run", readme, "animate run.nc --out run.gif --t-start 108 --t-end 120 --fps 10".split()),
        Command(
            "optimize_pto_tensegrity_per_generator",
            readme,
            "optimize-pto examples/thesis_tensegrity.toml --per-generator --json".split(),
        ),
        Command("simulate_irregular", readme, "simulate examples/irregular_heave.toml --out irregular.nc".split()),
        Command("hydro_bem_heave", readme, "hydro examples/bem_heave.toml --periods 3,4,5,6,8,10 --json".split()),
        Command("rao_bem_tensegrity", readme, "rao examples/bem_tensegrity.toml --optimal --json".split()),
        Command("simulate_bem_run", readme, "simulate examples/bem_tensegrity.toml --out bem_run.nc".split()),
    ]
    if not quick:
        cmds.append(
            Command(
                "power_matrix_table",
                readme,
                "power-matrix examples/irregular_heave.toml --scatter examples/isla_fuerte_scatter.csv --out matrix_table.nc".split(),
                note="the README's command, its table; --out renamed (matrix.nc is the --json run's)",
            )
        )
    for case in _case_files(tree):
        args = ["simulate", f"examples/{case.name}", "--out", f"simulate/{case.stem}.nc", "--json"]
        if quick and (d := _quick_duration(case)) is not None:
            args += ["--duration", f"{d:g}"]
        cmds.append(Command(f"simulate_{case.stem}", "examples", args))
    sweep_irr = ["sweep", "examples/irregular_heave.toml", "--out", "sweep_irregular.nc", "--json"]
    sweep_irr += (
        ["--vary", "pto.damping=5000:20000:2", "--duration", "120"] if quick else ["--vary", "pto.damping=5000:20000:4"]
    )
    matrix = "power-matrix examples/irregular_heave.toml --scatter examples/isla_fuerte_scatter.csv --out matrix.nc --json".split()
    if quick:
        matrix += ["--set", "simulation.duration=120"]
    cmds += [
        Command("sweep_irregular", "sweeps and power matrix", sweep_irr),
        Command("power_matrix", "sweeps and power matrix", matrix),
        Command("optimize_pto_heave", "optimize-pto, rao", "optimize-pto examples/thesis_heave.toml --json".split()),
        Command(
            "optimize_pto_tensegrity",
            "optimize-pto, rao",
            "optimize-pto examples/thesis_tensegrity.toml --json".split(),
        ),
        Command("rao_thesis_heave", "optimize-pto, rao", "rao examples/thesis_heave.toml --optimal --json".split()),
        Command("study", "studies", "study examples/study_tensegrity.toml --out study.zarr --json".split()),
    ]
    if not quick:
        cmds.append(
            Command(
                "study_workers2",
                "studies",
                "study examples/study_tensegrity.toml --out study_workers2.zarr --workers 2".split(),
                note="the README's command on a 2-worker LocalCluster; --out renamed (study.zarr is the in-process run's)",
            )
        )
    maxiter = ["--maxiter", "3"] if quick else []
    cmds += [
        Command(
            "optimize_heave",
            "studies",
            ["optimize", "examples/study_heave_optimize.toml", "--out", "heave_optimum", "--json", *maxiter],
        ),
        Command(
            "optimize_tensegrity",
            "studies",
            ["optimize", "examples/study_tensegrity.toml", "--out", "tensegrity_optimum", "--json", *maxiter],
        ),
        Command("reproduce", "reproduce", ["reproduce", "--out", "reproduction", *(["--quick"] if quick else [])]),
    ]
    for script in sorted((tree / "docs" / "tutorials").glob("*.py")):
        for mode in ("quick",) if quick else ("quick", "full"):
            where = f"tutorials/{script.stem}_{mode}"
            env = {"WAVEGRITY_TUTORIAL_QUICK": "1"} if mode == "quick" else {}
            # as tests/test_tutorials.py: from a folder outside the repository, the output folder as argument
            cmds.append(
                Command(
                    f"tutorial_{script.stem}_{mode}",
                    "tutorials",
                    [f"<TREE>/docs/tutorials/{script.name}", f"<OUT>/{where}/out"],
                    kind="script",
                    cwd=where,
                    env=env,
                )
            )
    return cmds


def _git(*args, cwd=ROOT) -> str:
    return subprocess.run(["git", *args], cwd=cwd, capture_output=True, text=True, check=True).stdout.strip("\n")


#: What a run executes or reads: its digest identifies the code that ran (tracked and untracked files).
SOURCES = ("src", "examples", "docs/tutorials", "pyproject.toml")


def source_digest(tree: Path) -> str:
    """SHA-256 over the paths and contents of the tree's SOURCES (git's tracked and untracked, not ignored)."""
    files = _git("ls-files", "--cached", "--others", "--exclude-standard", "-z", "--", *SOURCES, cwd=tree)
    h = hashlib.sha256()
    for rel in sorted(set(filter(None, files.split("\0")))):
        p = tree / rel
        if p.is_file():
            h.update(rel.encode() + b"\0" + p.read_bytes() + b"\0")
    return h.hexdigest()


def resolve_tree(rev: str) -> tuple[Path, dict]:
    """The source tree of REV (a worktree under /tmp for a revision) and what the manifest says of it."""
    if rev == "WORKTREE":
        status = _git("status", "--porcelain", "--", *SOURCES)
        return ROOT, {
            "commit": _git("rev-parse", "HEAD"),
            "revision": "WORKTREE",
            "uncommitted_changes": status.splitlines(),
        }
    sha = _git("rev-parse", "--verify", f"{rev}^{{commit}}")
    tree = Path(f"/tmp/wavegrity-compare-{_git('rev-parse', '--short', sha)}")
    if tree.exists():
        head = _git("rev-parse", "HEAD", cwd=tree)
        if head != sha:
            raise SystemExit(f"compare_outputs: {tree} is at {head}, not {sha}: remove it (git worktree remove) first")
        dirty = _git("status", "--porcelain", "--untracked-files=no", cwd=tree)
        if dirty:
            raise SystemExit(f"compare_outputs: {tree} has local changes:\n{dirty}")
        print(f"reusing worktree {tree} at {sha}")
    else:
        subprocess.run(["git", "worktree", "add", "--detach", str(tree), sha], cwd=ROOT, check=True)
    return tree, {"commit": sha, "revision": rev, "uncommitted_changes": []}


def _venv_python() -> Path:
    """The venv's python, not resolved (a venv's python is a link to the base interpreter)."""
    p = ROOT / ".venv" / "bin" / "python"
    return p if p.exists() else Path(sys.executable)


def _venv_prefix(python: Path) -> str | None:
    """The venv the commands run in (its path is masked in the comparison), or None for a plain interpreter."""
    prefix = python.parent.parent
    return str(prefix) if (prefix / "pyvenv.cfg").exists() else None


def _numba_cache(tree: Path) -> dict:
    files = [p for p in (tree / "src").rglob("__pycache__/*") if p.suffix in (".nbi", ".nbc")]
    return {"files": len(files), "newest": max((p.stat().st_mtime for p in files), default=None)}


def cmd_run(args) -> int:
    out = Path(args.out).absolute()
    if (out / MANIFEST).exists() or (out.exists() and any(out.iterdir())):
        if not args.force:
            raise SystemExit(f"compare_outputs: {out} is not empty (--force replaces it)")
        shutil.rmtree(out)
    tree, source = resolve_tree(args.commit)
    python = _venv_python()
    out.mkdir(parents=True)
    for sub in ("streams", "simulate", "_probe", "tutorials"):
        (out / sub).mkdir()
    (out / "_probe" / "sitecustomize.py").write_text(PROBE)
    (out / "examples").symlink_to(tree / "examples")
    bem_cache = Path(args.bem_cache).absolute() if args.bem_cache else out / "_cache" / "bem"
    bem_cache.mkdir(parents=True, exist_ok=True)
    probe_log = out / "_probe" / "imports.jsonl"
    probe_log.touch()
    env = {
        k: v
        for k, v in os.environ.items()
        if not k.startswith("WAVEGRITY_") and k not in ("NUMBA_CACHE_DIR", "PYTHONPATH")
    }
    env.update(
        PYTHONPATH=f"{out / '_probe'}{os.pathsep}{tree / 'src'}",
        MPLBACKEND="Agg",
        WAVEGRITY_CACHE_DIR=str(bem_cache),
        WAVEGRITY_COMPARE_SRC=str(tree / "src"),
        WAVEGRITY_COMPARE_PROBE=str(probe_log),
    )
    seed = None if args.no_capytaine_seed else CAPYTAINE_SEED
    if seed is not None:
        env["WAVEGRITY_COMPARE_CAPYTAINE_SEED"] = str(seed)
    cmds = command_list(tree, args.quick)
    if args.only:
        cmds = [c for c in cmds if any(fnmatch.fnmatch(c.name, g) for g in args.only)]
    t_start = time.time()
    numba_before = _numba_cache(tree)
    manifest = {
        "format": MANIFEST_FORMAT,
        **source,
        "tree": str(tree),
        "out": str(out),
        "venv": _venv_prefix(python),
        "python": str(python),
        "mode": "quick" if args.quick else "full",
        "machine": describe(),
        "host": socket.gethostname(),
        "date": time.strftime("%Y-%m-%d %H:%M:%S %Z"),
        "load_average_at_start": os.getloadavg()[0],
        "source_digest": source_digest(tree),
        "bem_cache": str(bem_cache),
        "capytaine_prony_rng_seed": seed,
        "numba_cache_before": numba_before,
        "environment": {k: env[k] for k in ("PYTHONPATH", "MPLBACKEND", "WAVEGRITY_CACHE_DIR")},
        "only": args.only or None,
        "commands": [],
    }
    print(f"machine: {manifest['machine']}")
    print(f"date: {manifest['date']}, load average {manifest['load_average_at_start']:.2f}")
    print(f"commit {source['commit']} ({args.commit}), tree {tree}, {manifest['mode']} run into {out}")
    if source["uncommitted_changes"]:
        print("uncommitted changes in the tree:\n  " + "\n  ".join(source["uncommitted_changes"]))
    offset = 0
    for i, c in enumerate(cmds, 1):
        if c.kind == "cli":
            argv = [str(python), "-c", CLI_DRIVER, *c.args]
        else:
            argv = [str(python), "-c", SCRIPT_DRIVER]
            argv += [a.replace("<TREE>", str(tree)).replace("<OUT>", str(out)) for a in c.args]
        cwd = out / c.cwd
        cwd.mkdir(parents=True, exist_ok=True)
        for rel in (c.stdout, c.stderr):
            (out / rel).parent.mkdir(parents=True, exist_ok=True)
        started = time.strftime("%Y-%m-%dT%H:%M:%S")
        t0 = time.perf_counter()
        with open(out / c.stdout, "wb") as so, open(out / c.stderr, "wb") as se:
            try:
                rc = subprocess.run(
                    argv, cwd=cwd, env={**env, **c.env}, stdout=so, stderr=se, timeout=COMMAND_TIMEOUT
                ).returncode
            except subprocess.TimeoutExpired:
                rc = "timeout"
        wall = time.perf_counter() - t0
        with open(probe_log) as fh:
            fh.seek(offset)
            entries = [json.loads(line) for line in fh.read().splitlines() if line.strip()]
            offset = fh.tell()
        lines = [e for e in entries if "file" in e]  # imports of wavegrity
        files = sorted({e["file"] for e in lines if e["file"]})
        bad = [e for e in lines if not e["ok"]]
        rec = {
            "name": c.name,
            "phase": c.phase,
            "command": c.display(),
            "argv": c.args,
            "kind": c.kind,
            "cwd": c.cwd,
            "env": c.env,
            "note": c.note,
            "exit_code": rc,
            "wall_s": round(wall, 3),
            "started": started,
            "stdout": c.stdout,
            "stdout_bytes": (out / c.stdout).stat().st_size,
            "stdout_sha256": hashlib.sha256((out / c.stdout).read_bytes()).hexdigest(),
            "stderr": c.stderr,
            "stderr_text": (out / c.stderr).read_text(errors="replace")[-20000:],
            "wavegrity_imports": len(lines),
            "wavegrity_files": files,
            "capytaine_rng_seeded": sum(1 for e in entries if "seeded" in e),
        }
        manifest["commands"].append(rec)
        _write_manifest(out, manifest, t_start)
        print(f"[{i:2d}/{len(cmds)}] {c.name:<40} exit {rc!s:<3} {wall:8.1f} s", flush=True)
        if rc == WRONG_TREE or bad or not lines:
            why = (
                f"processes imported wavegrity from outside {tree / 'src'}: {bad}"
                if bad
                else (
                    f"no process of {c.name} imported wavegrity: where it came from is unverified" if not lines else ""
                )
            )
            tail = (out / c.stderr).read_text(errors="replace")[-2000:]
            print(f"compare_outputs: {c.name}: {why or 'wrong tree'}\n{tail}", file=sys.stderr)
            return 3
    manifest["numba_cache_after"] = after = _numba_cache(tree)
    manifest["numba_compiled_in_run"] = bool(after["newest"] and after["newest"] >= t_start)
    manifest["source_digest_at_end"] = source_digest(tree)
    if manifest["source_digest_at_end"] != manifest["source_digest"]:
        print(f"WARNING: the sources in {tree} changed during the run: its outputs mix two states of the code")
    phases: dict[str, float] = {}
    for rec in manifest["commands"]:
        phases[rec["phase"]] = phases.get(rec["phase"], 0.0) + rec["wall_s"]
    manifest["phases_wall_s"] = {k: round(v, 1) for k, v in phases.items()}
    _write_manifest(out, manifest, t_start)
    failed = [r for r in manifest["commands"] if r["exit_code"] != 0]
    print("wall time per phase [s]: " + ", ".join(f"{k} {v:.1f}" for k, v in phases.items()))
    print(f"total {manifest['total_wall_s']:.1f} s; {len(cmds)} commands, {len(failed)} with a non-zero exit code")
    for r in failed:
        print(f"  exit {r['exit_code']}: {r['command']}  ({r['stderr']})")
    return 0


def _write_manifest(out: Path, manifest: dict, t_start: float) -> None:
    manifest["total_wall_s"] = round(time.time() - t_start, 1)
    tmp = out / (MANIFEST + ".tmp")
    tmp.write_text(json.dumps(manifest, indent=1) + "\n")
    tmp.replace(out / MANIFEST)


# --------------------------------------------------------------------------------------------
# compare
# --------------------------------------------------------------------------------------------

NUMBER = re.compile(r"[-+]?(?:\d+(?:\.\d*)?|\.\d+)(?:[eE][-+]?\d+)?")

#: (output glob, pattern, replacement, what): the volatile fields of the module docstring.
VOLATILE = [
    ("reproduction/report.*", r"(\*\*commit:\*\* |<dt>commit</dt><dd>)[^<\n]*", r"\1<commit>", "git commit"),
    ("reproduction/report.*", r"(\*\*date:\*\* |<dt>date</dt><dd>)[^<\n]*", r"\1<date>", "date"),
    ("reproduction/report.*", r"(\*\*machine:\*\* |<dt>machine</dt><dd>)[^:<\n]*:", r"\1<host>:", "host name"),
    ("reproduction/report.*", r"(\*\*run time:\*\* |<dt>run time</dt><dd>)[0-9.]+ s", r"\1<time> s", "run time"),
    ("streams/reproduce.stdout.txt", r"(report\.md in )[0-9.]+ s", r"\1<time> s", "run time"),
    ("streams/*.stdout.txt", r"(?m)^(\s*elapsed_s\s+)[0-9.]+ s$", r"\1<time> s", "elapsed_s"),
    ("*.svg", r"<dc:date>[^<]*</dc:date>", "<dc:date><date></dc:date>", "date"),
]
MASKED_JSON_KEYS = {"elapsed_s"}
SVG_ID = re.compile(r'\bid="([^"]+)"')


class Normaliser:
    """One run's view of its text: its own paths replaced, the volatile fields masked."""

    def __init__(self, manifest: dict):
        pairs = []
        for key, label in (("venv", "<VENV>"), ("out", "<OUT>"), ("tree", "<TREE>")):
            if manifest.get(key):
                for p in {manifest[key], os.path.realpath(manifest[key])}:
                    pairs.append((p.rstrip("/"), label))
        self.pairs = sorted(pairs, key=lambda p: -len(p[0]))  # the venv inside the tree first

    def paths(self, s: str) -> str:
        for old, new in self.pairs:
            s = s.replace(old, new)
        return s

    def text(self, s: str, name: str, masks: set) -> str:
        t = self.paths(s)
        if t != s:
            masks.add("paths")
        s = t
        for glob, pattern, repl, what in VOLATILE:
            if fnmatch.fnmatch(name, glob):
                s, n = re.subn(pattern, repl, s)
                if n:
                    masks.add(what)
        if name.endswith(".svg"):
            ids = list(dict.fromkeys(SVG_ID.findall(s)))
            if ids:
                rename = {v: f"id{i}" for i, v in enumerate(ids, 1)}
                s = re.sub(
                    r'(\bid="|#)([A-Za-z_][\w.\-]*)', lambda m: m.group(1) + rename.get(m.group(2), m.group(2)), s
                )
                masks.add("SVG ids")
        return s


class Diffs:
    """The differences found in one output, and the largest relative difference within tolerance."""

    def __init__(self, rtol: float):
        self.rtol = rtol
        self.items: list[tuple[str, str]] = []  # (key, what)
        self.bit_equal = True
        self.max_rel = 0.0
        self.max_rel_at = ""

    def add(self, key: str, what: str):
        self.items.append((key, what))

    def _rel(self, key: str, rel: float):
        self.bit_equal = False
        if rel > self.max_rel or not self.max_rel_at:
            self.max_rel, self.max_rel_at = rel, key

    def number(self, key: str, a, b):
        """Two scalars (int, float, complex; not bool); an int is not a float."""
        if type(a) is not type(b) and not (isinstance(a, float) and isinstance(b, float)):
            self.add(key, f"{a!r} ({type(a).__name__}) != {b!r} ({type(b).__name__})")
            return
        self.array(key, np.asarray([a]), np.asarray([b]), scalar=True)

    def array(self, key: str, a, b, scalar: bool = False, norm=None):
        """Two arrays: same dtype and shape, then the values (module docstring); ``norm``: (fa, fb) for strings."""
        a, b = np.asarray(a), np.asarray(b)
        if a.dtype != b.dtype and not (a.dtype.kind in "USOT" and b.dtype.kind in "USOT"):
            self.add(key, f"dtype {a.dtype} != {b.dtype}")
            return
        if a.shape != b.shape:
            self.add(key, f"shape {a.shape} != {b.shape}")
            return
        if a.dtype.kind not in "fciub":
            la, lb = a.ravel().tolist(), b.ravel().tolist()
            if norm is not None:
                la = [norm[0](x) if isinstance(x, str) else x for x in la]
                lb = [norm[1](x) if isinstance(x, str) else x for x in lb]
            bad = [i for i, (x, y) in enumerate(zip(la, lb)) if x != y]
            if bad:
                self.add(
                    self._at(key, a.shape, bad[0], scalar),
                    f"{la[bad[0]]!r} != {lb[bad[0]]!r} ({len(bad)} elements differ)",
                )
            return
        if a.tobytes() == b.tobytes():
            return
        if a.dtype.kind in "iub":
            bad = np.flatnonzero(a.ravel() != b.ravel())
            self.add(
                self._at(key, a.shape, bad[0], scalar),
                f"{_fmt(a.ravel()[bad[0]])} != {_fmt(b.ravel()[bad[0]])} ({bad.size} of {a.size} elements differ)",
            )
            return
        x, y = a.ravel(), b.ravel()
        nx, ny = np.isnan(x), np.isnan(y)
        if (nx != ny).any():
            i = int(np.flatnonzero(nx != ny)[0])
            self.add(
                self._at(key, a.shape, i, scalar),
                f"{_fmt(x[i])} != {_fmt(y[i])} (NaN at different places, {(nx != ny).sum()} elements)",
            )
            return
        inf = (np.isinf(x) | np.isinf(y)) & ~nx
        if (x[inf] != y[inf]).any():
            i = int(np.flatnonzero(inf)[np.flatnonzero(x[inf] != y[inf])[0]])
            self.add(self._at(key, a.shape, i, scalar), f"{_fmt(x[i])} != {_fmt(y[i])} (infinities differ)")
            return
        fin = ~(nx | inf)
        xf, yf = x[fin], y[fin]
        if not xf.size:
            self._rel(key, 0.0)
            return
        m = max(float(np.abs(xf).max()), float(np.abs(yf).max()))
        s = m if scalar else SCALE_FLOOR * m
        with np.errstate(over="ignore", invalid="ignore"):
            rel = np.abs(xf - yf) / np.maximum(np.maximum(np.abs(xf), np.abs(yf)), max(s, TINY))
        idx = np.flatnonzero(fin)
        worst = int(np.argmax(rel))
        self._rel(self._at(key, a.shape, int(idx[worst]), scalar), float(rel[worst]))
        bad = np.flatnonzero(rel > self.rtol)
        if bad.size:
            i = int(idx[bad[0]])
            self.add(
                self._at(key, a.shape, i, scalar),
                f"{_fmt(x[i])} != {_fmt(y[i])} (rel diff {rel[bad[0]]:.3g}; {bad.size} of {a.size} elements beyond rtol, "
                f"worst {rel[worst]:.3g} at {self._at(key, a.shape, int(idx[worst]), scalar)})",
            )

    @staticmethod
    def _at(key: str, shape: tuple, flat: int, scalar: bool) -> str:
        if scalar or not shape:
            return key
        return f"{key}[{', '.join(str(int(i)) for i in np.unravel_index(flat, shape))}]"

    def line(self, key: str, a: str, b: str):
        """Two lines of text: the text between numbers equal, the numbers within rtol (relatively)."""
        if a == b:
            return
        ta, tb = NUMBER.split(a), NUMBER.split(b)
        na, nb = NUMBER.findall(a), NUMBER.findall(b)
        if ta != tb or len(na) != len(nb):
            self.add(key, f"{_clip(a)!r} != {_clip(b)!r}")
            return
        for x, y in zip(na, nb):
            if x == y:
                continue
            fx, fy = float(x), float(y)
            rel = abs(fx - fy) / max(abs(fx), abs(fy), TINY)
            self._rel(key, rel)
            if rel > self.rtol:
                self.add(key, f"{_clip(a)!r} != {_clip(b)!r} ({x} != {y})")
                return

    def text(self, key: str, a: str, b: str):
        la, lb = a.splitlines(), b.splitlines()
        for i, (x, y) in enumerate(zip(la, lb), 1):
            self.line(f"{key}line {i}", x, y)
        if len(la) != len(lb):
            n = min(len(la), len(lb))
            extra = (la if len(la) > n else lb)[n]
            self.add(f"{key}line {n + 1}", f"{len(la)} lines != {len(lb)} lines (first extra line {_clip(extra)!r})")


def _fmt(v) -> str:
    """A value as Python writes it (17 significant digits for a float), without numpy's type wrapper."""
    return repr(v.item() if isinstance(v, np.generic) else v)


def _clip(s: str, n: int = 160) -> str:
    return s if len(s) <= n else s[: n - 20] + " ... " + s[-15:]


def _is_number(x) -> bool:
    return isinstance(x, (int, float)) and not isinstance(x, bool)


def _leaves(x, key: str, out: list) -> bool:
    """The leaves of a nested list if all are numbers or None (then True), with their keys."""
    if isinstance(x, list):
        return all(_leaves(v, f"{key}[{i}]", out) for i, v in enumerate(x))
    if x is None or _is_number(x):
        out.append((key, x))
        return True
    return False


def compare_json(d: Diffs, key: str, a, b, na: Normaliser, nb: Normaliser, name: str, masks: set):
    if isinstance(a, dict) and isinstance(b, dict):
        for k in list(a) + [k for k in b if k not in a]:
            sub = f"{key}.{k}" if key else k
            if k in MASKED_JSON_KEYS:
                masks.add(k)
                if (k in a) != (k in b):
                    d.add(sub, "only in A" if k in a else "only in B")
            elif k not in b:
                d.add(sub, f"only in A: {_clip(json.dumps(a[k]))}")
            elif k not in a:
                d.add(sub, f"only in B: {_clip(json.dumps(b[k]))}")
            else:
                compare_json(d, sub, a[k], b[k], na, nb, name, masks)
    elif isinstance(a, list) and isinstance(b, list):
        la, lb = [], []
        if len(a) == len(b) and _leaves(a, key, la) and _leaves(b, key, lb) and len(la) == len(lb) > 1:
            keys = [k for k, _ in la]
            if keys != [k for k, _ in lb]:
                d.add(key, "nested lists of different shapes")
                return
            none_a, none_b = [v is None for _, v in la], [v is None for _, v in lb]
            if none_a != none_b:
                i = [x != y for x, y in zip(none_a, none_b)].index(True)
                d.add(keys[i], f"{la[i][1]!r} != {lb[i][1]!r}")
                return
            pairs = [(k, x, y) for (k, x), (_, y) in zip(la, lb) if x is not None]
            types = [(k, x, y) for k, x, y in pairs if type(x) is not type(y)]
            if types:
                k, x, y = types[0]
                d.add(k, f"{x!r} ({type(x).__name__}) != {y!r} ({type(y).__name__})")
                return
            if pairs:
                sub = Diffs(d.rtol)
                sub.array("", np.array([x for _, x, _ in pairs]), np.array([y for _, _, y in pairs]))
                # report with the JSON keys instead of flat indices
                flat_keys = [k for k, _, _ in pairs]

                def rekey(s: str) -> str:
                    m = re.fullmatch(r"\[(\d+)\]", s)
                    return flat_keys[int(m.group(1))] if m else (s or key)

                for k, what in sub.items:
                    d.add(rekey(k), re.sub(r"at \[(\d+)\]", lambda m: "at " + flat_keys[int(m.group(1))], what))
                if not sub.bit_equal:
                    d._rel(rekey(sub.max_rel_at), sub.max_rel)
            return
        if len(a) != len(b):
            d.add(key, f"{len(a)} elements != {len(b)} elements")
        for i, (x, y) in enumerate(zip(a, b)):
            compare_json(d, f"{key}[{i}]", x, y, na, nb, name, masks)
    elif _is_number(a) and _is_number(b):
        d.number(key, a, b)
    elif isinstance(a, str) and isinstance(b, str):
        d.line(key, na.text(a, name, masks), nb.text(b, name, masks))
    elif a != b or type(a) is not type(b):
        d.add(key, f"{_clip(json.dumps(a))} != {_clip(json.dumps(b))}")


def compare_csv(d: Diffs, ta: str, tb: str):
    ra, rb = list(csv.reader(io.StringIO(ta))), list(csv.reader(io.StringIO(tb)))
    if not ra or not rb:
        d.text("", ta, tb)
        return
    header = ra[0]
    if ra[0] != rb[0]:
        d.add("header", f"{ra[0]} != {rb[0]}")
        return
    if len(ra) != len(rb):
        d.add("rows", f"{len(ra) - 1} rows != {len(rb) - 1} rows")
    rows = list(zip(ra[1:], rb[1:]))
    for j, col in enumerate(header):
        cells = [(i, x[j] if j < len(x) else None, y[j] if j < len(y) else None) for i, (x, y) in enumerate(rows)]
        num, text = [], []
        for i, x, y in cells:
            try:
                num.append((i, float(x), float(y)))
            except (TypeError, ValueError):
                text.append((i, x, y))
        if num:
            sub = Diffs(d.rtol)
            sub.array("", np.array([x for _, x, _ in num]), np.array([y for _, _, y in num]))
            rows_of = [i for i, _, _ in num]

            def rekey(s: str, col=col, rows_of=rows_of) -> str:
                m = re.search(r"\[(\d+)\]", s)
                return f"{col}[row {rows_of[int(m.group(1))] + 1}]" if m else col

            for k, what in sub.items:
                d.add(rekey(k), re.sub(r"at \[\d+\]", lambda m: "at " + rekey(m.group(0)), what))
            if not sub.bit_equal:
                d._rel(rekey(sub.max_rel_at), sub.max_rel)
        for i, x, y in text:
            if x is None or y is None:
                d.add(f"{col}[row {i + 1}]", f"{x!r} != {y!r}")
            else:
                d.line(f"{col}[row {i + 1}]", x, y)


def compare_attrs(d: Diffs, prefix: str, a: dict, b: dict, na: Normaliser, nb: Normaliser, name: str, masks: set):
    for k in list(a) + [k for k in b if k not in a]:
        key = f"{prefix}@{k}"
        if k not in b or k not in a:
            d.add(key, "only in A" if k in a else "only in B")
            continue
        x, y = a[k], b[k]
        if isinstance(x, str) and isinstance(y, str):
            d.text(key + " ", na.text(x, name, masks), nb.text(y, name, masks))
        else:  # numbers (with their dtypes: np.int32 is not np.int64), arrays, lists
            d.array(key, np.asarray(x), np.asarray(y), norm=(na.paths, nb.paths))


def compare_dataset(d: Diffs, pa: Path, pb: Path, na: Normaliser, nb: Normaliser, name: str, masks: set):
    import xarray as xr

    def load(p: Path):
        if p.is_dir():
            return xr.open_zarr(p, decode_cf=False)
        return xr.open_dataset(p, decode_cf=False)

    with load(pa) as a, load(pb) as b:
        if dict(a.sizes) != dict(b.sizes):
            d.add("dims", f"{dict(a.sizes)} != {dict(b.sizes)}")
        ca, cb = set(a.coords), set(b.coords)
        if ca != cb:
            d.add("coords", f"only in A: {sorted(ca - cb)}, only in B: {sorted(cb - ca)}")
        va, vb = list(a.variables), list(b.variables)
        for v in sorted(set(va) - set(vb)):
            d.add(v, "variable only in A")
        for v in sorted(set(vb) - set(va)):
            d.add(v, "variable only in B")
        compare_attrs(d, "", a.attrs, b.attrs, na, nb, name, masks)
        for v in [v for v in va if v in b.variables]:
            x, y = a.variables[v], b.variables[v]
            if x.dims != y.dims:
                d.add(v, f"dims {x.dims} != {y.dims}")
                continue
            compare_attrs(d, v, x.attrs, y.attrs, na, nb, name, masks)
            d.array(v, x.values, y.values, norm=(na.paths, nb.paths))


def compare_output(name: str, pa: Path, pb: Path, na: Normaliser, nb: Normaliser, rtol: float):
    """(kind, Diffs, masks) of one output present in both runs."""
    d = Diffs(rtol)
    masks: set = set()
    if pa.is_file() and pb.is_file() and pa.read_bytes() == pb.read_bytes():
        return "file", d, masks  # byte for byte
    if pa.is_dir() or pb.is_dir() or name.endswith(".nc"):
        if pa.is_dir() != pb.is_dir():
            d.add("", "a folder in one run, a file in the other")
            return "dataset", d, masks
        compare_dataset(d, pa, pb, na, nb, name, masks)
        return "dataset", d, masks
    ba, bb = pa.read_bytes(), pb.read_bytes()
    textual = name.endswith((".json", ".csv", ".txt", ".md", ".html", ".svg", ".toml"))
    if not textual:
        if ba != bb:
            k = next((i for i, (x, y) in enumerate(zip(ba, bb)) if x != y), min(len(ba), len(bb)))
            d.add("bytes", f"{len(ba)} bytes != {len(bb)} bytes, first difference at byte {k}")
        return "binary", d, masks
    ta, tb = ba.decode(errors="replace"), bb.decode(errors="replace")
    if name.endswith(".json"):
        try:
            ja, jb = json.loads(ta), json.loads(tb)
        except ValueError:
            pass
        else:
            compare_json(d, "", ja, jb, na, nb, name, masks)
            return "json", d, masks
    if name.endswith(".csv"):
        compare_csv(d, na.text(ta, name, masks), nb.text(tb, name, masks))
        return "csv", d, masks
    d.text("", na.text(ta, name, masks), nb.text(tb, name, masks))
    return "text", d, masks


def list_outputs(root: Path) -> dict[str, Path]:
    """Every output of a run by its path in DIR; a *.zarr folder is one output."""
    found = {}

    def walk(p: Path):
        for q in sorted(p.iterdir()):
            rel = q.relative_to(root).as_posix()
            if (p == root and q.name in NOT_OUTPUTS) or q.name.endswith(".tmp"):
                continue
            if q.is_dir() and not q.name.endswith(".zarr"):
                walk(q)
            else:
                found[rel] = q

    walk(root)
    return found


def _matches(key: str, var: str) -> bool:
    key = key.strip()
    return any(fnmatch.fnmatchcase(key, pat) for pat in (var, var + ".*", var + "[[]*", var + "@*", var + " *"))


def compare_manifests(ma: dict, mb: dict) -> list[str]:
    """What differs in the runs themselves: the mode, the command lines, the exit codes."""
    out = []
    if ma.get("mode") != mb.get("mode"):
        out.append(f"mode: A {ma.get('mode')}, B {mb.get('mode')}: the outputs are not comparable")
    for key in ("capytaine_prony_rng_seed", "only"):
        if ma.get(key) != mb.get(key):
            out.append(f"{key}: A {ma.get(key)!r}, B {mb.get(key)!r}")
    ca = {c["name"]: c for c in ma["commands"]}
    cb = {c["name"]: c for c in mb["commands"]}
    for n in ca.keys() - cb.keys():
        out.append(f"command only in A: {ca[n]['command']}")
    for n in cb.keys() - ca.keys():
        out.append(f"command only in B: {cb[n]['command']}")
    for n in [n for n in ca if n in cb]:
        if ca[n]["argv"] != cb[n]["argv"] or ca[n]["env"] != cb[n]["env"]:
            out.append(f"{n}: command {ca[n]['command']!r} != {cb[n]['command']!r}")
        if ca[n]["exit_code"] != cb[n]["exit_code"]:
            out.append(f"{n}: exit code {ca[n]['exit_code']} != {cb[n]['exit_code']}")
    return out


def cmd_compare(args) -> int:
    da, db = Path(args.a), Path(args.b)
    ma = json.loads((da / MANIFEST).read_text())
    mb = json.loads((db / MANIFEST).read_text())
    na, nb = Normaliser(ma), Normaliser(mb)
    expects = []
    for e in args.expect:
        if ":" not in e:
            raise SystemExit(f"compare_outputs: --expect {e!r}: NAME:VAR expected")
        expects.append(tuple(e.rsplit(":", 1)))
    print(f"machine: {describe()}")
    for tag, m, d in (("A", ma, da), ("B", mb, db)):
        dirty = " with uncommitted changes" if m.get("uncommitted_changes") else ""
        print(
            f"{tag}: {d} ({m['mode']}), commit {m['commit']}{dirty}, sources {m.get('source_digest', '?')[:12]}, "
            f"run {m['date']}, {m['total_wall_s']} s"
        )
    print(f"rtol {args.rtol:g}, scale floor {SCALE_FLOOR:g} x the variable's max |value|")
    oa, ob = list_outputs(da), list_outputs(db)
    counts = {"identical": 0, "within rtol": 0, "expected difference": 0, "DIFFERS": 0}
    width = max((len(n) for n in oa.keys() | ob.keys()), default=10)
    for name in sorted(oa.keys() & ob.keys()):
        try:
            kind, d, masks = compare_output(name, oa[name], ob[name], na, nb, args.rtol)
        except Exception as exc:  # noqa: BLE001 - an output we cannot read is a difference, not a crash
            kind, d, masks = "unreadable", Diffs(args.rtol), set()
            d.add("", f"{type(exc).__name__}: {exc}")
        exp = [e for e in expects if fnmatch.fnmatch(name, e[0]) or fnmatch.fnmatch(Path(name).name, e[0])]
        unexpected = [(k, w) for k, w in d.items if not any(_matches(k, v) for _, v in exp)]
        masked = f" (masked: {', '.join(sorted(masks))})" if masks else ""
        if not d.items and d.bit_equal:
            status, line = "identical", "identical" + masked
        elif not d.items:
            status = "within rtol"
            line = f"within rtol (max rel diff {d.max_rel:.3g} at {d.max_rel_at or '-'}){masked}"
        elif not unexpected:
            status, line = "expected difference", f"expected difference ({len(d.items)} keys){masked}"
        else:
            n_exp = len(d.items) - len(unexpected)
            also = f", {n_exp} expected" if n_exp else ""
            status, line = "DIFFERS", f"DIFFERS ({kind}: {len(unexpected)} unexpected differences{also}){masked}"
        counts[status] += 1
        print(f"{name:<{width}}  {line}")
        if status in ("DIFFERS", "expected difference"):
            shown = unexpected if status == "DIFFERS" else d.items
            for k, w in shown[: args.show]:
                print(f"{'':<{width}}    {k.strip() or '(file)'}: {w}")
            if len(shown) > args.show:
                print(f"{'':<{width}}    ... {len(shown) - args.show} more")
    only_a = sorted(oa.keys() - ob.keys())
    only_b = sorted(ob.keys() - oa.keys())
    for n in only_a:
        print(f"{n:<{width}}  only in A")
    for n in only_b:
        print(f"{n:<{width}}  only in B")
    run_diffs = compare_manifests(ma, mb)
    print(f"{MANIFEST:<{width}}  " + ("same commands and exit codes" if not run_diffs else "DIFFERS"))
    for line in run_diffs[: max(args.show, 20)]:
        print(f"{'':<{width}}    {line}")
    print(
        f"summary: {counts['identical']} identical, {counts['within rtol']} within tolerance, "
        f"{counts['expected difference']} expected differences, {counts['DIFFERS']} differ, "
        f"{len(only_a)} only in A, {len(only_b)} only in B; manifest: {len(run_diffs)} differences"
    )
    return 1 if counts["DIFFERS"] or only_a or only_b or run_diffs else 0


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(
        description=__doc__.splitlines()[0], formatter_class=argparse.RawDescriptionHelpFormatter
    )
    sub = ap.add_subparsers(dest="cmd", required=True)
    r = sub.add_parser("run", help="run every command of one commit into DIR")
    r.add_argument("--commit", required=True, help="WORKTREE (this checkout as it is) or a git revision")
    r.add_argument("--out", required=True, help="the output folder DIR (must be empty or absent)")
    r.add_argument("--quick", action="store_true", help="the short list (module docstring)")
    r.add_argument("--force", action="store_true", help="replace a non-empty --out")
    r.add_argument("--bem-cache", help="share this BEM cache folder between runs (default: DIR/_cache/bem, empty)")
    r.add_argument(
        "--no-capytaine-seed",
        action="store_true",
        help=f"leave {PRONY_MODULE}.RNG unseeded (BEM results then differ between processes)",
    )
    r.add_argument("--only", nargs="*", help="only the commands whose names match these globs (debugging)")
    c = sub.add_parser("compare", help="compare the outputs of two runs")
    c.add_argument("a", help="DIR_A")
    c.add_argument("b", help="DIR_B")
    c.add_argument("--rtol", type=float, default=1e-12, help="relative tolerance [-] (default 1e-12; 0: bit for bit)")
    c.add_argument("--expect", action="append", default=[], metavar="NAME:VAR", help="a known intended difference")
    c.add_argument("--show", type=int, default=5, help="differences shown per output (default 5)")
    args = ap.parse_args(argv)
    return cmd_run(args) if args.cmd == "run" else cmd_compare(args)


if __name__ == "__main__":
    sys.exit(main())
