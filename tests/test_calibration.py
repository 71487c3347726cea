"""Calibration on the small test track: the targets' checks, the model's values against a direct
computation, the recovery of known parameters from noisy targets (coverage of the standard errors), an
unconstrained key, contradicting targets, and `vtdaf calibrate` with its overlay."""

from __future__ import annotations

import dataclasses
import json
import math
import os
from multiprocessing import get_context

import numpy as np
import pandas as pd
import pytest
import yaml

from vtdaf import cli
from vtdaf.calibration import fit as cf
from vtdaf.calibration.predictions import daf_stretch_m, predict
from vtdaf.calibration.targets import Target, TargetError, read_targets
from vtdaf.model.params import merge_overrides
from vtdaf.config import load_config
from vtdaf.model.params import nested

#: The small test track (tests/workflow_small.yaml's): 12 slabs, 68 m, a 42 m run.
SMALL = {"track": {"n_slabs": 12}, "solver": {"run_length_m": 42.0, "start_offset_m": 22.0, "rail_modes": 108}}
TRUTH = {"subgrade.stiffness_N_m2": 1.7e8, "fastener.stiffness_N_m": 3.75e7}
FREE = ("subgrade.stiffness_N_m2=1e8:3e8", "fastener.stiffness_N_m=2e7:6e7")


def make_cfg(values: dict):
    return load_config(None, overrides=merge_overrides(SMALL, nested(values)))


@pytest.fixture(scope="module")
def small_yaml(tmp_path_factory):
    p = tmp_path_factory.mktemp("cfg") / "small.yaml"
    p.write_text(yaml.safe_dump(SMALL))
    return p


def _csv(path, rows):
    pd.DataFrame(rows).to_csv(path, index=False)
    return path


# --- 1. the targets' checks ---------------------------------------------------------------------------------


def test_every_bad_row_gets_its_message(tmp_path):
    ok = {"speed_kmh": 300, "lam": 0.5, "quantity": "stress_peak_kPa", "position_m": 35.0, "value": 25.0, "sd": 1.0}
    bad = [
        dict(ok, quantity="stress_kPa"),                         # row 3
        dict(ok, speed_kmh=-5),                                  # row 4
        dict(ok, lam=1.0),                                       # row 5
        dict(ok, position_m=""),                                 # row 6
        dict(ok, quantity="mu", position_m=35.0),                # row 7
        dict(ok, sd=0.0),                                        # row 8
        dict(ok, value="high"),                                  # row 9
        dict(ok, lam="", profile=""),                            # row 10
        dict(ok, lam="", profile="nowhere.csv"),                 # row 11
        dict(ok, position_m=5.0),                                # row 12: before the DAF stretch
        dict(ok, sd=""),                                         # row 13
    ]
    rows = [dict(ok, profile="")] + [dict({"profile": ""}, **b) for b in bad]
    path = _csv(tmp_path / "t.csv", rows)
    stretch = daf_stretch_m(__import__("vtdaf.model.simulate", fromlist=["build_model"]).build_model(make_cfg({})))
    with pytest.raises(TargetError) as exc:
        read_targets(path, stretch)
    msg = str(exc.value)
    expected = {3: "unknown quantity 'stress_kPa'", 4: "speed_kmh must be > 0", 5: "lam must be in [0, 1)",
                6: "give position_m", 7: "leave position_m empty", 8: "sd must be > 0",
                9: "value must be a number", 10: "give exactly one of lam", 11: "no such file",
                12: "outside the stretch the car passes whole", 13: "sd is missing"}
    for row, fragment in expected.items():
        line = next((ln for ln in msg.splitlines() if ln.strip().startswith(f"row {row}:")), None)
        assert line is not None and fragment in line, (row, msg)
    assert "11 bad entries" in msg and "row 2:" not in msg
    assert read_targets(_csv(tmp_path / "ok.csv", rows[:1]), stretch)[0].position_m == 35.0


def test_bad_columns_and_free_keys(tmp_path):
    with pytest.raises(TargetError, match="no column 'sd'"):
        read_targets(_csv(tmp_path / "a.csv", [{"speed_kmh": 300, "lam": 0.5, "quantity": "mu", "value": 1.1}]))
    with pytest.raises(TargetError, match="unknown column 'weight'"):
        read_targets(_csv(tmp_path / "b.csv", [{"speed_kmh": 300, "lam": 0.5, "quantity": "mu", "value": 1.1,
                                                "sd": 0.1, "weight": 1}]))
    with pytest.raises(ValueError, match="no such config key; allowed in subgrade"):
        cf.parse_free("subgrade.stiffnes_N_m2=1e8:2e8", make_cfg)
    with pytest.raises(ValueError, match="real-valued keys only"):
        cf.parse_free("track.n_slabs=10:20", make_cfg)
    with pytest.raises(ValueError, match="LOW < HIGH"):
        cf.parse_free("subgrade.stiffness_N_m2=2e8:1e8", make_cfg)
    with pytest.raises(ValueError, match="subgrade.stiffness_N_m2"):
        cf.parse_free("subgrade.stiffness_N_m2=-1e8:2e8", make_cfg)  # a negative stiffness: the config refuses it
    with pytest.raises(ValueError, match="SECTION.KEY=LOW:HIGH"):
        cf.parse_free("subgrade.stiffness_N_m2", make_cfg)


