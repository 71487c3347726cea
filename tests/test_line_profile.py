"""A measured record in: `vtdaf profile`, `vtdaf scenario --profile`, `vtdaf predict --profile`, the
Table 7 measures per km and the stretch a run takes.  The statistics of the λ fit itself are in
test_lambda_fit.py; the reading checks of records.py in test_records.py."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from vtdaf import cli, tables
from vtdaf.inspection import line_profile as lp
from vtdaf.inspection.design import design_daf, load_coefficients
from vtdaf.model.irregularity import generate_profile
from vtdaf.config import load_config, reading_summary

DX = 0.25


def _record(path, length_m=4000.0, lam=0.8, seed=3, x0=0.0, dx=DX, columns=("position_m", "profile_mm"),
            scale=1e3, bump=None):
    x, z = generate_profile(length_m, dx, lam, seed, wavelength_min_m=1.0, wavelength_max_m=200.0)
    if bump is not None:  # (centre [m], height [m]): a 10 m cosine dip, an isolated fault
        c, h = bump
        near = np.abs(x - c) < 5.0
        z = z + np.where(near, -0.5 * h * (1 + np.cos(np.pi * (x - c) / 5.0)), 0.0)
    df = pd.DataFrame({columns[0]: x + x0, columns[1]: z * scale})
    if str(path).endswith(".csv"):
        df.to_csv(path, index=False)
    else:
        df.to_parquet(path)
    return x + x0, z


def _main(capsys, *argv):
    code = cli.main([str(a) for a in argv])
    out, err = capsys.readouterr()
    return code, out, err


@pytest.fixture(scope="module")
def rec4k(tmp_path_factory):
    p = tmp_path_factory.mktemp("rec") / "line.csv"
    x, z = _record(p)
    return p, x, z


def test_profile_json_has_lambda_interval_bands_windows(rec4k, capsys):
    p, _, _ = rec4k
    code, out, err = _main(capsys, "profile", p, "--json", "--set", "inspection.samples=5")
    assert code == 0
    d = json.loads(out)
    # which config it used, in the JSON and on stderr (./config.yaml when the test runs in the checkout)
    file = "config.yaml" if Path("config.yaml").exists() else None
    cfg = load_config(file, overrides={"inspection": {"samples": 5}})
    assert d["config"] == {"file": file, "overlays": [], "set": ["inspection.samples=5"], "hash": cfg.config_hash(),
                           "reading": reading_summary(cfg)}
    assert f"vtdaf: config {file or '(built-in defaults)'} --set inspection.samples=5 [{cfg.config_hash()}]" in err
    assert d["lam_ci"][0] < d["lam"] < d["lam_ci"][1]
    assert abs(d["lam"] - 0.8) < 0.02 and d["lam_ci"][0] < 0.8 < d["lam_ci"][1]
    assert d["band_m"] == [1.0, 200.0]
    assert [b["wavelength_min_m"] for b in d["bands"]] == [1, 2, 4, 8, 16, 32, 64, 128]
    assert len(d["windows"]) == 4 and d["windows"][0]["start_m"] == 0.0 and d["windows"][-1]["end_m"] == 4000.0
    assert all(w["lam_low"] < 0.8 + 0.03 and w["lam_high"] > 0.8 - 0.03 for w in d["windows"])
    assert len(d["per_km"]) == 4 and len(d["classes"]) == 10
    assert d["shape_test"]["dof"] == 7 and 0.0 <= d["shape_test"]["p_value"] <= 1.0
    # the record's λ at the 5 % level is of Table 3's shape (it was generated so)
    assert d["shape_test"]["p_value"] > 0.01


def test_per_km_maxima_against_a_slow_mid_chord_offset(rec4k):
    p, x, z = rec4k
    cfg = load_config(None)
    from vtdaf.inspection.records import read_record

    rec = read_record(p)
    per = lp.maxima_per_length(rec, cfg)
    half = 20  # 5 m at 0.25 m
    for km in range(4):
        worst = 0.0
        for i in range(half, z.size - half):
            if km * 1000.0 <= x[i] < (km + 1) * 1000.0 or (km == 3 and x[i] == 4000.0):
                worst = max(worst, abs(z[i] - 0.5 * (z[i - half] + z[i + half])))
        assert per["mco10_max_mm"][km] == pytest.approx(1e3 * worst, rel=1e-9)
    classes = lp.management_classes(per)
    for row in classes:
        col = per[f"{row['measure']}_max_mm"]
        assert row["stretches_meeting"] == int(np.sum(col <= row["value_mm"]))
        assert row["worst_mm"] == pytest.approx(float(np.max(col)))


def test_a_dip_shows_in_its_kilometre_and_its_class(tmp_path, capsys):
    p = tmp_path / "dip.csv"
    _record(p, lam=0.5, bump=(2500.0, 0.012))  # a 12 mm dip 10 m long in km 3
    code, out, _ = _main(capsys, "profile", p, "--json")
    d = json.loads(out)
    mco = [k["mco10_max_mm"] for k in d["per_km"]]
    assert np.argmax(mco) == 2 and mco[2] > 7.0 and max(mco[:2] + mco[3:]) < 4.0
    regular = next(c for c in d["classes"] if c["measure"] == "mco10" and c["value_mm"] == 4.0)
    assert regular["stretches_meeting"] == 3 and regular["stretches"] == 4 and not regular["meets"]


def test_profile_out_writes_tables_with_units_and_a_figure(rec4k, tmp_path, capsys):
    from vtdaf.figures.common import is_blank
    from vtdaf.io import read_metadata, read_table, read_units

    p, _, _ = rec4k
    code, out, err = _main(capsys, "profile", p, "--out", tmp_path / "o", "--window-m", 500, "--step-m", 250)
    assert code == 0 and "lambda" in out
    win = read_table(tmp_path / "o" / "line_windows.parquet", tables.RECORD_WINDOWS)
    assert len(win) == 15 and np.allclose(np.diff(win["start_m"]), 250.0)
    assert read_units(tmp_path / "o" / "line_windows.parquet")["lam"] == "-"
    bands = read_table(tmp_path / "o" / "line_bands.parquet")
    assert bands["band"].tolist()[0] == "whole" and len(bands) == 9
    assert read_metadata(tmp_path / "o" / "line_psd.parquet")["record"]["band_m"] == [1.0, 200.0]
    assert read_units(tmp_path / "o" / "line_per_km.parquet")["mco10_max_mm"] == "mm"
    assert not is_blank(tmp_path / "o" / "line_profile.png")


def test_band_and_second_rail(tmp_path, capsys):
    p = tmp_path / "two.parquet"
    x, z = generate_profile(2000.0, DX, 0.7, 5, wavelength_min_m=1.0, wavelength_max_m=200.0)
    _, z2 = generate_profile(2000.0, DX, 0.7, 6, wavelength_min_m=1.0, wavelength_max_m=200.0)
    pd.DataFrame({"position_m": x, "left_mm": z * 1e3, "right_mm": z2 * 1e3}).to_parquet(p)
    _, out, _ = _main(capsys, "profile", p, "--z-column", "left_mm", "--json")
    left = json.loads(out)
    _, out, _ = _main(capsys, "profile", p, "--z-column", "right_mm", "--second-z-column", "left_mm",
                      "--rails", "second", "--json")
    assert json.loads(out)["lam"] == left["lam"]
    _, out, _ = _main(capsys, "profile", p, "--z-column", "left_mm", "--second-z-column", "right_mm", "--json",
                      "--band", 1.5, 120)
    avg = json.loads(out)
    assert avg["band_m"] == [1.5, 120.0]
    # two independent rails of the same λ averaged: half the variance, so the scale s halves
    s_avg = -np.log1p(-avg["lam"])
    assert 0.4 < s_avg / -np.log1p(-0.7) < 0.6
    assert any("averaged" in n for n in avg["notes"])


@pytest.mark.parametrize("case, fragment", [
    ("decreasing", "positions must increase"),
    ("uneven", "spacing not uniform"),
    ("gap", "a gap of"),
    ("metres_as_mm", "is it in metres"),
    ("mm_as_metres", "is it in millimetres"),
    ("short", "twice the longest wavelength"),
    ("column", "no column 'profile_mm'"),
    ("band", "0 < LOW < HIGH"),
])
def test_bad_records_exit_2_with_one_message_and_write_nothing(tmp_path, capsys, case, fragment):
    x = DX * np.arange(4001)
    _, z = generate_profile(1000.0, DX, 0.6, 1, wavelength_min_m=1.0, wavelength_max_m=200.0)
    cols = {"position_m": x, "profile_mm": z * 1e3}
    extra = []
    if case == "decreasing":
        cols["position_m"] = x.copy()
        cols["position_m"][100] = cols["position_m"][99]
    elif case == "uneven":
        cols["position_m"] = x + np.where(np.arange(x.size) % 2, 0.02, 0.0)
    elif case == "gap":
        cols["profile_mm"] = cols["profile_mm"].copy()
        cols["profile_mm"][1000:1010] = np.nan  # 2.75 m without values
    elif case == "metres_as_mm":
        cols["profile_mm"] = z * 1e-3
    elif case == "mm_as_metres":
        extra = ["--unit", "m"]
    elif case == "short":
        cols = {k: v[:1200] for k, v in cols.items()}
    elif case == "column":
        cols = {"position_m": x, "level_mm": z * 1e3}
    elif case == "band":
        extra = ["--band", 120, 1.5]
    p = tmp_path / "bad.csv"
    pd.DataFrame(cols).to_csv(p, index=False)
    code, out, err = _main(capsys, "profile", p, "--out", tmp_path / "out", *extra)
    assert code == 2
    assert err.count("vtdaf: error:") == 1 and fragment in err, err
    assert not (tmp_path / "out").exists()


def test_a_short_gap_is_bridged_and_reported(tmp_path, capsys):
    x = DX * np.arange(4001)
    _, z = generate_profile(1000.0, DX, 0.6, 1, wavelength_min_m=1.0, wavelength_max_m=200.0)
    zz = z * 1e3
    zz[2000:2002] = np.nan
    p = tmp_path / "gap.csv"
    pd.DataFrame({"position_m": x, "profile_mm": zz}).to_csv(p, index=False)
    code, out, err = _main(capsys, "profile", p, "--json")
    assert code == 0 and "gap of 0.75 m at 499.75 m bridged" in err


def test_scenario_over_a_record_in_metres_unfiltered_is_todays_scenario_bit_for_bit(tmp_path, capsys):
    cfg = load_config(None)
    ir = cfg.irregularity
    from vtdaf.model.irregularity import spectrum_options

    # the profile `vtdaf scenario --lam 0.632 --seed 0` runs when one period of 1000 m is generated
    x, eta = generate_profile(1000.0, ir.dx_m, 0.632, 0, **spectrum_options(ir))
    rec = tmp_path / "generated.parquet"
    pd.DataFrame({"position_m": x, "profile_m": eta}).to_parquet(rec)
    code, out, _ = _main(capsys, "scenario", "--speed", 400, "--lam", 0.632, "--seed", 0, "--set",
                         "irregularity.generation_length_m=1000", "--out", tmp_path / "a", "--json")
    assert code == 0
    today = json.loads(out.strip().splitlines()[-1])
    code, out, err = _main(capsys, "scenario", "--speed", 400, "--profile", rec, "--unit", "m", "--z-column",
                           "profile_m", "--no-filter", "--out", tmp_path / "b", "--json")
    assert code == 0, err
    over = json.loads(out.strip().splitlines()[-1])
    a = pd.read_parquet(tmp_path / "a" / "daf" / "v400_lam0.632_s0.parquet")
    b = pd.read_parquet(tmp_path / "b" / "daf" / "v400_generated_x0.parquet")
    assert np.array_equal(a["daf"].to_numpy(), b["daf"].to_numpy())
    assert np.array_equal(a["sigma_d_Pa"].to_numpy(), b["sigma_d_Pa"].to_numpy())
    for k in ("mu", "beta", "n", "stress_max_kPa"):
        assert over[k] == today[k]
    assert (b["seed"] == -1).all() and over["lam_ci"][0] < 0.632 < over["lam_ci"][1]


def test_stretch_for_model_slices_or_interpolates():
    """On the record's grid: its samples.  Finer: band-limited interpolation, which on the record's samples
    gives the samples and in between the sine itself (the closed form) to 3e-5 of its amplitude, where a
    linear one is off by up to h²/8 |z''| = 1.6e-4.  (This test asserted the linear midway values before the
    interpolation became band-limited.)"""
    x = 100.0 + DX * np.arange(2001)
    z = np.sin(x / 7.0)
    same = lp.stretch_for_model(z, x, DX, 150.0, 306.18, DX)
    assert same.size == 1226 and np.array_equal(same, z[200:1426])
    fine = lp.stretch_for_model(z, x, DX, 150.0, 306.18, 0.025)
    assert fine.size == 12249
    assert np.array_equal(fine[::10], z[200:200 + 1225])  # on the record's samples: the samples
    xq = 150.0 + 0.025 * np.arange(12249)
    assert np.max(np.abs(fine - np.sin(xq / 7.0))) < 3e-5
    assert np.max(np.abs(np.interp(xq, x, z) - np.sin(xq / 7.0))) > 1.5e-4  # what linear would give
    with pytest.raises(ValueError, match="--from-m 500"):
        lp.stretch_for_model(z, x, DX, 500.0, 306.18, DX)


def test_predict_from_a_record_gives_phi_at_lambda_and_interval_ends(rec4k, capsys):
    p, _, _ = rec4k
    # the whole band's λ (the default reading is λ at the speed, tests/test_effective_lambda.py)
    code, out, err = _main(capsys, "predict", "--profile", p, "--speed", 350, "--p", 0.95, "--coefficients",
                           "paper", "--json", "--lambda-reading", "whole")
    assert code == 0
    d = json.loads(out)
    coef = load_coefficients("paper")
    for lam, phi in ((d["lam"], d["phi"]), (d["lam_ci"][0], d["phi_ci"][0]), (d["lam_ci"][1], d["phi_ci"][1])):
        assert phi == design_daf([350.0], 0.95, coef, lam=lam).records[0]["phi"]
    assert d["phi_ci"][0] < d["phi"] < d["phi_ci"][1]
    assert d["extrapolated"] is False and "warning" not in err


def test_predict_warns_beyond_the_fitted_lambda_range(tmp_path, capsys):
    p = tmp_path / "rough.csv"
    _record(p, length_m=3000.0, lam=0.995, seed=1)
    code, out, err = _main(capsys, "predict", "--profile", p, "--speed", 300, "--coefficients", "paper", "--json",
                           "--lambda-reading", "whole")
    assert code == 0
    d = json.loads(out)
    assert d["lam"] > 0.99 and d["extrapolated"] is True
    assert "beyond the lambda range the predictor was fitted on" in err and d["warnings"]


def test_lambda_is_the_level_of_the_configs_reading(rec4k, capsys):
    """λ is the Eq. 7 level of whichever spectrum reading the config uses: read as the median (mean = Table 3
    / ln 2), the same record's scale s is ln 2 times the scale under the mean reading, ordinate for ordinate."""
    p, _, _ = rec4k
    _, out, _ = _main(capsys, "profile", p, "--json")
    mean = json.loads(out)
    _, out, _ = _main(capsys, "profile", p, "--json", "--set", "irregularity.spectrum_statistic=median")
    median = json.loads(out)
    s_mean, s_median = (-np.log1p(-d["lam"]) for d in (mean, median))
    assert s_median / s_mean == pytest.approx(np.log(2.0), rel=1e-12)
    for a, b in zip(mean["bands"], median["bands"]):
        assert b["scale"] / a["scale"] == pytest.approx(np.log(2.0), rel=1e-12)


