"""λ of management values (paper Table 7): bisection against the closed form, the periodic peak, errors."""

import math

import numpy as np
import pandas as pd
import pytest

from vtdaf import io, paper, tables
from vtdaf.inspection import management as mg
from vtdaf.inspection import track_quality as tq
from vtdaf.model.params import from_dict

# Three short samples keep each bisection to a fraction of a second.
SMALL = from_dict({"inspection": {"samples": 3, "sample_length_m": 400.0}})


def test_paper_rows_name_known_measures_and_behave_as_sqrt_log():
    assert len(paper.TABLE7) == 10
    for name, _, _, value, lam in paper.TABLE7:
        assert name in tq.MEASURES and value > 0 and 0 < lam < 1
    # The paper's own MCO rows: value / sqrt(-ln(1 - lam)) is nearly constant (2.22 ... 2.31 mm).
    c = [v / math.sqrt(-math.log1p(-lam)) for n, _, _, v, lam in paper.TABLE7 if n == "mco10"]
    assert max(c) / min(c) < 1.05


@pytest.mark.parametrize("name, value", [("mco10", 1.2), ("mcr5_30", 2.0), ("bp1.5_120", 3.0), ("mco10", 4.0)])
def test_bisection_on_regenerated_samples_equals_closed_form(name, value):
    # The bisection regenerates the samples at every λ; the closed form uses one statistic at λ_mid and the
    # sqrt(-ln(1 - λ)) law of Eq. 7.  Agreement checks both the bisection and the generator's λ scaling.
    lam = mg.management_lambda(SMALL, name, value)
    ref = mg.statistic_mm(SMALL, name, mg.LAM_MID)
    closed = mg.lambda_from_reference(value, ref)
    assert 1 - lam == pytest.approx(1 - closed, rel=1e-6)
    assert mg.statistic_mm(SMALL, name, lam) == pytest.approx(value, rel=1e-6)


def test_closed_form_values():
    assert mg.lambda_from_reference(2.0, 2.0) == pytest.approx(mg.LAM_MID, abs=1e-15)
    assert mg.lambda_from_reference(2.0 * math.sqrt(math.log(100.0)), 2.0) == pytest.approx(0.99, abs=1e-12)
    with pytest.raises(ValueError, match="beyond lambda < 1"):
        mg.lambda_from_reference(100.0, 1.0)
    with pytest.raises(ValueError, match="> 0 mm"):
        mg.lambda_from_reference(0.0, 1.0)


@pytest.mark.parametrize("name, gain", [
    ("mco10", lambda wl: 1 - math.cos(math.pi * 10.0 / wl)),
    ("bp1.5_42", lambda wl: 1.0 if 1.5 <= wl <= 42 else 0.0),
])
def test_periodic_peak_of_a_sine_is_its_amplitude_times_the_gain(name, gain):
    # One period of 1024 m holding a whole number of sine periods: every chord position sees the sine,
    # including those laid across the period's end, so the peak is A |H| (to the sampling of the peak).
    dx, n = 0.25, 4096
    for periods in (40, 64, 160):
        wl = n * dx / periods
        x = dx * np.arange(n)
        eta = 1e-3 * np.sin(2 * np.pi * x / wl + 0.3)
        expected = 1e-3 * gain(wl)
        assert mg.sample_peak_m(eta, dx, name) == pytest.approx(expected, rel=2e-3, abs=1e-12)


def test_sample_period_and_statistic_choices():
    assert mg.sample_period_m(from_dict()) == pytest.approx(1024.0)
    med = from_dict({"inspection": {"samples": 3, "sample_length_m": 400.0, "statistic": "median_peak"}})
    peaks = [mg.sample_peak_m(e, 0.25, "mco10") * 1e3 for e in mg.sample_profiles(SMALL, mg.LAM_MID)]
    assert mg.statistic_mm(SMALL, "mco10", mg.LAM_MID) == pytest.approx(np.mean(peaks), rel=1e-12)
    assert mg.statistic_mm(med, "mco10", mg.LAM_MID) == pytest.approx(np.median(peaks), rel=1e-12)


def test_errors_name_the_value():
    with pytest.raises(ValueError, match="unknown measure 'mco20'"):
        mg.management_lambda(SMALL, "mco20", 2.0)
    with pytest.raises(ValueError, match="> 0 mm"):
        mg.management_lambda(SMALL, "mco10", -1.0)
    with pytest.raises(ValueError, match="not reached"):
        mg.management_lambda(SMALL, "mco10", 1e3)
    short = from_dict({"inspection": {"samples": 1, "sample_length_m": 100.0}})
    with pytest.raises(ValueError, match="sample_length_m"):
        mg.statistic_mm(short, "mcr150_300", mg.LAM_MID)


def test_table7_columns_and_differences():
    rows = paper.TABLE7[:2] + paper.TABLE7[6:7] + (("mco10", "MCO", "beyond", 1e3, 0.999996),)
    df, units = mg.table7(SMALL, rows=rows)
    assert list(df["measure"]) == ["mco10", "mco10", "bp1.5_42", "mco10"]
    assert list(df["reached"]) == [True, True, True, False] and df["lam"].iloc[3] == 1.0
    assert set(units) == set(df.columns)
    np.testing.assert_allclose(df["lam_difference"], df["lam"] - df["lam_paper"], rtol=0, atol=1e-15)
    # Larger management value of one measure -> larger λ.
    assert df["lam"].iloc[1] > df["lam"].iloc[0]
    # The statistic at the paper's λ follows the same sqrt law from the statistic at λ_mid.
    ratio = np.sqrt(-np.log1p(-df["lam_paper"]))
    np.testing.assert_allclose(df["statistic_at_lam_paper_mm"], df["statistic_at_lam_mid_mm"] * ratio, rtol=1e-9)


def test_predict_lookup_uses_the_table_only_for_the_same_config(tmp_path):
    cfg = SMALL
    df = pd.DataFrame({"measure": ["mco10"], "statistic_at_lam_mid_mm": [2.0]})
    io.write_table(df, tmp_path / "table7.parquet", tables.TABLE7_MANAGEMENT,
                   config_hash=cfg.config_hash())
    got = mg.lambda_of_management_value("mco10", 2.0, cfg, tmp_path / "table7.parquet")
    assert got.lam == pytest.approx(mg.LAM_MID) and "from" in got.source
    other = from_dict({"inspection": {"samples": 2, "sample_length_m": 400.0}})
    got2 = mg.lambda_of_management_value("mco10", 2.0, other, tmp_path / "table7.parquet")
    assert "another configuration" in got2.source
    assert got2.reference_mm == pytest.approx(mg.statistic_mm(other, "mco10", mg.LAM_MID), rel=1e-12)
