"""Shared helpers of the engine tests (tests/test_engine_*.py).

``engine_cfg`` builds a short-track configuration; ``kernel_run`` calls the production kernel
``kernels.run_kernel`` with the arguments ``simulate.kernel_args`` builds, as ``simulate.run_dynamic`` does,
but integrates the caller's state arrays in place (``run_dynamic`` copies them), so that a test can read the
final state: body displacements, the rail's deflected shape, slab and base modal coordinates.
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
    (history, status, step).  The kernel's arguments come from ``simulate.kernel_args``, as in
    ``run_dynamic``, with no irregularity ramp."""
    n_steps = int(round(duration_s / dt))
    mon = np.asarray(monitored, dtype=np.int64)
    stride = max(1, -(-n_steps // max_hist))
    out = dyn.output_arrays(model.track.n_dst, n_steps // stride, mon.size)
    args = sim.kernel_args(model, v_kmh / 3.6, np.zeros(4) if profile is None else profile, profile_dx, ramp_m=0.0,
                           track_mode=track_mode, load_mode=load_mode, p_const=p_const, x_c0=x_c0, monitored=mon,
                           hist_stride=stride)
    status, step = dyn.run_kernel(n_steps, dt, *args, dyn.State(*state), out)
    if expect_ok:
        assert status == dyn.STATUS_OK, f"kernel stopped with status {status} at step {step}"
    return out.hist, status, step


@pytest.fixture(scope="session")
def engine_cfg():
    return _engine_cfg


@pytest.fixture(scope="session")
def kernel_run():
    return _kernel_run
