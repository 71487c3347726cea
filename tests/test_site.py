"""Your own line: config `site`, vtdaf.inspection.site and the `site` target of the workflow.

The config's site section is refused key by key with one line; the shipped example record is what its script
makes; the stretches of a record lie where the config puts them and their λ finds the record's own; a small
`snakemake -j2 site` run (tests/site_small.yaml: the 68 m track, one speed, three stretches, the paper's
coefficients) writes tables whose numbers are the library's: the DAF sample of a stretch is bit for bit
`run_on_profile` over `stretch_for_model` of the record, the predictor column is `design_daf` at the table's
λ; -j1 gives the same bytes, and the default target `all` runs none of it.
"""

import os
import re
import subprocess
import sys
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
import yaml

from vtdaf import config as vc
from vtdaf.inspection import site
from vtdaf.io import read_metadata, read_units
from vtdaf.model.params import ConfigError
from vtdaf.config import load_config

from workflow_helpers import SCHEMA, merge_config, needs_snakemake, snakemake

ROOT = Path(__file__).resolve().parents[1]
SMALL = ROOT / "tests" / "site_small.yaml"
RECORD = ROOT / "examples/site/example_record.csv"

# what examples/site/make_record.py writes: λ = 0.6 up to 1450 m, 0.95 from 1550 m
LAM_FIRST, LAM_SECOND, JOIN_FROM_M, JOIN_TO_M = 0.6, 0.95, 1450.0, 1550.0






def _validated(over: dict) -> dict:
    config = merge_config(yaml.safe_load((ROOT / "config.yaml").read_text()), over)
    vc.validate_config(config, SCHEMA, basedir=ROOT)
    return config


# --- the config -----------------------------------------------------------------------------------------

def test_the_default_site_section_validates_with_its_defaults_filled_in(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)  # the example's relative path resolves in the workflow's directory
    config = _validated({})
    entry = config["site"]["records"]["example_line"]
    assert entry == {"path": "examples/site/example_record.csv", "x_column": "position_m", "z_column": "profile_mm",
                     "unit": "mm", "band_m": None, "filter": True, "second_z_column": None,
                     "recording_filter": "none", "short_record": None}
    assert config["site"]["short_waves"] == {"enabled": False, "level": "octave", "realisations": 1, "seed": 0}
    assert vc.site_path(entry["path"], ROOT) == str(ROOT / entry["path"])
    assert vc.site_records(config) == ["example_line"]
    assert config["site"]["speeds_kmh"] == [250, 350] and config["site"]["coefficients"] == "fitted"
    # a record given only by its path gets every default
    config = _validated({"site": {"records": {"other": {"path": str(RECORD)}}, "run": ["other"]}})
    assert config["site"]["records"]["other"]["unit"] == "mm" and vc.site_records(config) == ["other"]
    # the model sections are what they are without the site section (load_config passes it over)
    assert vc.model_config(config).config_hash() == load_config(ROOT / "config.yaml").config_hash()


