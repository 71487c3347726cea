"""Tests of vtdaf.stats.extremes against analytic values and synthetic Gumbel samples."""

import math

import numpy as np
import pytest
from scipy import stats

from vtdaf.stats import extremes as ex

MU, BETA, N_PAPER = 1.2, 0.12, 634  # paper Section 3.2: 634 DAFs under 317 fasteners

# Asymptotic standard errors of the Gumbel MLE: Var(μ̂) = 1.1087 β²/n, Var(β̂) = 0.6079 β²/n.
# The least-squares ECDF fit is less efficient; 300 Monte Carlo replicates at n = 634 gave
# sd(μ̂) = 1.05 and sd(β̂) = 1.21 times these, so the LSQ tolerance is inflated by 1.3.
SE_MU = math.sqrt(1.1087) * BETA / math.sqrt(N_PAPER)
SE_BETA = math.sqrt(0.6079) * BETA / math.sqrt(N_PAPER)
GUMBEL_SKEW = 12 * math.sqrt(6) * 1.2020569031595942 / math.pi**3  # 1.1395


def gumbel_sample(n, seed, mu=MU, beta=BETA):
    return stats.gumbel_r.rvs(loc=mu, scale=beta, size=n, random_state=np.random.default_rng(seed))


# --------------------------------------------------------------------------- distribution


def test_gumbel_cdf_ppf_analytic():
    assert ex.gumbel_cdf(MU, MU, BETA) == pytest.approx(math.exp(-1.0))
    assert ex.gumbel_cdf(MU + BETA, MU, BETA) == pytest.approx(math.exp(-math.exp(-1.0)))
    np.testing.assert_allclose(ex.gumbel_cdf([1.0, 1.3], MU, BETA), stats.gumbel_r.cdf([1.0, 1.3], MU, BETA))
    p = np.array([0.01, 0.57, 0.75, 0.95, 0.999])
    np.testing.assert_allclose(ex.gumbel_cdf(ex.gumbel_ppf(p, MU, BETA), MU, BETA), p, rtol=1e-12)
    # ln(-1/ln p) at p = 0.95 is 2.9702: the 95 % DAF is μ + 2.97 β
    assert ex.gumbel_ppf(0.95, MU, BETA) == pytest.approx(MU + 2.970195 * BETA, abs=1e-6)
    # p = exp(-exp(-γ)) = 0.5704 gives the Gumbel mean, the "57.0 %" of Table 9
    assert ex.gumbel_ppf(math.exp(-math.exp(-0.5772156649)), MU, BETA) == pytest.approx(
        stats.gumbel_r.mean(MU, BETA), abs=1e-9)


def test_gumbel_degenerate_scale_is_a_step():
    np.testing.assert_array_equal(ex.gumbel_cdf([0.9, 1.0, 1.1], 1.0, 0.0), [0.0, 1.0, 1.0])
    assert ex.gumbel_ppf(0.3, 1.05, 0.0) == 1.05
    with pytest.raises(ValueError, match="beta"):
        ex.gumbel_cdf(1.0, 1.0, -0.1)
    with pytest.raises(ValueError, match="p must"):
        ex.gumbel_ppf(1.0, 1.0, 0.1)


def test_ecdf_plotting_positions():
    x, F = ex.ecdf([3.0, 1.0, 2.0, 4.0])
    np.testing.assert_array_equal(x, [1, 2, 3, 4])
    np.testing.assert_allclose(F, [0.25, 0.5, 0.75, 1.0])
    np.testing.assert_allclose(ex.ecdf([3.0, 1.0, 2.0, 4.0], "(i-0.5)/n")[1], [0.125, 0.375, 0.625, 0.875])
    np.testing.assert_allclose(ex.ecdf([3.0, 1.0, 2.0, 4.0], "i/(n+1)")[1], [0.2, 0.4, 0.6, 0.8])
    with pytest.raises(ValueError, match="plotting_position"):
        ex.ecdf([1.0, 2.0, 3.0], "median")


# --------------------------------------------------------------------------- fits


