"""Tests of vtdaf.stats.study, vtdaf.stats.normalisation and vtdaf.stats.comparison on synthetic data with known
answers."""

import numpy as np
import pandas as pd
import pytest

from vtdaf import paper, tables
from vtdaf.stats import predictor_curves as pc
from vtdaf.stats import predictor_distributions as pdist
from vtdaf.stats import comparison, study
from vtdaf.stats.normalisation import (irregularity_index_beta, irregularity_index_mu, normalisation, speed_index_beta,
                                       speed_index_mu)

PAPER = pc.PredictorCoefficients.paper()
V_GRID = np.arange(50.0, 501.0, 50.0)  # the paper's speeds without the 5 km/h reference
LAM_GRID = np.array([0.0, 0.10, 0.25, 0.50, 0.60, 0.632, 0.70, 0.75, 0.80, 0.90, 0.95, 0.99])


def synthetic_grid(v=V_GRID, lam=LAM_GRID, coef=PAPER):
    """μ, β on a (v, λ) grid from Eqs. 23-24 with the given coefficients."""
    vv, ll = (a.ravel() for a in np.meshgrid(v, lam, indexing="ij"))
    return pd.DataFrame({"v_kmh": vv, "lam": ll, "mu": pc.predict_mu(vv, ll, coef),
                         "beta": pc.predict_beta(vv, ll, coef)})


def synthetic_fits(grid, seeds=(0,), n=634):
    """A fit table carrying the grid's μ, β as the Gumbel least-squares parameters."""
    rows = []
    for s in seeds:
        for r in grid.itertuples():
            row = {k: 0.0 for k in tables.FIT.columns}
            row.update(v_kmh=r.v_kmh, lam=r.lam, seed=s, n=n, gumbel_lsq_mu=r.mu, gumbel_lsq_beta=r.beta,
                       gumbel_lsq_r2=0.99, ks_normal_reject=True, ks_gumbel_reject=False)
            rows.append(pd.DataFrame([row]))
    return study.combine_fits(rows)[0]


def gumbel_daf(mu, beta, n, v=400.0, lam=0.632, seed=0):
    rng = np.random.default_rng(seed)
    x = rng.gumbel(mu, beta, n)
    return pd.DataFrame({"v_kmh": v, "lam": lam, "seed": seed, "fastener": np.arange(n), "x_m": np.arange(n) * 0.6,
                         "bogie": "front", "sigma_d_Pa": x * 1e4, "sigma_0_Pa": 1e4, "daf": x})


# =========================================================================== per-scenario fits


def test_fit_scenario_recovers_gumbel_parameters():
    df, units = study.fit_scenario(gumbel_daf(1.2, 0.12, 4000))
    assert len(df) == 1 and list(df.columns) == list(units) == list(tables.FIT.columns)
    r = df.iloc[0]
    assert r["v_kmh"] == 400.0 and r["lam"] == 0.632 and r["seed"] == 0 and r["n"] == 4000
    for prefix in ("gumbel_lsq", "gumbel_mle"):
        assert r[f"{prefix}_mu"] == pytest.approx(1.2, abs=0.01)
        assert r[f"{prefix}_beta"] == pytest.approx(0.12, rel=0.05)
        assert r[f"{prefix}_r2"] > 0.99
    assert r["skew"] == pytest.approx(1.1395, abs=0.25)
    assert r["mean"] == pytest.approx(1.2 + 0.5772 * 0.12, abs=0.01)
    assert r["ks_d_crit_95"] == pytest.approx(1.36 / np.sqrt(4000))
    assert not r["ks_gumbel_reject"] and r["ks_normal_reject"]
    assert r["normal_sse"] > r["gumbel_lsq_sse"]


def test_fit_scenario_rejects_two_scenarios():
    two = pd.concat([gumbel_daf(1.2, 0.1, 50), gumbel_daf(1.2, 0.1, 50, seed=1)])
    with pytest.raises(ValueError, match="one scenario"):
        study.fit_scenario(two)


def test_combine_fits_sorts_and_rejects_duplicates():
    a = study.fit_scenario(gumbel_daf(1.3, 0.1, 200, v=400.0))[0]
    b = study.fit_scenario(gumbel_daf(1.1, 0.1, 200, v=200.0))[0]
    c = study.fit_scenario(gumbel_daf(1.1, 0.1, 200, v=200.0, seed=1))[0]
    df, units = study.combine_fits([a, c, b])
    assert df[["v_kmh", "seed"]].values.tolist() == [[200.0, 0], [200.0, 1], [400.0, 0]]
    assert set(units) == set(df.columns)
    with pytest.raises(ValueError, match="twice"):
        study.combine_fits([a, a])