@pytest.mark.parametrize("over, key, words", [
    ({"site": {"stretch_spacng_m": 500.0}}, "site.stretch_spacng_m", "unknown config key"),
    ({"site": {"records": {"example_line": {"colum": "x"}}}}, "site.records.example_line.colum", "unknown config key"),
    ({"site": {"records": {"nowhere": {"path": "examples/site/no_such_record.csv"}}}}, "site.records.nowhere.path",
     "no such file"),
    ({"site": {"records": {"bad/name": {"path": str(RECORD)}}}}, "site.records", "does not match"),
    ({"site": {"records": {"example_line": {"unit": "cm"}}}}, "site.records.example_line.unit", "not one of"),
    ({"site": {"records": {"example_line": {"band_m": [120.0, 1.5]}}}}, "site.records.example_line.band_m",
     "0 < short < long"),
    ({"site": {"stretch_spacing_m": -500.0}}, "site.stretch_spacing_m", "less than or equal to the minimum of 0"),
    ({"site": {"window_m": 0.0}}, "site.window_m", "less than or equal to the minimum of 0"),
    ({"site": {"p": 1.0}}, "site.p", "greater than or equal to the maximum of 1"),
    ({"site": {"p": 0.0}}, "site.p", "less than or equal to the minimum of 0"),
    ({"site": {"speeds_kmh": [350, 0]}}, "site.speeds_kmh", "less than or equal to the minimum of 0"),
    ({"site": {"speeds_kmh": [-250]}}, "site.speeds_kmh", "less than or equal to the minimum of 0"),
    ({"site": {"speeds_kmh": [350, 350.0]}}, "site.speeds_kmh", "duplicate"),
    ({"site": {"coefficients": "fited"}}, "site.coefficients", "allowed: fitted, paper"),
    ({"site": {"coefficients": "no_such_coefficients.parquet"}}, "site.coefficients", "no such file"),
    ({"site": {"run": ["elsewhere"]}}, "site.run", "not a record"),
    ({"site": {"short_waves": {"realisations": 0}}}, "site.short_waves.realisations", "less than the minimum of 1"),
    ({"site": {"short_waves": {"level": 1.0}}}, "site.short_waves.level", "is not valid"),
    ({"site": {"short_waves": {"levle": "octave"}}}, "site.short_waves.levle", "unknown config key"),
    ({"site": {"records": {"example_line": {"recording_filter": "chebyshev"}}}},
     "site.records.example_line.recording_filter", "does not match"),
    ({"site": {"records": {"example_line": {"short_record": {"path": "nowhere.csv", "band_m": [0.01, 1.5]}}}}},
     "site.records.example_line.short_record.path", "no such file"),
])
def test_a_bad_site_section_is_refused_naming_the_key(tmp_path, monkeypatch, over, key, words):
    monkeypatch.chdir(tmp_path)
    with pytest.raises(ConfigError) as err:
        _validated(over)
    msg = str(err.value)
    assert "\n" not in msg and key in msg and words in msg, msg


@needs_snakemake
@pytest.mark.workflow
def test_the_workflow_stops_on_a_bad_site_section_with_one_line(tmp_path):
    bad = tmp_path / "bad.yaml"
    bad.write_text(yaml.safe_dump({"site": {"records": {"example_line": {"path": "nowhere.csv"}}}}))
    r = snakemake("-n", "--configfile", str(bad), cwd=tmp_path)
    assert r.returncode != 0
    lines = [ln for ln in r.stderr.splitlines() if "vtdaf config error" in ln]
    assert len(lines) == 1 and "site.records.example_line.path: no such file nowhere.csv" in lines[0], r.stderr


# --- the example record ---------------------------------------------------------------------------------

def test_the_shipped_record_is_what_its_script_writes(tmp_path):
    out = tmp_path / "record.csv"
    r = subprocess.run([sys.executable, str(ROOT / "examples/site/make_record.py"), str(out)], capture_output=True,
                       text=True, timeout=120)
    assert r.returncode == 0, r.stderr
    assert out.read_bytes() == RECORD.read_bytes()
    assert RECORD.stat().st_size < 400_000
    df = pd.read_csv(RECORD)
    assert list(df.columns) == ["position_m", "profile_mm"] and len(df) == 12001
    assert np.array_equal(df["position_m"].to_numpy(), 0.25 * np.arange(12001))
    # the two halves' rms in the ratio of their spectra's scales (Eq. 7), the record in millimetres
    first = df.loc[df["position_m"] < JOIN_FROM_M, "profile_mm"].std()
    second = df.loc[df["position_m"] > JOIN_TO_M, "profile_mm"].std()
    assert 0.5 < first < 3.0 and second / first == pytest.approx(np.sqrt(np.log(20.0) / np.log(2.5)), rel=0.15)


# --- stretches and their λ -------------------------------------------------------------------------------

@pytest.fixture(scope="module")
def paper_stretches():
    """The default config's stretches of the example record (the paper's 306.18 m track, 500 m apart, λ on
    1000 m windows)."""
    cfg = load_config(ROOT / "config.yaml")
    spec = site.read_site_record(RECORD, site.RecordSettings(), cfg)
    table = site.stretches(spec, spacing_m=500.0, window_m=1000.0, length_m=cfg.track_length_m,
                           dx_m=cfg.irregularity.dx_m)
    return cfg, spec, pd.DataFrame(table)


