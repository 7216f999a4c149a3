"""Benchmark: a design study of a scatter diagram × a design grid on 2 local Dask workers.

The thesis tensegrity harvester in irregular JONSWAP seas (30 components,
60-s runs, 20 s discarded, dt = 0.05 s: a throughput test, not an accurate
power matrix) over the 35 sea states of examples/isla_fuerte_scatter.csv ×
a grid of tie stiffness × generator damping × base length sized to reach
``--configurations`` (default 10^5). Measures:

- the study on a ``LocalCluster`` of ``--workers`` workers × 1 thread, end to
  end into the Zarr store (cluster start included): configurations per
  second, peak memory (the sum of the client's and the workers' resident
  memory, sampled every 0.2 s), and the Dask overhead from the workers'
  task stream: study wall time × workers / time spent computing chunks − 1;
- the same chunks through ``evaluate_batch`` in this process (numba on every
  core, no Dask, no store): the batched kernel's own rate, and the ratio of
  the two (noisy on a shared machine: the runs meet different loads);
- the study in-process (Dask's synchronous scheduler, Zarr writes): the cost
  of the study machinery alone, against the same in-process time;
- a study run as a process, SIGKILLed when 50 % of its chunks are written,
  then resumed (``--resume``): the chunks rerun and the resume time against
  the uninterrupted study's remaining half; then ``--resume`` of the
  complete store, the fixed cost of a resume; and whether the resumed store
  is byte for byte the uninterrupted one.

Run: .venv/bin/python benchmarks/bench_study.py [--configurations 100000] [--workers 2] [--skip-inprocess]
"""

from __future__ import annotations

import argparse
import json
import math
import os
import shutil
import signal
import subprocess
import sys
import tempfile
import threading
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).parent))
from _machine import describe  # noqa: E402

ROOT = Path(__file__).resolve().parent.parent
CASE = ROOT / "examples" / "thesis_tensegrity.toml"
SCATTER = ROOT / "examples" / "isla_fuerte_scatter.csv"
N_SEA = 35  # 5 H_m0 x 7 T_e bins


def study_text(n: int, chunk_size: int) -> str:
    """A study of about ``n`` configurations: 35 sea states × stiffness × damping × 4 base lengths."""
    design = max(1, math.ceil(n / N_SEA))
    n_base = 4 if design >= 4 else 1
    rest = math.ceil(design / n_base)
    n_damp = max(1, int(math.sqrt(rest)))
    n_stiff = max(1, math.ceil(rest / n_damp))
    bases = [4.5, 5.0, 5.5, 6.0][:n_base]
    return f"""
[study]
case = "{CASE}"
scatter = "{SCATTER}"
chunk_size = {chunk_size}
[set]
"wave.type" = "jonswap"
"wave.hm0" = 0.6
"wave.tp" = 6.0
"wave.n_frequencies" = 30
"wave.ramp" = 10.0
"simulation.duration" = 60.0
"simulation.discard" = 20.0
"simulation.time_step" = 0.05
[vary]
"ties.stiffness" = {{ start = 200.0, stop = 2000.0, num = {n_stiff} }}
"pto.damping" = {{ start = 300.0, stop = 3000.0, num = {n_damp}, spacing = "log" }}
"mechanism.base_length" = {{ values = {bases} }}
"""


class PeakMemory:
    """Peak of the summed RSS of this process and its descendants (the workers), sampled in a thread."""

    def __init__(self, interval: float = 0.2):
        import psutil

        self.proc, self.interval, self.peak = psutil.Process(), interval, 0
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._run, daemon=True)

    def _sample(self) -> int:
        total = 0
        for p in [self.proc, *self.proc.children(recursive=True)]:
            try:
                total += p.memory_info().rss
            except Exception:  # noqa: BLE001 - a process may have ended
                pass
        return total

    def _run(self):
        while not self._stop.is_set():
            self.peak = max(self.peak, self._sample())
            self._stop.wait(self.interval)

    def __enter__(self):
        self._thread.start()
        return self

    def __exit__(self, *exc):
        self._stop.set()
        self._thread.join()


