"""Chunks of a study: hyper-rectangular blocks of its grid, one ``evaluate_batch`` call and one Zarr chunk each.

The block shape (:func:`chunk_shape`) keeps the trailing dimensions whole,
then a slice of the next; chunk ``k`` is the ``k``-th block in C order over
the chunk grid (:func:`chunk_grid`, :func:`chunk_block`).
"""

from __future__ import annotations

from typing import Sequence

import numpy as np

__all__ = ["chunk_shape", "chunk_grid", "chunk_block", "block_shape"]


def chunk_shape(shape: Sequence[int], target: int) -> tuple[int, ...]:
    """Block shape of at most ``target`` configurations: trailing dims whole, then a slice of the next."""
    out = [1] * len(shape)
    inner = 1
    for d in range(len(shape) - 1, -1, -1):
        if inner * shape[d] <= target:
            out[d] = shape[d]
            inner *= shape[d]
        else:
            out[d] = max(1, target // inner)
            break
    return tuple(out)


def chunk_grid(shape: Sequence[int], cshape: Sequence[int]) -> tuple[int, ...]:
    """Chunks along each dim of a grid of ``shape`` cut in blocks of ``cshape`` (the last ones may be partial)."""
    return tuple(-(-s // c) for s, c in zip(shape, cshape))


def chunk_block(shape: Sequence[int], cshape: Sequence[int], k: int) -> tuple[slice, ...]:
    """The slices of chunk ``k`` (C order over the chunk grid)."""
    idx = np.unravel_index(k, chunk_grid(shape, cshape))
    return tuple(slice(int(i) * c, min((int(i) + 1) * c, s)) for i, c, s in zip(idx, cshape, shape))


def block_shape(block: tuple[slice, ...]) -> tuple[int, ...]:
    """The shape of a block of the grid.

    Parameters
    ----------
    block : tuple of slice
        One slice per dim with explicit ``start`` and ``stop``, as
        :func:`chunk_block` gives.

    Returns
    -------
    tuple of int
        The configurations along each dim (their product: the block's size).
    """
    return tuple(s.stop - s.start for s in block)
