"""A whole train (config ``train.cars``): the cars one behind the other on one rail, each with its own body and
bogies, against the single car they are made of.

* One car: a config that says ``train.cars: 1`` is the default config (same hash) and gives the same run,
  bit for bit; its per-bogie peaks are the front and rear peaks.
* The train's quasi-static σ0 is the single car's static stress, shifted by each car's place and added
  (superposition, from the single car's influence line, with the bogie windows applied here), so that the
  car-end overlap is checked exactly.
* Two cars far apart each give every fastener the peaks of a single car started where that car starts; two
  close cars (the car-end bogies 7.5 m apart) do not.
* A bogie's static foundation stress against paper Eq. 9 for every vehicle preset, and the car-end overlap of
  a train against Eq. 9 summed over both cars' axles.
"""

import numpy as np
import pytest

from vtdaf.model import analytical
from vtdaf.model import simulate as sim
from vtdaf.model.prepared import SimulationError
from vtdaf.config import load_config
from vtdaf.model.daf import passage_frame
from vtdaf.model.scenario import irregularity
from vtdaf.model.track import laminated_track_properties
from vtdaf.model.vehicles import vehicle_names
from vtdaf.stats.scenario_fit import run_scenario

# A short track for trains: 33 slabs (187.1 m, 297 fasteners); the lead car's leading wheelset starts at
# 90 m and runs 26 m plus a car pitch per following car, so that every bogie passes a 6 m stretch (10 fasteners).
TRAIN_TRACK = {"track": {"n_slabs": 33}, "solver": {"start_offset_m": 90.0, "run_length_m": 26.0}}


def _cfg(cars=1, start_offset_m=90.0, **sections):
    over = {sec: dict(vals) for sec, vals in TRAIN_TRACK.items()}
    over["solver"]["start_offset_m"] = start_offset_m
    over["train"] = {"cars": cars}
    for sec, vals in sections.items():
        over.setdefault(sec, {}).update(vals)
    return load_config(overrides=over)


@pytest.fixture(scope="module")
def profile():
    """One irregularity sample (λ = 0.632, seed 3) on the short track's grid: x [m], eta [m]."""
    cfg = _cfg()
    return irregularity(cfg, cfg.track_length_m, 0.632, 3)


def test_one_car_train_is_the_single_car(profile):
    """``train.cars: 1`` written out is the default: the same config hash, the same run bit for bit; the
    per-bogie peaks of one car are its front and rear peaks, and its passage DAF the larger of the two."""
    short = {"track": {"n_slabs": 9}, "solver": {"start_offset_m": 24.0, "run_length_m": 26.0}}
    plain = load_config(overrides=short)
    one = load_config(overrides={**short, "train": {"cars": 1}})
    assert one.config_hash() == plain.config_hash()
    runs = [sim.run_dynamic(sim.build_model(c), 300.0, profile[1], c.irregularity.dx_m) for c in (plain, one)]
    for name in ("peak_front_Pa", "peak_rear_Pa", "base_disp_max_m", "base_vel_max_m_s", "base_acc_max_m_s2",
                 "history", "bogie_peaks_Pa"):
        a, b = getattr(runs[0], name), getattr(runs[1], name)
        assert a.tobytes() == b.tobytes(), name
    r = runs[0]
    assert r.bogie_peaks_Pa.shape == (2, r.fastener_x_m.size)
    assert np.array_equal(r.bogie_peaks_Pa[0], r.peak_front_Pa) and np.array_equal(r.bogie_peaks_Pa[1], r.peak_rear_Pa)
    model = sim.build_model(plain)
    qs = sim.quasi_static_reference(model)
    idx = model.daf_fasteners()
    pf = passage_frame(idx, model.track.fastener_x, r.bogie_peaks_Pa, qs.bogie_peaks_Pa, 300.0, 0.632, 3)
    expected = np.maximum(r.peak_front_Pa[idx], r.peak_rear_Pa[idx]) / np.maximum(qs.peak_front_Pa[idx],
                                                                                   qs.peak_rear_Pa[idx])
    np.testing.assert_array_equal(pf["passage_daf"].to_numpy(), expected)


def _bogie_windows(rel, car_off, window_m):
    """The bogie (2 c front, 2 c + 1 rear of car c) a stress at a fastener ``rel`` [m] ahead of the lead car's
    centre belongs to, written here from the rule's words: the nearest car centre's car, its front bogie while
    its centre has not passed the fastener; -1 outside the span from the last car's window to the lead car's."""
    centres = np.asarray(car_off)
    c = np.argmin(np.abs(rel[..., None] - centres), axis=-1)
    bg = 2 * c + (rel < centres[c])
    inside = (rel <= window_m) & (rel >= centres[-1] - window_m)
    return np.where(inside, bg, -1)


