"""Tests of vtdaf.stats.predictor_curves and of its fits (vtdaf.stats.fitting): the coefficients, the index
forms at the paper's printed numbers and the fits on synthetic data."""

import json

import numpy as np
import pytest

from vtdaf import paper
from vtdaf.stats import fitting
from vtdaf.stats import predictor_curves as pc

PAPER = pc.PredictorCoefficients.paper()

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
    assert pc.PredictorCoefficients.from_dict(d) == c
    with pytest.raises(ValueError, match="unknown"):
        pc.PredictorCoefficients.from_dict({**d, "gamma": 1.0})
    with pytest.raises(ValueError, match="missing"):
        pc.PredictorCoefficients.from_dict({k: v for k, v in d.items() if k != "mu_lam_a"})
    with pytest.raises(ValueError, match="slopes"):
        pc.PredictorCoefficients(mu_v_slopes=(0.0, 0.0041))


def test_printed_speed_indices():
    # Eq. 17 and Eq. 18 at a point of each segment and at the right-closed breakpoints
    np.testing.assert_allclose(pc.piecewise_linear([50, 100, 200, 300, 400], PAPER.mu_v_breakpoints,
                                                   PAPER.mu_v_slopes, PAPER.mu_v_intercepts),
                               [0.0, 0.0, 0.41, 0.82, 1.02], atol=1e-12)
    np.testing.assert_allclose(pc.piecewise_linear([50, 100, 200, 350, 400], PAPER.beta_v_breakpoints,
                                                   PAPER.beta_v_slopes, PAPER.beta_v_intercepts),
                               [0.015, 0.03, 0.38, 0.905, 1.01], atol=1e-12)


# =========================================================================== index fits


def test_fit_piecewise_linear_eq17_form():
    rng = np.random.default_rng(1)
    v = np.repeat(V_GRID, 12)
    truth = pc.piecewise_linear(v, PAPER.mu_v_breakpoints, PAPER.mu_v_slopes, PAPER.mu_v_intercepts)
    fit = fitting.fit_piecewise_linear(v, truth + rng.normal(0, 0.005, v.size), (100, 300), "zero")
    assert fit.slopes[0] == 0.0 and fit.intercepts[0] == 0.0
    np.testing.assert_allclose(fit.slopes[1:], PAPER.mu_v_slopes[1:], atol=1e-4)
    np.testing.assert_allclose(fit.intercepts[1:], PAPER.mu_v_intercepts[1:], atol=0.02)
    assert fit.r2 > 0.999
    np.testing.assert_allclose(fit(V_GRID), pc.piecewise_linear(V_GRID, (100, 300), PAPER.mu_v_slopes,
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
    truth = pc.piecewise_linear(v, c.beta_v_breakpoints, c.beta_v_slopes, c.beta_v_intercepts)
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
    truth = pc.linear_exponential(lam, 1.08, 0.003, 0.07)
    exact = fitting.fit_linear_exponential(lam, truth)
    assert (exact.a, exact.b, exact.c) == pytest.approx((1.08, 0.003, 0.07), rel=1e-5)
    assert exact.r2 == pytest.approx(1.0, abs=1e-12)
    fit = fitting.fit_linear_exponential(lam, truth + rng.normal(0, 0.005, lam.size))
    assert fit.a == pytest.approx(1.08, rel=0.02)
    assert fit.b == pytest.approx(0.003, rel=0.15)
    assert fit.c == pytest.approx(0.07, rel=0.05)
    assert fit.r2 > 0.999 and fit.lam0 == 0.632
    # the exponential term stays finite at the end λ = 1
    assert np.isfinite(pc.linear_exponential(1.0, 1.08, 0.003, 0.07))


def test_fit_cubic_through_origin_eq22_form():
    rng = np.random.default_rng(4)
    lam = np.tile(LAM_GRID, 10)
    truth = pc.cubic_through_origin(lam, 3.91, -6.94, 5.09)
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
