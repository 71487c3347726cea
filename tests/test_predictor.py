"""Tests of vtdaf.stats.predictor: index fits on synthetic data and the paper's printed numbers."""

import json
import math

import numpy as np
import pytest

from vtdaf import paper
from vtdaf.stats import fitting
from vtdaf.stats import predictor as pr
from vtdaf.stats.extremes import gumbel_cdf, gumbel_ppf

PAPER = pr.PredictorCoefficients.paper()

# Table 9, Prediction columns: (v [km/h], λ): φ at p = 0.57, 0.75, 0.95
TABLE9 = {
    (200, 0.632): (1.11, 1.14, 1.21),
    (200, 0.99): (1.22, 1.28, 1.44),
    (300, 0.632): (1.22, 1.27, 1.43),
    (300, 0.99): (1.44, 1.56, 1.88),
    (350, 0.632): (1.25, 1.32, 1.51),
    (350, 0.99): (1.51, 1.66, 2.05),
    (400, 0.632): (1.27, 1.36, 1.57),
    (400, 0.99): (1.56, 1.73, 2.16),
    (500, 0.632): (1.33, 1.43, 1.68),
    (500, 0.99): (1.67, 1.87, 2.39),
}
TABLE9_P = (0.57, 0.75, 0.95)

FIG13_INTERVALS = [(0.25, 0.50), (0.50, 0.75), (0.75, 1.0), (0.0, 1.0)]
# Eq. 27 with uniform f_Λ and the printed coefficients, computed independently (adaptive quadrature)
FIG13_EXPECTED = {0.95: (1.409, 1.561, 1.888, 1.630), 0.75: (1.249, 1.351, 1.538, 1.327)}
# As printed in Section 4.4 for the three intervals (the second printed as [0.25, 0.50), a misprint)
FIG13_PRINTED = {0.95: (1.42, 1.58, 1.91), 0.75: (1.25, 1.36, 1.55)}

V_GRID = np.array([5, 50, 100, 150, 200, 250, 300, 350, 400, 450, 500], dtype=float)  # paper Section 4.2
LAM_GRID = np.array([0.0, 0.10, 0.25, 0.50, 0.60, 0.632, 0.70, 0.75, 0.80, 0.90, 0.95, 0.99])


# =========================================================================== coefficients


def test_paper_coefficients_and_round_trip():
    c = PAPER
    assert c.mu_v_breakpoints == (100.0, 300.0) and c.beta_v_breakpoints == (100.0, 350.0)
    assert (c.mu_lam_a, c.mu_lam_b, c.mu_lam_c) == (1.08, 0.003, 0.07)
    assert (c.beta_lam_c1, c.beta_lam_c2, c.beta_lam_c3) == (3.91, -6.94, 5.09)
    assert (c.mu_char_high, c.mu_char_mid, c.beta_char_mid) == (1.4397, 1.1994, 0.1187)
    # the two numbers printed in Eq. 23
    assert c.mu_char_high - c.mu_char_mid == pytest.approx(0.2403)
    assert c.mu_char_mid - 1 == pytest.approx(0.1994)
    d = json.loads(json.dumps(c.to_dict()))
    assert pr.PredictorCoefficients.from_dict(d) == c
    with pytest.raises(ValueError, match="unknown"):
        pr.PredictorCoefficients.from_dict({**d, "gamma": 1.0})
    with pytest.raises(ValueError, match="missing"):
        pr.PredictorCoefficients.from_dict({k: v for k, v in d.items() if k != "mu_lam_a"})
    with pytest.raises(ValueError, match="slopes"):
        pr.PredictorCoefficients(mu_v_slopes=(0.0, 0.0041))


def test_printed_speed_indices():
    # Eq. 17 and Eq. 18 at a point of each segment and at the right-closed breakpoints
    np.testing.assert_allclose(pr.piecewise_linear([50, 100, 200, 300, 400], PAPER.mu_v_breakpoints,
                                                   PAPER.mu_v_slopes, PAPER.mu_v_intercepts),
                               [0.0, 0.0, 0.41, 0.82, 1.02], atol=1e-12)
    np.testing.assert_allclose(pr.piecewise_linear([50, 100, 200, 350, 400], PAPER.beta_v_breakpoints,
                                                   PAPER.beta_v_slopes, PAPER.beta_v_intercepts),
                               [0.015, 0.03, 0.38, 0.905, 1.01], atol=1e-12)