@pytest.mark.parametrize("cars", [2, 3])
def test_train_sigma0_is_the_single_car_shifted_and_superposed(cars):
    """σ0 of every bogie of a train (quasi-static passage) equals the single car's static stress at each car's
    place, added, maximised over the bogie's window; relative agreement 1e-9 (two routes to the same influence
    lines).  The car-end bogies' σ0 differs from the outer ones' (the overlap), by as much as the superposition
    says."""
    cfg = _cfg(cars=cars, start_offset_m=95.0)
    train_model = sim.build_model(cfg)
    single = sim.build_model(_cfg(cars=1, start_offset_m=95.0))
    qs = sim.quasi_static_reference(train_model)
    train = train_model.train
    assert qs.bogie_peaks_Pa.shape == (2 * cars, train_model.track.n_dst)
    dx = qs.grid_dx_m
    n_pos = int(np.floor((cfg.solver.run_length_m + (cars - 1) * cfg.vehicle.car_length_m) / dx)) + 1
    xc = train_model.x_centre0() + dx * np.arange(n_pos)
    idx = train_model.daf_fasteners()
    assert idx.size > 5
    for i in idx:
        # the single car's static stress [kPa] with its centre at each car's place, added over the cars
        sigma = sum(sim.static_passage_kPa(single, int(i), xc + off) for off in train.car_offsets) * 1e3
        rel = train_model.track.fastener_x[i] - xc
        bg = _bogie_windows(rel, train.car_offsets, train_model.window_m)
        for b in range(2 * cars):
            assert qs.bogie_peaks_Pa[b, i] == pytest.approx(sigma[bg == b].max(), rel=1e-9)
    inner = qs.bogie_peaks_Pa[1:-1, idx].mean()
    outer = qs.bogie_peaks_Pa[[0, -1]][:, idx].mean()
    assert abs(inner / outer - 1) > 2e-3


def _far_worst(pitch_m):
    """Largest and median relative difference, over the stretch's fasteners and the four bogies, between a
    two-car train at ``pitch_m`` and single cars started where each of its cars starts and run as far."""
    def cfg_of(cars, start):
        return _cfg(cars=cars, start_offset_m=start, vehicle={"car_length_m": pitch_m}, track={"n_slabs": 42})

    cfg = cfg_of(2, 150.0)
    x, eta = irregularity(cfg, cfg.track_length_m, 0.632, 3)
    train_model = sim.build_model(cfg)
    run = sim.run_dynamic(train_model, 300.0, eta, cfg.irregularity.dx_m)
    idx = train_model.daf_fasteners()
    diffs = []
    for car, start in enumerate((150.0, 150.0 - pitch_m)):
        single = sim.run_dynamic(sim.build_model(cfg_of(1, start)), 300.0, eta, cfg.irregularity.dx_m,
                                 run_length_m=cfg.solver.run_length_m + pitch_m)
        for bogie, own in enumerate((single.peak_front_Pa, single.peak_rear_Pa)):
            diffs.append(np.abs(run.bogie_peaks_Pa[2 * car + bogie, idx] / own[idx] - 1))
    d = np.concatenate(diffs)
    return float(d.max()), float(np.median(d))


def test_far_apart_cars_give_the_single_car_peaks():
    """Two cars 60 m apart (car-end bogies 42.5 m apart, beyond five bogie influence lengths): at every
    fastener of the stretch each car's front and rear peaks equal those of a single car started where that
    car starts and run as far, to 1e-3.  What is left is the other car's response carried along the rail
    (measured on the AMD EPYC: 3.7e-4 largest, 2.0e-4 median at 42.5 m; 8.4e-4 and 2.7e-4 at 27.5 m, the
    same with every slab and base integrated, so not the active window), and it shrinks with the distance."""
    far, far_median = _far_worst(60.0)
    nearer, nearer_median = _far_worst(45.0)
    assert far < 1e-3
    assert far < nearer and far_median < nearer_median


