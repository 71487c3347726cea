"""The sine transforms' C library for the kernels, loaded without rocket-fft's Python side when nothing compiles.

Why.  The explicit kernel calls ``scipy.fft.dst``, which rocket-fft gives numba: its Python package registers
the typing and lowering that turn the call into a call of its C library (DUCC0, the FFT that also powers
scipy.fft).  Importing that package imports scipy.fft as well, 0.17-0.28 s in every process that runs a
kernel (AMD EPYC, 2026-12-25), a quarter of a dynamics job at 400 km/h.  Code loaded from numba's cache needs
none of the registrations: its machine code calls the library's symbols by name, and the library allocates
the arrays it returns through numba's runtime.  So :class:`vtdaf.model.kernels.cache.KernelCache` calls
:func:`load_library` before it reads a cache, and :func:`register_overloads` (the whole of rocket-fft) only
when it has to compile.

What loading takes, as rocket-fft 0.4 does it (``rocket_fft/_native.py``): the same build of the library
(the AVX2/FMA one where the CPU has those and the build exists, the generic one otherwise; the variable
``ROCKET_FFT_SIMD`` forces one, as for rocket-fft itself), its symbols made visible to LLVM, and numba's
runtime API handed to it.  The choice must be rocket-fft's: the two builds may round differently, and a
process that compiled would then differ from one that loaded.  ``tests/test_kernels_cache.py`` checks that
both pick the same file.  Should the library not be the ABI this module knows (:data:`ABI_VERSION`), or
anything else not be where it is expected, the whole of rocket-fft is imported instead, which checks its
library itself.
"""

from __future__ import annotations

import ctypes
import importlib
import importlib.machinery
import importlib.util
import os

#: The ABI of rocket-fft's C library that :func:`load_library` speaks (its ``rf_abi_version()``).
ABI_VERSION = 1

_loaded: list[str] = []


def library_path() -> str | None:
    """The file of rocket-fft's C library that rocket-fft itself would load in this process, or None when it
    cannot be told without importing rocket-fft (the package or its generic build not found, or
    ``ROCKET_FFT_SIMD`` not one of its values)."""
    spec = importlib.util.find_spec("rocket_fft")  # a top-level name: found, not imported
    if spec is None or not spec.submodule_search_locations:
        return None

    def build(name):
        found = importlib.machinery.PathFinder.find_spec(name, list(spec.submodule_search_locations))
        return None if found is None else found.origin

    generic = build("_rocket_fft_numba")
    choice = os.environ.get("ROCKET_FFT_SIMD", "auto").strip().lower()
    if generic is None or choice not in ("auto", "generic", "avx2"):
        return None
    if choice == "generic":
        return generic
    avx2 = build("_rocket_fft_numba_avx2")
    if avx2 is not None and ctypes.CDLL(generic).rf_cpu_supports_avx2() != 0:
        return avx2
    return None if choice == "avx2" else generic  # a forced AVX2 that cannot be had: rocket-fft's error


def load_library() -> str:
    """Make the library callable from code loaded out of numba's cache (once per process); returns the file
    loaded, or ``"rocket_fft"`` when the whole package had to be imported instead."""
    if _loaded:
        return _loaded[0]
    path = library_path()
    lib = None if path is None else ctypes.CDLL(path)
    if lib is None or not hasattr(lib, "rf_abi_version") or lib.rf_abi_version() != ABI_VERSION:
        register_overloads()
        _loaded.append("rocket_fft")
        return _loaded[0]
    from llvmlite.binding import load_library_permanently
    from numba.core.runtime import _nrt_python

    load_library_permanently(path)
    get_api = ctypes.CFUNCTYPE(ctypes.c_void_p)(_nrt_python.c_helpers["get_api"])
    lib.rf_set_nrt_api.argtypes = [ctypes.c_void_p]
    lib.rf_set_nrt_api(get_api())
    _loaded.append(path)
    return path


def register_overloads() -> None:
    """Import rocket-fft, which registers ``numpy.fft`` and ``scipy.fft`` for numba's compiler (and loads its
    library itself)."""
    importlib.import_module("rocket_fft")
