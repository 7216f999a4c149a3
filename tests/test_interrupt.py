"""Ctrl-C and SIGTERM stop a long sweep between its compiled chunks and keep what was completed
(issue 15, item 4): exit 130 / 143, one line on stderr naming the partial file, the completed
configurations in ``OUT.partial.nc`` marked partial, and no file at ``--out`` (never a partial
result where a complete one is expected)."""

import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest
import xarray as xr

from wavegrity.cases import load_case
from wavegrity.harvest.evaluation import evaluate_batch

ROOT = Path(__file__).resolve().parent.parent
EXE = Path(sys.executable).with_name("wavegrity")


@pytest.mark.parametrize("sig, code, word", [(signal.SIGINT, 130, "aborted"), (signal.SIGTERM, 143, "terminated")])
def test_a_signal_keeps_the_completed_chunks(tmp_path, sig, code, word):
    out = tmp_path / "sweep.nc"
    n = 8000
    proc = subprocess.Popen(
        [str(EXE), "sweep", "examples/thesis_heave.toml", "--vary", f"pto.damping=100:5000:{n}", "--out", str(out)],
        cwd=ROOT,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
    time.sleep(8.0)
    proc.send_signal(sig)
    _, err = proc.communicate(timeout=120)
    if proc.returncode == 0:  # pragma: no cover - a machine fast enough to finish 8000 runs in 8 s
        pytest.skip("the sweep finished before the signal")
    lines = err.strip().splitlines()
    assert proc.returncode == code and len(lines) == 1 and lines[0].startswith(f"wavegrity: {word} (interrupted: ")
    partial = out.with_suffix(".partial.nc")
    assert not out.exists() and partial.exists() and str(partial) in lines[0]
    ds = xr.open_dataset(partial)
    done = ds.sizes["configuration"]
    assert 0 < done < n and f"{done} of {n} configurations completed" in ds.attrs["partial"]
    # The completed configurations are the first ones of the grid, with their real results.
    first = evaluate_batch(
        [
            load_case(ROOT / "examples/thesis_heave.toml", {"pto.damping": float(d)})
            for d in np.linspace(100, 5000, n)[[0, done - 1]]
        ]
    )
    assert np.allclose(ds.mean_absorbed_power.values[[0, done - 1]], first.mean_absorbed_power.values, rtol=1e-12)
    ds.close()