def test_close_cars_differ_from_the_single_car():
    """Two cars at the vehicle's 25 m pitch (car-end bogies 7.5 m apart): the rear bogie of the lead car and
    the front bogie of the second feel each other, so their peaks depart from the single car's by more than
    the far cars' tolerance above; the outer bogies much less."""
    cfg2, cfg1 = (_cfg(cars=n, start_offset_m=50.0, track={"n_slabs": 18}) for n in (2, 1))
    x, eta = irregularity(cfg2, cfg2.track_length_m, 0.632, 3)
    m2 = sim.build_model(cfg2)
    run2 = sim.run_dynamic(m2, 300.0, eta, cfg2.irregularity.dx_m)
    run1 = sim.run_dynamic(sim.build_model(cfg1), 300.0, eta, cfg1.irregularity.dx_m,
                           run_length_m=cfg1.solver.run_length_m + 25.0)
    idx = m2.daf_fasteners()
    rear_lead = np.abs(run2.bogie_peaks_Pa[1, idx] / run1.peak_rear_Pa[idx] - 1)
    front_lead = np.abs(run2.bogie_peaks_Pa[0, idx] / run1.peak_front_Pa[idx] - 1)
    assert np.median(rear_lead) > 2e-3  # ten times the far cars' median
    assert np.median(front_lead) < np.median(rear_lead)


@pytest.mark.parametrize("preset", vehicle_names())
def test_bogie_static_stress_against_eq9(engine_cfg, preset):
    """Continuous slab and base on a very stiff SCC layer (one laminated beam, as paper Eqs. 9-10 take it): the
    peak quasi-static stress under a bogie of each preset equals Eq. 9 summed over its two axles (the preset's
    static axle load, its wheelbase) at the bogie centre, to 3.5 %; the model lies above it (the rail spreads
    each axle load towards the bogie centre, tests/test_system.py): measured +2.91 % for each preset
    (18.88 against 18.35 kPa for the paper's car, 18.31 / 17.79 for CRH-2, 20.66 / 20.08 for CRH-3)."""
    cfg = engine_cfg(n_slabs=12, track={"base_continuity": "continuous", "slab_continuity": "continuous"},
                     scc={"stiffness_N_m2": 1e12}, vehicle={"preset": preset}, start_offset_m=30.0,
                     run_length_m=26.0, solver={"slab_modes": 80})
    model = sim.build_model(cfg)
    qs = sim.quasi_static_reference(model)
    lam = laminated_track_properties(cfg)
    lt = cfg.vehicle.wheelset_half_distance_m
    p0 = model.car.static_wheel_load * 2  # the axle load the masses carry (both rails)
    eq9 = analytical.laminated_beam_stress(0.0, [p0, p0], [-lt, lt], **lam)
    i = model.daf_fasteners()[model.daf_fasteners().size // 2]
    got = max(qs.peak_front_Pa[i], qs.peak_rear_Pa[i])
    assert got == pytest.approx(float(eq9), rel=0.035)
    assert got > float(eq9)


def test_train_scenario_fits_each_car_and_the_passage(profile):
    """A train's scenario: one DAF row per fastener, car and bogie; the fit is the mean of the cars' own fits
    (each car's sample size, not the pooled one), and the passage DAF is the largest dynamic stress over the
    largest quasi-static one under each fastener."""
    cfg = _cfg(cars=2, start_offset_m=50.0, track={"n_slabs": 18})
    model = sim.build_model(cfg)
    res = run_scenario(model, 250.0, 0.632, 3)
    n_f = model.daf_fasteners().size
    assert len(res.daf) == 4 * n_f and sorted(res.daf["car"].unique()) == [1, 2]
    assert res.fit.n == 2 * n_f
    assert res.fit.mu == pytest.approx(np.mean([f.mu for f in res.car_fits]), rel=1e-12)
    p = res.passage
    sd = res.run.bogie_peaks_Pa[:, p["fastener"]].max(axis=0)
    s0 = res.reference.bogie_peaks_Pa[:, p["fastener"]].max(axis=0)
    np.testing.assert_allclose(p["passage_daf"], sd / s0, rtol=1e-15)
    assert (p["passage_daf"] >= res.daf.groupby("fastener")["daf"].min().to_numpy() - 1e-12).all()
    s = res.summary()
    assert s["cars"] == 2 and s["mu_car_min"] <= s["mu"] <= s["mu_car_max"]


def test_train_needs_explicit_low_speed_runs():
    """The quasi-static track carries one car: a train at 5 km/h with that method is refused by name."""
    cfg = _cfg(cars=2, start_offset_m=95.0, solver={"low_speed_method": "quasi_static_track"})
    with pytest.raises(SimulationError, match="train.cars"):
        sim.run_dynamic(sim.build_model(cfg), 5.0, np.zeros(8), 100.0)
