"""The sensitivity study: design and variant validation, the tidy table and its summary against the paper
(synthetic frames), and one small real run of `snakemake sensitivity`."""

import copy
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import yaml

from vtdaf import tables
from vtdaf.stats import sensitivity as sens
from vtdaf.io import read_metadata, read_table, read_units
from vtdaf.model.params import ConfigError, defaults

ROOT = Path(__file__).resolve().parents[1]
SNAKEMAKE = str(Path(sys.executable).with_name("snakemake"))
SMALL = ROOT / "tests" / "sensitivity_small.yaml"


def _sens():
    return copy.deepcopy(yaml.safe_load((ROOT / "config.yaml").read_text())["sensitivity"])


# --- design ---------------------------------------------------------------------------------------------


def test_default_design_jobs_and_speeds():
    s = _sens()
    design = sens.variant_design(s, "default")
    jobs = sens.design_jobs(design)
    # λ = 0: one sample; λ = 0.632, 0.99: three samples at every speed, seeds 3-9 only at 400 km/h
    assert len(jobs) == 1 + 10 + 10
    assert sum(len(sp) for _, _, sp in jobs) == 8 + 2 * (3 * 8 + 7)
    assert sens.job_speeds(design, 0.632, 1) == [100.0, 150.0, 200.0, 250.0, 300.0, 350.0, 400.0, 500.0]
    assert sens.job_speeds(design, 0.99, 9) == [400.0]
    assert sens.job_speeds(design, 0.0, 1) == [] and sens.job_speeds(design, 0.632, 10) == []
    # every reading runs the whole design, the costly ones (5 km/h reference, continuous base) included
    for name in s["run"]:
        assert sens.design_jobs(sens.variant_design(s, name)) == jobs, name


def test_default_variants_validate_and_differ():
    s = _sens()
    models = sens.validate(defaults(), s)
    assert list(models) == s["run"]
    assert len({m.config_hash() for m in models.values()}) == len(models)
    combo = sens.variant_config(defaults(), s, "layers_whole_track+psd_two_sided")
    assert combo.track.layer_values == "whole_track" and combo.irregularity.psd_sided == "two"
    assert models["default"].track.layer_values == "per_rail"
    assert models["primary_printed"].vehicle.primary_stiffness_N_m == 1.176e5
    assert models["reference_run_5kmh"].daf.reference == "run_5kmh"


@pytest.mark.parametrize("overrides, words", [
    ({"track": {"layer_value": "per_rail"}}, ["sensitivity.variants.bad", "track.layer_value"]),
    ({"trak": {"n_slabs": 3}}, ["sensitivity.variants.bad", "'trak'"]),
    ({"vehicle": {"primary_stiffness_N_m": -1.0}}, ["sensitivity.variants.bad", "vehicle.primary_stiffness_N_m"]),
    ({"contact": {"hertz_formula": "new"}}, ["sensitivity.variants.bad", "contact.hertz_formula"]),
])
def test_bad_variant_key_is_one_line_naming_variant_and_key(overrides, words):
    s = _sens()
    s["variants"]["bad"] = {"description": "a typo", "overrides": overrides}
    s["run"] = ["default", "bad"]
    with pytest.raises(ConfigError) as exc:
        sens.validate(defaults(), s)
    msg = str(exc.value)
    assert "\n" not in msg and all(w in msg for w in words), msg


