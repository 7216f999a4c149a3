"""Design studies: a case and a design space, run in chunks by Dask into a Zarr store.

A study file (TOML, see docs/studies.md) names a case and what to vary:

- ``[vary]``: one dimension per case key, in the order given: a linear range
  ``{start, stop, num}``, a logarithmic one (``spacing = "log"``) or a list
  ``{values = [...]}`` (a bare list works too); integer keys stay integers;
- ``[study] table = "cases.csv"``: a table of cases, one row a case and one
  column a dotted case key (as WEC-Sim's MCR): one dimension ``case``;
- ``[study] scatter = "scatter.csv"``: a scatter diagram of sea states
  (:func:`~wavegrity.studies.power_matrix.read_scatter`): two dimensions
  ``hm0`` and ``te`` (or ``tp``), and the annual energy Σ P·hours;
- ``[set]``: overrides of the case for every configuration.

The configurations (the outer product of the dimensions, C order) are cut
into chunks, hyper-rectangular blocks of the grid, each one call of
:func:`wavegrity.harvest.evaluation.evaluate_batch`, scheduled by Dask: in-process
(the synchronous scheduler, nothing to start), on a
``dask.distributed.LocalCluster`` (``workers=N``) or on an existing cluster
(``scheduler="tcp://host:port"``). The client writes each chunk into the Zarr
store as it arrives, then marks it in the store's ``completed`` mask: a study
interrupted at any moment resumes (``resume=True``) with only the missing
chunks, and the final store is identical, byte for byte, to an
uninterrupted run. Every data variable of ``evaluate_batch`` becomes one variable
on the study's dims with its ``units`` and ``long_name``. A configuration
that cannot be prepared (an invalid combination of values, a time step too
long for it) or that diverges is kept with ``failed`` true and its cause in
``failure``; nothing is dropped.

This module runs a study (:func:`run_study`) and summarises its store
(:func:`summarize`); the parts are modules of their own:
:mod:`~wavegrity.studies.design_space` (the study file, :class:`Study`),
:mod:`~wavegrity.studies.chunks`, :mod:`~wavegrity.studies.workers` (what
runs on the workers), :mod:`~wavegrity.studies.dask_executor`
(:class:`Executor`) and :mod:`~wavegrity.studies.store` (the Zarr store).
The names of ``__all__`` are importable from here too.
"""

from __future__ import annotations

import contextlib
import shutil
import time
from pathlib import Path
from typing import Callable

import numpy as np
import zarr

from ..errors import InputError
from ..flags import RUN_FLAG_BITS as FLAGS
from .chunks import block_shape, chunk_block, chunk_shape
from .dask_executor import CONNECT_TIMEOUT, Executor
from .design_space import DEFAULT_CHUNK_SIZE, Factor, Grid, SeaStates, Study, load_study, parse_study
from .store import (
    StudyStore,
    clean_partials,
    create_store,
    is_store,
    lock_store,
    open_study,
    quiet_zarr,
    store_template,
)
from .workers import chunk_task, evaluate_configurations, probe_task

__all__ = [
    "Factor",
    "Grid",
    "Study",
    "SeaStates",
    "Executor",
    "load_study",
    "parse_study",
    "chunk_shape",
    "run_study",
    "open_study",
    "evaluate_configurations",
    "DEFAULT_CHUNK_SIZE",
]


def _prepare_out(out: Path, resume: bool, overwrite: bool) -> bool:
    """Check the output policy; return True when an existing store is to be resumed."""
    if resume and overwrite:
        raise InputError("give --resume or --overwrite, not both")
    if not out.exists():
        if not out.parent.exists():
            raise InputError(f"folder of --out does not exist: {out.parent}")
        return False
    if not out.is_dir() or not is_store(out):
        raise InputError(f"{out} exists and is not a Zarr store; not touching it")
    if resume:
        return True
    if overwrite:
        return False
    raise InputError(f"{out} exists; pass --resume to continue that study or --overwrite to replace it")