# --- 2. the model's values are the statistics they say ---------------------------------------------------


def test_predictions_are_the_scenarios_statistics(tmp_path):
    from vtdaf.model.irregularity import generate_profile
    from vtdaf.model.simulate import build_model
    from vtdaf.stats import extremes
    from vtdaf.stats.scenario_fit import run_scenario

    x, z = generate_profile(600.0, 0.025, 0.5, 9, wavelength_min_m=0.1, wavelength_max_m=200.0)
    rec = tmp_path / "rec.parquet"
    pd.DataFrame({"position_m": x, "profile_mm": z * 1e3}).to_parquet(rec)
    targets = [Target(2, 300.0, 0.632, None, None, "stress_peak_kPa", 36.0, 0, 1),
               Target(3, 300.0, 0.632, None, None, "base_acc_peak_m_s2", 36.0, 0, 1),
               Target(4, 300.0, 0.632, None, None, "q95", None, 0, 1),
               Target(5, 400.0, 0.632, None, None, "mu", None, 0, 1),
               Target(6, 400.0, math.nan, str(rec), 50.0, "sd", None, 0, 1)]
    cfg = make_cfg({})
    pred = predict(cfg, targets, [3, 4])
    assert pred.runs == 2 + 2 + 1  # two passages each at 300 and 400 km/h (λ 0.632), one over the record
    model = build_model(cfg)
    fx = model.track.fastener_x
    stretch = model.daf_fasteners()
    f = int(stretch[np.argmin(np.abs(fx[stretch] - 36.0))])
    for k, seed in enumerate([3, 4]):
        r3, r4 = run_scenario(model, 300.0, 0.632, seed), run_scenario(model, 400.0, 0.632, seed)
        assert pred.per_seed[k, 0] == max(r3.run.peak_front_Pa[f], r3.run.peak_rear_Pa[f]) / 1e3
        assert pred.per_seed[k, 1] == r3.run.base_acc_max_m_s2[f]
        assert pred.per_seed[k, 2] == np.quantile(r3.daf["daf"], 0.95)
        assert pred.per_seed[k, 3] == extremes.fit_gumbel_lsq(r4.daf["daf"].to_numpy()).mu
    assert pred.per_seed[0, 4] == pred.per_seed[1, 4]  # one passage over a record, whatever the seed
    np.testing.assert_array_equal(pred.mean, pred.per_seed.mean(axis=0))


# --- 3. recovery of known values from noisy targets -----------------------------------------------------

LAM = 0.001  # rough enough that the seeds differ, smooth enough that the noise, not the seeds, dominates
# peaks only: no σ0 needed, one passage per evaluation (the DAF statistics are checked in test 2 and below)
SPECS = [(400.0, "stress_peak_kPa", 35.0), (400.0, "base_disp_peak_mm", 35.0), (400.0, "base_acc_peak_m_s2", 35.0),
         (400.0, "base_vel_peak_mm_s", 35.0)]
NOISE = 0.03  # the targets' sd: 3 % of the value
N_SETS = 100


def _truth():
    template = [Target(i + 2, v, LAM, None, None, q, p, 0.0, 1.0) for i, (v, q, p) in enumerate(SPECS)]
    # the "measured" values: the truth's passages on seeds 100-103, disjoint from the calibration's seed 0
    return template, predict(make_cfg(TRUTH), template, range(100, 104)).mean


def _one_set(k: int):
    template, clean = _TRUTH
    rng = np.random.default_rng([14, k])
    sd = NOISE * np.abs(clean)
    y = clean + sd * rng.standard_normal(len(template))
    targets = [dataclasses.replace(t, value=float(v), sd=float(s)) for t, v, s in zip(template, y, sd)]
    free = [cf.parse_free(f, make_cfg) for f in FREE]
    r = cf.calibrate(make_cfg, targets, free, [0], start=TRUTH, base_values=TRUTH, log=None, cache=_CACHE)
    return r.estimates, r.se, r.evaluations


_TRUTH = None
_CACHE: dict = {}


