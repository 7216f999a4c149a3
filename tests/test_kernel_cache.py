"""Instant start: the compiled kernel is loaded from numba's on-disk cache in a new process."""

import json
import os
import subprocess
import sys

from wavegrity.dynamics import integrators

SNIPPET = r"""
import json, warnings
warnings.simplefilter("ignore")
from wavegrity.cases import load_case
from wavegrity.dynamics.run import simulate
from wavegrity.dynamics.integrators import cache_stats
ds = simulate(load_case("examples/thesis_tensegrity.toml", {"simulation.duration": 12.0}))
print(json.dumps({**cache_stats(), "mean_excitation_power": float(ds.mean_excitation_power)}))
"""


def _last_line(snippet: str, **env: str) -> str:
    """The last line a fresh Python process running ``snippet`` prints, with ``env`` added to the environment."""
    out = subprocess.run(
        [sys.executable, "-c", snippet],
        capture_output=True,
        text=True,
        check=True,
        timeout=600,
        env={**os.environ, **env},
    )
    return out.stdout.strip().splitlines()[-1]


def _run(snippet: str = SNIPPET, **env: str):
    """The JSON object a fresh process running ``snippet`` prints last."""
    return json.loads(_last_line(snippet, **env))


def test_a_second_process_compiles_nothing():
    first = _run()  # compiles if the cache is cold, else loads
    second = _run()
    assert second["cache_misses"] == 0 and second["cache_hits"] >= 1
    assert second["mean_excitation_power"] == first["mean_excitation_power"]


def test_a_changed_kernel_source_drops_the_stale_cache(tmp_path, monkeypatch):
    d = tmp_path / "__pycache__"
    d.mkdir()
    stale = [
        d / "equations.rhs-1.py311.nbi",
        d / "equations.rhs-1.py311.1.nbc",
        d / "integrators._integrate-9.py311.nbi",
    ]
    other = d / "spectra.something-3.py311.nbi"
    for f in stale + [other]:
        f.write_bytes(b"x")
    (d / "wavegrity-kernel.sha256").write_text("an older digest")
    monkeypatch.setattr(integrators, "_cache_dirs", lambda: [d])
    assert integrators.invalidate_stale_cache() is True
    assert not any(f.exists() for f in stale) and other.exists()
    # The digest is recorded: nothing more is dropped until a kernel source changes again.
    stale[0].write_bytes(b"x")
    assert integrators.invalidate_stale_cache() is False and stale[0].exists()


DASK_SNIPPET = r"""
import json, sys, warnings
warnings.simplefilter("ignore")
import wavegrity.api as api
ds = api.simulate("thesis_heave", duration=12.0)
before = "dask.array" in sys.modules
import dask.array as da
import xarray as xr
from xarray.namedarray.pycompat import array_type
lazy = xr.Dataset({"a": ("x", da.zeros(10, chunks=5))})
print(json.dumps({"dask_array_before": before, "chunks": dict(lazy.chunks), "power": float(ds.mean_excitation_power),
                  "lazy_type": type(lazy.a.data).__module__, "types": [t.__name__ for t in array_type("dask")],
                  "repr": repr(lazy.a)}))
"""


def test_a_run_does_not_import_dask_array_and_dask_data_stay_lazy():
    """xarray's dask check is deferred (wavegrity._deferred_dask): a run in a fresh process never
    imports dask.array (0.2 s), and a dask array wrapped afterwards is still seen as one (chunked, not computed)."""
    got = _run(DASK_SNIPPET)
    assert got["dask_array_before"] is False
    assert got["chunks"] == {"x": [5, 5]} and got["lazy_type"].startswith("dask.array")
    assert got["types"] == ["Array"] and "dask.array<zeros_like" in got["repr"]  # xarray's own dask check, from then on
    assert got["power"] > 0.0


NRT_SNIPPET = """
import json
import numpy as np
from numba.core.runtime import rtsys
from wavegrity.cases import load_case
from wavegrity.dynamics.run import prepare, run_kernel
out = {}
for name, over in (("linear", {}), ("hs+fk", {"hydro.hydrostatics": "nonlinear", "hydro.froude_krylov": "nonlinear"})):
    base = load_case("examples/thesis_tensegrity.toml", {"simulation.duration": 12.0, **over})
    prep = [prepare(base.with_overrides({"pto.damping": float(c)})) for c in np.geomspace(100, 4e3, 20)]
    run_kernel(prep)
    s0 = rtsys.get_allocation_stats()
    res = run_kernel(prep, True, 1)
    finite = bool(np.isfinite(res["traj"]).all() and np.isfinite(res["boundaries"]).all())
    del res
    s1 = rtsys.get_allocation_stats()
    out[name] = [s1.alloc - s0.alloc, s1.free - s0.free, s1.mi_alloc - s0.mi_alloc, s1.mi_free - s0.mi_free, finite]
print(json.dumps(out))
"""