def run_study(
    study: Study,
    out: str | Path,
    *,
    resume: bool = False,
    overwrite: bool = False,
    workers: int | None = None,
    scheduler: str | None = None,
    threads_per_worker: int = 1,
    progress: Callable[[int, int], None] | None = None,
    connect_timeout: float = CONNECT_TIMEOUT,
) -> dict:
    """Run (or resume) ``study`` into the Zarr store ``out``; return the summary.

    The summary holds ``configurations``, ``completed`` (configurations in
    written chunks), ``failed`` (with ``failures``: the first 20 with their
    coordinates and cause), ``elapsed_s``, ``chunks``, ``chunks_run`` and
    ``flag_counts``. ``progress(done, total)`` counts configurations.
    """
    start = time.perf_counter()
    out = Path(out)
    existing = _prepare_out(out, resume, overwrite)
    grid = study.grid
    executor = Executor(workers, scheduler, threads_per_worker, connect_timeout)
    lock, lock_path = lock_store(out)
    try:
        store = None
        if existing:
            store = StudyStore(out)
            if store.attrs.get("study_fingerprint") != study.fingerprint():
                raise InputError(
                    f"{out} holds a different study (its case or design space differ from {study.path.name}); use another --out or --overwrite"
                )
            clean_partials(out)
        with executor:
            if store is None:
                schema, batch_attrs = executor.run(probe_task, grid)
                cshape = chunk_shape(grid.shape, study.chunk_size)
                if out.exists():  # --overwrite, checked above to be a Zarr store
                    shutil.rmtree(out)
                create_store(out, store_template(study, schema, batch_attrs, cshape))
                store = StudyStore(out)
            cshape = store.cshape
            n_chunks = store.completed.size
            sizes = [int(np.prod(block_shape(chunk_block(grid.shape, cshape, k)))) for k in range(n_chunks)]
            done = sum(s for s, c in zip(sizes, store.completed) if c)
            total = grid.size
            if progress:
                progress(done, total)
            pending = [k for k in range(n_chunks) if not store.completed[k]]
            schema = store.schema()
            ran = 0
            for k, result in executor.map_unordered(chunk_task, (grid, schema, cshape), pending):
                store.write(k, chunk_block(grid.shape, cshape, k), result)
                ran += 1
                done += sizes[k]
                if progress:
                    progress(done, total)
            _finalize(study, out, store)
        summary = summarize(out, study)
        summary.update(
            chunks=n_chunks,
            chunks_run=ran,
            elapsed_s=time.perf_counter() - start,
            executor=executor.description,
            out=str(out),
        )
        return summary
    finally:
        lock.close()
        with contextlib.suppress(OSError):
            lock_path.unlink()


def _finalize(study: Study, out: Path, store: StudyStore) -> None:
    """Derived variables once every chunk is in: the annual energy over the scatter diagram."""
    if study.sea is None or not store.completed.all():
        return
    hours = study.sea.hours
    for name, source in (
        ("annual_energy", "mean_absorbed_power"),
        ("annual_electrical_energy", "mean_electrical_power"),
    ):
        if name not in store.group or source not in store.arrays:
            continue
        p = np.asarray(store.arrays[source][...], dtype=float)
        contrib = np.where(hours > 0, p * hours, 0.0)
        store.group[name][...] = contrib.sum(axis=(-2, -1))


def summarize(out: str | Path, study: Study | None = None, max_failures: int = 20) -> dict:
    """Counts, failures (with coordinates and cause) and flag counts of a study store."""

    out = Path(out)
    with quiet_zarr():
        g = zarr.open_group(out, mode="r", use_consolidated=True)
    attrs = dict(g.attrs)
    dims = list(attrs["grid_dims"])
    cshape = tuple(attrs["chunk_shape"])
    completed = np.asarray(g["completed"][...], dtype=bool)
    shape = tuple(g[attrs["result_variables"][0]].shape[: len(dims)])
    total = int(np.prod(shape, dtype=np.int64))
    done = 0
    for k in np.flatnonzero(completed):
        done += int(np.prod(block_shape(chunk_block(shape, cshape, int(k)))))
    result = {"configurations": total, "completed": done, "dims": dict(zip(dims, shape))}
    mask = np.zeros(shape, dtype=bool)
    for k in np.flatnonzero(completed):
        mask[chunk_block(shape, cshape, int(k))] = True
    failures = []
    n_failed = 0
    if "failed" in g:
        failed = np.asarray(g["failed"][...], dtype=bool) & mask
        n_failed = int(failed.sum())
        idx = np.argwhere(failed)[:max_failures]
        if idx.size:
            causes = g["failure"].vindex[tuple(idx.T)] if "failure" in g else [""] * len(idx)
            for index, cause in zip(idx, causes):
                where = study.grid.label(index) if study is not None else {d: int(i) for d, i in zip(dims, index)}
                failures.append({"configuration": where, "cause": str(cause)})
    result["failed"] = n_failed
    result["failures"] = failures
    # The best configuration: the largest annual energy (scatter diagram) or mean absorbed power.
    target = "annual_energy" if "annual_energy" in g and completed.all() else "mean_absorbed_power"
    if target in g:
        values = np.asarray(g[target][...], dtype=float)
        if target == "mean_absorbed_power":
            values = np.where(mask, values, np.nan)
        if np.isfinite(values).any():
            index = np.unravel_index(int(np.nanargmax(values)), values.shape)
            if study is not None:
                where = {}
                for f, i in zip(study.grid.factors, index):
                    where.update(f.label(int(i)))
            else:
                where = {d: int(i) for d, i in zip(dims, index)}
            result["best"] = {
                "variable": target,
                "value": float(values[index]),
                "units": dict(g[target].attrs).get("units", ""),
                "configuration": where,
            }
    if "flags" in g:
        flags = np.asarray(g["flags"][...])
        result["flag_counts"] = {
            name: int(((flags & bit) != 0)[mask].sum())
            for name, bit in FLAGS.items()
            if ((flags & bit) != 0)[mask].any()
        }
    return result
