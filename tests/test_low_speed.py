"""The low-speed options: the car on a quasi-static track (vtdaf.model.low_speed) and the explicit
kernel at a longer step, against independent references.

Short track: 9 slabs (51.03 m, 81 fasteners), leading wheelset from 20.5 m, 30 m run: 15 DAF fasteners (30 DAF samples).
"""

import numpy as np
import pytest

from vtdaf.model import low_speed as ls
from vtdaf.model.kernels.layout import RD_SUBGRADE, TRACK_RIGID_RAIL
from vtdaf.model.params import ConfigError, from_dict
from vtdaf.model.scenario import history_table, irregularity, peaks_table
from vtdaf.model.simulate import build_model, quasi_static_reference, run_dynamic, run_quasi_static_track
from vtdaf.model.prepared import SimulationError
from vtdaf.model.system import rail_load_vector, static_solve, stress_influence_lines

# The explicit 5 km/h reference at solver.dt_s = 1e-4 s on the track as it is (low_speed_explicit_dt_s 0, no
# mass scaling; the default is 2.3e-4 s on the track scaled above 600 Hz, tests/test_mass_scaling.py).
SHORT = {"track": {"n_slabs": 9}, "solver": {"start_offset_m": 20.5, "run_length_m": 30.0,
                                             "low_speed_explicit_dt_s": 0.0, "low_speed_mass_scaling_Hz": 0.0}}


@pytest.fixture(scope="module")
def model():
    return build_model(from_dict(SHORT))


@pytest.fixture(scope="module")
def rough(model):
    """The lambda = 0.99 profile (seed 0) and the explicit 5 km/h run over it (dt = 1e-4 s)."""
    _, eta = irregularity(model.cfg, model.track.length_m, 0.99, 0)
    return eta, run_dynamic(model, 5.0, eta, model.cfg.irregularity.dx_m, method="explicit")


def daf(model, run, ref):
    idx = model.daf_fasteners()
    return np.concatenate([run.peak_front_Pa[idx] / ref.peak_front_Pa[idx],
                           run.peak_rear_Pa[idx] / ref.peak_rear_Pa[idx]])


def test_tables_equal_static_solves(model):
    """The tabulated rail flexibility under the wheels and the stress influence lines, read by the kernel's
    cubic interpolation at positions off the grid, against static solves of the assembled track (order 0:
    the static track): 1e-7 of the largest value (measured 1e-8 and 3e-8)."""
    track, system, car = model.track, model.system, model.car
    tab = ls.tables(track, model.slow_expansion(), car.wheel_offsets, 5 / 3.6, (20.0, 40.0),
                    np.arange(track.n_dst), 30.1, order=0)

    def cubic(values, x0, dx, x):
        u = (x - x0) / dx
        m = int(np.floor(u))
        f = u - m
        w = (-f * (f - 1) * (f - 2) / 6, (f + 1) * (f - 1) * (f - 2) / 2, -(f + 1) * f * (f - 2) / 2,
             (f + 1) * f * (f - 1) / 6)
        return sum(w[d] * values[m - 1 + d] for d in range(4))

    rng = np.random.default_rng(1)
    for x_c in rng.uniform(21.0, 39.0, 3):
        x_w = x_c + car.wheel_offsets
        shapes = track.rail_shape(x_w)[:, :system.n_rail]
        exact = np.column_stack([shapes @ static_solve(system, rail_load_vector(track, system, x_w[k:k + 1],
                                                                                np.ones(1)))[:system.n_rail]
                                 for k in range(4)])
        got = cubic(tab.flex, tab.flex_x0, tab.flex_dx, x_c)
        assert np.max(np.abs(got - exact)) < 1e-7 * np.max(np.abs(exact))
    i = 40
    x = track.fastener_x[i] + rng.uniform(-25.0, 25.0, 40)
    exact = stress_influence_lines(track, system, track.rail_shape(x), np.array([i]))[:, 0]
    line = tab.lines[i, :, RD_SUBGRADE]
    got = np.array([cubic(line, tab.line_start[i] * tab.line_dx, tab.line_dx, xx) for xx in x])
    assert np.max(np.abs(got - exact)) < 1e-7 * np.max(np.abs(exact))