@pytest.mark.parametrize("seed", [1, 2, 3, 4, 5])
def test_gumbel_fits_recover_parameters_n634(seed):
    x = gumbel_sample(N_PAPER, seed)
    lsq = ex.fit_gumbel_lsq(x)
    mle = ex.fit_gumbel_mle(x)
    assert lsq.method == "lsq" and mle.method == "mle" and lsq.n == mle.n == N_PAPER
    assert abs(mle.mu - MU) < 3 * SE_MU
    assert abs(mle.beta - BETA) < 3 * SE_BETA
    assert abs(lsq.mu - MU) < 3 * 1.3 * SE_MU
    assert abs(lsq.beta - BETA) < 3 * 1.3 * SE_BETA
    assert lsq.r2 > 0.99 and mle.r2 > 0.99
    # least squares minimises the SSE that both report
    assert lsq.sse <= mle.sse + 1e-12


def test_gumbel_fits_large_n():
    x = gumbel_sample(20_000, 11)
    se_scale = math.sqrt(N_PAPER / 20_000)
    for fit in (ex.fit_gumbel_lsq(x), ex.fit_gumbel_mle(x)):
        assert fit.mu == pytest.approx(MU, rel=0.01)
        assert abs(fit.beta - BETA) < 3 * 1.3 * SE_BETA * se_scale
    # β to 1 % needs more than n = 20 000: there its LSQ standard error is 0.67 % of β
    x = gumbel_sample(200_000, 12)
    for fit in (ex.fit_gumbel_lsq(x), ex.fit_gumbel_mle(x)):
        assert fit.mu == pytest.approx(MU, rel=0.01)
        assert fit.beta == pytest.approx(BETA, rel=0.01)


def test_gof_definitions_by_hand():
    x = gumbel_sample(50, 7)
    fit = ex.fit_gumbel_lsq(x, plotting_position="(i-0.5)/n")
    xs = np.sort(x)
    F = (np.arange(1, 51) - 0.5) / 50
    resid = stats.gumbel_r.cdf(xs, fit.mu, fit.beta) - F
    sse = np.sum(resid**2)
    assert fit.sse == pytest.approx(sse, rel=1e-10)
    assert fit.r2 == pytest.approx(1 - sse / np.sum((F - F.mean()) ** 2), rel=1e-10)
    assert fit.rmse == pytest.approx(np.sqrt(sse / (50 - 2)), rel=1e-10)


def test_normal_fit_worse_than_gumbel_on_gumbel_data():
    # strongly Gumbel data: a large sample, where the skewness (1.14) is unmistakable
    x = gumbel_sample(5_000, 21)
    g = ex.fit_gumbel_lsq(x)
    nm = ex.fit_normal(x)
    nl = ex.fit_normal(x, method="lsq")
    assert nm.mean == pytest.approx(np.mean(x)) and nm.sd == pytest.approx(np.std(x, ddof=1))
    assert nm.method == "moments" and nl.method == "lsq"
    assert nl.sse <= nm.sse
    assert nl.sse > 5 * g.sse and nm.sse > 5 * g.sse
    assert g.r2 > nl.r2
    with pytest.raises(ValueError, match="method"):
        ex.fit_normal(x, method="mle")


def test_describe():
    x = gumbel_sample(101, 3)
    d = ex.describe(x)
    n = x.size
    m = x.sum() / n
    sd = math.sqrt(np.sum((x - m) ** 2) / (n - 1))
    g1 = np.mean((x - m) ** 3) / np.mean((x - m) ** 2) ** 1.5
    G1 = g1 * math.sqrt(n * (n - 1)) / (n - 2)
    assert d["n"] == n
    assert d["mean"] == pytest.approx(m, rel=1e-12)
    assert d["sd"] == pytest.approx(sd, rel=1e-12)
    assert d["skew"] == pytest.approx(G1, rel=1e-10)
    assert d["min"] == x.min() and d["max"] == x.max()


def test_describe_gumbel_skewness():
    # the sample skewness of Gumbel data converges slowly: sd ≈ 0.004 at n = 10⁶
    d = ex.describe(gumbel_sample(1_000_000, 5))
    assert GUMBEL_SKEW == pytest.approx(1.1395, abs=1e-4)
    assert d["skew"] == pytest.approx(GUMBEL_SKEW, rel=0.02)