def test_the_stretches_lie_every_spacing_from_the_record_start_inside_it(paper_stretches):
    from vtdaf.model.simulate import build_model

    cfg, spec, st = paper_stretches
    assert cfg.track_length_m == build_model(cfg).track.length_m == pytest.approx(306.18)
    span = 12248 * 0.025  # ceil(306.18 / 0.025) steps of the model's grid, as a generated profile has them
    assert st["stretch"].tolist() == [0, 1, 2, 3, 4, 5]
    assert np.array_equal(st["from_m"], 500.0 * np.arange(6))  # 2500 + 306.2 <= 3000 < 3000 + 306.2
    assert np.allclose(st["to_m"], st["from_m"] + span, rtol=0, atol=1e-9)
    assert np.allclose(st["centre_m"], st["from_m"] + span / 2, rtol=0, atol=1e-9)
    # windows of 4000 samples (a 1000 m periodogram) about the centre, moved inwards at the ends: the last one
    # ends on the record's last sample
    assert st["window_from_m"].tolist() == [0.0, 153.0, 653.0, 1153.0, 1653.0, 2000.25]
    assert np.array_equal(st["window_to_m"], st["window_from_m"] + 999.75)
    assert (st["band_min_m"] == 1.0).all() and (st["band_max_m"] == 200.0).all() and (st["n_ordinates"] == 996).all()
    assert not st["beyond_fitted_lam"].any()
    # a window longer than the record: the whole record
    whole = site.stretches(spec, spacing_m=500.0, window_m=1.0e4, length_m=cfg.track_length_m,
                           dx_m=cfg.irregularity.dx_m)
    assert set(whole["window_from_m"]) == {0.0} and set(whole["window_to_m"]) == {3000.0}
    assert len(set(whole["lam"])) == 1
    # a record too short for the track, and one that just fits
    with pytest.raises(ValueError, match="no stretch fits"):
        site.stretch_starts(0.0, 300.0, 500.0, 306.18, 0.025)
    assert site.stretch_starts(10.0, 10.0 + span, 500.0, 306.18, 0.025).tolist() == [10.0]
    assert site.stretch_starts(10.0, 1010.0 + span, 500.0, 306.18, 0.025).tolist() == [10.0, 510.0, 1010.0]


def test_each_stretch_finds_the_records_own_lambda(paper_stretches):
    cfg, spec, st = paper_stretches
    first = st[st["window_to_m"] <= JOIN_FROM_M]
    second = st[st["window_from_m"] >= JOIN_TO_M]
    assert len(first) == 2 and len(second) == 2  # the other two windows straddle the join
    for part, lam in ((first, LAM_FIRST), (second, LAM_SECOND)):
        assert np.allclose(part["lam"], lam, atol=0.012), part["lam"].tolist()
        assert ((part["lam_low"] < lam) & (lam < part["lam_high"])).all()  # within its 95 % interval
        # the interval: the exact chi-square one of 996 ordinates (about ±6.5 % in the scale)
        assert np.allclose(part["scale_high"] / part["scale"] - 1, 0.066, atol=0.004)
    straddle = st[(st["window_to_m"] > JOIN_FROM_M) & (st["window_from_m"] < JOIN_TO_M)]
    assert (straddle["lam"] > LAM_FIRST + 0.05).all() and (straddle["lam"] < LAM_SECOND - 0.03).all()
    # as read (no band-limiting: the record is band-limited already) the same to within the intervals
    raw = site.read_site_record(RECORD, site.RecordSettings(filtered=False), cfg)
    raw = pd.DataFrame(site.stretches(raw, spacing_m=500.0, window_m=1000.0, length_m=cfg.track_length_m,
                                      dx_m=cfg.irregularity.dx_m))
    assert np.allclose(raw["lam"], st["lam"], atol=0.002)


