"""Instant start: the compiled kernel is loaded from numba's on-disk cache in a new process."""

import json
import subprocess
import sys

from wavegrity.dynamics import integrators

SNIPPET = r"""
import json, warnings
warnings.simplefilter("ignore")
from wavegrity.cases import load_case
from wavegrity.dynamics.simulate import simulate
from wavegrity.dynamics.integrators import cache_stats
ds = simulate(load_case("examples/thesis_tensegrity.toml", {"simulation.duration": 12.0}))
print(json.dumps({**cache_stats(), "mean_excitation_power": float(ds.mean_excitation_power)}))
"""


def _run():
    out = subprocess.run([sys.executable, "-c", SNIPPET], capture_output=True, text=True, check=True, timeout=600)
    return json.loads(out.stdout.strip().splitlines()[-1])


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
