"""Every compiled kernel in numba's on-disk cache loaded into this process at once, compiling nothing.

For the warm job server (:mod:`vtdaf.job_server`): it loads them once the model stage has compiled them, so
that the jobs it forks find them loaded, as a process that has called them once does, instead of each
loading them on its first call (0.07-0.1 s of a dynamics job on the AMD EPYC).  The code loaded is the
cache's, the same machine code the first call would load.
"""

from __future__ import annotations

from pathlib import Path

from vtdaf.model.kernels import cache


def cache_index_state() -> tuple:
    """(path, modification time [ns], size) of every cache index of
    :data:`~vtdaf.model.kernels.cache.DISPATCHERS` that exists: it changes when what :func:`load_all_cached`
    would find does."""
    out = []
    for disp in cache.DISPATCHERS:
        path = disp._cache._cache_file._index_path
        try:
            st = Path(path).stat()
        except OSError:
            continue
        out.append((path, st.st_mtime_ns, st.st_size))
    return tuple(out)


def load_all_cached() -> int:
    """Load every compiled version that numba's cache holds for
    :data:`~vtdaf.model.kernels.cache.DISPATCHERS` under the package's current key; returns how many.

    A version is loaded only when its index key is the one this process would look up itself (the same
    signature, machine and bytecode), and then as the dispatcher loads a hit
    (:func:`~vtdaf.model.kernels.cache.load_from_cache`); nothing is compiled, and a version whose data file
    is missing is left to the first call."""
    n = 0
    for disp in cache.DISPATCHERS:
        store = disp._cache
        codegen = disp.targetctx.codegen()
        for key in store._cache_file._load_index():  # empty when missing or under another key
            sig = key[0]
            if store._index_key(sig, codegen) != key or tuple(sig) in disp.overloads:
                continue
            n += cache.load_from_cache(disp, sig)
    return n
