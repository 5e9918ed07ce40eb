"""
Values built once per object, safely from many threads.

The cost network searches and smooths on worker threads (the numba kernels release the GIL), and those threads
reach fields of the shared model that are built on first use: the penalty-depth fields, the clear runs and
blocks, the landmark fields, the exact geometry and its triangulations. ``functools.cached_property`` takes no
lock from Python 3.12 on (and on 3.11 one lock for every instance of a class), so two threads could both build
a field, one while the other already reads it; two nogil kernels filling one array at once overran a queue and
crashed the process (issue 30).

:class:`once` is a drop-in for ``cached_property`` that builds under a lock of the instance, so a value is built
exactly once and no thread sees it half made; :func:`instance_lock` is that lock, for fields built in parts
(one penalty level at a time) or kept in a dict by key. The lock is re-entrant: one field may ask for another of
the same object while it is built.
"""

from __future__ import annotations

import threading
import weakref
from collections.abc import Callable
from typing import Any, Generic, TypeVar, overload

T = TypeVar("T")
#: The lock of each live object that has one, by ``id``: kept outside the object, so it still pickles (the disk
#: cache keeps models) and frozen, unhashable dataclasses need no change; dropped when the object goes.
_LOCKS: dict[int, threading.RLock] = {}
_MAKE_LOCK = threading.Lock()


def instance_lock(obj: object) -> threading.RLock:
    """The re-entrant lock of ``obj``, made on first use and dropped with the object."""
    key = id(obj)
    lock = _LOCKS.get(key)
    if lock is None:
        with _MAKE_LOCK:
            lock = _LOCKS.get(key)
            if lock is None:
                lock = _LOCKS[key] = threading.RLock()
                weakref.finalize(obj, _LOCKS.pop, key, None)
    return lock


class once(Generic[T]):  # noqa: N801 - used as a decorator, like cached_property
    """
    A property computed on first access, under the instance's lock, and kept in the instance's ``__dict__``.

    Later reads find the value in ``__dict__`` before the descriptor (it defines no ``__set__``), so they cost
    what a plain attribute does and take no lock.
    """

    def __init__(self, fn: Callable[[Any], T]) -> None:
        self.fn = fn
        self.name = fn.__name__
        self.__doc__ = fn.__doc__

    def __set_name__(self, owner: type, name: str) -> None:
        self.name = name

    @overload
    def __get__(self, obj: None, owner: type | None = None) -> once[T]: ...

    @overload
    def __get__(self, obj: object, owner: type | None = None) -> T: ...

    def __get__(self, obj: object | None, owner: type | None = None) -> T | once[T]:
        if obj is None:
            return self
        d = obj.__dict__
        if self.name in d:
            return d[self.name]  # type: ignore[no-any-return]
        with instance_lock(obj):
            if self.name not in d:
                d[self.name] = self.fn(obj)
            return d[self.name]  # type: ignore[no-any-return]