def test_the_help_example_runs_on_the_shipped_record(monkeypatch, capsys):
    """`vtdaf profile --help` ends with `vtdaf profile examples/site/example_record.csv`: it runs from the
    repository's root, and finds the record's two halves (λ = 0.6, then 0.95: examples/site/make_record.py)."""
    import shlex
    from pathlib import Path

    root = Path(__file__).resolve().parents[1]
    monkeypatch.chdir(root)
    line = cli.EXAMPLES["profile"].splitlines()[1].split("vtdaf ", 1)[1]
    code, out, _ = _main(capsys, *shlex.split(line), "--json")
    assert code == 0
    km = [w["lam"] for w in json.loads(out)["windows"]]
    assert len(km) == 3 and 0.55 < km[0] < 0.65 and 0.93 < km[2] < 0.97


def test_a_short_record_in_a_narrow_band_reports_what_it_cannot_say(tmp_path, capsys):
    """200 m in 1.5-42 m: no 300 m chord fits (its maxima and classes are null in the JSON, not NaN), and in
    50-60 m no two octaves hold ordinates (the shape test is 'not tested', not failed)."""
    p = tmp_path / "short.csv"
    _record(p, length_m=200.0, lam=0.6)
    code, out, err = _main(capsys, "profile", p, "--band", 1.5, 42, "--json", "--out", tmp_path / "o")
    assert code == 0, err
    d = json.loads(out)
    assert all(k["mcr150_300_max_mm"] is None for k in d["per_km"])
    assert next(c for c in d["classes"] if c["measure"] == "mcr150_300")["worst_mm"] is None
    assert (tmp_path / "o" / "short_windows.parquet").exists()
    code, out, _ = _main(capsys, "profile", p, "--band", 50, 60)
    assert code == 0 and "shape   not tested" in out
    code, _, err = _main(capsys, "profile", p, "--band", 5, 0)
    assert code == 2 and "--band LOW HIGH must have 0 < LOW < HIGH" in err