def _init():
    global _TRUTH
    _TRUTH = _truth()


@pytest.mark.slow
def test_known_values_recovered_within_two_standard_errors(monkeypatch):
    # Two fresh processes with one BLAS thread each (set for the children only): the models are small, and
    # forked children that inherit the parent's BLAS thread pool take six times as long, fighting for the cores.
    for var in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
        monkeypatch.setenv(var, "1")
    with get_context("spawn").Pool(2, initializer=_init) as pool:
        out = pool.map(_one_set, range(N_SETS), chunksize=N_SETS // 2)
    for key, true in TRUTH.items():
        est = np.array([o[0][key] for o in out])
        se = np.array([o[1][key] for o in out])
        assert np.all(np.isfinite(se))
        covered = int(np.sum(np.abs(est - true) <= 2.0 * se))
        spread = float(np.std(est, ddof=1))
        print(f"{key}: covered {covered}/{N_SETS}, mean se {se.mean():.4g}, spread {spread:.4g}, "
              f"bias {est.mean() - true:+.4g}")
        assert 90 <= covered <= 99, (key, covered)
        assert 0.7 <= se.mean() / spread <= 1.3, (key, se.mean(), spread)


# --- 4. what the targets cannot say, and what they contradict -----------------------------------------------


def test_a_key_no_target_depends_on_is_flagged():
    template, clean = _truth()
    targets = [dataclasses.replace(t, value=float(v), sd=float(0.03 * v)) for t, v in zip(template, clean)]
    # the Hertz constant is read only with contact.hertz_formula = value; the default is the conical formula
    free = [cf.parse_free(FREE[0], make_cfg), cf.parse_free("contact.hertz_G_m_N23=3e-8:8e-8", make_cfg)]
    r = cf.calibrate(make_cfg, targets, free, [0], start=TRUTH, base_values=TRUTH, log=None)
    assert any(w.startswith("contact.hertz_G_m_N23: no target depends on it") for w in r.warnings)
    assert math.isinf(r.se["contact.hertz_G_m_N23"])
    assert math.isfinite(r.se["subgrade.stiffness_N_m2"])
    assert r.estimates["subgrade.stiffness_N_m2"] == pytest.approx(1.7e8, rel=0.03)


def test_contradicting_targets_leave_a_large_residual():
    template, clean = _truth()
    disp = template[1]
    targets = [dataclasses.replace(disp, row=2, value=float(clean[1]), sd=0.01 * clean[1]),
               dataclasses.replace(disp, row=3, value=float(1.3 * clean[1]), sd=0.01 * clean[1]),
               dataclasses.replace(template[0], row=4, value=float(clean[0]), sd=0.03 * clean[0])]
    free = [cf.parse_free(FREE[0], make_cfg)]
    r = cf.calibrate(make_cfg, targets, free, [0], start=TRUTH, base_values=TRUTH, log=None)
    res = {x["row"]: x["residual_sd"] for x in r.residuals}
    # the two displacements 30 % apart with 1 % sd: the fit sits between them, each ~13 sd away
    assert res[2] > 8.0 and res[3] < -8.0
    assert r.chi2 > 200 and r.dof == 2
    assert sum("contradict" in w for w in r.warnings) == 2


# --- 5. the command and its overlay ----------------------------------------------------------------------


def test_vtdaf_calibrate_writes_an_overlay_that_stacks(tmp_path, small_yaml, capsys):
    template, clean = _truth()
    rows = [{"speed_kmh": t.speed_kmh, "lam": t.lam, "quantity": t.quantity,
             "position_m": "" if t.position_m is None else t.position_m, "value": float(v), "sd": 0.03 * float(v)}
            for t, v in zip(template, clean)]
    targets = _csv(tmp_path / "targets.csv", rows)
    out = tmp_path / "calibrated.yaml"
    args = ["calibrate", str(targets), "--config", str(small_yaml), "--seeds", "1", "--json", "--out", str(out)]
    for f in FREE:
        args += ["--free", f]
    assert cli.main(args) == 0
    captured = capsys.readouterr()
    d = json.loads(captured.out)
    assert set(d["estimates"]) == set(d["se"]) == set(TRUTH)
    assert len(d["residuals"]) == 4 and all(abs(r["residual_sd"]) < 2 for r in d["residuals"])
    for key, true in TRUTH.items():
        assert abs(d["estimates"][key] - true) <= 3 * d["se"][key]
    assert "calibration evaluation 1" in captured.err
    text = out.read_text()
    assert d["targets_hash"] in text and "seeds: [0]" in text
    cfg = load_config(small_yaml, overlays=[out])
    assert cfg.subgrade.stiffness_N_m2 == d["estimates"]["subgrade.stiffness_N_m2"]
    assert cfg.fastener.stiffness_N_m == d["estimates"]["fastener.stiffness_N_m"]
    assert oct(out.stat().st_mode & 0o777) == oct(0o666 & ~_umask())


def test_vtdaf_calibrate_bad_input_exit_2(tmp_path, small_yaml, capsys):
    targets = _csv(tmp_path / "t.csv", [{"speed_kmh": 300, "lam": 0.5, "quantity": "mu", "value": 1.1, "sd": -1}])
    code = cli.main(["calibrate", str(targets), "--config", str(small_yaml), "--free", FREE[0],
                     "--out", str(tmp_path / "o.yaml")])
    err = capsys.readouterr().err
    assert code == 2 and "row 2: sd must be > 0" in err and not (tmp_path / "o.yaml").exists()
    code = cli.main(["calibrate", str(targets), "--config", str(small_yaml)])
    assert code == 2 and "give at least one --free" in capsys.readouterr().err


def _umask() -> int:
    old = os.umask(0)
    os.umask(old)
    return old


# --- 6. the passages on worker processes -----------------------------------------------------------------


def test_calibration_on_two_workers_is_the_serial_one_bit_for_bit(tmp_path):
    from vtdaf.calibration.parallel import PassagePool, one_blas_thread
    from vtdaf.calibration.predictions import passages

    # two speeds, two seeds, a DAF statistic among the peaks: four passages a point, each with its σ0 reading
    template = [Target(2, 400.0, LAM, None, None, "stress_peak_kPa", 35.0, 0.0, 1.0),
                Target(3, 400.0, LAM, None, None, "base_disp_peak_mm", 35.0, 0.0, 1.0),
                Target(4, 300.0, 0.632, None, None, "mu", None, 0.0, 1.0)]
    truth = predict(make_cfg(TRUTH), template, range(100, 102)).mean
    targets = [dataclasses.replace(t, value=float(v), sd=float(0.03 * v)) for t, v in zip(template, truth)]
    assert len(passages(targets, [0, 1])) == 4
    assert cf.most_workers(targets, 2, [0, 1], seed_sets=1) == 4 * 3
    free = [cf.parse_free(f, make_cfg) for f in FREE]
    start = {"subgrade.stiffness_N_m2": 1.4e8, "fastener.stiffness_N_m": 4.2e7}
    kw = dict(start=start, base_values=TRUTH, seed_sets=1, max_evaluations=4, log=None)
    serial = cf.calibrate(make_cfg, targets, free, [0, 1], **kw)
    log = tmp_path / "log.txt"
    with log.open("w") as fh:
        par = cf.calibrate(make_cfg, targets, free, [0, 1], jobs=2, **{**kw, "log": fh})
    assert "calibration on 2 worker processes" in log.read_text()
    assert serial.evaluations == par.evaluations >= 6 and serial.runs == par.runs
    for name in ("estimates", "se", "se_seeds", "se_seed_sets", "se_total", "correlation", "chi2", "residuals",
                 "converged", "warnings"):
        assert getattr(par, name) == getattr(serial, name), name
    drop = lambda h: [{k: v for k, v in row.items() if k != "wall_s"} for row in h]  # noqa: E731
    assert drop(par.history) == drop(serial.history)
    # the same passages in the pool as one after another in this process, for a batch of two configs
    cfgs = [make_cfg(TRUTH), make_cfg(start)]
    with PassagePool(2) as pool:
        out = pool.predict([(c, targets, [0, 1]) for c in cfgs])
    for c, (pred, wall) in zip(cfgs, out):
        with one_blas_thread():
            ref = predict(c, targets, [0, 1])
        np.testing.assert_array_equal(pred.per_seed, ref.per_seed)
        assert pred.runs == ref.runs == 4 and wall > 0


@pytest.mark.parametrize("jobs", [0, -1, 1.5, "2", True])
def test_bad_jobs_named(jobs):
    free = [cf.parse_free(FREE[0], make_cfg)]
    with pytest.raises(ValueError, match=r"jobs must be a whole number >= 1 .*got"):
        cf.calibrate(make_cfg, [], free, [0], jobs=jobs, log=None)


def test_vtdaf_calibrate_bad_jobs_exit_2(tmp_path, small_yaml, capsys):
    targets = _csv(tmp_path / "t.csv", [{"speed_kmh": 300, "lam": 0.5, "quantity": "mu", "value": 1.1, "sd": 0.1}])
    code = cli.main(["calibrate", str(targets), "--config", str(small_yaml), "--free", FREE[0], "-j", "0"])
    assert code == 2 and "--jobs must be a whole number >= 1" in capsys.readouterr().err
