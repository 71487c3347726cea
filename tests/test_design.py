"""`vtdaf predict`: each option against the predictor it wraps, the JSON form, warnings and one-line errors."""

import json
import subprocess
import sys

import pytest

from vtdaf import io, tables
from vtdaf.inspection import management as mg
from vtdaf.stats import predictor_curves as pc
from vtdaf.stats import predictor_distributions as pdist
from vtdaf.model.params import from_dict
from vtdaf.config import reading_summary

PAPER = pc.PredictorCoefficients.paper()


def predict(*args, cwd):
    return subprocess.run([sys.executable, "-m", "vtdaf.cli", "predict", *args], capture_output=True, text=True,
                          cwd=cwd)


def json_lines(r):
    assert r.returncode == 0, r.stderr
    return [json.loads(line) for line in r.stdout.splitlines()]


def test_point_lambda_prints_eq25(tmp_path):
    r = predict("--speed", "350", "--lam", "0.9", "--p", "0.95", "--coefficients", "paper", cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    # which config it used: on stderr, and in every JSON record
    assert f"vtdaf: config (built-in defaults) [{from_dict().config_hash()}]" in r.stderr
    (rec,) = json_lines(predict("--speed", "350", "--lam", "0.9", "--coefficients", "paper", "--json", cwd=tmp_path))
    assert rec["config"] == {"file": None, "overlays": [], "set": [], "hash": from_dict().config_hash(),
                             "reading": reading_summary(from_dict())}
    phi = float(pdist.phi(350.0, 0.9, 0.95, PAPER))
    assert f"{phi:.3f}" in r.stdout.splitlines()[-1]
    assert "paper" in r.stdout and "critical speed" in r.stdout
    (rec,) = json_lines(predict("--speed", "350", "--lam", "0.9", "--p", "0.95", "--coefficients", "paper",
                                "--json", cwd=tmp_path))
    assert rec["speed"] == 350 and rec["lam"] == 0.9 and rec["p"] == 0.95
    assert rec["phi"] == pytest.approx(phi, rel=1e-12)
    assert rec["mu"] + rec["beta"] * (-__import__("math").log(-__import__("math").log(0.95))) == \
        pytest.approx(phi, rel=1e-12)


def test_lambda_range_is_eq27_and_total_probability(tmp_path):
    recs = json_lines(predict("--speed", "300", "--speed", "400", "--lam-range", "0.75", "1", "--p", "0.95",
                              "--coefficients", "paper", "--json", cwd=tmp_path))
    assert [r["speed"] for r in recs] == [300, 400]
    for r in recs:
        assert r["lam_range"] == [0.75, 1.0]
        assert r["phi"] == pytest.approx(float(pdist.conditional_quantile(0.95, r["speed"], 0.75, 1.0, PAPER)),
                                         rel=1e-10)
    (tot,) = json_lines(predict("--speed", "400", "--lam-range", "0", "1", "--p", "0.9", "--coefficients", "paper",
                                "--json", cwd=tmp_path))
    assert tot["phi"] == pytest.approx(float(pdist.conditional_quantile(0.9, 400.0, 0.0, 1.0, PAPER)), rel=1e-10)


def test_management_value_converts_to_lambda_first(tmp_path):
    (rec,) = json_lines(predict("--speed", "350", "--management", "mco10=4", "--coefficients", "paper", "--json",
                                cwd=tmp_path))
    cfg = from_dict()
    lam = mg.lambda_from_reference(4.0, mg.statistic_mm(cfg, "mco10", mg.LAM_MID))
    assert rec["management"]["measure"] == "mco10" and rec["management"]["value_mm"] == 4.0
    assert rec["lam"] == pytest.approx(lam, rel=1e-12)
    assert rec["phi"] == pytest.approx(float(pdist.phi(350.0, lam, 0.95, PAPER)), rel=1e-12)


def test_coefficients_default_file_and_missing(tmp_path):
    r = predict("--speed", "350", "--lam", "0.9", cwd=tmp_path)
    assert r.returncode == 2
    assert r.stderr.count("\n") == 1 and "--coefficients paper" in r.stderr and "snakemake" in r.stderr
    # A fit of this workflow's form, as the default path and as a named file (Parquet and JSON).
    coef = pc.PredictorCoefficients(mu_char_high=1.5, mu_char_mid=1.25, beta_char_mid=0.13)
    path = tmp_path / "results" / "tables" / "predictor_coefficients.parquet"
    io.write_table(coef.to_table(), path, tables.PREDICTOR_COEFFICIENTS)
    (json_path := tmp_path / "c.json").write_text(json.dumps(coef.to_dict()))
    expected = float(pdist.phi(350.0, 0.9, 0.95, coef))
    for extra in ([], ["--coefficients", str(path)], ["--coefficients", str(json_path)]):
        (rec,) = json_lines(predict("--speed", "350", "--lam", "0.9", "--json", *extra, cwd=tmp_path))
        assert rec["phi"] == pytest.approx(expected, rel=1e-12)
        assert (extra[1] if extra else "results/tables/predictor_coefficients.parquet") in rec["coefficients"]


def test_warnings_beyond_fitted_range_and_near_critical_speed(tmp_path):
    r = predict("--speed", "600", "--lam", "0.5", "--coefficients", "paper", cwd=tmp_path)
    assert r.returncode == 0 and "outside the range the coefficients were fitted on [0, 500]" in r.stderr
    # A very soft subgrade brings the track's critical speed down to a few hundred km/h.
    r = predict("--speed", "300", "--lam", "0.5", "--coefficients", "paper", "--set", "subgrade.stiffness_N_m2=5e5",
                "--json", cwd=tmp_path)
    (rec,) = json_lines(r)
    assert rec["critical_speed_kmh"] < 300 / 0.7
    assert "of the track's critical speed" in r.stderr
    r = predict("--speed", "300", "--lam", "0.5", "--coefficients", "paper", cwd=tmp_path)
    assert "warning" not in r.stderr


@pytest.mark.parametrize("args, fragment", [
    (["--speed", "350", "--lam", "1.0"], "--lam must lie in [0, 1)"),
    (["--speed", "350", "--lam", "-0.1"], "--lam must lie in [0, 1)"),
    (["--speed", "350", "--lam-range", "0.5", "0.5"], "--lam-range A B needs 0 <= A < B <= 1"),
    (["--speed", "350", "--lam-range", "0.2", "1.2"], "--lam-range A B needs 0 <= A < B <= 1"),
    (["--speed", "350", "--lam", "0.5", "--p", "0"], "--p must lie in the open interval (0, 1)"),
    (["--speed", "350", "--lam", "0.5", "--p", "1"], "--p must lie in the open interval (0, 1)"),
    (["--speed", "-1", "--lam", "0.5"], "--speed must be a finite speed >= 0 km/h"),
    (["--speed", "350", "--management", "mco10"], "--management expects MEASURE=VALUE_MM"),
    (["--speed", "350", "--management", "mco99=4"], "unknown measure 'mco99'"),
    (["--speed", "350", "--management", "mco10=90"], "beyond lambda < 1"),
    (["--speed", "350", "--lam", "0.5", "--coefficients", "nofile.parquet"], "--coefficients: no such file"),
    (["--speed", "350", "--lam", "0.5", "--lam-range", "0", "1"], "not allowed with argument"),
    (["--speed", "350"], "one of the arguments --lam --lam-range --management --profile is required"),
])
def test_bad_input_one_line_exit_2(tmp_path, args, fragment):
    extra = [] if "--coefficients" in args else ["--coefficients", "paper"]
    r = predict(*args, *extra, cwd=tmp_path)
    assert r.returncode == 2
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1 and fragment in lines[0], r.stderr
    assert r.stdout == ""