def test_index_definitions():
    assert pr.speed_index_mu(1.1, 1.2) == pytest.approx(0.5)
    assert pr.speed_index_beta(0.06, 0.12) == pytest.approx(0.5)
    assert pr.irregularity_index_mu(1.3, 1.2, 1.4) == pytest.approx(0.5)
    assert pr.irregularity_index_mu(1.2, 1.2, 1.4) == 0.0
    assert pr.irregularity_index_beta(0.05, 0.1) == pytest.approx(0.5)
    np.testing.assert_allclose(pr.speed_index_mu([1.0, 1.2], 1.2), [0.0, 1.0])
    with pytest.raises(ValueError, match="speed_index_mu"):
        pr.speed_index_mu(1.1, 1.0)


# =========================================================================== index fits


def test_fit_piecewise_linear_eq17_form():
    rng = np.random.default_rng(1)
    v = np.repeat(V_GRID, 12)
    truth = pr.piecewise_linear(v, PAPER.mu_v_breakpoints, PAPER.mu_v_slopes, PAPER.mu_v_intercepts)
    fit = fitting.fit_piecewise_linear(v, truth + rng.normal(0, 0.005, v.size), (100, 300), "zero")
    assert fit.slopes[0] == 0.0 and fit.intercepts[0] == 0.0
    np.testing.assert_allclose(fit.slopes[1:], PAPER.mu_v_slopes[1:], atol=1e-4)
    np.testing.assert_allclose(fit.intercepts[1:], PAPER.mu_v_intercepts[1:], atol=0.02)
    assert fit.r2 > 0.999
    np.testing.assert_allclose(fit(V_GRID), pr.piecewise_linear(V_GRID, (100, 300), PAPER.mu_v_slopes,
                                                                 PAPER.mu_v_intercepts), atol=0.01)
    # noise-free data are recovered exactly, continuous or not, and the breakpoints are found
    exact = fitting.fit_piecewise_linear(v, truth, (100, 300), "zero", continuous=True)
    np.testing.assert_allclose(exact.slopes, PAPER.mu_v_slopes, atol=1e-12)
    np.testing.assert_allclose(exact.intercepts, PAPER.mu_v_intercepts, atol=1e-10)
    # Searching breakpoints needs continuity: with independent segments the speed at a kink lies
    # on both lines, so a breakpoint one data speed earlier (250 km/h) fits as well.
    found = fitting.fit_piecewise_linear(v, truth + rng.normal(0, 0.005, v.size), 2, "zero", continuous=True,
                                    optimise_breakpoints=True)
    assert found.breakpoints == (100.0, 300.0)
    free = fitting.fit_piecewise_linear(v, truth, 2, "zero", optimise_breakpoints=True)
    assert free.sse == pytest.approx(0.0, abs=1e-20)


def test_fit_piecewise_linear_eq18_form():
    rng = np.random.default_rng(2)
    v = np.repeat(V_GRID, 12)
    c = PAPER
    truth = pr.piecewise_linear(v, c.beta_v_breakpoints, c.beta_v_slopes, c.beta_v_intercepts)
    noisy = truth + rng.normal(0, 0.005, v.size)
    fit = fitting.fit_piecewise_linear(v, noisy, (100, 350), "through_origin")
    assert fit.intercepts[0] == 0.0
    np.testing.assert_allclose(fit.slopes, c.beta_v_slopes, atol=1.5e-4)
    np.testing.assert_allclose(fit.intercepts[1:], c.beta_v_intercepts[1:], atol=0.03)
    assert fit.r2 > 0.999
    free = fitting.fit_piecewise_linear(v, noisy, (100, 350), "free")
    assert free.sse <= fit.sse
    found = fitting.fit_piecewise_linear(v, noisy, (150, 300), "through_origin", continuous=True,
                                    optimise_breakpoints=True)
    assert found.breakpoints == (100.0, 350.0)


def test_fit_piecewise_linear_errors():
    v = np.array([50.0, 100, 200, 300, 400, 500])
    with pytest.raises(ValueError, match="first_segment"):
        fitting.fit_piecewise_linear(v, v / 400, (100, 300), "origin")
    with pytest.raises(ValueError, match="too few distinct speeds"):
        fitting.fit_piecewise_linear(v, v / 400, (100, 450), "zero")  # (450, 500] holds one speed
    with pytest.raises(ValueError, match="same length"):
        fitting.fit_piecewise_linear(v, v[:-1], (100, 300))
    with pytest.raises(ValueError, match="v must"):
        fitting.fit_piecewise_linear(-v, v, (100, 300))