def test_the_comparison_flags_an_interval_beyond_the_fitted_grid():
    """comparison(): a stretch whose λ interval reaches beyond 0.99 is flagged; φ at an end of 1 is φ at the
    largest λ below 1, the rule ``vtdaf predict --profile`` keeps (this test asserted NaN there before the site
    and the command shared one design answer, vtdaf.inspection.design.design_at_lambda)."""
    from vtdaf.inspection.design import load_coefficients
    from vtdaf.stats import predictor_curves as pc
    from vtdaf.stats import predictor_distributions as pdist

    st = pd.DataFrame({"stretch": [0, 1], "from_m": [0.0, 500.0], "centre_m": [150.0, 650.0],
                       "lam": [0.6, 0.985], "lam_low": [0.58, 0.98], "lam_high": [0.62, 1.0],
                       "beyond_fitted_lam": [False, True]})
    fits = pd.DataFrame({"stretch": [0, 1], "v_kmh": [350.0, 350.0], "n": [600, 600], "gumbel_lsq_mu": [1.2, 1.4],
                         "gumbel_lsq_beta": [0.1, 0.12], "gumbel_lsq_r2": [0.99, 0.98]})
    table, units = site.comparison(st, fits, 0.95, load_coefficients("paper"))
    assert set(units) == set(table.columns)
    c = pc.PredictorCoefficients.paper()
    assert table["phi"].tolist() == [pytest.approx(pdist.phi(350.0, lam, 0.95, c), rel=1e-15) for lam in (0.6, 0.985)]
    assert table["beyond_fitted_lam"].tolist() == [False, True]
    assert table["phi_high"].iloc[1] == pytest.approx(pdist.phi(350.0, np.nextafter(1.0, 0.0), 0.95, c), rel=1e-15)
    assert table["phi_high"].iloc[1] > table["phi"].iloc[1]
    assert table["realisation"].tolist() == [0, 0] and table["phi_eff"].isna().all()  # no λ for the DAF given
    assert table["daf_design"].iloc[0] == pytest.approx(1.2 + 0.1 * np.log(-1 / np.log(0.95)), rel=1e-15)
    assert not table["speed_outside_fit"].any()


# --- the workflow's site target ---------------------------------------------------------------------------