def test_the_kernel_frees_what_it_allocates_with_its_borrowed_arrays():
    """The kernel lends its per-configuration arrays to the right-hand sides without their memory
    reference (integrators._borrowed); numba's own allocation counters (NUMBA_NRT_STATS) show that
    every allocation of a pass is freed once, no more and no fewer, and the results are finite."""
    for name, (alloc, free, mi_alloc, mi_free, finite) in _run(NRT_SNIPPET, NUMBA_NRT_STATS="1").items():
        assert alloc > 0 and alloc == free and mi_alloc == mi_free, name
        assert finite, name


NOJIT_SNIPPET = """
import json, warnings
from wavegrity.cases import load_case
from wavegrity.dynamics.run import NotSettledWarning, simulate
warnings.simplefilter("ignore", NotSettledWarning)
over = {"simulation.duration": 6.0, "simulation.time_step": 0.5, "pto.damping": 2000.0}
ds = simulate(load_case("examples/thesis_heave.toml", over))
print(json.dumps([float(ds.mean_absorbed_power), int(ds.interpolated_outputs)]))
"""


def test_the_kernel_runs_as_plain_python_without_the_jit():
    """With NUMBA_DISABLE_JIT=1 the kernel is plain Python (the borrowed arrays are the arrays
    themselves) and gives the compiled kernel's mean power; the run crosses output times."""
    plain, n_plain = _run(NOJIT_SNIPPET, NUMBA_DISABLE_JIT="1")
    compiled, n_compiled = _run(NOJIT_SNIPPET)
    assert plain > 0 and abs(plain - compiled) <= 1e-6 * compiled
    assert n_plain == n_compiled > 0


PERTURB_SNIPPET = """
import hashlib
import numpy as np
from wavegrity.cases import load_case
from wavegrity.dynamics.run import prepare, run_kernel
over = {"simulation.duration": 12.0, "hydro.hydrostatics": "nonlinear", "hydro.froude_krylov": "nonlinear"}
base = load_case("examples/thesis_tensegrity.toml", over)
prep = [prepare(base.with_overrides({"pto.damping": float(c)})) for c in np.geomspace(100, 4e3, 24)]
out = run_kernel(prep, True, 1)
print(hashlib.sha256(out["traj"].tobytes() + out["boundaries"].tobytes()).hexdigest())
"""


def test_the_borrowed_arrays_outlive_no_owner():
    """glibc's MALLOC_PERTURB_ fills freed memory with a pattern: a kernel that used an array after
    numba freed its owner (integrators._borrowed, the keep-alive read of ``own``) would give other
    numbers or crash. Both threads, the same batch with and without it: the same bytes."""
    assert _last_line(PERTURB_SNIPPET, MALLOC_PERTURB_="165") == _last_line(PERTURB_SNIPPET)


def _waiting_for_flock(pid: int) -> bool:
    """True when /proc/locks lists process ``pid`` as blocked on a flock (a ``->`` entry)."""
    with open("/proc/locks") as fh:
        return any("->" in line and "FLOCK" in line and str(pid) in line.split() for line in fh)


def test_a_process_loads_the_kernel_only_after_another_has_compiled_it():
    """While another process holds the first-call lock (it is compiling the kernel), a new process
    waits for it at its first kernel call, instead of compiling the same kernel a second time; when
    the lock is released it goes on and gives the same result."""
    import fcntl
    import time

    reference = _run()
    with open(integrators.first_call_lock_path(), "a") as fh:
        fcntl.flock(fh, fcntl.LOCK_EX)  # this test stands for a process compiling the kernel
        proc = subprocess.Popen(
            [sys.executable, "-c", SNIPPET], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True
        )
        try:
            while not _waiting_for_flock(proc.pid):  # the event: the process blocked on this lock
                assert proc.poll() is None, f"finished without waiting for the lock: {proc.communicate()}"
                time.sleep(0.05)  # the polling interval, not a deadline
        finally:
            fcntl.flock(fh, fcntl.LOCK_UN)
    out, err = proc.communicate(timeout=600)
    assert proc.returncode == 0, err[-2000:]
    waited = json.loads(out.strip().splitlines()[-1])
    assert waited["mean_excitation_power"] == reference["mean_excitation_power"]
    assert waited["cache_misses"] == 0  # it loaded the cache, as every process after the first does
