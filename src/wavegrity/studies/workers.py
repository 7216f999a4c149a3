"""Evaluating a study's configurations: what runs on the Dask workers.

A chunk's configurations go through one :func:`wavegrity.harvest.evaluation.evaluate_batch`
call (:func:`evaluate_configurations`); a configuration that cannot be
prepared is located, set aside with its cause and the others run. The
results come back as flat arrays laid out by a schema (:func:`schema_of`),
found by a probe run (:func:`probe_task`) before the store is created.
"""

from __future__ import annotations

import json

import numpy as np

from ..errors import InputError, WavegrityError
from ..harvest.evaluation import evaluate_batch
from .chunks import chunk_block
from .design_space import Grid, python_value

__all__ = [
    "value_kind",
    "schema_of",
    "FILL_VALUES",
    "KIND_DTYPES",
    "evaluate_configurations",
    "evaluate_block",
    "chunk_task",
    "probe_task",
]


def value_kind(dtype) -> str:
    """The kind of a result variable, as its schema and the store's arrays record it.

    Parameters
    ----------
    dtype : numpy dtype or dtype-like
        The dtype of a ``evaluate_batch`` variable or of a store array
        (``StringDType`` included).

    Returns
    -------
    str
        ``"f"`` (real), ``"b"`` (boolean), ``"i"`` (integer, signed or not) or
        ``"U"`` (anything else: text), the keys of :data:`FILL_VALUES` and
        :data:`KIND_DTYPES`.
    """
    dtype = np.dtype(dtype) if not isinstance(dtype, np.dtypes.StringDType) else dtype
    if dtype.kind == "f":
        return "f"
    if dtype.kind == "b":
        return "b"
    if dtype.kind in "iu":
        return "i"
    return "U"


def schema_of(ds) -> dict:
    """``{variable: {"kind", "extra_dims", "extra_shape", "attrs"}}`` of an evaluate_batch Dataset."""
    out = {}
    for name, var in ds.data_vars.items():
        if var.dims[:1] != ("configuration",):
            continue
        attrs = {k: python_value(v) for k, v in var.attrs.items()}
        out[name] = {
            "kind": value_kind(var.dtype),
            "extra_dims": list(var.dims[1:]),
            "extra_shape": list(var.shape[1:]),
            "attrs": attrs,
        }
    return out


#: Value of a result not computed, by kind (:func:`value_kind`): NaN, false, 0, "".
FILL_VALUES = {"f": np.nan, "b": False, "i": 0, "U": ""}
#: NumPy dtype of a result array by kind (text as Python objects; the store writes them as StringDType).
KIND_DTYPES = {"f": np.float64, "b": bool, "i": np.int64, "U": object}


def _bisect(cases: list, positions: list[int]) -> list:
    """evaluate_batch on ``cases``; when it refuses the batch, halve it until the culprits are alone."""

    try:
        return [(positions, evaluate_batch(cases))]
    except Exception as exc:  # noqa: BLE001 - any error: set the configuration aside with its cause
        if len(cases) == 1:
            cause = str(exc) if isinstance(exc, WavegrityError) else f"{type(exc).__name__}: {exc}"
            return [(positions, f"not run: {cause}")]
        mid = len(cases) // 2
        return _bisect(cases[:mid], positions[:mid]) + _bisect(cases[mid:], positions[mid:])