def test_fit_linear_exponential_eq21_form():
    rng = np.random.default_rng(3)
    lam = np.tile(LAM_GRID, 10)
    truth = pr.linear_exponential(lam, 1.08, 0.003, 0.07)
    exact = fitting.fit_linear_exponential(lam, truth)
    assert (exact.a, exact.b, exact.c) == pytest.approx((1.08, 0.003, 0.07), rel=1e-5)
    assert exact.r2 == pytest.approx(1.0, abs=1e-12)
    fit = fitting.fit_linear_exponential(lam, truth + rng.normal(0, 0.005, lam.size))
    assert fit.a == pytest.approx(1.08, rel=0.02)
    assert fit.b == pytest.approx(0.003, rel=0.15)
    assert fit.c == pytest.approx(0.07, rel=0.05)
    assert fit.r2 > 0.999 and fit.lam0 == 0.632
    # the exponential term stays finite at the end λ = 1
    assert np.isfinite(pr.linear_exponential(1.0, 1.08, 0.003, 0.07))


def test_fit_cubic_through_origin_eq22_form():
    rng = np.random.default_rng(4)
    lam = np.tile(LAM_GRID, 10)
    truth = pr.cubic_through_origin(lam, 3.91, -6.94, 5.09)
    exact = fitting.fit_cubic_through_origin(lam, truth)
    assert (exact.c1, exact.c2, exact.c3) == pytest.approx((3.91, -6.94, 5.09), rel=1e-9)
    fit = fitting.fit_cubic_through_origin(lam, truth + rng.normal(0, 0.01, lam.size))
    assert (fit.c1, fit.c2, fit.c3) == pytest.approx((3.91, -6.94, 5.09), abs=0.15)
    assert fit.r2 > 0.999
    np.testing.assert_allclose(fit(LAM_GRID), truth[: LAM_GRID.size], atol=0.01)


def _grid_from_boundary(a, b, c, threshold, v):
    """A grid y(v, λ) = 1 + (threshold - 1)·v / v_b(λ), linear in v, crossing threshold at v_b(λ)."""
    lam = np.linspace(0.05, 0.99, 30)
    v_b = -b * np.log((lam - c) / a)  # inverse of λ = a·exp(−v/b) + c
    return lam, v_b, (threshold - 1.0) * v[None, :] / v_b[:, None] + 1.0


def test_fit_boundary_eq13_form():
    v = np.arange(0.0, 505.0, 5.0)
    a, b, _ = paper.EQ13_BOUNDARY
    lam, v_b, grid = _grid_from_boundary(a, b, 0.0, 1.01, v)
    fit = fitting.fit_boundary(v, lam, grid, threshold=1.01)
    np.testing.assert_allclose(fit.v_cross, v_b, rtol=1e-10)  # exact: the grid is linear in v
    assert (fit.a, fit.b, fit.c) == pytest.approx((47.95, 27.23, 0.0), rel=1e-6)
    assert fit.r2 == pytest.approx(1.0, abs=1e-10) and fit.n == lam.size


def test_fit_boundary_eq14_form_with_offset():
    v = np.arange(0.0, 505.0, 5.0)
    a, b, c = paper.EQ14_BOUNDARY
    lam, v_b, grid = _grid_from_boundary(a, b, c, 0.01 + 1.0, v)
    beta_grid = grid - 1.0  # a β grid crossing 0.01
    rng = np.random.default_rng(5)
    fit = fitting.fit_boundary(v, lam, beta_grid, threshold=0.01, fit_offset=True)
    assert (fit.a, fit.b, fit.c) == pytest.approx((26.36, 29.76, 0.025), rel=1e-5)
    noisy = fitting.fit_boundary(v, lam, beta_grid * (1 + rng.normal(0, 0.003, beta_grid.shape[0]))[:, None],
                            threshold=0.01, fit_offset=True)
    assert noisy.a == pytest.approx(26.36, rel=0.15)
    assert noisy.b == pytest.approx(29.76, rel=0.05)
    assert noisy.r2 > 0.999


def test_fit_boundary_skips_rows_without_crossing_and_errors():
    v = np.arange(0.0, 505.0, 5.0)
    lam, _, grid = _grid_from_boundary(47.95, 27.23, 0.0, 1.01, v)
    grid = np.vstack([grid, np.ones(v.size), np.full(v.size, 1.5)])
    fit = fitting.fit_boundary(v, np.append(lam, [0.0, 0.995]), grid, threshold=1.01)
    assert fit.n == lam.size
    with pytest.raises(ValueError, match="shape"):
        fitting.fit_boundary(v, lam, grid, threshold=1.01)
    with pytest.raises(ValueError, match="cross"):
        fitting.fit_boundary(v, [0.0, 0.1, 0.2], np.ones((3, v.size)), threshold=1.01)