def test_run_list_and_combinations_are_checked():
    s = _sens()
    s["run"] = ["default", "nosuch"]
    with pytest.raises(ConfigError, match="sensitivity.run: unknown variant 'nosuch'"):
        sens.validate(defaults(), s)
    s = _sens()
    s["variants"]["c"] = {"description": "x", "combine": ["layers_whole_track", "nosuch"]}
    s["run"] = ["c"]
    with pytest.raises(ConfigError, match="variants.c.combine: unknown variant 'nosuch'"):
        sens.validate(defaults(), s)
    s = _sens()
    for k in range(sens.MAX_COMBINATIONS + 1):
        s["variants"][f"c{k}"] = {"description": "x", "combine": ["layers_whole_track", "primary_printed"]}
    s["run"] = [f"c{k}" for k in range(sens.MAX_COMBINATIONS + 1)]
    with pytest.raises(ConfigError, match="at most 5"):
        sens.validate(defaults(), s)
    s = _sens()
    s["variants"]["x"] = {"description": "x", "overrides": {"track": {"layer_values": "per_rail"}}}
    s["variants"]["c"] = {"description": "x", "combine": ["layers_whole_track", "x"]}
    s["run"] = ["c"]
    with pytest.raises(ConfigError, match="track.layer_values is set to 'whole_track' and 'per_rail'"):
        sens.validate(defaults(), s)
    s = _sens()
    s["variants"]["default"]["design"] = {"lams": [0.0, 1e-7]}
    with pytest.raises(ConfigError, match="variants.default.design: lam 1e-07 has no plain decimal file name"):
        sens.validate(defaults(), s)
    s["variants"]["default"]["design"] = {"speed_kmh": [100]}
    with pytest.raises(ConfigError, match="variants.default.design: unknown key 'speed_kmh'"):
        sens.validate(defaults(), s)


# --- tables (synthetic) -----------------------------------------------------------------------------------


def _synthetic():
    """Two variants; μ = 1 + a·(v/400)²·(1 + λ) + 0.01·seed, β = 0.1·μ - 0.1 + 0.001·seed."""
    rows = []
    for variant, a in (("default", 0.2), ("other", 0.1)):
        for v in (100.0, 400.0):
            for lam in (0.0, 0.632, 0.99):
                for seed in range(1 if lam == 0 else 3):
                    mu = 1 + a * (v / 400) ** 2 * (1 + lam) + 0.01 * seed
                    fit = {"v_kmh": v, "lam": lam, "seed": seed, "n": 70, "mean": mu + 0.01, "sd": 0.05,
                           "gumbel_lsq_mu": mu, "gumbel_lsq_beta": 0.1 * mu - 0.1 + 0.001 * seed,
                           "gumbel_lsq_r2": 0.98}
                    rows.append(sens.run_row(fit, variant, f"{variant} reading"))
    return sens.run_table(rows[::-1])


def test_run_table_is_sorted_tidy_and_refuses_duplicates():
    t = _synthetic()
    assert list(t.columns) == list(tables.SENSITIVITY_RUN.columns)
    assert len(t) == 2 * 2 * 7
    assert list(dict.fromkeys(t["variant"])) == ["other", "default"]  # order of first appearance
    assert t.groupby("variant")[["v_kmh", "lam", "seed"]].apply(
        lambda g: g.equals(g.sort_values(["v_kmh", "lam", "seed"]))).all()
    assert t["seed"].dtype == np.int64
    with pytest.raises(ValueError, match="twice"):
        sens.run_table([t, t.iloc[:1]])