def _run_pieces(cases: list, positions: list[int]) -> list:
    """evaluate_batch on ``cases``: ``[(positions, Dataset or the message of why they were not run)]``.

    evaluate_batch refuses a whole batch when one configuration cannot be prepared
    (for example a time step too long for its stiffness). Its progress
    callback counts the configurations prepared, which locates the culprit:
    it is set aside and the search goes on after it, so that finding k
    culprits prepares each configuration at most twice. Should the count not
    locate it, halving the batch does.
    """

    n = len(cases)
    pieces: list = []
    good: list[int] = []
    unknown = list(range(n))
    while unknown:
        prepared = [0]

        def count(done, total, prepared=prepared):
            prepared[0] = done

        try:
            ds = evaluate_batch([cases[i] for i in unknown], progress=count)
        except Exception as exc:  # noqa: BLE001 - located below, or by halving
            p = prepared[0]
            if p >= len(unknown) or not isinstance(exc, WavegrityError):  # not a preparation refusal: halve
                return _bisect(cases, positions)
            good += unknown[:p]
            pieces.append(([positions[unknown[p]]], f"not run: {exc}"))
            unknown = unknown[p + 1 :]
            continue
        pieces.append(([positions[i] for i in unknown], ds))
        break
    if good:
        pieces += _bisect([cases[i] for i in good], [positions[i] for i in good])
    return pieces


def evaluate_configurations(cases: list, schema: dict | None):
    """Results of ``cases`` (a :class:`Case` or an invalid-configuration message each) as flat arrays.

    With ``schema`` None (the probe) returns the first evaluate_batch Dataset.
    """
    valid = [i for i, c in enumerate(cases) if not isinstance(c, str)]
    pieces = _run_pieces([cases[i] for i in valid], valid) if valid else []
    pieces += [([i], c) for i, c in enumerate(cases) if isinstance(c, str)]
    if schema is None:
        for _pos, res in pieces:
            if not isinstance(res, str):
                return res
        return next(res for _pos, res in pieces)
    n = len(cases)
    out = {}
    for name, s in schema.items():
        arr = np.empty((n, *s["extra_shape"]), dtype=KIND_DTYPES[s["kind"]])
        arr[...] = FILL_VALUES[s["kind"]]
        out[name] = arr
    for pos, res in pieces:
        if isinstance(res, str):
            if "failed" in out:
                out["failed"][pos] = True
            if "failure" in out:
                out["failure"][pos] = res
            continue
        for name, arr in out.items():
            if name in res:
                v = res[name].values
                arr[pos] = v.astype(object) if arr.dtype == object else v
    return out


def evaluate_block(grid: Grid, schema: dict | None, block: tuple[slice, ...]):
    """One chunk: the configurations of ``block`` through one evaluate_batch call (see :func:`evaluate_configurations`)."""
    return evaluate_configurations(grid.cases(block), schema)


def chunk_task(shared: tuple, k: int) -> dict:
    """The Dask task of one chunk: its results as flat arrays, laid out by the schema.

    Parameters
    ----------
    shared : tuple
        ``(grid, schema, cshape)``, sent to each worker once: the
        :class:`~wavegrity.studies.design_space.Grid`, the schema of the
        results (:func:`schema_of`) and the chunk shape.
    k : int
        The chunk, in C order over the chunk grid
        (:func:`~wavegrity.studies.chunks.chunk_block`).

    Returns
    -------
    dict
        ``{variable: array}``, one row per configuration of the chunk in C
        order (see :func:`evaluate_configurations`).
    """
    grid, schema, cshape = shared
    return evaluate_block(grid, schema, chunk_block(grid.shape, cshape, k))


def probe_task(grid: Grid) -> tuple[dict, dict]:
    """The schema of the results, from the first configuration that runs of the first, middle and last.

    Parameters
    ----------
    grid : Grid
        The study's configurations.

    Returns
    -------
    schema : dict
        :func:`schema_of` the probe's ``evaluate_batch`` Dataset.
    attrs : dict
        That Dataset's attributes.

    Raises
    ------
    InputError
        When none of the three can be run, with the coordinates and the
        cause of the first.
    """
    n = grid.size
    first_message = None
    for flat in dict.fromkeys((0, n // 2, n - 1)):
        index = np.unravel_index(flat, grid.shape)
        block = tuple(slice(int(i), int(i) + 1) for i in index)
        res = evaluate_block(grid, None, block)
        if not isinstance(res, str):
            return schema_of(res), dict(res.attrs)
        first_message = first_message or (grid.label(index), res)
    label, msg = first_message
    raise InputError(f"no configuration of the study can be run; e.g. {json.dumps(label, default=python_value)}: {msg}")
