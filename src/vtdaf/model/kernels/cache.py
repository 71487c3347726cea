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

Every jitted function of the package is made with :func:`cached_njit`, which imports this module before
the first one is compiled; this is the package's only import of numba.
"""

from __future__ import annotations

import functools
import hashlib
from pathlib import Path

import numba
from numba.core import caching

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


def cached_njit(**options):
    """``numba.njit(cache=True, **options)``, cached under the package's key (:func:`package_stamp`)."""
    return numba.njit(cache=True, **options)
