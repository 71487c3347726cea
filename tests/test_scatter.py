"""Realisation scatter (vtdaf.stats.scatter): pooled fits, seed spread and bootstrap intervals on synthetic DAF
samples drawn from a known Gumbel(μ, β)."""

import numpy as np
import pandas as pd
import pytest

from vtdaf.stats import extremes

from vtdaf.stats import scatter

MU, BETA = 1.2, 0.08
N_FASTENERS = 160  # two bogies -> 320 DAF values per seed


def _daf(v, lam, seed, mu=MU, beta=BETA, n_fasteners=N_FASTENERS, data_seed=0):
    rng = np.random.default_rng([data_seed, seed, int(v), int(lam * 1000)])
    fast = np.arange(100, 100 + n_fasteners)
    rows = [pd.DataFrame({"v_kmh": float(v), "lam": float(lam), "seed": np.int64(seed), "fastener": fast,
                          "bogie": bogie, "daf": rng.gumbel(mu, beta, n_fasteners)})
            for bogie in ("front", "rear")]
    return pd.concat(rows, ignore_index=True)


def _dafs(n_seeds, points=((400.0, 0.632),), **kw):
    return [_daf(v, lam, s, **kw) for v, lam in points for s in range(n_seeds)]


def _fits(dafs):
    rows = []
    for d in dafs:
        f = extremes.fit_gumbel_lsq(d["daf"])
        rows.append({"v_kmh": d["v_kmh"].iat[0], "lam": d["lam"].iat[0], "seed": d["seed"].iat[0],
                     "gumbel_lsq_mu": f.mu, "gumbel_lsq_beta": f.beta})
    return pd.DataFrame(rows)


def test_pooled_fit_recovers_mu_and_beta():
    dafs = _dafs(8, points=((200.0, 0.5), (400.0, 0.632)))
    df, units = scatter.pooled_fits(dafs)
    assert list(df.columns) == list(units)
    assert list(zip(df["v_kmh"], df["lam"])) == [(200.0, 0.5), (400.0, 0.632)]
    assert (df["n_seeds"] == 8).all() and (df["n"] == 8 * 2 * N_FASTENERS).all()
    assert np.allclose(df["mu"], MU, atol=0.01) and np.allclose(df["beta"], BETA, rtol=0.08)
    assert (df["r2"] > 0.99).all()
    # the pooled fit is the fit of the concatenated sample
    x = np.concatenate([d["daf"] for d in dafs[8:]])
    assert df["mu"].iat[1] == pytest.approx(extremes.fit_gumbel_lsq(x).mu, abs=1e-12)


def test_seed_spread_equals_numpy_on_the_per_seed_values():
    fits = _fits(_dafs(5, points=((200.0, 0.5), (400.0, 0.632))))
    df, units = scatter.seed_spread(fits)
    assert list(df.columns) == list(units) and len(df) == 2
    for (v, lam), g in fits.groupby(["v_kmh", "lam"]):
        row = df[(df["v_kmh"] == v) & (df["lam"] == lam)].iloc[0]
        for p in ("mu", "beta"):
            x = g[f"gumbel_lsq_{p}"].to_numpy()
            assert row[f"{p}_seed_mean"] == pytest.approx(np.mean(x), abs=1e-15)
            assert row[f"{p}_seed_sd"] == pytest.approx(np.std(x, ddof=1), abs=1e-15)
            assert row[f"{p}_seed_min"] == x.min() and row[f"{p}_seed_max"] == x.max()
            assert row[f"{p}_seed_sem"] == pytest.approx(np.std(x, ddof=1) / np.sqrt(5), abs=1e-15)


def test_seed_spread_of_one_seed_has_nan_sd():
    df, _ = scatter.seed_spread(_fits(_dafs(1)))
    assert df["n_seeds"].iat[0] == 1
    assert np.isnan(df["mu_seed_sd"].iat[0]) and np.isnan(df["beta_seed_sem"].iat[0])
    assert df["mu_seed_min"].iat[0] == df["mu_seed_max"].iat[0] == df["mu_seed_mean"].iat[0]


def test_bootstrap_over_seeds_contains_truth_and_narrows_with_more_seeds():
    widths = {}
    for n in (4, 32):
        df, units = scatter.bootstrap_intervals(_dafs(n), n_boot=200, rng_seed=0)
        assert list(df.columns) == list(units)
        r = df.iloc[0]
        assert r["method"] == "seeds" and r["n_seeds"] == n and r["n_boot"] == 200
        assert r["mu_lo"] < MU < r["mu_hi"] and r["beta_lo"] < BETA < r["beta_hi"]
        widths[n] = (r["mu_hi"] - r["mu_lo"], r["beta_hi"] - r["beta_lo"])
    # 8x the seeds: about 1/2.8 of the width
    assert widths[32][0] < 0.7 * widths[4][0] and widths[32][1] < 0.7 * widths[4][1]