def completed(out: Path) -> int:
    import zarr

    try:
        return int(np.asarray(zarr.open_array(out / "completed", mode="r")[...]).sum())
    except Exception:  # noqa: BLE001 - not created yet
        return 0


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument(
        "--configurations", type=int, default=100_000, help="size of the study (scatter diagram x design grid)"
    )
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--chunk-size", type=int, default=1000)
    ap.add_argument(
        "--skip-inprocess", action="store_true", help="skip the in-process study (Dask synchronous scheduler)"
    )
    ap.add_argument("--keep", action="store_true", help="keep the temporary folder")
    args = ap.parse_args()

    from wavegrity.harvest.evaluation import evaluate_batch
    from wavegrity.studies.study import chunk_block, load_study, run_study

    print(describe())
    import dask
    import distributed
    import numba
    import zarr

    print(
        f"dask {dask.__version__}, distributed {distributed.__version__}, zarr {zarr.__version__}, numba {numba.__version__} ({numba.config.NUMBA_NUM_THREADS} threads in-process)"
    )
    tmp = Path(tempfile.mkdtemp(prefix="bench_study_"))
    path = tmp / "study.toml"
    path.write_text(study_text(args.configurations, args.chunk_size))
    st = load_study(path)
    g = st.grid
    print(f"study: {dict(zip(g.dims, g.shape))} = {g.size} configurations, chunk shape from chunk_size {st.chunk_size}")
    evaluate_batch(g.cases(tuple(slice(0, 1) for _ in g.shape)))  # compile / load the kernels here once
    results = {"configurations": g.size, "workers": args.workers}

    # 1. The study on a LocalCluster, end to end (as `--workers N` makes it), with the workers' task stream.
    import logging

    from distributed import Client, LocalCluster

    out = tmp / "cluster.zarr"
    results["load_average_before"] = os.getloadavg()[0]
    with PeakMemory() as mem:
        t0 = time.perf_counter()
        with (
            LocalCluster(
                n_workers=args.workers,
                threads_per_worker=1,
                dashboard_address=None,
                silence_logs=logging.ERROR,
                env={"NUMBA_NUM_THREADS": "1"},
            ) as cluster,
            Client(cluster) as client,
        ):
            client.get_task_stream()  # start recording the workers' compute intervals
            t1 = time.perf_counter()
            s = run_study(st, out, scheduler=cluster.scheduler_address)
            t_study = time.perf_counter() - t1
            stream = client.get_task_stream()
        t_cluster = time.perf_counter() - t0
    compute = sum(ss["stop"] - ss["start"] for task in stream for ss in task["startstops"] if ss["action"] == "compute")
    busy = compute / (t_study * args.workers)
    results.update(
        cluster_s=t_cluster,
        cluster_start_s=t1 - t0,
        study_s=t_study,
        cluster_rate=g.size / t_cluster,
        chunks=s["chunks"],
        failed=s["failed"],
        peak_memory_mib=mem.peak / 2**20,
        worker_compute_s=compute,
        worker_busy_fraction=busy,
        dask_overhead_task_stream=1 / busy - 1,
    )
    print(
        f"LocalCluster {args.workers} workers: {t_cluster:.1f} s end to end ({t1 - t0:.1f} s cluster start), {g.size / t_cluster:.0f} configurations/s, {s['chunks']} chunks, {s['failed']} failed, peak memory {mem.peak / 2**20:.0f} MiB (client + workers)"
    )
    print(
        f"workers computing chunks {100 * busy:.1f} % of the study's wall time x {args.workers}: Dask overhead (scheduling, transfers, the probe, the last chunks' imbalance) {100 * (1 / busy - 1):+.1f} %"
    )

    # 2. The same chunks through evaluate_batch in this process, no Dask, no store.
    import zarr as _z

    cshape = tuple(_z.open_group(out, mode="r").attrs["chunk_shape"])
    t0 = time.perf_counter()
    for k in range(s["chunks"]):
        evaluate_batch([c for c in g.cases(chunk_block(g.shape, cshape, k)) if not isinstance(c, str)])
    t_direct = time.perf_counter() - t0
    results.update(inprocess_batch_s=t_direct, inprocess_rate=g.size / t_direct, dask_overhead=t_cluster / t_direct - 1)
    print(f"evaluate_batch in-process on the same chunks: {t_direct:.1f} s, {g.size / t_direct:.0f} configurations/s")
    print(
        f"LocalCluster study end to end / in-process batches - 1: {100 * (t_cluster / t_direct - 1):+.1f} % (the two runs meet different loads on a shared machine)"
    )

    # 3. The study in-process (synchronous scheduler, Zarr writes) against the same.
    if not args.skip_inprocess:
        t0 = time.perf_counter()
        run_study(st, tmp / "inprocess.zarr")
        t_sync = time.perf_counter() - t0
        results.update(inprocess_study_s=t_sync, study_machinery_overhead=t_sync / t_direct - 1)
        print(
            f"in-process study (Dask synchronous scheduler + Zarr): {t_sync:.1f} s, overhead {100 * (t_sync / t_direct - 1):+.1f} % over the bare batches"
        )

    # 4. Kill at 50 %, resume.
    killed = tmp / "killed.zarr"
    cmd = [sys.executable, "-m", "wavegrity", "study", str(path), "--out", str(killed), "--workers", str(args.workers)]
    t0 = time.perf_counter()
    proc = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    half = s["chunks"] // 2
    while completed(killed) < half and proc.poll() is None:
        time.sleep(0.02)
    t_to_half = time.perf_counter() - t0
    proc.send_signal(signal.SIGKILL)
    proc.wait()
    done = completed(killed)
    time.sleep(1.0)  # the orphaned workers notice their parent is gone
    t0 = time.perf_counter()
    r = subprocess.run([*cmd, "--resume", "--json"], capture_output=True, text=True, check=True)
    t_resume = time.perf_counter() - t0
    rs = json.loads(r.stdout)
    rerun = rs["chunks_run"]
    expected = t_cluster * rerun / s["chunks"]
    results.update(
        killed_after_s=t_to_half,
        chunks_done_at_kill=done,
        resume_s=t_resume,
        chunks_rerun=rerun,
        resume_cost=t_resume / expected - 1,
    )
    print(
        f"killed (SIGKILL) after {t_to_half:.1f} s with {done} of {s['chunks']} chunks written; resume ran {rerun} chunks in {t_resume:.1f} s (process start, cluster start included): {100 * (t_resume / expected - 1):+.1f} % over the uninterrupted study's share of those chunks"
    )
    t0 = time.perf_counter()
    r = subprocess.run([*cmd, "--resume", "--json"], capture_output=True, text=True, check=True)
    t_fixed = time.perf_counter() - t0
    results.update(resume_complete_store_s=t_fixed, resume_complete_chunks_run=json.loads(r.stdout)["chunks_run"])
    print(
        f"--resume of the complete store (the fixed cost: process and cluster start, mask read, summary): {t_fixed:.1f} s, {results['resume_complete_chunks_run']} chunks run"
    )
    from_ref = {str(p.relative_to(out)): p.read_bytes() for p in out.rglob("*") if p.is_file()}
    from_kill = {str(p.relative_to(killed)): p.read_bytes() for p in killed.rglob("*") if p.is_file()}
    same = from_ref == from_kill
    results["resumed_store_identical"] = same
    print(f"resumed store identical, byte for byte, to the uninterrupted one: {same}")
    results["load_average_after"] = os.getloadavg()[0]
    print(
        f"load average (1 min) before {results['load_average_before']:.2f}, after {results['load_average_after']:.2f}"
    )
    print(json.dumps(results, indent=2))
    if not args.keep:
        shutil.rmtree(tmp, ignore_errors=True)
    else:
        print(f"kept {tmp}")


if __name__ == "__main__":
    main()