def test_parameter_grid_means_over_seeds():
    grid = synthetic_grid(v=[200.0, 400.0], lam=[0.632])
    fits = synthetic_fits(grid, seeds=(0, 1))
    fits.loc[fits["seed"] == 1, "gumbel_lsq_mu"] += 0.02
    g = study.parameter_grid(fits)
    assert len(g) == 2 and (g["n_seeds"] == 2).all()
    assert np.allclose(g["mu"], grid["mu"] + 0.01)
    assert set(g.columns) == set(tables.GRID.columns)


# =========================================================================== normalisation


def test_index_definitions():
    assert speed_index_mu(1.1, 1.2) == pytest.approx(0.5)
    assert speed_index_beta(0.06, 0.12) == pytest.approx(0.5)
    assert irregularity_index_mu(1.3, 1.2, 1.4) == pytest.approx(0.5)
    assert irregularity_index_mu(1.2, 1.2, 1.4) == 0.0
    assert irregularity_index_beta(0.05, 0.1) == pytest.approx(0.5)
    np.testing.assert_allclose(speed_index_mu([1.0, 1.2], 1.2), [0.0, 1.0])
    with pytest.raises(ValueError, match="speed_index_mu"):
        speed_index_mu(1.1, 1.0)


@pytest.fixture(scope="module")
def normalised():
    return normalisation(synthetic_fits(synthetic_grid()))


def test_normalisation_recovers_speed_indices(normalised):
    """Eq. 15 divides by I_μv(400) = 0.002·400 + 0.22 = 1.02 of the printed Eq. 17 (not 1), Eq. 16
    by I_βv(400) = 1.01, so the recoverable slopes/intercepts are the printed ones over those."""
    idx, units, reg, reg_units, coef = normalised
    i_mu_400 = float(pc.piecewise_linear(400.0, PAPER.mu_v_breakpoints, PAPER.mu_v_slopes, PAPER.mu_v_intercepts))
    i_beta_400 = float(pc.piecewise_linear(400.0, PAPER.beta_v_breakpoints, PAPER.beta_v_slopes,
                                           PAPER.beta_v_intercepts))
    assert i_mu_400 == pytest.approx(1.02) and i_beta_400 == pytest.approx(1.01)
    np.testing.assert_allclose(coef.mu_v_slopes, np.array(PAPER.mu_v_slopes) / i_mu_400, rtol=1e-9, atol=1e-12)
    np.testing.assert_allclose(coef.mu_v_intercepts, np.array(PAPER.mu_v_intercepts) / i_mu_400, atol=1e-9)
    np.testing.assert_allclose(coef.beta_v_slopes, np.array(PAPER.beta_v_slopes) / i_beta_400, rtol=1e-9)
    np.testing.assert_allclose(coef.beta_v_intercepts, np.array(PAPER.beta_v_intercepts) / i_beta_400, atol=1e-9)
    assert coef.mu_v_breakpoints == (100.0, 300.0) and coef.beta_v_breakpoints == (100.0, 350.0)
    fb = reg[(reg["variant"] == "fitted_breakpoints") & reg["coefficient"].str.startswith("breakpoint")]
    assert fb[fb["equation"] == "Eq. 17"]["value"].tolist() == pytest.approx([100.0, 300.0])
    assert fb[fb["equation"] == "Eq. 18"]["value"].tolist() == pytest.approx([100.0, 350.0])
    # within ~2 % of the printed values, which is the 1.02/1.01 inconsistency of the paper itself
    pb = reg[reg["variant"] == "paper_breakpoints"]
    assert np.allclose(pb["value"], pb["paper_value"], rtol=0.021)
    assert set(idx.columns) == set(units) and set(reg.columns) == set(reg_units)
    assert idx["I_beta_v"][idx["lam"] == 0.0].isna().all()  # β(400, 0) = 0: Eq. 16 undefined


def test_normalisation_recovers_irregularity_indices(normalised):
    """Eq. 20 divides by I_βλ(0.632) of the printed Eq. 22 (0.984, not 1): the cubic comes back
    scaled by it exactly. Eq. 19 shifts by I_μλ(0.632) = 0.003, which the Eq. 21 form cannot
    carry, so only the reconstructed μ is exact to ~1e-3."""
    idx, _, reg, _, coef = normalised
    i_b = float(pc.cubic_through_origin(0.632, PAPER.beta_lam_c1, PAPER.beta_lam_c2, PAPER.beta_lam_c3))
    assert i_b == pytest.approx(0.9840, abs=1e-3)
    np.testing.assert_allclose([coef.beta_lam_c1, coef.beta_lam_c2, coef.beta_lam_c3],
                               np.array([3.91, -6.94, 5.09]) / i_b, rtol=1e-9)
    assert coef.mu_char_high == pytest.approx(float(pc.predict_mu(400.0, 0.99)), abs=1e-12)
    assert coef.mu_char_mid == pytest.approx(float(pc.predict_mu(400.0, 0.632)), abs=1e-12)
    assert coef.beta_char_mid == pytest.approx(float(pc.predict_beta(400.0, 0.632)), abs=1e-12)
    assert coef.mu_lam_c == pytest.approx(0.07, rel=0.05)
    r21 = reg[(reg["equation"] == "Eq. 21") & (reg["coefficient"] == "R2")]["value"].iloc[0]
    assert r21 > 0.9999
    assert (idx.loc[idx["v_kmh"] > 100, "I_mu_lam"].notna()).all()
    v, lam = np.meshgrid([150.0, 250.0, 400.0, 500.0], LAM_GRID)
    np.testing.assert_allclose(pc.predict_mu(v, lam, coef), pc.predict_mu(v, lam, PAPER), atol=1.5e-3)
    np.testing.assert_allclose(pc.predict_beta(v, lam, coef), pc.predict_beta(v, lam, PAPER), atol=1e-12)