def test_smooth_rail_creep_speed_is_the_static_solution(model):
    """At 0.5 km/h on the smooth rail (static track, order 0) the car's inertia is 100 times smaller than at
    5 km/h: every wheel carries its static load to 1e-5 and the peaks are quasi_static_reference's (on a 5 mm
    grid of car positions) to 1e-5, at every DAF fastener and both bogies."""
    eta = np.zeros(int(model.track.length_m / 0.025) + 2)
    run = run_quasi_static_track(model, 0.5, eta, 0.025, order=0, monitored=[40])
    p0 = model.car.static_wheel_load
    hist = run.history[~np.isnan(run.history[:, 0])]
    forces = hist[hist[:, 1] > model.x_centre0() + 1.0, 2:6]
    assert np.max(np.abs(forces / p0 - 1)) < 1e-5
    assert abs(run.wheel_force_max_N / p0 - 1) < 1e-5 and abs(run.wheel_force_min_N / p0 - 1) < 1e-5
    ref = quasi_static_reference(model, grid_dx_m=0.005)
    d = daf(model, run, ref)
    assert d.size == 30 and np.max(np.abs(d - 1)) < 1e-5


def test_smooth_rail_5kmh_equals_the_explicit_run(model):
    """On the smooth rail at 5 km/h the car on the quasi-static track (damping and inertia to second order,
    dt = 1e-3 s) gives the explicit kernel's DAF (dt = 1e-4 s) to 1e-6 at every DAF fastener (measured 6e-8;
    the static track alone, order 0, is 8e-5 off: the track's inertia and damping at 5 km/h)."""
    eta = np.zeros(int(model.track.length_m / 0.025) + 2)
    ref = quasi_static_reference(model)
    explicit = daf(model, run_dynamic(model, 5.0, eta, 0.025, method="explicit"), ref)
    new = run_dynamic(model, 5.0, eta, 0.025, method="quasi_static_track")
    assert new.dt_s == 1e-3 and new.n_steps == round(30.0 / (5 / 3.6) / 1e-3)
    assert np.max(np.abs(daf(model, new, ref) - explicit)) < 1e-6
    static = daf(model, run_quasi_static_track(model, 5.0, eta, 0.025, order=0), ref)
    assert np.max(np.abs(static - explicit)) > 2e-5


def test_rough_rail_car_dynamics_and_the_known_gap(model, rough):
    """On the lambda = 0.99 profile the car's own dynamics are the explicit run's: the wheel forces averaged
    over 0.5 s (the car body and bogies, below 2 Hz) agree to 15 % of their variation (measured 10 %).  What
    the quasi-static track leaves out is the track's 40-80 Hz vibration that the profile's 0.025 m kinks
    excite at 5 km/h (55.6 Hz): the DAF is off by up to a few 1e-3 (measured 2.9e-3), not 1e-5."""
    eta, explicit = rough
    new = run_dynamic(model, 5.0, eta, 0.025, method="quasi_static_track")
    he = explicit.history[~np.isnan(explicit.history[:, 0])]
    hn = new.history[~np.isnan(new.history[:, 0])]
    ker = np.ones(500) / 500        # 0.5 s at the quasi-static track's 1e-3 s rows
    for j in range(4):
        pe = np.convolve(np.interp(hn[:, 0], he[:, 0], he[:, 2 + j]), ker, mode="valid")
        pn = np.convolve(hn[:, 2 + j], ker, mode="valid")
        assert np.sqrt(np.mean((pn - pe) ** 2)) < 0.15 * np.std(pe)
    ref = quasi_static_reference(model)
    gap = np.max(np.abs(daf(model, new, ref) - daf(model, explicit, ref)))
    assert 1e-4 < gap < 1e-2


def test_explicit_at_the_longer_step_matches_the_reference(model, rough):
    """solver.low_speed_explicit_dt_s = 1.7e-4 s (below the stable 1.76e-4 s of this track, without mass
    scaling) at 5 km/h: the DAF within 1e-5 of the run at solver.dt_s = 1e-4 s on the lambda = 0.99 profile
    (measured 1.8e-6)."""
    eta, explicit = rough
    cfg = from_dict({**SHORT, "solver": {**SHORT["solver"], "low_speed_explicit_dt_s": 1.7e-4}})
    longer = build_model(cfg)
    run = run_dynamic(longer, 5.0, eta, 0.025)
    assert run.dt_s == 1.7e-4 and run_dynamic(longer, 50.0, eta, 0.025, run_length_m=0.5).dt_s == 1e-4
    assert explicit.dt_s == 1e-4
    defaults = from_dict({}).solver  # the default: a longer step on the mass-scaled track
    assert (defaults.low_speed_explicit_dt_s, defaults.low_speed_mass_scaling_Hz) == (2.3e-4, 600.0)
    ref = quasi_static_reference(model)
    assert np.max(np.abs(daf(model, run, ref) - daf(model, explicit, ref))) < 1e-5


