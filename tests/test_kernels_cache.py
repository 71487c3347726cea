"""The kernels' on-disk cache is keyed on every file of their package (vtdaf.model.kernels.cache).

numba's own key is the file that defines a function, while the layout's constants and the jitted helpers of
other files of the package are compiled into it.  A copy of the package in a temporary directory is compiled
with the cache, run again (a cache hit), then a constant of its layout is changed: the function of another
file that reads it must recompile and return the new value.  The same steps with numba's own locator show
the stale value this prevents.
"""

import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

from vtdaf.model.kernels import cache, car, explicit, native_fft, quasi_static_track, records

KERNELS = Path(cache.__file__).parent

# _car_accelerations (car.py) at rest, without wheel forces: the car body's acceleration is gravity,
# veh[VEH_GRAVITY] (13.0 for veh = 1 ... 13); with VEH_GRAVITY bound to VEH_MC's index it is veh[0] = 1.0.
PROBE = """
import numpy as np
from vtdaf.model.kernels.car import _car_accelerations
av = np.zeros(10)
_car_accelerations(np.zeros(10), np.zeros(10), np.arange(1.0, 14.0), np.zeros(4), av)
s = _car_accelerations.stats
print(av[0], sum(s.cache_hits.values()), sum(s.cache_misses.values()))
"""


def _copy_package(root: Path) -> Path:
    """The kernels package alone, as vtdaf.model.kernels under ``root`` (empty parent packages)."""
    dst = root / "vtdaf" / "model" / "kernels"
    shutil.copytree(KERNELS, dst, ignore=shutil.ignore_patterns("__pycache__"))
    for parent in (root / "vtdaf", root / "vtdaf" / "model"):
        (parent / "__init__.py").write_text("")
    return dst


def _probe(root: Path, **env) -> tuple[float, int, int]:
    """(the car body's acceleration, cache hits, cache misses) of one fresh process on the copy at ``root``."""
    base = {k: v for k, v in os.environ.items() if not k.startswith("NUMBA_")}
    r = subprocess.run([sys.executable, "-c", PROBE], capture_output=True, text=True, timeout=300,
                       env={**base, "PYTHONPATH": str(root), **env})
    assert r.returncode == 0, r.stderr[-3000:]
    value, hits, misses = r.stdout.split()
    return float(value), int(hits), int(misses)


def _edit_layout(kernels: Path):
    layout = kernels / "layout.py"
    layout.write_text(layout.read_text() + "\nVEH_GRAVITY = VEH_MC\n")


def test_an_edit_to_the_layout_recompiles_the_kernels_that_read_it(tmp_path):
    kernels = _copy_package(tmp_path)
    assert _probe(tmp_path) == (13.0, 0, 1)      # compiled, saved beside the copy
    assert list((kernels / "__pycache__").glob("car._car_accelerations-*.nbi"))
    assert _probe(tmp_path) == (13.0, 1, 0)      # loaded from the cache
    _edit_layout(kernels)
    assert _probe(tmp_path) == (1.0, 0, 1)       # the edit is seen: recompiled
    assert _probe(tmp_path) == (1.0, 1, 0)


def test_numbas_own_key_would_keep_the_stale_value(tmp_path):
    """The same steps with numba's in-tree locator, keyed on car.py alone: the edit goes unseen."""
    kernels = _copy_package(tmp_path)
    own = {"NUMBA_CACHE_LOCATOR_CLASSES": "InTreeCacheLocator"}
    assert _probe(tmp_path, **own) == (13.0, 0, 1)
    _edit_layout(kernels)
    assert _probe(tmp_path, **own) == (13.0, 1, 0)


def test_every_jitted_function_of_the_package_is_keyed_on_the_package():
    jitted = [f for m in (car, records, explicit, quasi_static_track) for f in vars(m).values()
              if hasattr(f, "py_func") and f.py_func.__module__ == m.__name__]
    if os.environ.get("NUMBA_DISABLE_JIT") == "1":
        pytest.skip("numba's JIT is off")
    decorated = sum(p.read_text().count("\n@cached_njit(") for p in KERNELS.glob("*.py"))
    assert len(jitted) == decorated > 0
    for f in jitted:
        locator = f._cache._impl.locator
        assert isinstance(locator, cache.LOCATORS), f
        assert locator.get_source_stamp() == cache.package_stamp()


