"""What the tests share: the engine helpers, the small grid's one run, the test groups and markers.

**Engine helpers** (tests/test_engine_*.py).
``engine_cfg`` builds a short-track configuration; ``kernel_run`` calls the production kernel
``kernels.explicit.run_kernel`` with the arguments ``simulate.kernel_args`` builds, as ``simulate.run_dynamic`` does,
but integrates the caller's state arrays in place (``run_dynamic`` copies them), so that a test can read the
final state: body displacements, the rail's deflected shape, slab and base modal coordinates.

**The small grid** (``small_grid``, ``shared_small_grid``): tests/workflow_small.yaml through ``snakemake -j2``
once per session, shared by the xdist workers, for every test that only reads its outputs (tests/
test_workflow.py, and tests/test_slurm.py as the local run the cluster's bytes are compared with); its wall
time scales the Slurm test's time limit.

**Groups and markers.**  pyproject.toml runs the suite on two pytest-xdist workers (``-n 2 --dist
loadgroup``).  Every test module is one group, so that a module's fixtures are built once, on one worker,
and the costliest groups are handed out first, so that neither worker is left with a long tail.  The markers ``workflow`` (runs Snakemake),
``slurm`` (needs the test cluster) and ``slow`` (a study of many samples) select or skip them: ``pytest -m
"not workflow and not slurm and not slow"`` is the fast loop of the unit tests (the guide, docs/guide/install.md).
"""

import fcntl
import json
import os
import shutil
import tempfile
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pytest

from vtdaf import config as vc
from vtdaf.model import simulate as sim
from vtdaf.model.kernels.explicit import run_kernel
from vtdaf.model.kernels.layout import LOAD_VEHICLE, STATUS_OK, TRACK_FULL, State, output_arrays

# vtdaf scenario's cache of prepared models (vtdaf.model.model_cache) in a folder of this test process, not the
# user's ~/.cache/vtdaf; set before any test starts a command, so that every subprocess inherits it
os.environ.setdefault("VTDAF_CACHE_DIR", tempfile.mkdtemp(prefix="vtdaf-test-cache-"))


def _engine_cfg(n_slabs=9, start_offset_m=22.0, run_length_m=24.0, **sections):
    """Default parameters on a track of ``n_slabs`` slabs (9 slabs = 51.03 m, 81 fasteners), all rail modes
    (one per fastener) kept unless ``solver.rail_modes`` is given; extra keyword arguments are config sections."""
    over = {sec: dict(vals) for sec, vals in sections.items()}
    over.setdefault("track", {})["n_slabs"] = n_slabs
    solver = over.setdefault("solver", {})
    solver.setdefault("start_offset_m", start_offset_m)
    solver.setdefault("run_length_m", run_length_m)
    return vc.load_config(overrides=over)


