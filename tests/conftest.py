"""Shared helpers of the engine tests (tests/test_engine_*.py).

``engine_cfg`` builds a short-track configuration; ``kernel_run`` calls the production kernel
``dynamics.run_kernel`` exactly as ``simulate.run_dynamic`` does, but integrates the caller's state arrays in
place (``run_dynamic`` copies them), so that a test can read the final state: body displacements, the
rail's deflected shape, slab and base modal coordinates.
"""

import numpy as np
import pytest

from vtdaf.model import kernels as dyn
from vtdaf.model import params
from vtdaf.model import simulate as sim


def _engine_cfg(n_slabs=9, start_offset_m=22.0, run_length_m=24.0, **sections):
    """Default parameters on a track of ``n_slabs`` slabs (9 slabs = 51.03 m, 81 fasteners), all rail modes
    (one per fastener) kept unless ``solver.rail_modes`` is given; extra keyword arguments are config sections."""
    over = {sec: dict(vals) for sec, vals in sections.items()}
    over.setdefault("track", {})["n_slabs"] = n_slabs
    solver = over.setdefault("solver", {})
    solver.setdefault("start_offset_m", start_offset_m)
    solver.setdefault("run_length_m", run_length_m)
    return params.load_config(overrides=over)


def _kernel_run(model, v_kmh, duration_s, state, *, dt=1e-4, track_mode=dyn.TRACK_FULL,
                load_mode=dyn.LOAD_VEHICLE, p_const=None, profile=None, profile_dx=1.0, x_c0=None,
                monitored=(0,), max_hist=20000, expect_ok=True):
    """Integrate ``state`` = (qr, vr, qs, vs, qb, vb, zv, vv) in place for ``duration_s``; return
    (history, status, step).  The arguments mirror those that ``run_dynamic`` passes to the kernel."""
    speed = v_kmh / 3.6
    n_steps = int(round(duration_s / dt))
    qr, vr, qs, vs, qb, vb, zv, vv = state
    n_f = model.track.n_dst
    mon = np.asarray(monitored, dtype=np.int64)
    stride = max(1, -(-n_steps // max_hist))
    hist = np.full((n_steps // stride, dyn.HIST_WHEEL_COLS + dyn.HIST_PER_FASTENER * mon.size), np.nan)
    peaks_f, peaks_r = np.full(n_f, -np.inf), np.full(n_f, -np.inf)
    maxima = [np.zeros(n_f) for _ in range(3)]
    extremes = np.zeros(6)
    prof = np.zeros(4) if profile is None else np.ascontiguousarray(profile, dtype=float)
    pc = np.zeros(4) if p_const is None else np.asarray(p_const, dtype=float)
    # The moving active stretch of the substructure, where the engine has one (same arguments as run_dynamic).
    active = sim._active_args(model) if hasattr(sim, "_active_args") else ()
    status, step = dyn.run_kernel(
        n_steps, dt, model.x_centre0() if x_c0 is None else x_c0, speed, model.car.wheel_offsets,
        model.car.veh, pc, load_mode, track_mode, prof, 0.0, profile_dx, 0.0,
        *sim._kernel_track_args(model), *active, model.window_m, mon, stride, 0.1,
        qr, vr, qs, vs, qb, vb, zv, vv, peaks_f, peaks_r, *maxima, extremes, hist)
    if expect_ok:
        assert status == dyn.STATUS_OK, f"kernel stopped with status {status} at step {step}"
    return hist, status, step


@pytest.fixture(scope="session")
def engine_cfg():
    return _engine_cfg


@pytest.fixture(scope="session")
def kernel_run():
    return _kernel_run