def test_the_stamp_covers_every_file_of_the_package():
    files = sorted(p.name for p in KERNELS.glob("*.py"))
    assert {"__init__.py", "cache.py", "car.py", "explicit.py", "layout.py", "quasi_static_track.py",
            "records.py"} <= set(files)
    assert [p.name for p in cache._sources()] == files


# A scenario of the explicit kernel on the 9-slab track (81 fasteners, 24 m at 300 km/h), in a fresh process:
# the bytes of its DAF sample, the cache hits and misses of the kernel, and whether numba's lowering
# registries (numba.np.arraymath, numba.np.linalg with scipy.linalg) were imported.  With "numba" the
# kernel's cache is read by numba's own FunctionCache, the control.
SCENARIO = """
import hashlib, sys
if sys.argv[1] == "numba":
    from numba.core.caching import FunctionCache
    from vtdaf.model.kernels import explicit
    k = explicit.run_kernel
    k._cache = FunctionCache(k.py_func)
    del k._compilation_chain_init_hook
from vtdaf.model.params import from_dict
from vtdaf.model.simulate import build_model
from vtdaf.stats.scenario_fit import run_scenario
from vtdaf.model.kernels.explicit import run_kernel
short = {"track": {"n_slabs": 9}, "solver": {"start_offset_m": 22.0, "run_length_m": 24.0}}
res = run_scenario(build_model(from_dict(short)), 300, 0.632, 0)
s = run_kernel.stats
print(hashlib.sha256(res.daf["daf"].to_numpy().tobytes()).hexdigest(), sum(s.cache_hits.values()),
      sum(s.cache_misses.values()), "numba.np.arraymath" in sys.modules, "numba.np.linalg" in sys.modules,
      "rocket_fft" in sys.modules)
"""


def _scenario(cache_dir, loader):
    base = {k: v for k, v in os.environ.items() if not k.startswith("NUMBA_")}
    r = subprocess.run([sys.executable, "-c", SCENARIO, loader], capture_output=True, text=True, timeout=600,
                       env={**base, "NUMBA_CACHE_DIR": str(cache_dir)})
    assert r.returncode == 0, r.stderr[-3000:]
    digest, hits, misses, arraymath, linalg, rocket = r.stdout.split()
    return digest, int(hits), int(misses), arraymath == "True", linalg == "True", rocket == "True"


@pytest.mark.skipif(os.environ.get("NUMBA_DISABLE_JIT") == "1", reason="numba's JIT is off")
def test_a_kernel_from_the_cache_loads_without_numbas_registries_and_runs_bit_for_bit(tmp_path):
    """The first process compiles (a miss: numba's registries and rocket-fft are loaded for the compiler); the
    second reads the cache through KernelCache and imports none of them (rocket-fft's C library alone is
    loaded, by vtdaf.model.kernels.native_fft); the third reads it as numba does, importing them all.  All three
    give the same bytes of the DAF sample."""
    compiled = _scenario(tmp_path, "vtdaf")
    light = _scenario(tmp_path, "vtdaf")
    own = _scenario(tmp_path, "numba")
    assert compiled[1:] == (0, 1, True, True, True)
    assert light[1:] == (1, 0, False, False, False)
    assert own[1:] == (1, 0, True, True, True)
    assert compiled[0] == light[0] == own[0]


# The same scenario after vtdaf.model.kernels.preload has loaded every cached kernel (as the warm job server
# does before it forks a job): how many it loaded, and the kernel's overloads, hits and misses before and
# after the scenario.
PRELOADED = """
import hashlib
from vtdaf.model.kernels import explicit, preload
n = preload.load_all_cached()
s = explicit.run_kernel.stats
before = (len(explicit.run_kernel.overloads), sum(s.cache_hits.values()), sum(s.cache_misses.values()))
from vtdaf.model.params import from_dict
from vtdaf.model.simulate import build_model
from vtdaf.stats.scenario_fit import run_scenario
short = {"track": {"n_slabs": 9}, "solver": {"start_offset_m": 22.0, "run_length_m": 24.0}}
res = run_scenario(build_model(from_dict(short)), 300, 0.632, 0)
s = explicit.run_kernel.stats
print(hashlib.sha256(res.daf["daf"].to_numpy().tobytes()).hexdigest(), n, *before, sum(s.cache_hits.values()),
      sum(s.cache_misses.values()))
"""