def test_summary_means_sds_and_paper_rows():
    s = sens.summarise(_synthetic())
    assert list(s.columns) == list(tables.SENSITIVITY_SUMMARY.columns)
    d = s[s["variant"] == "default"].set_index(["v_kmh", "lam", "quantity"])
    mu = 1 + 0.2 * 1.632
    r = d.loc[(400.0, 0.632, "mu")]
    assert r["value"] == pytest.approx(mu + 0.01) and r["seed_sd"] == pytest.approx(0.01)
    assert r["n_seeds"] == 3 and r["paper"] == 1.1994
    assert r["rel_diff"] == pytest.approx((mu + 0.01) / 1.1994 - 1)
    assert r["diff"] == pytest.approx(mu + 0.01 - 1.1994)
    assert np.isnan(d.loc[(400.0, 0.0, "mu"), "seed_sd"]) and d.loc[(400.0, 0.0, "mu"), "n_seeds"] == 1
    assert d.loc[(400.0, 0.632, "beta"), "value"] == pytest.approx(0.1 * (mu + 0.01) - 0.1 + 0.001)
    assert d.loc[(100.0, 0.632, "mu"), "target"] == ""
    paper = sens.paper_rows(s)
    for variant in ("default", "other"):
        p = paper[paper["variant"] == variant]
        assert set(p["target"]) >= {w for *_, w in sens.PAPER_TARGETS}
        # + I_mu_v at two λ, + growth with λ, + beta(400, 0.99) against Eq. 24 (the one surface cell value
        # that is no characteristic point), + 9 surface summaries and 2 per-speed rms rows (one speed >= 150)
        assert len(p) == len(sens.PAPER_TARGETS) + 2 + 1 + 1 + 11
    # the surface rows: Eqs. 23-24 with the paper's coefficients, computed here from Eqs. 17-24 by hand
    i_mu_v, i_beta_v = 0.002 * 400 + 0.22, 0.0021 * 400 + 0.17
    eq23 = {lam: 1 + 0.2403 * i_mu_v * (1.08 * (lam - 0.632) + 0.003 * np.exp((lam - 0.632) / 0.07))
            + 0.1994 * i_mu_v for lam in (0.632, 0.99)}
    eq24 = {lam: 0.1187 * i_beta_v * (3.91 * lam - 6.94 * lam ** 2 + 5.09 * lam ** 3) for lam in (0.632, 0.99)}
    b = d.loc[(400.0, 0.99, "beta")]
    assert b["target"] == sens.SURFACE_TARGET and b["paper"] == pytest.approx(eq24[0.99], rel=1e-12)
    mu_means = {lam: 1 + 0.2 * (1 + lam) + 0.01 for lam in (0.632, 0.99)}
    rel = np.array([mu_means[lam] / eq23[lam] - 1 for lam in (0.632, 0.99)])
    summ = s[(s["variant"] == "default") & s["quantity"].str.startswith("surface_")].set_index("quantity")
    assert summ.loc["surface_rms_mu_rel", "value"] == pytest.approx(np.sqrt(np.mean(rel ** 2)), rel=1e-9)
    assert summ.loc["surface_share_mu_within_3pct", "value"] == pytest.approx(np.mean(np.abs(rel) <= 0.03))
    assert summ.loc["surface_worst_mu_rel", "value"] == pytest.approx(rel[np.argmax(np.abs(rel))], rel=1e-9)
    assert summ.loc["surface_worst_mu_rel", "lam"] == [0.632, 0.99][int(np.argmax(np.abs(rel)))]
    assert summ.loc["surface_rms_mu_rel_at_v", "v_kmh"] == 400.0
    assert (summ["n_seeds"].loc[["surface_rms_mu_rel", "surface_rms_beta_rel"]] == 2).all()
    # derived: speed index at 100 km/h and the growth of μ with λ, from the seed means
    i = d.loc[(100.0, 0.99, "I_mu_v")]
    m100, m400 = 1 + 0.2 / 16 * 1.99 + 0.01, 1 + 0.2 * 1.99 + 0.01
    assert i["value"] == pytest.approx((m100 - 1) / (m400 - 1)) and i["paper"] == 0.0
    assert i["diff"] == pytest.approx(i["value"]) and np.isnan(i["rel_diff"])
    g = d.loc[(400.0, 0.99, "mu_growth_lam")]
    assert g["value"] == pytest.approx((0.2 * 1.99 + 0.01) / (0.2 * 1.632 + 0.01))
    assert g["paper"] == pytest.approx(0.4397 / 0.1994)


def test_summary_shows_a_missing_target():
    t = _synthetic()
    t = t[~((t["v_kmh"] == 400.0) & (t["lam"] == 0.99))]
    s = sens.summarise(t)
    r = s[(s["variant"] == "default") & (s["target"] == "Eq. 23 characteristic mu(400, 0.99)")]
    assert len(r) == 1 and np.isnan(r["value"].iloc[0]) and r["n_seeds"].iloc[0] == 0
    assert not (s["quantity"] == "mu_growth_lam").any()


def test_plot_is_not_blank(tmp_path):
    from vtdaf.figures.common import is_blank
    from vtdaf.figures.sensitivity import fig_sensitivity

    path = fig_sensitivity(sens.summarise(_synthetic()), tmp_path / "s.png")
    assert path.exists() and not is_blank(path)


# --- the workflow ---------------------------------------------------------------------------------------


def _snakemake(*args, cwd=ROOT, timeout=300):
    return subprocess.run([SNAKEMAKE, "-s", str(ROOT / "Snakefile"), *args], capture_output=True, text=True,
                          cwd=cwd, timeout=timeout)