def test_routing_and_outputs(model):
    """solver.low_speed_method routes the runs at or below solver.low_speed_max_kmh over the whole track with
    the car; the run fills every output of the explicit one, and the tables the workflow writes take it."""
    cfg = from_dict({**SHORT, "solver": {**SHORT["solver"], "low_speed_method": "quasi_static_track"}})
    qs_model = build_model(cfg)
    assert qs_model.run_method(5.0) == "quasi_static_track" and qs_model.run_method(5.1) == "explicit"
    assert qs_model.run_method(5.0, track_mode=TRACK_RIGID_RAIL) == "explicit"
    assert model.run_method(5.0) == "explicit"
    _, eta = irregularity(cfg, qs_model.track.length_m, 0.5, 1)
    run = run_dynamic(qs_model, 5.0, eta, 0.025, run_length_m=10.0)
    assert run.dt_s == cfg.solver.low_speed_dt_s and "quasi-static" in run.stability.governing
    assert run.stability.dt_max_s > 3 * run.dt_s    # 4.5e-3 s here (the rear wheel near the track end)
    assert np.isfinite(run.peak_front_Pa).sum() > 40         # every fastener within the window at some step
    loaded = run.peak_front_Pa > 1e4                          # those a bogie passed over
    assert loaded.sum() >= 5
    for a in (run.base_disp_max_m, run.base_vel_max_m_s, run.base_acc_max_m_s2):
        assert np.all(a[loaded] > 0) and np.all(np.isfinite(a))
    assert 6.9e4 < run.wheel_force_min_N < run.wheel_force_max_N < 7.0e4
    assert 5e-4 < run.rail_disp_max_m < 2e-3 and 2e4 < run.fastener_force_max_N < 6e4
    assert run.scc_stress_max_Pa > 0
    assert run.subgrade_stress_max_Pa == max(np.max(run.peak_front_Pa), np.max(run.peak_rear_Pa))
    hist, units = history_table(run, 5.0, 0.5, 1)
    assert len(hist) > 100 and not hist.isna().any().any() and units["f40_base_acc_m_s2"] == "m/s^2"
    assert len(peaks_table(qs_model, run, 5.0, 0.5, 1)) == qs_model.track.n_dst


def test_bad_values_are_refused():
    with pytest.raises(ConfigError) as err:
        from_dict({"solver": {"low_speed_dt_s": -1e-3}})
    assert str(err.value) == "solver.low_speed_dt_s: got -0.001; allowed: > 0 [s]"
    with pytest.raises(ConfigError, match="solver.low_speed_method: got 'implicit'; allowed: explicit, "
                                          "quasi_static_track"):
        from_dict({"solver": {"low_speed_method": "implicit"}})
    with pytest.raises(ConfigError, match=r"solver.low_speed_explicit_dt_s: got -1.0; allowed: >= 0"):
        from_dict({"solver": {"low_speed_explicit_dt_s": -1.0}})


def test_unstable_or_unsupported_runs_are_refused(model):
    eta = np.zeros(2100)
    with pytest.raises(SimulationError, match=r"solver.low_speed_dt_s = 0.01 s is unstable for the car on the "
                                              r"quasi-static track; the limit is 0.00"):
        run_quasi_static_track(model, 5.0, eta, 0.025, dt_s=0.01, run_length_m=1.0)
    with pytest.raises(SimulationError, match="whole track"):
        run_dynamic(model, 5.0, eta, 0.025, method="quasi_static_track", track_mode=TRACK_RIGID_RAIL)
    with pytest.raises(SimulationError, match="method must be one of explicit, quasi_static_track"):
        run_dynamic(model, 5.0, eta, 0.025, method="implicit")
    fast = build_model(from_dict({**SHORT, "solver": {**SHORT["solver"], "low_speed_explicit_dt_s": 5e-4}}))
    with pytest.raises(SimulationError, match="solver.low_speed_explicit_dt_s = 0.0005 s is unstable"):
        run_dynamic(fast, 5.0, eta, 0.025, run_length_m=1.0)