@pytest.mark.skipif(os.environ.get("NUMBA_DISABLE_JIT") == "1", reason="numba's JIT is off")
def test_preloading_the_cache_loads_what_a_first_call_would_and_compiles_nothing(tmp_path):
    """On an empty cache preload loads nothing and compiles nothing; once a process has compiled the kernel,
    preload loads it (one cache hit, before any call), the scenario then finds it loaded (no second hit, no
    miss), and its DAF sample has the bytes of the process that compiled it."""
    base = {k: v for k, v in os.environ.items() if not k.startswith("NUMBA_")}

    def run(code, *args):
        r = subprocess.run([sys.executable, "-c", code, *args], capture_output=True, text=True, timeout=600,
                           env={**base, "NUMBA_CACHE_DIR": str(tmp_path)})
        assert r.returncode == 0, r.stderr[-3000:]
        return r.stdout.split()

    empty = run("from vtdaf.model.kernels import explicit, preload; "
                "print(preload.load_all_cached(), len(explicit.run_kernel.overloads))")
    assert empty == ["0", "0"]
    compiled = _scenario(tmp_path, "vtdaf")
    digest, n, overloads, hits_before, misses_before, hits, misses = run(PRELOADED)
    assert int(n) >= 1 and (int(overloads), int(hits_before), int(misses_before)) == (1, 1, 0)
    assert (int(hits), int(misses)) == (1, 0)
    assert digest == compiled[0]


# Which file of rocket-fft's C library a process loads: rocket-fft's own choice (imported whole) and
# native_fft's (without importing it), under a setting of ROCKET_FFT_SIMD.
LIBRARY = """
import sys
from vtdaf.model.kernels import native_fft
mine = native_fft.library_path()
assert "rocket_fft" not in sys.modules
import rocket_fft._native
print(mine, rocket_fft._native.LIBRARY_PATH)
"""


@pytest.mark.parametrize("simd", [None, "generic", "avx2"])
def test_the_fft_library_loaded_without_rocket_fft_is_the_one_rocket_fft_loads(simd):
    """Both builds of rocket-fft's library may round differently, so the file native_fft loads for code from
    the cache must be the one rocket-fft loads when it compiles: the AVX2 build where the CPU has it, the
    generic one otherwise or when ROCKET_FFT_SIMD says so."""
    env = {k: v for k, v in os.environ.items() if k != "ROCKET_FFT_SIMD"}
    if simd is not None:
        env["ROCKET_FFT_SIMD"] = simd
    r = subprocess.run([sys.executable, "-c", LIBRARY], capture_output=True, text=True, timeout=120, env=env)
    if simd == "avx2" and r.returncode != 0 and "ROCKET_FFT_SIMD=avx2" in r.stderr:
        pytest.skip("this CPU or build has no AVX2 variant")
    assert r.returncode == 0, r.stderr[-3000:]
    mine, theirs = r.stdout.split()
    assert mine == theirs
    assert Path(mine).name.startswith("_rocket_fft_numba_avx2" if simd == "avx2" else "_rocket_fft_numba")
    if simd == "generic":
        assert "avx2" not in Path(mine).name


def test_a_library_of_another_abi_falls_back_to_rocket_fft(monkeypatch):
    """Where the library is not the ABI native_fft speaks, the whole of rocket-fft is imported instead (its own
    loader then checks the library)."""
    monkeypatch.setattr(native_fft, "_loaded", [])
    monkeypatch.setattr(native_fft, "ABI_VERSION", native_fft.ABI_VERSION + 1)
    assert native_fft.load_library() == "rocket_fft"
    assert "rocket_fft" in sys.modules
