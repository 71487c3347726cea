"""The prepared model (vtdaf.model.prepared, the workflow's model stage): written once, loaded by every
dynamics job; a run on the loaded file is the run of the model built in the process, bit for bit, and the
job that makes it imports neither scipy's solvers nor pandas.

Short track: 9 slabs (51.03 m), leading wheelset from 20.5 m, 30 m run.
"""

import subprocess
import sys

import numpy as np
import pandas as pd
import pytest

from vtdaf import io, tables
from vtdaf import workflow_support as ws
from vtdaf.model import prepared
from vtdaf.model.params import from_dict
from vtdaf.model.scenario import history_table, irregularity, peaks_table
from vtdaf.model.simulate import build_model, run_dynamic
from vtdaf.model.prepared import SimulationError

SHORT = {"track": {"n_slabs": 9}, "solver": {"start_offset_m": 20.5, "run_length_m": 30.0}}


@pytest.fixture(scope="module")
def model():
    return build_model(from_dict(SHORT))


@pytest.fixture(scope="module")
def saved(model, tmp_path_factory):
    path = tmp_path_factory.mktemp("prepared") / "prepared.npz"
    prepared.save(model.prepared(), path)
    return path


def _same_run(a, b):
    """Every output array and scalar of two DynamicRuns equal (NaN where NaN), the wall time aside."""
    return [k for k, v in a.__dict__.items()
            if k not in ("wall_s", "stability") and not np.array_equal(v, b.__dict__[k], equal_nan=True)]


@pytest.mark.parametrize("v_kmh, lam, monitored", [(400.0, 0.632, None), (150.0, 0.99, [30, 40]), (5.0, 0.99, None)])
def test_a_run_on_the_loaded_file_is_the_built_models_run(model, saved, v_kmh, lam, monitored):
    _, eta = irregularity(model.cfg, model.track.length_m, lam, 0)
    loaded = prepared.load(saved, model.cfg)
    a = run_dynamic(model, v_kmh, eta, 0.025, monitored=monitored)
    b = prepared.run(loaded, v_kmh, eta, 0.025, monitored=monitored)
    assert not _same_run(a, b)
    # 5 km/h takes the low-speed explicit step (2.3e-4 s by default) on the mass-scaled track, the others
    # solver.dt_s on the track as it is
    low = v_kmh <= 5.0
    assert a.n_steps == b.n_steps > 0 and b.stability == model.stability(scaled=low)
    assert b.dt_s == (2.3e-4 if low else 1e-4)


def test_the_file_keeps_every_array_and_refuses_another_config(model, saved):
    p = model.prepared()
    q = prepared.load(saved)
    assert q.cfg.config_hash() == model.cfg.config_hash()
    for name in p.track_args._fields:
        a, b = getattr(p.track_args, name), getattr(q.track_args, name)
        assert type(a) is type(b) and np.array_equal(a, b), name
        if isinstance(b, np.ndarray):
            assert b.flags.writeable and b.flags.c_contiguous and b.dtype == np.asarray(a).dtype, name
    assert np.array_equal(p.start_q, q.start_q) and np.array_equal(p.start_wr, q.start_wr)
    assert q.sizes == p.sizes and q.x_c0 == p.x_c0 and q.window_m == p.window_m
    other = from_dict({**SHORT, "subgrade": {"stiffness_N_m2": 1.0e8}})
    with pytest.raises(SimulationError, match=f"prepared for config {model.cfg.config_hash()}, not for this "
                                              f"config \\({other.config_hash()}\\)"):
        prepared.load(saved, other)


def test_the_start_is_the_static_equilibrium_of_the_built_model(model):
    """The stored static start reproduces simulate.initial_state, and at rest the wheels carry their static
    loads: the convected velocities vanish at zero speed."""
    from vtdaf.model.simulate import initial_state

    _, eta = irregularity(model.cfg, model.track.length_m, 0.632, 0)
    p = model.prepared()
    px = 0.025 * np.arange(eta.size)
    for speed in (0.0, 400 / 3.6):
        a = initial_state(model, 0.0, 0.025, eta, speed, 0.0)
        b = prepared.convected_start(p.train, p.start_q, p.start_wr, p.x_c0, px, eta, 0.0, speed, True, p.sizes)
        assert all(np.array_equal(x, y) for x, y in zip(a, b, strict=True))
    rest = prepared.convected_start(p.train, p.start_q, p.start_wr, p.x_c0, px, eta, 0.0, 0.0, True, p.sizes)
    assert not np.any(rest.vr) and not np.any(rest.vs) and not np.any(rest.vv)