def test_normalisation_interpolates_lambda_and_requires_400():
    grid = synthetic_grid(lam=LAM_GRID[LAM_GRID != 0.632])
    idx, *_ = normalisation(grid)
    g = grid[grid["v_kmh"] == 300.0].sort_values("lam")
    expected = np.interp(0.632, g["lam"], g["mu"])
    assert idx.loc[idx["v_kmh"] == 300.0, "mu_0632"].iloc[0] == pytest.approx(expected)
    with pytest.raises(ValueError, match="400 km/h"):
        normalisation(synthetic_grid(v=np.array([50.0, 100.0, 150.0, 200.0, 300.0, 350.0, 450.0, 500.0])))
    with pytest.raises(ValueError, match="0.99"):
        normalisation(synthetic_grid(lam=LAM_GRID[LAM_GRID < 0.95]))


def test_residual_table_zero_on_self_consistent_grid(normalised):
    *_, coef = normalised
    grid = synthetic_grid()
    res, units = comparison.residual_table(grid, coef)
    assert set(res.columns) == set(units)
    r = res.set_index("parameter")
    assert r.loc["mu", "n_points"] == 8 * 12  # v in (100, 500]: 150 ... 500, all 12 λ
    assert r.loc["mu", "v_set_kmh"] == "150;200;250;300;350;400;450;500"
    assert abs(r.loc["mu", "min_residual"]) < 1.5e-3 and abs(r.loc["mu", "max_residual"]) < 1.5e-3
    assert abs(r.loc["beta", "min_residual"]) < 1e-12 and abs(r.loc["beta", "max_residual"]) < 1e-12
    # the paper's own coefficients on their own grid: exactly zero
    res0, _ = comparison.residual_table(grid, PAPER)
    assert np.allclose(res0[["min_residual", "max_residual"]], 0.0, atol=1e-12)


# =========================================================================== Table 9, Fig. 13, comparison


def test_prediction_table_paper_coefficients():
    grid = synthetic_grid(v=np.array([200.0, 300.0, 400.0]))
    dafs = [gumbel_daf(1.2, 0.1, 5000, v=400.0, lam=0.632)]
    df, units = comparison.prediction_table(grid, PAPER, dafs=dafs)
    assert len(df) == 30 and set(df.columns) == set(units)
    for r in df.itertuples():
        key = f"Table 9 prediction v={r.v_kmh:g} lam={r.lam:g} p={r.p:g}"
        assert r.prediction == pytest.approx(paper.COMPARISON_VALUES[key], abs=0.035), key
    have = df["v_kmh"].isin([200.0, 300.0, 400.0])
    np.testing.assert_allclose(df.loc[have, "simulation"], df.loc[have, "prediction"], atol=1e-12)
    assert df.loc[~have, "simulation"].isna().all()
    emp = df[(df["v_kmh"] == 400.0) & (df["lam"] == 0.632)].set_index("p")["empirical"]
    for p in (0.57, 0.75, 0.95):
        assert emp[p] == pytest.approx(1.2 - 0.1 * np.log(-np.log(p)), abs=0.015)
    assert df.loc[df["v_kmh"] != 400.0, "empirical"].isna().all()


def test_conditional_table_paper_coefficients():
    df, units = comparison.conditional_table(PAPER, 400.0)
    assert set(df.columns) == set(units)
    q = df[df["kind"] == "quantile"]
    assert len(q) == 8
    for r in q[q["b"] - q["a"] < 1].itertuples():
        key = f"Fig. 13 p={r.p:g} lam in [{r.a:g},{r.b:g})"
        assert r.daf == pytest.approx(paper.COMPARISON_VALUES[key], abs=0.03), key
    cr = df[df["kind"] == "crossing"].set_index("reference")["p"]
    assert cr["characteristic"] == pytest.approx(0.83, abs=0.005)
    assert cr["model"] == pytest.approx(0.8405, abs=0.002)


