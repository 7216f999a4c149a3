"""One keyed, bounded cache for what a process computes again and again.

A sweep over design keys meets the same sea, the same hydrodynamic dataset and the same
radiation fit in every configuration; a study does so in every chunk. :data:`CACHE` keeps
those results in the process, each kind in a namespace of its own with its own bound, and
evicts the least recently used entry of a full namespace (not the whole namespace at once).
:func:`cache_stats` reports the hits, misses and sizes, so that a cache said to work can be
shown to hit.

Keys must be hashable and hold everything the result depends on; values are returned as
stored (callers that hand out mutable values copy them, or store read-only arrays).
"""

from __future__ import annotations

import threading
from collections import OrderedDict
from typing import Any, Callable, Hashable

__all__ = ["KeyedCache", "CACHE", "cache_stats"]


class KeyedCache:
    """Namespaced least-recently-used caches with hit and miss counts (thread-safe).

    ``limits`` maps a namespace to its largest number of entries; other namespaces get
    ``default_limit``.
    """

    def __init__(self, limits: dict[str, int] | None = None, default_limit: int = 256) -> None:
        self._limits = dict(limits or {})
        self._default = int(default_limit)
        self._data: dict[str, OrderedDict] = {}
        self._hits: dict[str, int] = {}
        self._misses: dict[str, int] = {}
        self._lock = threading.RLock()

    def limit(self, namespace: str) -> int:
        """Largest number of entries kept in ``namespace``."""
        return self._limits.get(namespace, self._default)

    def get(self, namespace: str, key: Hashable, compute: Callable[[], Any]) -> Any:
        """The value stored under (``namespace``, ``key``), computed by ``compute()`` on a miss."""
        with self._lock:
            entries = self._data.setdefault(namespace, OrderedDict())
            if key in entries:
                entries.move_to_end(key)
                self._hits[namespace] = self._hits.get(namespace, 0) + 1
                return entries[key]
            self._misses[namespace] = self._misses.get(namespace, 0) + 1
        value = compute()  # outside the lock: a BEM solve may take a minute
        with self._lock:
            entries = self._data.setdefault(namespace, OrderedDict())
            entries[key] = value
            entries.move_to_end(key)
            while len(entries) > self.limit(namespace):
                entries.popitem(last=False)
        return value

    def clear(self, namespace: str | None = None) -> None:
        """Forget ``namespace`` (or everything), counts included."""
        with self._lock:
            for ns in [namespace] if namespace is not None else list(self._data):
                self._data.pop(ns, None)
                self._hits.pop(ns, None)
                self._misses.pop(ns, None)

    def stats(self) -> dict[str, dict[str, int]]:
        """``{namespace: {"hits", "misses", "entries", "limit"}}``."""
        with self._lock:
            names = sorted(set(self._data) | set(self._hits) | set(self._misses))
            return {
                ns: {
                    "hits": self._hits.get(ns, 0),
                    "misses": self._misses.get(ns, 0),
                    "entries": len(self._data.get(ns, ())),
                    "limit": self.limit(ns),
                }
                for ns in names
            }


#: The process's cache. Hydrodynamic datasets and radiation fits are the large entries (tens of
#: kB each); the small ones (wave powers, wavenumbers, rest lengths) are kept by the thousand.
CACHE = KeyedCache(
    {
        "hydro_dataset": 64,
        "radiation_modes": 64,
        "hydro_at_wave": 1024,
        "hydro_coefficients": 4096,
        "wavenumbers": 4096,
        "wave_power": 4096,
        "rest_generator_lengths": 4096,
    }
)


def cache_stats() -> dict[str, dict[str, int]]:
    """Hits, misses and sizes of every namespace of :data:`CACHE`."""
    return CACHE.stats()