def test_single_seed_falls_back_to_fastener_blocks_with_a_finite_interval():
    dafs = _dafs(1)
    df, _ = scatter.bootstrap_intervals(dafs, n_boot=100)
    r = df.iloc[0]
    assert r["method"] == "fastener_blocks" and r["n_seeds"] == 1
    point = extremes.fit_gumbel_lsq(dafs[0]["daf"])
    for p, est in (("mu", point.mu), ("beta", point.beta)):
        lo, hi = r[f"{p}_lo"], r[f"{p}_hi"]
        assert np.isfinite(lo) and np.isfinite(hi) and lo < est < hi


def test_blocks_keep_both_bogies_of_a_fastener_together():
    d = _dafs(1)[0]
    # make the rear value of every fastener a copy of its front value: any resample then holds each value
    # an even number of times only if both bogies' rows of a fastener always travel together
    d.loc[d["bogie"] == "rear", "daf"] = d.loc[d["bogie"] == "front", "daf"].to_numpy()
    g = d.sort_values("seed")
    rng = np.random.default_rng(1)
    captured = []
    orig = scatter._fit_mu_beta
    try:
        scatter._fit_mu_beta = lambda x: (captured.append(np.sort(x)), orig(x))[1]
        scatter._boot_blocks(g, 5, 16, rng)
    finally:
        scatter._fit_mu_beta = orig
    for x in captured:
        assert len(x) == len(d)  # 160 fasteners in 10 full blocks
        _, counts = np.unique(x, return_counts=True)
        assert (counts % 2 == 0).all()


def test_scatter_table_is_deterministic_and_complete():
    dafs = _dafs(3, points=((200.0, 0.5), (400.0, 0.632))) + _dafs(1, points=((300.0, 0.99),))
    fits = _fits(dafs)
    a, units = scatter.scatter_table(dafs, fits, n_boot=50, rng_seed=7)
    b, _ = scatter.scatter_table(dafs, fits, n_boot=50, rng_seed=7)
    pd.testing.assert_frame_equal(a, b, check_exact=True)
    assert list(a.columns) == list(units)
    assert list(a["method"]) == ["seeds", "fastener_blocks", "seeds"]
    assert list(a["n_seeds"]) == [3, 1, 3]
    assert a[["mu_lo", "mu_hi", "beta_lo", "beta_hi", "mu_pooled", "beta_pooled"]].notna().all().all()
    # a row does not depend on the other rows of the table
    c, _ = scatter.scatter_table(dafs[:3], fits.iloc[:3], n_boot=50, rng_seed=7)
    pd.testing.assert_frame_equal(c.iloc[[0]].reset_index(drop=True), a.iloc[[0]].reset_index(drop=True))
    # another rng seed changes the interval but not the point estimates
    d, _ = scatter.scatter_table(dafs, fits, n_boot=50, rng_seed=8)
    assert (d["mu_pooled"] == a["mu_pooled"]).all() and not (d["mu_lo"] == a["mu_lo"]).all()


def test_scatter_table_rejects_mismatched_inputs():
    dafs = _dafs(2)
    with pytest.raises(ValueError, match="different scenarios"):
        scatter.scatter_table(dafs, _fits(dafs[:1]))
    with pytest.raises(ValueError, match="given twice"):
        scatter.pooled_fits(dafs + dafs[:1])
    with pytest.raises(ValueError, match="n_boot"):
        scatter.bootstrap_intervals(dafs, n_boot=3)
    with pytest.raises(ValueError, match="level"):
        scatter.bootstrap_intervals(dafs, level=1.5)


@pytest.mark.filterwarnings("ignore:Eq. 14 boundary not fitted")  # the small grid, not the band
def test_figures_draw_the_band_and_are_unchanged_without_it(tmp_path):
    from vtdaf.figures.common import is_blank
    from vtdaf.figures.reproduction import fig10_parameters_speed, fig12_lambda
    from vtdaf.stats.normalisation import normalisation
    from vtdaf.stats import predictor_curves as pc

    coef = pc.PredictorCoefficients.paper()
    vv, ll = (a.ravel() for a in np.meshgrid([50.0, 100.0, 200.0, 300.0, 400.0, 500.0], [0.0, 0.632, 0.8, 0.99],
                                             indexing="ij"))
    grid = pd.DataFrame({"v_kmh": vv, "lam": ll, "mu": pc.predict_mu(vv, ll), "beta": pc.predict_beta(vv, ll)})
    idx, *_ = normalisation(grid)
    band = grid.assign(mu_lo=grid["mu"] - 0.02, mu_hi=grid["mu"] + 0.02, beta_lo=grid["beta"] * 0.8,
                       beta_hi=grid["beta"] * 1.2, level=0.95, method="seeds")
    for name, draw in (("f10", lambda p, **kw: fig10_parameters_speed(grid, p, **kw)),
                       ("f12", lambda p, **kw: fig12_lambda(grid, idx, coef, p, **kw))):
        plain, none, banded = (tmp_path / f"{name}_{k}.png" for k in ("plain", "none", "band"))
        draw(plain), draw(none, band=None), draw(banded, band=band)
        assert plain.read_bytes() == none.read_bytes()
        assert not is_blank(banded) and banded.read_bytes() != plain.read_bytes()