def _kernel_run(model, v_kmh, duration_s, state, *, dt=1e-4, track_mode=TRACK_FULL,
                load_mode=LOAD_VEHICLE, p_const=None, profile=None, profile_dx=1.0, x_c0=None,
                monitored=(0,), max_hist=20000, expect_ok=True):
    """Integrate ``state`` = (qr, vr, qs, vs, qb, vb, zv, vv) in place for ``duration_s``; return
    (history, status, step).  The kernel's arguments come from ``simulate.kernel_args``, as in
    ``run_dynamic``, with no irregularity ramp."""
    n_steps = int(round(duration_s / dt))
    mon = np.asarray(monitored, dtype=np.int64)
    stride = max(1, -(-n_steps // max_hist))
    out = output_arrays(model.track.n_dst, n_steps // stride, mon.size)
    args = sim.kernel_args(model, v_kmh / 3.6, np.zeros(4) if profile is None else profile, profile_dx, ramp_m=0.0,
                           track_mode=track_mode, load_mode=load_mode, p_const=p_const, x_c0=x_c0, monitored=mon,
                           hist_stride=stride)
    status, step = run_kernel(n_steps, dt, *args, State(*state), out)
    if expect_ok:
        assert status == STATUS_OK, f"kernel stopped with status {status} at step {step}"
    return out.hist, status, step


@pytest.fixture(scope="session")
def engine_cfg():
    return _engine_cfg


@pytest.fixture(scope="session")
def kernel_run():
    return _kernel_run


# --- the small grid, once a session ----------------------------------------------------------------------

@dataclass(frozen=True)
class SmallGrid:
    """The small grid's run: its working directory (``results/``, ``logs/``, ``benchmarks/`` below it) and
    the wall time of ``snakemake -j2`` [s] on this machine, in this session."""

    dir: Path
    wall_s: float


def shared_small_grid(tmp_path_factory, worker_id="master"):
    """tests/workflow_small.yaml run with -j2 once a session, whichever worker asks first: the others wait for
    it (a lock file in the session's temporary root, which every xdist worker shares) and read the same
    directory.  Tests only read it: one that reruns or adds files works on a copy (``shutil.copytree``), since
    a test on the other worker may be reading the same files."""
    from workflow_helpers import SMALL, SMALL_GRID_HANG_S, snakemake

    root = tmp_path_factory.getbasetemp()
    root = root.parent if worker_id != "master" else root
    d, done = root / "small_grid", root / "small_grid.json"
    with open(root / "small_grid.lock", "w") as lock:
        fcntl.flock(lock, fcntl.LOCK_EX)  # released when the file closes, also when the run fails
        if not done.exists():
            shutil.rmtree(d, ignore_errors=True)  # a failed run of another worker: run again
            d.mkdir()
            t0 = time.monotonic()
            # every job in a fresh interpreter, as on a cluster: the Slurm test's time limit scales with this
            # run, and tests/test_workflow.py's -j1 run goes through the job server against it
            r = snakemake("--directory", str(d), "--configfile", str(SMALL), "-j2", timeout=SMALL_GRID_HANG_S,
                          env={"VTDAF_JOB_SERVER": "off"})
            wall = time.monotonic() - t0
            assert r.returncode == 0, r.stderr[-5000:]
            done.write_text(json.dumps({"wall_s": wall, "worker": worker_id}))
    return SmallGrid(d, json.loads(done.read_text())["wall_s"])


@pytest.fixture(scope="session")
def small_grid(tmp_path_factory, worker_id):
    """The session's one run of the small grid (``shared_small_grid``)."""
    return shared_small_grid(tmp_path_factory, worker_id)


# --- groups, order and the time report -------------------------------------------------------------------

# One BLAS thread in the xdist workers and every process a test starts (with -n 0 the one test process has
# loaded numpy before this runs and keeps its threads): the two workers and their Snakemake jobs already fill the two
# cores, and OpenBLAS's threads, two per process, then fight for them (the dense complex solves of the DAF's
# wavelengths took 72 s instead of 13 s beside the other worker's workflow runs).  Set in the controlling
# process before the workers start, so that they and everything they run inherit it; a value the caller set
# is kept.
BLAS_THREADS = {"OPENBLAS_NUM_THREADS": "1", "OMP_NUM_THREADS": "1", "MKL_NUM_THREADS": "1"}


def pytest_configure(config):
    for var, value in BLAS_THREADS.items():
        os.environ.setdefault(var, value)


# The groups handed out first, costliest first (docs/benchmarks.md, "Test suite"); the others follow in
# collection order.  xdist gives the first worker the first group and the second the second, then one more
# each: the small grid (built by test_workflow's first test) and the Slurm run, which waits on the cluster's
# status polls most of its time, start together on the two workers.
FIRST_GROUPS = ("test_workflow", "test_slurm", "test_site", "test_calibration", "test_calibration_workflow",
                "test_short_waves", "test_sensitivity")


@pytest.hookimpl(tryfirst=True)
def pytest_collection_modifyitems(config, items):
    """Give every test the group of its module unless it names one, and put the costliest groups first.
    tryfirst: before pytest-xdist reads the groups."""
    def group(item):
        marks = list(item.iter_markers("xdist_group"))
        if marks:
            return marks[0].args[0] if marks[0].args else marks[0].kwargs.get("name", "default")
        name = Path(str(item.fspath)).stem
        item.add_marker(pytest.mark.xdist_group(name))
        return name

    # within a group, the tests that read the small grid come first, so that its run starts at once
    rank = {name: k for k, name in enumerate(FIRST_GROUPS)}
    keyed = [(rank.get(group(item), len(rank)), "small_grid" not in item.fixturenames, k, item)
             for k, item in enumerate(items)]
    items[:] = [item for *_, item in sorted(keyed, key=lambda t: t[:3])]


def pytest_terminal_summary(terminalreporter):
    """Print what tests recorded as ``record_property("timing", line)``: the Slurm part's local and cluster
    times, among others.  A test on an xdist worker cannot write to the terminal itself; its report's
    properties reach the controlling process."""
    lines = [value for reports in terminalreporter.stats.values() for rep in reports
             for key, value in getattr(rep, "user_properties", ())
             if key == "timing" and getattr(rep, "when", "call") == "call"]
    if lines:
        terminalreporter.section("where the time goes")
        for line in lines:
            terminalreporter.write_line(line)