def test_paper_comparison_rows_and_paper_column(normalised):
    idx, _, reg, _, coef = normalised
    fits = synthetic_fits(synthetic_grid())
    res, _ = comparison.residual_table(fits, coef)
    pred, _ = comparison.prediction_table(fits, coef)
    cond, _ = comparison.conditional_table(coef, 400.0)
    extra = [{"quantity": "bogie influence length", "where": "Sec. 3.1 influence length", "unit": "m",
              "paper": 9.03, "ours": 9.5}]
    df, units = comparison.paper_comparison(reg, res, pred, cond, fits, extra_rows=extra)
    assert list(df.columns) == list(units)
    body = df.iloc[:-1]
    assert set(body["where"]) == set(paper.COMPARISON_VALUES)
    assert len(body) == len(paper.COMPARISON_VALUES)
    assert body["paper"].tolist() == [float(paper.COMPARISON_VALUES[w]) for w in body["where"]]
    last = df.iloc[-1]
    assert last["where"] == "Sec. 3.1 influence length" and last["difference"] == pytest.approx(0.47)
    row = df.set_index("where")
    assert row.loc["Sec. 3.2 sample count v=400 lam=0.632", "ours"] == 634
    assert row.loc["Sec. 4.2 min Gumbel R2", "ours"] == pytest.approx(0.99)
    assert row.loc["Eq. 17 slope (100,300]", "ours"] == pytest.approx(0.0041 / 1.02)
    assert row.loc["Eq. 22 c1", "ours"] == pytest.approx(coef.beta_lam_c1)
    assert row.loc["Eq. 23 mu(400,0.632)", "ours"] == pytest.approx(coef.mu_char_mid)
    assert np.isfinite(body["ours"]).all()
    np.testing.assert_allclose(df["rel_difference"], df["difference"] / df["paper"])


def test_speed_fits_are_continuous_at_the_breakpoints():
    # A speed dependence that is not piecewise linear: fitted segment by segment the lines would not meet.
    grid = synthetic_grid()
    grid["mu"] = 1.0 + (grid["mu"] - 1.0) * (1.0 + 0.3 * np.sin(grid["v_kmh"] / 60.0))
    grid["beta"] = grid["beta"] * (1.0 + 0.3 * np.cos(grid["v_kmh"] / 45.0))
    fits = synthetic_fits(grid)
    for continuous, expect_gap in ((True, False), (False, True)):
        coef = normalisation(fits, continuous_speed_fits=continuous, speed_breakpoints="paper").coef
        gaps = []
        for bp in (*coef.mu_v_breakpoints, *coef.beta_v_breakpoints):
            lo, hi = pdist.phi(np.array([bp - 1e-9, bp + 1e-9]), 0.9, 0.95, coef)
            gaps.append(abs(hi - lo))
        assert (max(gaps) > 1e-3) == expect_gap, gaps


def test_scale_speed_fit_keeps_beta_non_negative():
    # β nearly zero up to 150 km/h, then rising steeply: a continuous line from 100 km/h would need a
    # negative first slope; the fit takes s0 = 0 instead, and β stays >= 0 at every speed.
    grid = synthetic_grid()
    grid["beta"] = np.where(grid["v_kmh"] <= 150, 1e-4 * grid["v_kmh"] / 150, grid["beta"])
    coef = normalisation(synthetic_fits(grid), speed_breakpoints="paper").coef
    assert coef.beta_v_slopes[0] == 0.0
    v = np.linspace(0.0, 500.0, 501)
    assert (pc.predict_beta(v, 0.9, coef) >= 0).all()
    # The default, breakpoints fitted too: continuous and non-negative as well.
    coef = normalisation(synthetic_fits(grid)).coef
    assert coef.beta_v_slopes[0] >= 0 and (pc.predict_beta(v, 0.9, coef) >= 0).all()
    lo, hi = pc.predict_beta(np.array([coef.beta_v_breakpoints[0] - 1e-9, coef.beta_v_breakpoints[0] + 1e-9]), 0.9,
                             coef)
    assert abs(hi - lo) < 1e-9


def test_predictor_takes_the_fitted_breakpoints_unless_told():
    fits = synthetic_fits(synthetic_grid())
    _, _, reg, _, coef = normalisation(fits)
    bp = reg[(reg["equation"] == "Eq. 17") & (reg["variant"] == "fitted_breakpoints")
             & reg["coefficient"].str.startswith("breakpoint")]["value"].tolist()
    assert list(coef.mu_v_breakpoints) == bp
    assert normalisation(fits, speed_breakpoints="paper").coef.mu_v_breakpoints == PAPER.mu_v_breakpoints
    with pytest.raises(ValueError, match="speed_breakpoints"):
        normalisation(fits, speed_breakpoints="mine")