# =========================================================================== predictor (paper numbers)


def test_table9_predictions():
    worst = 0.0
    for (v, lam), expected in TABLE9.items():
        got = pr.phi(v, lam, np.array(TABLE9_P))
        worst = max(worst, float(np.max(np.abs(got - expected))))
    # largest difference 0.030 at (350 km/h, 0.99, p = 0.95); see the phi docstring
    assert worst < 0.035


def test_phi_vectorised_and_consistent_with_parameters():
    v = np.array([[200.0], [400.0]])
    lam = np.array([0.632, 0.99])
    got = pr.phi(v, lam, 0.95)
    assert got.shape == (2, 2)
    mu, beta = pr.predict_mu(v, lam), pr.predict_beta(v, lam)
    np.testing.assert_allclose(got, mu + beta * math.log(-1 / math.log(0.95)))
    # the predictor's own value at the characteristic point (Eq. 17 gives I_μv(400) = 1.02, not 1)
    assert pr.predict_mu(400, 0.632) == pytest.approx(1.2041, abs=1e-4)
    assert pr.predict_beta(400, 0.632) == pytest.approx(0.1180, abs=1e-4)
    # no speed, no dynamics
    assert pr.phi(0.0, 0.99, 0.95) == pytest.approx(1.0)


def test_design_values():
    assert pr.phi(300, 0.99, 0.95) == pytest.approx(1.87, abs=0.02)
    assert pr.phi(300, 0.632, 0.75) == pytest.approx(1.27, abs=0.02)
    # Eq. 25 with the printed coefficients gives 2.135, 0.025 below the printed 2.16: the
    # p = 0.95 column of Table 9 sits 0.01-0.03 above the printed coefficients throughout,
    # i.e. the paper evaluated unrounded coefficients.
    assert pr.phi(400, 0.99, 0.95) == pytest.approx(2.16, abs=0.03)
    assert pr.phi(400, 0.99, 0.95) == pytest.approx(2.1355, abs=5e-4)
    assert pr.phi(400, 0.632, 0.75) == pytest.approx(1.36, abs=0.02)


def test_phi_300_no_irregularity_is_1_03_not_1_08():
    # The text quotes φ(300, 0, 75 %) = 1.08; Eq. 25 with the printed coefficients gives 1.029:
    # β(300, 0) = 0 and μ = 1 + 0.82·(0.2403·I_μλ(0) + 0.1994) with I_μλ(0) = −0.683.
    assert pr.predict_beta(300, 0.0) == 0.0
    assert pr.phi(300, 0.0, 0.75) == pytest.approx(1.029, abs=0.005)


@pytest.mark.parametrize("p", [0.95, 0.75])
def test_fig13_conditional_dafs(p):
    got = [float(pr.conditional_quantile(p, 400, a, b)) for a, b in FIG13_INTERVALS]
    np.testing.assert_allclose(got, FIG13_EXPECTED[p], atol=0.005)
    np.testing.assert_allclose(got[:3], FIG13_PRINTED[p], atol=0.03)


def test_conditional_cdf_properties():
    x = np.linspace(0.9, 3.0, 50)
    F = pr.conditional_cdf(x, 400)
    assert F.shape == x.shape and np.all(np.diff(F) >= 0) and F[0] < 1e-4 and F[-1] > 0.999
    # Eq. 26 is the mixture of the Eq. 27 intervals, weighted by their lengths
    parts = sum((b - a) * pr.conditional_cdf(x, 400, a, b) for a, b in FIG13_INTERVALS[:3])
    np.testing.assert_allclose(parts + 0.25 * pr.conditional_cdf(x, 400, 0.0, 0.25), F, atol=1e-9)
    # the Gumbel model puts a little mass below φ = 1 (left tail of the high-λ components)
    assert 0 < F[0]
    # a narrow interval reduces to the Gumbel CDF of its midpoint
    mu, beta = pr.predict_mu(400, 0.632), pr.predict_beta(400, 0.632)
    np.testing.assert_allclose(pr.conditional_cdf(x, 400, 0.6319, 0.6321, n_quad=8), gumbel_cdf(x, mu, beta),
                               atol=1e-5)
    # quantile and CDF are inverse; v = 0 degenerates to a point mass at φ = 1
    q = pr.conditional_quantile([0.1, 0.5, 0.9], 300, 0.5, 0.75)
    np.testing.assert_allclose(pr.conditional_cdf(q, 300, 0.5, 0.75), [0.1, 0.5, 0.9], atol=1e-9)
    assert pr.conditional_quantile(0.5, 0.0) == pytest.approx(1.0)
    # quadrature converged: doubling the nodes changes nothing visible
    np.testing.assert_allclose(pr.conditional_cdf(x, 400, n_quad=512), F, atol=1e-6)


