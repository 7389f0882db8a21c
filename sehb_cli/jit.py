"""The numba decorators of the package: compiled, cached on disk where a cache folder can be written.

Both the model (:mod:`sehb_cli.model.core`) and the compiled integrator
(:mod:`sehb_cli.ode.compiled`) compile with these, so that neither imports the other for them.
Importing this module imports numba (about 0.35 s): commands that do not integrate never import it.
"""

from __future__ import annotations

import hashlib
import os
from pathlib import Path

from numba import cfunc, njit, types

RHS_SIGNATURE = types.void(
    types.float64,
    types.CPointer(types.float64),
    types.int64,
    types.CPointer(types.float64),
    types.CPointer(types.float64),
)
"""C signature of a right-hand side or event callback: (t, y, n, p, out)."""


COMPILED_SOURCES = ("jit.py", "model/*.py", "physics/*.py", "ode/*.py")
"""The package's files whose code is compiled into the cached functions, relative to the package."""


def compiled_source_digest(root: Path | None = None) -> bytes:
    """SHA-256 over the files of :data:`COMPILED_SOURCES` under ``root`` (the package), in name
    order: the stamp that every cached function of the package is checked against."""
    root = Path(__file__).resolve().parent if root is None else root
    digest = hashlib.sha256()
    for path in sorted({p for pattern in COMPILED_SOURCES for p in root.glob(pattern)}):
        digest.update(path.relative_to(root).as_posix().encode())
        digest.update(path.read_bytes())
    return digest.digest()


def _install_package_stamp() -> None:
    """Make numba's disk cache follow every compiled source of the package, not one file.

    numba checks a cached function against its own source file only (its stamp): a function
    that calls, or inlines, one from another module keeps its compiled code when only that
    other module changes, and an upgrade that changes only ``physics/*.py`` would run the old
    equations. This puts, in front of numba's own cache locators, one of each kind for the
    package's files alone, whose stamp also holds :func:`compiled_source_digest`; numba then
    finds every entry of the package stale when any compiled source changed, and compiles
    anew. Functions outside the package are left to numba's locators."""
    try:
        from numba.core import caching
    except ImportError:  # pragma: no cover - numba moved its caching module
        return
    impl = getattr(caching, "CacheImpl", None) or getattr(caching, "_CacheImpl", None)
    if impl is None or getattr(impl, "_sehb_stamp", False):
        return
    root = str(Path(__file__).resolve().parent) + os.sep
    stamp = compiled_source_digest()

    def package_locator(base):
        class PackageLocator(base):
            @classmethod
            def from_function(cls, py_func, py_file):
                if not str(Path(py_file).resolve()).startswith(root):
                    return None
                return super().from_function(py_func, py_file)

            def get_source_stamp(self):
                return (super().get_source_stamp(), stamp)

        PackageLocator.__name__ = PackageLocator.__qualname__ = f"Package{base.__name__}"
        return PackageLocator

    names = ("UserProvidedCacheLocator", "InTreeCacheLocator", "UserWideCacheLocator")
    bases = [getattr(caching, n, None) or getattr(caching, "_" + n, None) for n in names]
    if any(b is None for b in bases):  # pragma: no cover - numba renamed its locators
        return
    impl._locator_classes[:0] = [package_locator(b) for b in bases]
    impl._sehb_stamp = True


_install_package_stamp()


def cached_njit(fn=None, **options):
    """``numba.njit(cache=True, error_model="numpy")``, or without the disk cache where no cache
    folder can be written (numba then raises at decoration): the code still runs, compiled anew in
    each process. The numpy error model makes a division by zero inf or nan, as in numpy, instead
    of an exception a C callback cannot raise: the integrator rejects a non-finite step."""
    options.setdefault("error_model", "numpy")

    def wrap(f):
        try:
            return njit(cache=True, **options)(f)
        except RuntimeError:
            return njit(cache=False, **options)(f)

    return wrap if fn is None else wrap(fn)


def cached_cfunc(signature):
    """``numba.cfunc(signature, cache=True)``, falling back as :func:`cached_njit`."""

    def wrap(f):
        try:
            return cfunc(signature, cache=True, error_model="numpy")(f)
        except RuntimeError:
            return cfunc(signature, error_model="numpy")(f)

    return wrap


class LazyCFunc:
    """A C callback compiled, or loaded from the disk cache, on first use, not at import.

    ``numba.cfunc`` compiles when it decorates: a module of callbacks would compile (or load)
    all of them when imported, whatever the command runs. This stands in for the compiled
    callback and makes it (:func:`cached_cfunc`, the function's own name, so its cache entry is
    the same) when its ``address``, ``ctypes`` or any other attribute is first asked for."""

    def __init__(self, fn, signature):
        import threading

        self.py_func = fn
        self.signature = signature
        self.__name__ = fn.__name__
        self.__qualname__ = fn.__qualname__
        self.__module__ = fn.__module__
        self.__doc__ = fn.__doc__
        self._compiled = None
        self._lock = threading.Lock()

    @property
    def compiled(self) -> bool:
        """Whether the callback has been made in this process."""
        return self._compiled is not None

    def cfunc(self):
        """The compiled callback (a ``numba`` ``CFunc``), made on the first call."""
        with self._lock:
            if self._compiled is None:
                self._compiled = cached_cfunc(self.signature)(self.py_func)
        return self._compiled

    @property
    def address(self) -> int:
        return self.cfunc().address

    @property
    def ctypes(self):
        return self.cfunc().ctypes

    def __getattr__(self, name):
        if name.startswith("_"):
            raise AttributeError(name)
        return getattr(self.cfunc(), name)

    def __repr__(self) -> str:
        return f"<lazy cfunc {self.__module__}.{self.__qualname__}{'' if self.compiled else ' (not made)'}>"


def lazy_cfunc(signature):
    """Decorator: the function as a :class:`LazyCFunc` of ``signature``."""

    def wrap(f):
        return LazyCFunc(f, signature)

    return wrap


class CompileWatch:
    """Counts the time numba spends compiling (cache misses only: a function loaded from the disk
    cache is not compiled), and calls ``on_first()`` once, when the first compilation starts.

    :meth:`install` registers it for numba's ``numba:compile`` events in this process; the
    command line uses it to say that a command compiles, whatever part of the core it needs.
    """

    def __init__(self, on_first=None):
        self.on_first = on_first
        self.seconds = 0.0
        self.compiled = 0
        self._depth = 0
        self._start = 0.0
        self._notified = False

    def install(self) -> CompileWatch:
        from numba.core import event

        class _Listener(event.Listener):
            def on_start(listener, ev):  # noqa: N805 - the watch is self
                self._begin()

            def on_end(listener, ev):  # noqa: N805
                self._end()

        event.register("numba:compile", _Listener())
        return self

    def reset(self) -> None:
        """Forget what was compiled so far (the next compilation calls ``on_first`` again)."""
        self.seconds, self.compiled, self._notified = 0.0, 0, False

    def _begin(self) -> None:
        import time

        if self._depth == 0:
            if not self._notified and self.on_first is not None:
                self._notified = True
                self.on_first()
            self._start = time.perf_counter()
        self._depth += 1

    def _end(self) -> None:
        import time

        self._depth -= 1
        if self._depth == 0:
            self.compiled += 1
            self.seconds += time.perf_counter() - self._start
