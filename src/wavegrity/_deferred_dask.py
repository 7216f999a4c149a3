"""Keep xarray from importing ``dask.array`` before anything uses dask (0.2–0.25 s of every command).

xarray tests every array it wraps with ``isinstance(data, dask.array.Array)``
(``xarray.namedarray.pycompat.array_type("dask")``), and the first such test imports
``dask.array``, with scipy.fft and jinja2 behind it, as soon as dask is installed; dask is
our dependency for studies (:mod:`wavegrity.studies.study`), so every ``simulate`` and
``sweep`` paid 0.2–0.25 s for an answer known in advance: no object can be a dask array
before ``dask.array`` has been imported.

:func:`install` puts :class:`DeferredDask` in xarray's cache of duck-array modules: its
``type`` is ``()`` while ``dask.array`` is not in ``sys.modules`` and the real record's after;
every other attribute (``module``, ``version``, ``available``) builds the real record
(importing ``dask.array``) and answers from it. The answer to every ``isinstance`` test is
therefore xarray's own. Should xarray's private cache change shape, :func:`install` does
nothing and xarray behaves as released (only the start-up cost comes back);
tests/test_kernel_cache.py checks both the saving and that dask arrays are still seen as such.
"""

from __future__ import annotations

import sys

__all__ = ["DeferredDask", "install"]


class DeferredDask:
    """xarray's record of the dask module, built only once ``dask.array`` is imported by someone."""

    def __init__(self, factory):
        self._factory = factory
        self._real = None

    def _record(self):
        if self._real is None:
            self._real = self._factory("dask")
        return self._real

    @property
    def type(self) -> tuple:
        if self._real is None and "dask.array" not in sys.modules:
            return ()  # no dask array can exist yet
        return self._record().type

    def __getattr__(self, name: str):
        if name.startswith("_"):  # not a record attribute (and no recursion on a copy without __init__)
            raise AttributeError(name)
        return getattr(self._record(), name)


def install() -> bool:
    """Put :class:`DeferredDask` in xarray's duck-array cache; True if it is there (or already was)."""
    try:
        from xarray.namedarray import pycompat
    except ImportError:
        return False
    cache = getattr(pycompat, "_cached_duck_array_modules", None)
    factory = getattr(pycompat, "DuckArrayModule", None)
    if not isinstance(cache, dict) or factory is None:
        return False
    if "dask" not in cache:
        cache["dask"] = DeferredDask(factory)
    return isinstance(cache["dask"], DeferredDask) or "dask.array" in sys.modules