def test_an_unstable_step_is_refused_when_the_model_is_prepared():
    fast = build_model(from_dict({**SHORT, "solver": {**SHORT["solver"], "low_speed_explicit_dt_s": 5e-4,
                                                      "low_speed_mass_scaling_Hz": 0.0}}))
    with pytest.raises(SimulationError, match=r"config: solver.low_speed_explicit_dt_s = 0.0005 s is unstable; "
                                              r"the limit is 0.000175\d s"):
        fast.prepared()
    # on the track scaled above 600 Hz (the default), against that track's limit (lower here than the paper
    # track's 2.62e-4 s: the car starts near the rail's simply supported end)
    scaled = build_model(from_dict({**SHORT, "solver": {**SHORT["solver"], "low_speed_explicit_dt_s": 5e-4}}))
    with pytest.raises(SimulationError, match=r"config: solver.low_speed_explicit_dt_s = 0.0005 s is unstable; "
                                              r"the limit is 0.000244\d s"):
        scaled.prepared()
    # the quasi-static track runs the low speeds instead: the explicit low-speed step is then not used
    qs = build_model(from_dict({**SHORT, "solver": {**SHORT["solver"], "low_speed_explicit_dt_s": 5e-4,
                                                    "low_speed_method": "quasi_static_track"}}))
    assert qs.prepared().stability.dt_max_s < 5e-4


def test_columns_written_without_pandas_are_the_dataframes_bytes(model, tmp_path):
    """io.write_columns (the dynamics job's writer) and io.write_table of the same columns as a DataFrame
    (what every other stage writes) give the same file, byte for byte: peaks and histories."""
    _, eta = irregularity(model.cfg, model.track.length_m, 0.632, 0)
    run = run_dynamic(model, 300.0, eta, 0.025)
    peaks = prepared.peaks_columns(run, model.daf_fasteners(), 300.0, 0.632, 0)
    hist, units = prepared.history_table_columns(run, 300.0, 0.632, 0)
    for table, cols, df in ((tables.PEAKS, peaks, peaks_table(model, run, 300.0, 0.632, 0)),
                            (tables.HISTORY, hist, history_table(run, 300.0, 0.632, 0)[0])):
        kind = table.kind
        meta = dict(config=model.cfg, scenario=ws.scenario_meta(300.0, 0.632, 0))
        io.write_columns(cols, tmp_path / f"{kind}_cols.parquet", table, **meta)
        io.write_table(df, tmp_path / f"{kind}_df.parquet", table, **meta)
        assert (tmp_path / f"{kind}_cols.parquet").read_bytes() == (tmp_path / f"{kind}_df.parquet").read_bytes()
        assert io.read_units(tmp_path / f"{kind}_cols.parquet") == (units if kind == "history" else table.units)
        back = io.read_columns(tmp_path / f"{kind}_cols.parquet", list(cols), table)
        assert all(np.array_equal(a, b) for a, b in zip(back, cols.values(), strict=True))
        assert all(a.flags.writeable for a in back)
    pd.testing.assert_frame_equal(io.read_table(tmp_path / "peaks_cols.parquet"), peaks_table(model, run, 300.0, 0.632, 0))
    with pytest.raises(io.TableError, match="expected a 'history' table, found 'peaks'"):
        io.read_columns(tmp_path / "peaks_cols.parquet", ["x_m"], tables.HISTORY)


