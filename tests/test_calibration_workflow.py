"""The calibration in the workflow: config `calibration`, `snakemake calibration` and
`snakemake calibrated_grid`.

The config's calibration section is refused key by key with one line; the shipped example targets are what their
script makes; a small `snakemake -j2 calibration` run (tests/calibration_small.yaml: the 68 m track, one seed, four
targets this test makes at known values of the two free keys) recovers those values, writes an overlay that
load_config stacks to the estimates of its table, a residual table whose model columns are bit for bit
vtdaf.calibration.predictions.predict at the overlay's and at the config's values, and a figure; -j1 gives the
same bytes; the default target `all` runs none of it, and `calibrated_grid` is checked by dry runs: its own and
the nested run of the grid it starts.
"""

import json
import os
import re
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
import yaml

from vtdaf import config as vc
from vtdaf.calibration.fit import config_values
from vtdaf.calibration.targets import read_targets, targets_hash
from vtdaf.io import read_metadata, read_units
from vtdaf.model.params import ConfigError
from vtdaf.config import load_config

from workflow_helpers import SCHEMA, merge_config, needs_snakemake, snakemake

ROOT = Path(__file__).resolve().parents[1]
SMALL = ROOT / "tests" / "calibration_small.yaml"
EXAMPLE = ROOT / "examples/calibration/targets.csv"

#: The known values the test's targets are made at (the example's: subgrade x 1.15, fastener x 0.9).
TRUTH = {"subgrade.stiffness_N_m2": 1.955e8, "fastener.stiffness_N_m": 3.375e7}
DEFAULTS = {"subgrade.stiffness_N_m2": 1.7e8, "fastener.stiffness_N_m": 3.75e7}
#: (speed, quantity) of the test's targets, all at the fastener nearest 35 m, λ = 0.632.
SPECS = [(300.0, "stress_peak_kPa"), (300.0, "base_disp_peak_mm"), (400.0, "stress_peak_kPa"),
         (400.0, "base_disp_peak_mm")]