needs_snakemake = pytest.mark.skipif(not Path(SNAKEMAKE).exists(), reason="snakemake is not installed")


@needs_snakemake
@pytest.mark.workflow
def test_dry_run_counts_jobs_and_sensitivity_is_not_in_all(tmp_path):
    r = _snakemake("--directory", str(tmp_path), "-n", "--quiet", "rules", "--", "sensitivity")
    assert r.returncode == 0, r.stderr
    import re

    counts = dict(re.findall(r"^(\w+)\s+(\d+)$", r.stdout + r.stderr, flags=re.M))
    # every variant of `run` (13) runs the whole design: 21 jobs (λ, seed) each
    n_run = len(_sens()["run"])
    assert n_run == 13 and counts["sensitivity_run"] == str(n_run * 21) and counts["sensitivity_combine"] == "1"
    r = _snakemake("--directory", str(tmp_path), "-n", "--quiet", "rules")
    assert r.returncode == 0, r.stderr
    assert "sensitivity" not in r.stdout + r.stderr


@needs_snakemake
@pytest.mark.workflow
def test_a_bad_variant_key_stops_the_workflow(tmp_path):
    bad = tmp_path / "bad.yaml"
    bad.write_text(yaml.safe_dump({"sensitivity": {"variants": {"oops": {"description": "x",
                                   "overrides": {"track": {"layer_value": "per_rail"}}}}}}))
    r = _snakemake("--directory", str(tmp_path), "--configfile", str(bad), "-n", "sensitivity")
    assert r.returncode != 0
    assert "vtdaf config error: sensitivity.variants.oops.overrides: unknown config key track.layer_value" \
        in r.stdout + r.stderr


@needs_snakemake
@pytest.mark.workflow
def test_small_sensitivity_run(tmp_path):
    from vtdaf.figures.common import is_blank

    r = _snakemake("--directory", str(tmp_path), "--configfile", str(SMALL), "-j2", "sensitivity")
    assert r.returncode == 0, r.stdout[-3000:] + r.stderr[-3000:]
    res = tmp_path / "results" / "sensitivity"
    t = read_table(res / "sensitivity.parquet", tables.SENSITIVITY)
    assert list(t.columns) == list(tables.SENSITIVITY_RUN.columns)
    assert read_units(res / "sensitivity.parquet")["v_kmh"] == "km/h"
    assert read_metadata(res / "sensitivity.parquet")["config_hash"]
    # per variant: λ = 0 one seed, λ = 0.632 and 0.99 two seeds, at 200 and 400 km/h; seed 2 at (400, 0.632)
    assert len(t) == 2 * (2 * (1 + 2 + 2) + 1)
    assert list(dict.fromkeys(t["variant"])) == ["default", "layers_whole_track"]
    d = t[t["variant"] == "default"]
    assert sorted(d.loc[(d["v_kmh"] == 400) & (d["lam"] == 0.632), "seed"]) == [0, 1, 2]
    assert (t["n"] > 0).all() and t[["mu", "beta", "r2"]].notna().all().all() and (t["mu"] > 0.9).all()
    # the two variants are different models
    a = t[t["variant"] == "default"]["mu"].to_numpy()
    b = t[t["variant"] == "layers_whole_track"]["mu"].to_numpy()
    assert not np.allclose(a, b)
    s = read_table(res / "summary.parquet", tables.SENSITIVITY_SUMMARY)
    paper = sens.paper_rows(s)
    for variant in ("default", "layers_whole_track"):
        p = paper[paper["variant"] == variant].set_index("target")
        for *_, where in sens.PAPER_TARGETS:
            assert np.isfinite(p.loc[where, "value"]) and np.isfinite(p.loc[where, "rel_diff"])
        assert p.loc["Eq. 23 characteristic mu(400, 0.632)", "n_seeds"] == 3
    assert not (tmp_path / "results" / "runs").exists()  # no main-workflow stage was run
    fig = tmp_path / "results" / "figures" / "sensitivity.png"
    assert fig.exists() and not is_blank(fig)