def test_the_dynamics_job_imports_neither_pandas_nor_scipys_solvers(model, saved, tmp_path):
    """What workflow/scripts/dynamics.py imports for an explicit run: numpy, numba's kernels, pyarrow; the
    scipy modules of the model build (the sparse eigen-solver) and of the statistics, and pandas, stay out,
    and with the kernel in numba's cache (the warm-up here puts it there) so do rocket-fft and scipy.fft
    (vtdaf.model.kernels.native_fft).  Its peak RSS is measured in benchmarks/bench_grid.py."""
    prepared.warm_up(prepared.load(saved, model.cfg))
    _, eta = irregularity(model.cfg, model.track.length_m, 0.632, 0)
    io.write_columns({"x_m": 0.025 * np.arange(eta.size), "eta_m": eta}, tmp_path / "profile.parquet",
                     tables.IRREGULARITY_PROFILE)
    code = f"""
import sys
from vtdaf import io, tables, workflow_support as ws
from vtdaf.model import prepared
from vtdaf.model.params import from_dict
cfg = from_dict({SHORT!r})
prep = prepared.load({str(saved)!r}, cfg)
x, eta = io.read_columns({str(tmp_path / "profile.parquet")!r}, ["x_m", "eta_m"], tables.IRREGULARITY_PROFILE)
peaks, hist, units = ws.scenario_run(400.0, 0.632, 0, x, eta, cfg, prepared=prep)
io.write_columns(peaks, {str(tmp_path / "peaks.parquet")!r}, tables.PEAKS, config=cfg)
heavy = sorted(m for m in sys.modules if m.split(".")[0] == "pandas" or m.startswith(("scipy.sparse",
               "scipy.optimize", "scipy.stats", "scipy.interpolate", "scipy.fft", "rocket_fft", "matplotlib",
               "vtdaf.model.simulate", "vtdaf.model.system", "vtdaf.model.track")))
print(heavy)
"""
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, r.stderr[-3000:]
    assert r.stdout.strip() == "[]"
    a = pd.read_parquet(tmp_path / "peaks.parquet")
    b = peaks_table(model, run_dynamic(model, 400.0, eta, 0.025), 400.0, 0.632, 0)
    pd.testing.assert_frame_equal(a, b, check_exact=True)


def test_the_time_step_table_says_how_each_speed_is_integrated(model, tmp_path):
    """results/model/time_steps.parquet: 5 km/h at the low-speed step on the mass-scaled track, the others at
    solver.dt_s, the steps the run length takes (30 m at 5/3.6 m/s x 2.3e-4 s = 93,913; at 400/3.6 m/s x 1e-4 s
    = 2,700), each beside its track's stable step; the quasi-static track's speeds without an explicit step;
    the same bytes as the DataFrame writer's."""
    cols = prepared.time_step_columns(model.prepared(), [5, 400])
    assert list(cols["method"]) == ["explicit", "explicit"] and list(cols["dt_s"]) == [2.3e-4, 1e-4]
    assert list(cols["n_steps"]) == [93913, 2700] and list(cols["mass_scaling_Hz"]) == [600.0, 0.0]
    lims = [model.stability(scaled=True), model.stability()]
    assert list(cols["stable_dt_s"]) == [lim.dt_max_s for lim in lims] and set(cols["governing"]) == {"rail"}
    assert np.allclose(cols["highest_frequency_Hz"], [lim.omega_max_rad_s / (2 * np.pi) for lim in lims], rtol=1e-15)
    qs = build_model(from_dict({**SHORT, "solver": {**SHORT["solver"], "low_speed_method": "quasi_static_track"}}))
    cols_qs = prepared.time_step_columns(qs.prepared(), [5, 400])
    assert list(cols_qs["method"]) == ["quasi_static_track", "explicit"] and np.isnan(cols_qs["dt_s"][0])
    assert list(cols_qs["n_steps"]) == [0, 2700]
    a, b = tmp_path / "columns.parquet", tmp_path / "frame.parquet"
    io.write_columns(cols, a, tables.TIME_STEPS, config=model.cfg)
    io.write_table(pd.DataFrame(cols), b, tables.TIME_STEPS, config=model.cfg)
    assert a.read_bytes() == b.read_bytes()


def test_a_model_with_another_config_prepares_anew(model):
    """dataclasses.replace(model, cfg=...) (how tests vary one solver value on one built track) gets a prepared
    model of its own config, not the cached one of the model it was copied from."""
    import dataclasses

    p = model.prepared(full=False)
    cfg = dataclasses.replace(model.cfg, solver=dataclasses.replace(model.cfg.solver, active_window_m=12.0))
    other = dataclasses.replace(model, cfg=cfg)
    assert other.prepared(full=False).cfg is cfg and model.prepared(full=False) is p
    assert prepared.run_args(other.prepared(full=False), 1.0, np.zeros(4), 1.0).active_w == 12.0
    assert prepared.run_args(p, 1.0, np.zeros(4), 1.0).active_w == 40.0


def test_the_file_has_the_same_bytes_every_time(model, tmp_path):
    """Two saves of the same prepared model, a second apart, give the same bytes (no time stamp in the
    archive), and np.load reads it as any .npz."""
    import time

    a, b = tmp_path / "a.npz", tmp_path / "b.npz"
    prepared.save(model.prepared(), a)
    time.sleep(1.1)
    prepared.save(model.prepared(), b)
    assert a.read_bytes() == b.read_bytes()
    with np.load(a) as z:
        assert np.array_equal(z["start_q"], model.prepared().start_q)