OUTPUTS = ["estimates.parquet", "overlay.yaml", "residuals.csv", "residuals.parquet", "targets.png"]
# Snakemake runs every job with one BLAS thread; the model's eigen-solutions differ in their last bits with more, so
# the direct computations below run as the jobs do.
ONE_THREAD = {k: "1" for k in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS", "NUMBA_NUM_THREADS")}






def _validated(*overs: dict) -> dict:
    config = yaml.safe_load((ROOT / "config.yaml").read_text())
    for over in overs:
        config = merge_config(config, over)
    vc.validate_config(config, SCHEMA, basedir=ROOT)
    return config


def _csv(path, rows):
    pd.DataFrame(rows).to_csv(path, index=False)
    return str(path)


def _counts(r) -> dict:
    return dict(re.findall(r"^(\w+)\s+(\d+)$", r.stdout + r.stderr, flags=re.M))


CAL_RULES = ("calibrate", "fig_calibration", "calibration", "calibrated_grid")

# --- the config -----------------------------------------------------------------------------------------


def test_the_default_calibration_section_validates_with_its_defaults(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)  # the example's relative path resolves in the workflow's directory
    config = _validated()
    cal = config["calibration"]
    assert cal == {"targets": "examples/calibration/targets.csv", "seeds": 3, "seed_sets": 0, "max_evaluations": 60,
                   "free": ["subgrade.stiffness_N_m2=1.0e8:3.0e8", "fastener.stiffness_N_m=2.0e7:6.0e7"]}
    assert vc.site_path(cal["targets"], ROOT) == str(EXAMPLE)
    model = vc.model_config(config)
    free = vc.calibration_free(cal["free"], vc.calibration_make_cfg(model))
    assert [(f.key, f.low, f.high) for f in free] == [("subgrade.stiffness_N_m2", 1e8, 3e8),
                                                      ("fastener.stiffness_N_m", 2e7, 6e7)]
    # the defaults of the free keys lie inside their bounds: the calibration starts from the config
    base = config_values(model, [f.key for f in free])
    assert all(f.low < base[f.key] < f.high for f in free)
    # the section is the workflow's, not the model's: load_config passes it over
    assert model.config_hash() == load_config(ROOT / "config.yaml").config_hash()
    # the example's targets run over the shipped record (a path relative to the targets file)
    assert vc.calibration_records(str(EXAMPLE)) == [str((ROOT / "examples/site/example_record.csv").resolve())]
    # make_cfg puts values over the workflow's model config, nothing else
    cfg = vc.calibration_make_cfg(model)(TRUTH)
    assert (cfg.subgrade.stiffness_N_m2, cfg.fastener.stiffness_N_m) == tuple(TRUTH.values())
    assert vc.calibration_make_cfg(model)({}).config_hash() == model.config_hash()


def _bad_targets(tmp_path, rows):
    return {"calibration": {"targets": _csv(tmp_path / "bad.csv", rows)}}


ROW = {"speed_kmh": 300, "lam": 0.632, "quantity": "stress_peak_kPa", "position_m": 150.0, "value": 25.0, "sd": 1.0}


@pytest.mark.parametrize("over, key, words", [
    ({"calibration": {"seed": 3}}, "calibration.seed", "unknown config key"),
    ({"calibration": {"targets": "examples/calibration/no_such_targets.csv"}}, "calibration.targets",
     "no such file examples/calibration/no_such_targets.csv"),
    ({"calibration": {"targets": str(ROOT / "config.yaml")}}, "calibration.targets", "is not a .csv file"),
    ({"calibration": {"targets": ""}}, "calibration.targets", "should be non-empty"),
    (lambda tmp: _bad_targets(tmp, [dict(ROW, sd=-1.0), dict(ROW, quantity="stress")]), "calibration.targets",
     "2 bad entries: row 2: sd must be > 0, got -1; row 3: unknown quantity 'stress'"),
    (lambda tmp: _bad_targets(tmp, [{k: v for k, v in ROW.items() if k != "sd"}]), "calibration.targets",
     "no column 'sd'"),
    (lambda tmp: _bad_targets(tmp, [ROW]), "calibration.free", "2 free keys but 1 target"),
    ({"calibration": {"free": ["subgrade.stiffnes_N_m2=1e8:3e8"]}}, "calibration.free: subgrade.stiffnes_N_m2",
     "no such config key; allowed in subgrade"),
    ({"calibration": {"free": ["subgrad.stiffness_N_m2=1e8:3e8"]}}, "calibration.free: subgrad.stiffness_N_m2",
     "no such config key; sections"),
    ({"calibration": {"free": ["track.n_slabs=10:60"]}}, "calibration.free: track.n_slabs", "real-valued keys only"),
    ({"calibration": {"free": ["contact.hertz_formula=1:2"]}}, "calibration.free: contact.hertz_formula",
     "real-valued keys only"),
    ({"calibration": {"free": ["subgrade.stiffness_N_m2=3e8:1e8"]}}, "calibration.free: subgrade.stiffness_N_m2",
     "LOW < HIGH"),
    ({"calibration": {"free": ["subgrade.stiffness_N_m2=2e8:2e8"]}}, "calibration.free: subgrade.stiffness_N_m2",
     "LOW < HIGH"),
    ({"calibration": {"free": ["subgrade.stiffness_N_m2=-1e8:3e8"]}}, "calibration.free: subgrade.stiffness_N_m2",
     "allowed: > 0"),
    ({"calibration": {"free": ["subgrade.stiffness_N_m2=low:high"]}}, "calibration.free: subgrade.stiffness_N_m2",
     "bounds must be numbers"),
    ({"calibration": {"free": ["subgrade.stiffness_N_m2"]}}, "calibration.free", "SECTION.KEY=LOW:HIGH"),
    ({"calibration": {"free": ["subgrade.stiffness_N_m2=1e8:3e8", "subgrade.stiffness_N_m2=1e8:4e8"]}},
     "calibration.free: subgrade.stiffness_N_m2", "freed twice"),
    ({"calibration": {"free": []}}, "calibration.free", "should be non-empty"),
    ({"calibration": {"free": ["a=1:2", "a=1:2"]}}, "calibration.free", "duplicate"),
    ({"calibration": {"free": "subgrade.stiffness_N_m2=1e8:3e8"}}, "calibration.free", "is not of type 'array'"),
    ({"calibration": {"seeds": 0}}, "calibration.seeds", "less than the minimum of 1"),
    ({"calibration": {"seeds": 2.5}}, "calibration.seeds", "is not of type 'integer'"),
    ({"calibration": {"seed_sets": -1}}, "calibration.seed_sets", "less than the minimum of 0"),
    ({"calibration": {"max_evaluations": 0}}, "calibration.max_evaluations", "less than the minimum of 1"),
])
def test_a_bad_calibration_section_is_refused_naming_the_key(tmp_path, monkeypatch, over, key, words):
    over = over(tmp_path) if callable(over) else over
    monkeypatch.chdir(tmp_path)
    with pytest.raises(ConfigError) as err:
        _validated(over)
    msg = str(err.value)
    assert "\n" not in msg and key in msg and words in msg, msg


@needs_snakemake
@pytest.mark.workflow
def test_the_workflow_stops_on_a_bad_calibration_section_with_one_line(tmp_path):
    bad = tmp_path / "bad.yaml"
    bad.write_text(yaml.safe_dump({"calibration": {"free": ["subgrade.stiffness_N_m2=3e8:1e8"]}}))
    r = snakemake("-n", "--configfile", str(bad), cwd=tmp_path)
    assert r.returncode != 0
    lines = [ln for ln in r.stderr.splitlines() if "vtdaf config error" in ln]
    assert len(lines) == 1 and "calibration.free: subgrade.stiffness_N_m2: need finite LOW < HIGH" in lines[0], \
        r.stderr


# --- the example targets --------------------------------------------------------------------------------


def test_the_shipped_targets_are_what_their_script_writes_and_say_they_are_synthetic(tmp_path):
    out = tmp_path / "targets.csv"
    r = subprocess.run([sys.executable, str(ROOT / "examples/calibration/make_targets.py"), str(out)],
                       capture_output=True, text=True, timeout=300, env={**os.environ, **ONE_THREAD})
    assert r.returncode == 0, r.stderr
    assert out.read_bytes() == EXAMPLE.read_bytes()
    targets = read_targets(EXAMPLE)
    assert len(targets) == 6 and {t.speed_kmh for t in targets} == {250.0, 350.0}
    assert {t.quantity for t in targets} == {"base_disp_peak_mm", "base_acc_peak_m_s2", "stress_peak_kPa"}
    assert all(t.position_m == 150.0 and t.sd == pytest.approx(0.03 * t.value, rel=0.15) for t in targets)
    readme = (ROOT / "examples/calibration/README.md").read_text()
    assert "SYNTHETIC" in readme and "1.955e8" in readme and "3.375e7" in readme
    assert "SYNTHETIC" in (ROOT / "examples/calibration/make_targets.py").read_text()
    # no overlay fitted to anything ships
    assert not list(ROOT.glob("overlays/*calibrat*")) and not list((ROOT / "examples").rglob("*overlay*"))


# --- the workflow's calibration target ----------------------------------------------------------------------

MAKE_TARGETS = """
import json, sys
import pandas as pd
from vtdaf.model.params import nested
from vtdaf.calibration.predictions import predict
from vtdaf.calibration.targets import Target
from vtdaf.config import load_config

config, small, out, specs, truth = sys.argv[1], sys.argv[2], sys.argv[3], json.loads(sys.argv[4]), json.loads(sys.argv[5])
cfg = load_config(config, overlays=[small], overrides=nested(truth))
template = [Target(i + 2, v, 0.632, None, None, q, 35.0, 0.0, 1.0) for i, (v, q) in enumerate(specs)]
mean = predict(cfg, template, [0]).mean
pd.DataFrame([{"speed_kmh": t.speed_kmh, "lam": t.lam, "quantity": t.quantity, "position_m": t.position_m,
               "value": float(m), "sd": 0.03 * float(m)} for t, m in zip(template, mean)]).to_csv(out, index=False)
"""

DIRECT = """
import json, sys
from vtdaf.calibration.predictions import predict
from vtdaf.calibration.targets import read_targets
from vtdaf.config import load_config

config, targets, seeds, *overlays = sys.argv[1:]
cfg = load_config(config, overlays=overlays)
print(json.dumps([float(x).hex() for x in predict(cfg, read_targets(targets), json.loads(seeds)).mean]))
"""


def _direct(targets, seeds, *overlays) -> np.ndarray:
    """predict() of the targets under config.yaml and the overlays, in a process of one BLAS thread."""
    r = subprocess.run([sys.executable, "-c", DIRECT, str(ROOT / "config.yaml"), str(targets), json.dumps(seeds),
                        *map(str, overlays)], capture_output=True, text=True, timeout=300,
                       env={**os.environ, **ONE_THREAD})
    assert r.returncode == 0, r.stderr[-3000:]
    return np.array([float.fromhex(x) for x in json.loads(r.stdout.strip().splitlines()[-1])])


@pytest.fixture(scope="module")
def calibration_runs(tmp_path_factory):
    """Targets made at TRUTH on the small track (seed 0, the calibration's), then `snakemake -j2 calibration` on
    them and the same with -j1 in another directory."""
    base = tmp_path_factory.mktemp("cal_targets")
    targets = base / "targets.csv"
    r = subprocess.run([sys.executable, "-c", MAKE_TARGETS, str(ROOT / "config.yaml"), str(SMALL), str(targets),
                        json.dumps(SPECS), json.dumps(TRUTH)], capture_output=True, text=True, timeout=300,
                       env={**os.environ, **ONE_THREAD})
    assert r.returncode == 0, r.stderr[-3000:]
    where = base / "targets.yaml"
    where.write_text(yaml.safe_dump({"calibration": {"targets": str(targets)}}))
    out = {"targets": targets, "overlays": [SMALL, where]}
    for jobs in ("2", "1"):
        d = tmp_path_factory.mktemp(f"cal_j{jobs}")
        r = snakemake("--directory", str(d), "--configfile", str(SMALL), str(where), "-j", jobs, "calibration")
        assert r.returncode == 0, r.stderr[-5000:]
        out[jobs] = d
    return out


@needs_snakemake
@pytest.mark.workflow
def test_the_calibration_target_writes_its_files_and_recovers_the_known_values(calibration_runs):
    d = calibration_runs["2"]
    cal = d / "results/calibration"
    assert sorted(p.name for p in cal.iterdir()) == OUTPUTS
    # no stage of the grid is needed: every evaluation builds its own model
    assert sorted(p.name for p in (d / "results").iterdir()) == ["calibration", "run_manifest.json"]
    est = pd.read_parquet(cal / "estimates.parquet").set_index("key")
    assert list(est.index) == list(TRUTH)
    for key, true in TRUTH.items():
        e = est.loc[key]
        # exact targets on the calibration's own seed: the fit lands on the truth, well within its standard error
        assert e["estimate"] == pytest.approx(true, rel=1e-4) and abs(e["estimate"] - true) < 0.01 * e["se"]
        assert 0 < e["se"] < 0.3 * true and e["se_total"] == e["se"] and np.isnan(e["se_seeds"])  # one seed
        assert (e["uncalibrated"], e["start"]) == (DEFAULTS[key], pytest.approx(DEFAULTS[key], rel=1e-12))
        assert e["searched"] == "log" and e[f"corr_{key}"] == pytest.approx(1.0)
    assert (est.loc[:, "low"].tolist(), est.loc[:, "high"].tolist()) == ([1e8, 2e7], [3e8, 6e7])
    assert est.loc["subgrade.stiffness_N_m2", "corr_fastener.stiffness_N_m"] == \
        est.loc["fastener.stiffness_N_m", "corr_subgrade.stiffness_N_m2"]
    units = read_units(cal / "estimates.parquet")
    assert all(units.values()) and units["corr_fastener.stiffness_N_m"] == "-"
    assert est["unit"].tolist() == ["N/m2", "N/m"]
    meta = read_metadata(cal / "estimates.parquet")
    assert meta["kind"] == "calibration_estimates"
    m = meta["calibration"]
    assert m["dof"] == 2 and m["chi2"] < 1e-6 and m["chi2_dof"] == m["chi2"] / 2 and m["seeds"] == [0]
    assert m["targets"] == str(calibration_runs["targets"]) and m["targets_hash"] == targets_hash(
        calibration_runs["targets"])
    assert len(m["history"]) == m["evaluations"] and not any("wall_s" in h for h in m["history"])
    # the job's log: one line per evaluation
    log = (d / "logs/calibration/calibrate.log").read_text()
    assert len(re.findall(r"^vtdaf: calibration evaluation \d+", log, flags=re.M)) == m["evaluations"]
    from vtdaf.figures.common import is_blank

    assert not is_blank(cal / "targets.png")


@needs_snakemake
@pytest.mark.workflow
def test_the_overlay_stacks_to_the_estimates(calibration_runs):
    cal = calibration_runs["2"] / "results/calibration"
    overlay = cal / "overlay.yaml"
    text = overlay.read_text()
    assert targets_hash(calibration_runs["targets"]) in text and "seeds: [0]" in text
    assert text.startswith("# Calibrated overlay written by `snakemake calibration`")
    assert set(yaml.safe_load(text)) == {"subgrade", "fastener"}
    cfg = load_config(ROOT / "config.yaml", overlays=[*calibration_runs["overlays"], overlay])
    est = pd.read_parquet(cal / "estimates.parquet").set_index("key")["estimate"]
    assert cfg.subgrade.stiffness_N_m2 == est["subgrade.stiffness_N_m2"]
    assert cfg.fastener.stiffness_N_m == est["fastener.stiffness_N_m"]
    assert cfg.config_hash() == read_metadata(cal / "estimates.parquet")["calibration"]["calibrated_config_hash"]


@needs_snakemake
@pytest.mark.workflow
def test_the_residual_table_holds_predict_at_the_overlay_and_at_the_config(calibration_runs):
    cal = calibration_runs["2"] / "results/calibration"
    res = pd.read_parquet(cal / "residuals.parquet")
    assert list(res.columns) == ["row", "target", "quantity", "unit", "speed_kmh", "lam", "profile", "from_m",
                                 "position_m", "value", "sd", "model", "model_uncalibrated", "residual_sd"]
    units = read_units(cal / "residuals.parquet")
    assert all(units.values()) and units["speed_kmh"] == "km/h" and units["position_m"] == "m"
    assert read_metadata(cal / "residuals.parquet")["kind"] == "calibration_residuals"
    targets = read_targets(calibration_runs["targets"])
    assert res["row"].tolist() == [t.row for t in targets] == [2, 3, 4, 5]
    assert res["unit"].tolist() == ["kPa", "mm", "kPa", "mm"] and res["speed_kmh"].tolist() == [300.0, 300, 400, 400]
    assert (res["lam"] == 0.632).all() and res["profile"].isna().all() and (res["position_m"] == 35.0).all()
    assert res["value"].tolist() == [t.value for t in targets] and res["sd"].tolist() == [t.sd for t in targets]
    # the model columns: bit for bit predict() on the calibration's seeds at the overlay's values and at the config's
    overlays = calibration_runs["overlays"]
    np.testing.assert_array_equal(res["model"].to_numpy(), _direct(calibration_runs["targets"], [0], *overlays,
                                                                   cal / "overlay.yaml"))
    np.testing.assert_array_equal(res["model_uncalibrated"].to_numpy(),
                                  _direct(calibration_runs["targets"], [0], *overlays))
    assert res["residual_sd"].tolist() == ((res["model"] - res["value"]) / res["sd"]).tolist()
    # the uncalibrated model misses the displacements by several sd, the calibrated one meets every target
    assert (np.abs(res["residual_sd"]) < 1e-3).all() and (res["model_uncalibrated"] / res["value"]).iloc[1] > 1.1
    csv = pd.read_csv(cal / "residuals.csv")
    assert list(csv.columns) == list(res.columns) and np.array_equal(csv["model"], res["model"])


@needs_snakemake
@pytest.mark.workflow
def test_j1_and_j2_write_identical_calibration_files(calibration_runs):
    a, b = (calibration_runs[j] / "results/calibration" for j in ("2", "1"))
    assert sorted(p.name for p in b.iterdir()) == OUTPUTS
    differ = [name for name in OUTPUTS if (a / name).read_bytes() != (b / name).read_bytes()]
    assert not differ


@needs_snakemake
@pytest.mark.workflow
def test_the_default_target_runs_no_calibration_rule(tmp_path):
    r = snakemake("--directory", str(tmp_path), "-n", "--quiet", "rules")
    assert r.returncode == 0, r.stderr[-3000:]
    counts = _counts(r)
    assert counts["dynamics"] == "121" and counts["all"] == "1"
    assert not [rule for rule in counts if rule in CAL_RULES], counts
    # the calibration target on the default config: its two jobs and the target, no stage of the grid
    r = snakemake("calibration", "--directory", str(tmp_path), "-n", "--quiet", "rules")
    assert r.returncode == 0, r.stderr[-3000:]
    counts = _counts(r)
    assert counts == {"calibrate": "1", "calibration": "1", "fig_calibration": "1", "total": "3"}, counts


@needs_snakemake
@pytest.mark.workflow
def test_calibrated_grid_dry_runs_the_grid_under_the_overlay_elsewhere(calibration_runs, tmp_path):
    d = tmp_path / "run"
    shutil.copytree(calibration_runs["2"], d, symlinks=True)
    overlays = [str(p) for p in calibration_runs["overlays"]]
    r = snakemake("--directory", str(d), "--configfile", *overlays, "-n", "calibrated_grid")
    assert r.returncode == 0, r.stderr[-3000:]
    counts = _counts(r)
    assert counts["calibrated_grid"] == "1" and counts["total"] == "1", counts  # the calibration is up to date
    # the nested run it starts: this workflow's default target with the config as it stands and the overlay over
    # it, in results/calibration/grid (dry: the grid's jobs, none of them under the run's own results/)
    config = _validated(*(yaml.safe_load(Path(p).read_text()) for p in overlays))
    grid_config = vc.calibrated_grid_config(config, ROOT)
    assert grid_config["calibration"]["targets"] == str(calibration_runs["targets"])
    assert grid_config["site"]["records"]["example_line"]["path"] == str(ROOT / "examples/site/example_record.csv")
    directory = d / vc.CALIBRATED_GRID_DIR
    directory.mkdir(parents=True)
    (directory / "grid_config.yaml").write_text(yaml.safe_dump(grid_config))
    overlay = d / "results/calibration/overlay.yaml"
    cmd = vc.calibrated_grid_command(ROOT / "Snakefile", vc.CALIBRATED_GRID_DIR,
                                     [directory / "grid_config.yaml", overlay], 2, extra=["-n", "--quiet", "rules"])
    r = subprocess.run(cmd, capture_output=True, text=True, cwd=d, timeout=300)
    assert r.returncode == 0, r.stderr[-3000:]
    counts = _counts(r)
    assert int(counts["dynamics"]) + int(counts["dynamics_monitored"]) == 132 and counts["all"] == "1", counts
    assert not [rule for rule in counts if rule in CAL_RULES]
    # the nested run's model: the config's with the overlay's values (what the calibration's table names)
    nested = vc.model_config(merge_config(grid_config, yaml.safe_load(overlay.read_text())))
    assert nested.config_hash() == read_metadata(d / "results/calibration/estimates.parquet")["calibration"][
        "calibrated_config_hash"]
    assert sorted(p.name for p in (d / "results").iterdir()) == ["calibration", "run_manifest.json"]