# --------------------------------------------------------------------------- KS test


def test_ks_statistic_by_hand():
    x = np.array([1.31, 1.05, 1.18, 1.22, 1.40, 1.12, 1.27])
    mu, beta = 1.18, 0.09
    xs = np.sort(x)
    n = xs.size
    F = stats.gumbel_r.cdf(xs, mu, beta)
    i = np.arange(1, n + 1)
    d_hand = max(np.max(i / n - F), np.max(F - (i - 1) / n))
    res = ex.ks_test(x, "gumbel", (mu, beta))
    assert res.d == pytest.approx(d_hand, rel=1e-12)
    assert res.d_crit_95 == pytest.approx(1.36 / math.sqrt(n))
    assert res.reject == (d_hand > 1.36 / math.sqrt(n))
    assert 0 < res.p_value <= 1


def test_ks_decisions():
    x = gumbel_sample(20_000, 8)
    normal = ex.ks_test(x, "normal", ex.fit_normal(x))
    gumbel = ex.ks_test(x, "gumbel", ex.fit_gumbel_lsq(x))
    assert normal.reject and normal.d > normal.d_crit_95 and normal.p_value < 1e-6
    assert not gumbel.reject and gumbel.d < gumbel.d_crit_95
    small = gumbel_sample(N_PAPER, 9)
    assert not ex.ks_test(small, "gumbel", ex.fit_gumbel_mle(small)).reject
    with pytest.raises(ValueError, match="dist"):
        ex.ks_test(x, "weibull", (1.0, 0.1))
    with pytest.raises(ValueError, match="scale"):
        ex.ks_test(x, "gumbel", (1.0, 0.0))


# --------------------------------------------------------------------------- bad samples


@pytest.mark.parametrize(
    "func",
    [ex.ecdf, ex.fit_gumbel_lsq, ex.fit_gumbel_mle, ex.fit_normal, ex.describe,
     lambda s: ex.ks_test(s, "gumbel", (1.0, 0.1))],
)
@pytest.mark.parametrize(
    "sample, message",
    [([], "empty"), ([1.0, np.nan, 1.2, 1.3], "NaN"), ([1.0, 1.1], "at least 3"), ([1.0, np.inf, 1.1], "infinite")],
)
def test_bad_samples_rejected(func, sample, message):
    with pytest.raises(ValueError, match=message):
        func(sample)


@pytest.mark.parametrize("func", [ex.fit_gumbel_lsq, ex.fit_gumbel_mle, ex.fit_normal])
def test_constant_sample_rejected(func):
    with pytest.raises(ValueError, match="zero spread"):
        func([1.1, 1.1, 1.1, 1.1])


def test_skew_is_scipys_bit_for_bit_and_the_hand_formula():
    """extremes.skew_unbiased against scipy.stats.skew(bias=False), the function it stands in for (the fit
    tables' ``skew`` column keeps its bytes), over 1,200 samples of four shapes, and against G1 worked by hand
    for {0, 1, 5}: mean 2, m2 = (4 + 1 + 9)/3 = 14/3, m3 = (-8 - 1 + 27)/3 = 6, g1 = m3 / m2^1.5, G1 = g1 sqrt(6) / 1."""
    from scipy import stats

    rng = np.random.default_rng(7)
    for n in (3, 5, 33, 257, 1944, 3888):
        for k in range(200):
            x = (rng.gumbel(1.1, 0.05, n), rng.normal(0, 1, n), 1.0 + 1e-3 * rng.exponential(1, n),
                 rng.uniform(-5, 5, n))[k % 4]
            assert ex.skew_unbiased(x) == float(stats.skew(x, bias=False))
    g1 = 6.0 / (14 / 3) ** 1.5
    assert ex.skew_unbiased(np.array([0.0, 1.0, 5.0])) == pytest.approx(g1 * 6 ** 0.5, rel=1e-14)
    assert np.isnan(ex.skew_unbiased(np.full(10, 1.2)))
