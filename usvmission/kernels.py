"""
Loading the compiled planning kernels before the first query needs them.

numba keeps every compiled kernel in its cache (``__pycache__/*.nbi`` and ``*.nbc`` beside the module), but a
fresh process still rebuilds each one from there on its first call: 5-20 ms a kernel, about 60 ms for the
seven a route query calls (search, trace, the smoothing's segment tests, the penalty depth), paid inside the
user's first query. :func:`preload` loads them on a background thread while the chart is read and the model
built, which leaves those 60 ms off the query (issue 31, part 6: the search stage of a fresh ``route``).

Only the signatures the cache already holds are loaded (read from its index), so a preload never compiles:
where the cache is empty or stale it does nothing, and the first call compiles as it always did. It touches
numba's cache index, which is not numba's public API; any error there leaves the kernels to load on first use.
"""

from __future__ import annotations

import importlib
import threading
from typing import Any

#: The kernels a route query calls, in the order it calls them.
QUERY_KERNELS: tuple[str, ...] = (
    "usvmission.routing.search:search_kernel",
    "usvmission.routing.search:_trace",
    "usvmission.routing.smooth:smooth_paper_kernel",
    "usvmission.grid.raster:segment_worst_kernel",
    "usvmission.grid.raster:segment_cells_kernel",
    "usvmission.grid.raster:hex_ring_nearest",
    "usvmission.grid.raster:hex_depth_kernel",
)

#: The kernels a plan of task points calls besides a route query's: the tour solvers'.
TOUR_KERNELS: tuple[str, ...] = (
    "usvmission.tour.exact:held_karp_kernel",
    "usvmission.tour.aco:aco_kernel",
    "usvmission.tour.local:local_search_kernel",
    "usvmission.tour.local:perturbed_search_kernel",
)

_lock = threading.Lock()
_started: set[str] = set()


def cached_signatures(dispatcher: Any) -> list[tuple[Any, ...]]:
    """
    The argument types of every compilation of ``dispatcher`` in numba's cache that this process can load
    (same machine, same source); empty without a cache.
    """
    cache: Any = getattr(dispatcher, "_cache", None)
    index_file = getattr(cache, "_cache_file", None)
    if cache is None or index_file is None:
        return []
    codegen = dispatcher.targetctx.codegen()
    out = []
    for key in index_file._load_index():
        sig = key[0]
        if key == cache._index_key(sig, codegen):
            out.append(sig)
    return out


def load(name: str) -> int:
    """
    Load the cached compilations of the kernel ``module:function`` into this process; how many were new.

    A compilation already loaded is not loaded again.
    """
    module, _, attr = name.partition(":")
    dispatcher = getattr(importlib.import_module(module), attr)
    have = set(dispatcher.overloads)
    done = 0
    for sig in cached_signatures(dispatcher):
        if tuple(sig) not in have:
            dispatcher.compile(tuple(sig))
            done += 1
    return done


def _load_all(names: tuple[str, ...]) -> None:
    for name in names:
        try:
            load(name)
        except Exception:  # numba's cache internals changed, or a stale file: the first call loads it instead
            continue


def preload(names: tuple[str, ...] = QUERY_KERNELS, background: bool = True) -> threading.Thread | None:
    """
    Load the kernels ``names`` (``module:function``) from numba's cache, on a daemon thread by default.

    Each kernel is preloaded once a process; the thread started, or None when there was nothing left to start
    (or ``background`` is False, when the loading is done on return).
    """
    with _lock:
        todo = tuple(n for n in names if n not in _started)
        _started.update(todo)
    if not todo:
        return None
    if not background:
        _load_all(todo)
        return None
    thread = threading.Thread(target=_load_all, args=(todo,), name="usvmission-kernels", daemon=True)
    thread.start()
    return thread
