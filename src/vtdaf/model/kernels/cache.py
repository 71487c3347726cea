"""numba for the kernels: :func:`cached_njit`, whose on-disk cache is keyed on every source file of this package.

Why.  numba's cache checks one file: a compiled function is reused while the file that defines it is
unchanged (its index stores that file's stamp).  But what the function calls and reads from other files is
compiled into it: the layout's module-level ints (:mod:`vtdaf.model.kernels.layout`) are constants in the
machine code, and a jitted helper of another module (:mod:`vtdaf.model.kernels.car`) is linked into it.  With
numba's own key, editing ``Z_WHEEL`` in the layout or the car's accelerations would leave every cached kernel
on the old values, silently.

How.  numba finds a function's cache through the locator classes listed in
``numba.core.caching.CacheImpl._locator_classes``, the first that accepts the function's file; the locator's
``get_source_stamp()`` is the key an index is checked against.  This module puts three locators in front of
that list that accept this package's files only: numba's own (``NUMBA_CACHE_DIR`` if set, else the
``__pycache__`` beside the source, else the user-wide cache directory), with the stamp replaced by
:func:`package_stamp`, a hash of every ``*.py`` of the package.  An edit to any of them recompiles every
kernel on its next call (all of them, even those the edit cannot touch: a few seconds once).  Functions
elsewhere keep numba's locators.  The list is numba's internal API (numba 0.68, pinned in environment.txt):
should a numba release rename it, importing this module fails, rather than the kernels going stale, and
``tests/test_kernels_cache.py`` checks that an edit to the layout reaches a cached kernel.  Setting
``NUMBA_CACHE_LOCATOR_CLASSES`` replaces the list, and with it this key.

Loading, cheaper.  Before it reads a cache, numba refreshes the CPU target: it imports and installs every
lowering registry it has (numpy's, linalg's with scipy.linalg's BLAS, random's, the typed containers', ...) and
runs the extensions' entry points, 0.2-0.3 s in every process (a dynamics job at 400 km/h on the AMD EPYC, warm
cache: 1.0 s median without it, 1.17 s with it).  Code loaded from the cache uses none of that: its machine code
is linked against numba's runtime (NRT) and C symbols (the FFT library's, :mod:`vtdaf.model.kernels.native_fft`).
The package's functions therefore read their cache through :class:`KernelCache`, which initialises the runtime
and loads the FFT library only, and on a miss imports rocket-fft and refreshes the target (as numba does)
before the compiler, which refreshes it again, runs.  A test checks that a process running a kernel from the
cache imports none of the registries, neither rocket-fft nor scipy.fft, and that its result is bit for bit the
one numba's own loading gives.

Every jitted function of the package is made with :func:`cached_njit`, which imports this module before
the first one is compiled; this module and :mod:`~vtdaf.model.kernels.native_fft` are the package's only
imports of numba.
"""

from __future__ import annotations

import functools
import hashlib
from pathlib import Path

import numba
from numba.core import caching, entrypoints
from numba.core.dispatcher import Dispatcher
from numba.core.runtime import rtsys

from vtdaf.model.kernels import native_fft

#: The directory of the package whose files make the key.
PACKAGE_DIR = Path(__file__).resolve().parent


def _sources():
    return sorted(PACKAGE_DIR.glob("*.py"))


@functools.lru_cache(maxsize=None)
def _stamp(files):
    h = hashlib.sha256()
    for name, _, _ in files:
        h.update(name.encode() + b"\0" + (PACKAGE_DIR / name).read_bytes() + b"\0")
    return h.hexdigest()


def package_stamp() -> str:
    """SHA-256 over the names and contents of every ``*.py`` of the package (hashed again only when a file's
    name, modification time or size changes, as numba does for one file)."""
    return _stamp(tuple((p.name, (st := p.stat()).st_mtime_ns, st.st_size) for p in _sources()))


class _PackageStamp:
    """Mixin for numba's source-file locators: this package's files only, stamped by :func:`package_stamp`."""

    def get_source_stamp(self):
        return package_stamp()

    @classmethod
    def from_function(cls, py_func, py_file):
        if Path(py_file).resolve().parent != PACKAGE_DIR:
            return None
        return super().from_function(py_func, py_file)


class UserProvidedLocator(_PackageStamp, caching.UserProvidedCacheLocator):
    """``NUMBA_CACHE_DIR``, keyed on the package."""


class InTreeLocator(_PackageStamp, caching.InTreeCacheLocator):
    """The package's ``__pycache__``, keyed on the package."""


class UserWideLocator(_PackageStamp, caching.UserWideCacheLocator):
    """The user-wide cache directory, keyed on the package."""


LOCATORS = (UserProvidedLocator, InTreeLocator, UserWideLocator)
if not any(c.__module__ == __name__ for c in caching.CacheImpl._locator_classes):  # once, even on a reload
    caching.CacheImpl._locator_classes[:0] = LOCATORS


class KernelCache(caching.FunctionCache):
    """numba's on-disk cache of one function, whose hits load the compiled code without refreshing the target.

    numba's :meth:`~numba.core.caching.FunctionCache.load_overload` refreshes the CPU target before every look
    into the cache (see the module's docstring); here a hit needs the runtime and the FFT library only.  A miss
    imports rocket-fft, refreshes the target and runs the extensions' entry points first, as numba's dispatcher
    would have before typing the arguments, so that the compilation that follows sees everything a compilation
    of numba's own sees."""

    def load_hit(self, sig, target_context):
        """The compiled version for ``sig`` from the cache, or None: the runtime and the FFT library only,
        nothing imported or compiled on a miss."""
        rtsys.initialize(target_context)  # the runtime (NRT) the compiled code allocates with
        native_fft.load_library()  # the C symbols the cached code calls, before it is linked
        with self._guard_against_spurious_io_errors():
            return self._load_overload(sig, target_context)

    def load_overload(self, sig, target_context):
        cres = self.load_hit(sig, target_context)
        if cres is None:
            native_fft.register_overloads()
            entrypoints.init_all()
            target_context.refresh()
        return cres


def _no_entry_points_yet():
    """A dispatcher's first step on a new signature, which in numba runs the extensions' entry points;
    :class:`KernelCache` runs them on a miss, where a compilation needs them."""


#: Every dispatcher :func:`cached_njit` made, in the order their modules were imported.
DISPATCHERS: list[Dispatcher] = []


def cached_njit(**options):
    """``numba.njit(cache=True, **options)``, cached under the package's key (:func:`package_stamp`) and read
    through :class:`KernelCache`."""
    jit = numba.njit(cache=True, **options)

    def decorate(py_func):
        disp = jit(py_func)
        if isinstance(disp, Dispatcher):  # not with NUMBA_DISABLE_JIT, which returns py_func itself
            disp._cache = KernelCache(disp.py_func)
            disp._compilation_chain_init_hook = _no_entry_points_yet
            DISPATCHERS.append(disp)
        return disp

    return decorate


def load_from_cache(disp: Dispatcher, sig: tuple) -> bool:
    """Load the compiled version of ``disp`` for the argument types ``sig`` from its on-disk cache, as the
    dispatcher does on a hit (:mod:`vtdaf.model.kernels.preload`); True when it was there.  Never compiles:
    where the cache does not hold it, nothing changes."""
    cres = disp._cache.load_hit(sig, disp.targetctx)
    if cres is None:
        return False
    disp._cache_hits[sig] += 1
    disp.targetctx.insert_user_function(cres.entry_point, cres.fndesc, [cres.library])
    disp.add_overload(cres)
    return True