# Snakemake runs every job with one BLAS thread (OMP_NUM_THREADS and the like = the rule's threads); the model's
# eigen-solutions differ in their last bits with more, so the direct computation below runs as the jobs do.
ONE_THREAD = {k: "1" for k in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS", "NUMBA_NUM_THREADS")}

DIRECT = """
import sys
import numpy as np
from vtdaf.inspection.line_profile import record_spectrum, stretch_for_model
from vtdaf.inspection.records import read_record
from vtdaf.config import load_config
from vtdaf.model.simulate import build_model
from vtdaf.stats.scenario_fit import run_on_profile

config, overlay, record, out = sys.argv[1:5]
from_m, lam, v = (float(a) for a in sys.argv[5:8])
cfg = load_config(config, overlays=[overlay])
model = build_model(cfg)
rec = read_record(record)
eta = stretch_for_model(record_spectrum(rec, cfg).z_m, rec.x_m, rec.dx_m, from_m, model.track.length_m,
                        cfg.irregularity.dx_m)
res = run_on_profile(model, v, eta, label="direct", lam=lam)
res.daf.to_parquet(out)
print(res.fit.mu, res.fit.beta)
"""


def _direct(tmp_path, from_m, lam, v, overlays=(SMALL,)):
    """run_on_profile over stretch_for_model of the record, in a process of one BLAS thread; the DAF table."""
    overlay = tmp_path / "overlay.yaml"
    merged = {}
    for o in overlays:
        merged = merge_config(merged, yaml.safe_load(Path(o).read_text()))
    overlay.write_text(yaml.safe_dump(merged))
    out = tmp_path / "direct.parquet"
    r = subprocess.run([sys.executable, "-c", DIRECT, str(ROOT / "config.yaml"), str(overlay), str(RECORD), str(out),
                        repr(from_m), repr(lam), repr(v)], capture_output=True, text=True, timeout=300,
                       env={**os.environ, **ONE_THREAD})
    assert r.returncode == 0, r.stderr[-3000:]
    return pd.read_parquet(out)


@pytest.fixture(scope="module")
def site_runs(tmp_path_factory):
    """`snakemake -j2 site` on the small config, then the same with -j1 in another directory."""
    out = {}
    for jobs in ("2", "1"):
        d = tmp_path_factory.mktemp(f"site_j{jobs}")
        r = snakemake("--directory", str(d), "--configfile", str(SMALL), "-j", jobs, "site")
        assert r.returncode == 0, r.stderr[-5000:]
        out[jobs] = d
    return out


@needs_snakemake
@pytest.mark.workflow
def test_the_site_target_writes_every_table_with_units(site_runs):
    from vtdaf.figures.common import is_blank

    d = site_runs["2"] / "results/site/example_line"
    names = sorted(str(p.relative_to(d)) for p in d.rglob("*") if p.is_file())
    assert names == ["daf/stretch000_v350.parquet", "daf/stretch001_v350.parquet", "daf/stretch002_v350.parquet",
                     "design_daf.png", "effective.parquet", "fits.parquet", "profiles.parquet", "realisations.parquet",
                     "runs/stretch000_v350.parquet", "runs/stretch001_v350.parquet", "runs/stretch002_v350.parquet",
                     "spread.csv", "spread.parquet", "stretches.parquet", "summary.csv", "summary.parquet"]
    cfg = load_config(ROOT / "config.yaml", overlays=[SMALL])
    kinds = {"stretches.parquet": "site_stretches", "profiles.parquet": "site_profiles", "fits.parquet": "site_fits",
             "summary.parquet": "site_summary", "realisations.parquet": "site_realisations",
             "effective.parquet": "site_effective", "spread.parquet": "site_spread"}
    for p in d.rglob("*.parquet"):
        meta = read_metadata(p)
        assert meta["config_hash"] == cfg.config_hash() and meta["config"] == cfg.to_dict(), p
        assert meta["kind"] == kinds.get(p.name, p.parent.name.replace("runs", "peaks")), p
        assert all(read_units(p).values()), p
    assert read_metadata(d / "stretches.parquet")["site"]["record_path"] == "examples/site/example_record.csv"
    assert read_units(d / "summary.parquet")["v_kmh"] == "km/h" and read_units(d / "stretches.parquet")["from_m"] == "m"
    assert not is_blank(d / "design_daf.png")
    # the grid's stages the site needs (the prepared model, the quasi-static σ0), and no grid run
    res = site_runs["2"] / "results"
    assert (res / "model/prepared.npz").exists() and (res / "reference/quasi_static.parquet").exists()
    assert not (res / "runs").exists() and not (res / "tables").exists()


@needs_snakemake
@pytest.mark.workflow
def test_the_site_tables_hold_the_librarys_numbers(site_runs, tmp_path):
    from vtdaf.inspection.design import design_daf, load_coefficients
    from vtdaf.stats.extremes import fit_gumbel_lsq, gumbel_ppf

    d = site_runs["2"] / "results/site/example_line"
    st = pd.read_parquet(d / "stretches.parquet")
    summary = pd.read_parquet(d / "summary.parquet")
    # 68.04 m stretches 1000 m apart, λ on 800 m windows: two on the λ = 0.6 half, one on the 0.95 half
    assert st["from_m"].tolist() == [0.0, 1000.0, 2000.0]
    assert np.allclose(st["to_m"] - st["from_m"], 2722 * 0.025, rtol=0, atol=1e-9)
    assert st["window_from_m"].tolist() == [0.0, 634.0, 1634.0]
    assert np.allclose(st["lam"], [LAM_FIRST, LAM_FIRST, LAM_SECOND], atol=0.015)
    assert ((st["lam_low"] < [LAM_FIRST, LAM_FIRST, LAM_SECOND]) & ([LAM_FIRST, LAM_FIRST, LAM_SECOND] < st["lam_high"])).all()
    # the profile each stretch ran over: the band-limited record under the model's track
    prof = pd.read_parquet(d / "profiles.parquet")
    assert (prof.groupby("stretch").size() == 2723).all()
    # the DAF sample of the last stretch: bit for bit run_on_profile over stretch_for_model of the record
    row = summary[summary["stretch"] == 2].iloc[0]
    daf = pd.read_parquet(d / "daf/stretch002_v350.parquet")
    direct = _direct(tmp_path, float(row["from_m"]), float(row["lam"]), 350.0)
    pd.testing.assert_frame_equal(daf, direct, check_exact=True)
    assert (daf["seed"] == -1).all() and (daf["lam"] == row["lam"]).all() and len(daf) == row["n"] == 70
    # the fit and the design values: the sample's Gumbel quantile, the predictor at the table's λ and its ends
    fit = fit_gumbel_lsq(daf["daf"].to_numpy())
    assert (row["mu"], row["beta"]) == (fit.mu, fit.beta)
    assert row["daf_design"] == gumbel_ppf(0.95, fit.mu, fit.beta)
    coef = load_coefficients("paper")
    for lam_col, phi_col in (("lam", "phi"), ("lam_low", "phi_low"), ("lam_high", "phi_high")):
        for _, r in summary.iterrows():
            assert r[phi_col] == design_daf([350.0], 0.95, coef, lam=r[lam_col]).records[0]["phi"], (lam_col, r)
    assert np.allclose(summary["rel_diff"], summary["daf_design"] / summary["phi"] - 1, rtol=0, atol=1e-15)
    assert (summary["phi_low"] < summary["phi"]).all() and (summary["phi"] < summary["phi_high"]).all()
    assert summary[["stretch", "lam", "lam_low", "lam_high"]].to_numpy().tolist() == \
        st[["stretch", "lam", "lam_low", "lam_high"]].to_numpy().tolist()
    # the CSV twin holds the same numbers
    csv = pd.read_csv(d / "summary.csv")
    assert np.allclose(csv["phi"], summary["phi"], rtol=1e-15) and list(csv.columns) == list(summary.columns)


@needs_snakemake
@pytest.mark.workflow
def test_j1_and_j2_write_identical_site_tables(site_runs):
    a, b = (site_runs[j] / "results/site" for j in ("2", "1"))
    files = sorted(p.relative_to(a) for p in a.rglob("*") if p.is_file())
    assert len(files) == 16 and files == sorted(p.relative_to(b) for p in b.rglob("*") if p.is_file())
    differ = [str(p) for p in files if (a / p).read_bytes() != (b / p).read_bytes()]
    assert not differ


@needs_snakemake
@pytest.mark.workflow
def test_a_run_5kmh_reference_runs_over_the_same_stretch(site_runs, tmp_path):
    """daf.reference = run_5kmh: σ0 of a stretch's sample is a 5 km/h run over that stretch (rule
    site_reference), the sample again bit for bit run_on_profile's."""
    import shutil

    d = tmp_path / "ref5"
    shutil.copytree(site_runs["2"], d, symlinks=True)
    ref = tmp_path / "ref5.yaml"
    ref.write_text(yaml.safe_dump({"daf": {"reference": "run_5kmh"}}))
    target = "results/site/example_line/daf/stretch000_v350.parquet"
    r = snakemake("--directory", str(d), "--configfile", str(SMALL), str(ref), "-j2", target)
    assert r.returncode == 0, r.stderr[-5000:]
    log = r.stdout + r.stderr
    assert sorted(set(re.findall(r"^(?:local)?(?:rule|checkpoint) (\w+):$", log, flags=re.M))) == \
        ["model", "site_dynamics", "site_reference", "site_stretches"]
    daf = pd.read_parquet(d / target)
    peaks5 = pd.read_parquet(d / "results/site/example_line/reference/stretch000.parquet")
    assert (peaks5["v_kmh"] == 5.0).all()
    idx = daf["fastener"].to_numpy()[daf["bogie"] == "front"]
    assert np.array_equal(daf.loc[daf["bogie"] == "front", "sigma_0_Pa"], peaks5["peak_front_Pa"].to_numpy()[idx])
    st = pd.read_parquet(d / "results/site/example_line/stretches.parquet")
    direct = _direct(tmp_path, 0.0, float(st["lam"].iloc[0]), 350.0, overlays=(SMALL, ref))
    pd.testing.assert_frame_equal(daf, direct, check_exact=True)


@needs_snakemake
@pytest.mark.workflow
def test_the_default_target_runs_no_site_rule(tmp_path):
    r = snakemake("--directory", str(tmp_path), "-n", "--quiet", "rules")
    assert r.returncode == 0, r.stderr[-3000:]
    counts = dict(re.findall(r"^(\w+)\s+(\d+)$", r.stdout + r.stderr, flags=re.M))
    assert counts["dynamics"] == "121" and counts["all"] == "1"
    assert not [rule for rule in counts if rule.startswith("site") or rule == "fig_site"], counts
    # and the site target on the default config: its checkpoint first, on the fitted coefficients of the grid
    r = snakemake("site", "--directory", str(tmp_path), "-n", "--quiet", "rules")
    assert r.returncode == 0, r.stderr[-3000:]
    counts = dict(re.findall(r"^(\w+)\s+(\d+)$", r.stdout + r.stderr, flags=re.M))
    assert counts["site_stretches"] == "1" and counts["normalisation"] == "1" and counts["fig_site"] == "1"


DIRECT_ETA = """
import sys
import numpy as np
from vtdaf.config import load_config
from vtdaf.model.simulate import build_model
from vtdaf.stats.scenario_fit import run_on_profile

config, overlay, eta_file, out = sys.argv[1:5]
lam, v = (float(a) for a in sys.argv[5:7])
cfg = load_config(config, overlays=[overlay])
res = run_on_profile(build_model(cfg), v, np.load(eta_file), label="direct", lam=lam)
res.daf.to_parquet(out)
"""


@pytest.fixture(scope="module")
def completed_site(site_runs, tmp_path_factory):
    """The small site run again with its records completed, two realisations a stretch (a copy of the
    uncompleted run's directory: the model is not made again)."""
    import shutil

    d = tmp_path_factory.mktemp("site_completed") / "run"
    shutil.copytree(site_runs["2"], d, symlinks=True)
    over = d / "completed.yaml"
    over.write_text(yaml.safe_dump({"site": {"short_waves": {"enabled": True, "realisations": 2, "seed": 3}}}))
    r = snakemake("--directory", str(d), "--configfile", str(SMALL), str(over), "-j2", "site")
    assert r.returncode == 0, r.stderr[-5000:]
    return d, over


@needs_snakemake
@pytest.mark.workflow
def test_a_completed_site_runs_every_realisation_and_keeps_the_record(site_runs, completed_site, tmp_path):
    """site.short_waves: every stretch completed twice (stretchNNN_r00, _r01), the record's part of each profile
    the uncompleted run's bit for bit, each run's DAF sample run_on_profile's over record + added part, and the
    spread table the summary's own mean, sd, min and max over the realisations; λ for the DAF beside the
    whole-band λ in the summary."""
    d, over = completed_site
    res = d / "results/site/example_line"
    daf_names = sorted(p.name for p in (res / "daf").iterdir() if "_r" in p.name)  # beside the copied plain run's
    assert daf_names == [f"stretch{k:03d}_r{r:02d}_v350.parquet" for k in range(3) for r in range(2)]
    plain = pd.read_parquet(site_runs["2"] / "results/site/example_line/profiles.parquet")
    prof = pd.read_parquet(res / "profiles.parquet")
    assert (plain["added_m"] == 0).all() and (plain["realisation"] == 0).all()
    for r in (0, 1):
        part = prof[prof["realisation"] == r].reset_index(drop=True)
        assert np.array_equal(part["record_eta_m"], plain["eta_m"])
        assert np.array_equal(part["eta_m"], part["record_eta_m"] + part["added_m"])
        assert (part.groupby("stretch")["added_m"].std() > 0).all()
    runs = pd.read_parquet(res / "realisations.parquet")
    assert runs["seed"].nunique() == 6 and (runs["level"] == "octave").all()
    # one run against the library, in a process of one BLAS thread
    st = pd.read_parquet(res / "stretches.parquet")
    sel = (prof["stretch"] == 2) & (prof["realisation"] == 1)
    np.save(tmp_path / "eta.npy", prof.loc[sel, "eta_m"].to_numpy())
    merged = merge_config(yaml.safe_load(SMALL.read_text()), yaml.safe_load(over.read_text()))
    (tmp_path / "overlay.yaml").write_text(yaml.safe_dump(merged))
    r = subprocess.run([sys.executable, "-c", DIRECT_ETA, str(ROOT / "config.yaml"), str(tmp_path / "overlay.yaml"),
                        str(tmp_path / "eta.npy"), str(tmp_path / "direct.parquet"), repr(float(st["lam"].iloc[2])),
                        "350.0"], capture_output=True, text=True, timeout=300, env={**os.environ, **ONE_THREAD})
    assert r.returncode == 0, r.stderr[-3000:]
    pd.testing.assert_frame_equal(pd.read_parquet(res / "daf/stretch002_r01_v350.parquet"),
                                  pd.read_parquet(tmp_path / "direct.parquet"), check_exact=True)
    summary = pd.read_parquet(res / "summary.parquet")
    spread = pd.read_parquet(res / "spread.parquet")
    assert len(summary) == 6 and len(spread) == 3 and (spread["realisations"] == 2).all()
    g = summary.groupby("stretch")
    assert np.allclose(spread["mu_mean"], g["mu"].mean(), rtol=1e-15)
    assert np.allclose(spread["daf_design_sd"], g["daf_design"].std(ddof=1), rtol=1e-12)
    assert np.array_equal(spread["daf_design_max"], g["daf_design"].max())
    eff = pd.read_parquet(res / "effective.parquet")
    assert np.array_equal(summary.drop_duplicates("stretch")["lam_eff"], eff["lam_eff"])
    assert ((eff["lam_eff_low"] < eff["lam_eff"]) & (eff["lam_eff"] < eff["lam_eff_high"])).all()
    assert np.allclose(eff["weight_measured"] + eff["weight_unmeasured_short"] + eff["weight_unmeasured_long"], 1.0)