def test_cdf_crossing_near_0_83():
    model = pr.cdf_crossing(400)
    assert model.p == pytest.approx(0.83, abs=0.02)
    assert model.p == pytest.approx(0.8405, abs=5e-4)
    # against the characteristic Gumbel (μ, β) = (1.1994, 0.1187) the crossing is the printed 0.83
    char = pr.cdf_crossing(400, reference=(PAPER.mu_char_mid, PAPER.beta_char_mid))
    assert char.p == pytest.approx(0.8305, abs=5e-4)
    # at the crossing both CDFs agree
    mu, beta = pr.predict_mu(400, 0.632), pr.predict_beta(400, 0.632)
    assert pr.conditional_cdf(model.phi, 400) == pytest.approx(float(gumbel_cdf(model.phi, mu, beta)), abs=1e-9)


# =========================================================================== validation


@pytest.mark.parametrize(
    "call, name",
    [
        (lambda: pr.phi(300, 1.0, 0.95), "lam"),
        (lambda: pr.phi(300, -0.1, 0.95), "lam"),
        (lambda: pr.phi(300, 0.5, 1.0), "p must"),
        (lambda: pr.phi(300, 0.5, 0.0), "p must"),
        (lambda: pr.phi(-1.0, 0.5, 0.5), "v must"),
        (lambda: pr.predict_mu(-1.0, 0.5), "v must"),
        (lambda: pr.predict_beta(300, 1.2), "lam"),
        (lambda: pr.conditional_cdf(1.2, 400, 0.5, 0.5), r"a < b"),
        (lambda: pr.conditional_cdf(1.2, 400, 0.6, 0.5), r"a < b"),
        (lambda: pr.conditional_cdf(1.2, 400, -0.1, 0.5), r"0 <= a"),
        (lambda: pr.conditional_cdf(1.2, 400, 0.5, 1.1), r"b <= 1"),
        (lambda: pr.conditional_cdf(1.2, -5.0), "v must"),
        (lambda: pr.conditional_cdf(1.2, [300, 400]), "v must be a scalar"),
        (lambda: pr.conditional_cdf(1.2, 400, n_quad=1), "n_quad"),
        (lambda: pr.conditional_quantile(1.5, 400), "p must"),
        (lambda: pr.conditional_quantile(0.5, 400, 0.9, 0.1), r"a < b"),
    ],
)
def test_invalid_arguments(call, name):
    with pytest.raises(ValueError, match=name):
        call()


def test_speed_beyond_fitted_range_warns():
    with pytest.warns(UserWarning, match="v_max"):
        pr.phi(550, 0.632, 0.5)


def test_cdf_crossing_is_where_the_interval_daf_becomes_the_larger():
    # A fitted predictor (this workflow's, 2026-12-14) whose total-probability CDF also crosses the λ = 0.632
    # CDF in the lower tail, where smooth-rail values sit below the reference; Sec. 4.4's crossing is the
    # upper one, above which the total-probability DAF is the larger.
    c = pr.PredictorCoefficients(
        mu_v_slopes=(0.0, 0.0021472, 0.0050478), mu_v_intercepts=(0.0, -0.21472, -1.0849),
        beta_v_slopes=(0.0, 0.0033260, 0.0035329), beta_v_intercepts=(0.0, -0.41295, -0.48537),
        mu_lam_a=0.91972, mu_lam_b=0.013476, mu_lam_c=0.092113,
        beta_lam_c1=4.4677, beta_lam_c2=-8.0670, beta_lam_c3=5.4600,
        mu_char_high=1.36597, mu_char_mid=1.16520, beta_char_mid=0.116401)
    ref = (c.mu_char_mid, c.beta_char_mid)
    cross = pr.cdf_crossing(400.0, c, reference=ref)
    assert cross.p > 0.5
    for dp, larger in ((-0.02, False), (0.02, True)):
        q_mix = pr.conditional_quantile(cross.p + dp, 400.0, 0.0, 1.0, c)
        q_ref = float(gumbel_ppf(cross.p + dp, *ref))
        assert (q_mix > q_ref) == larger
