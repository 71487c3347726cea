"""Tests of vtdaf.stats.predictor_distributions: φ, the λ-integrated CDFs, their quantiles and the CDF crossing
against the paper's printed numbers, and the checks of every argument."""

import math

import numpy as np
import pytest

from vtdaf.stats import predictor_curves as pc
from vtdaf.stats import predictor_distributions as pdist
from vtdaf.stats.extremes import gumbel_cdf, gumbel_ppf

PAPER = pc.PredictorCoefficients.paper()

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


# =========================================================================== predictor (paper numbers)


def test_table9_predictions():
    worst = 0.0
    for (v, lam), expected in TABLE9.items():
        got = pdist.phi(v, lam, np.array(TABLE9_P))
        worst = max(worst, float(np.max(np.abs(got - expected))))
    # largest difference 0.030 at (350 km/h, 0.99, p = 0.95); see the phi docstring
    assert worst < 0.035


def test_phi_vectorised_and_consistent_with_parameters():
    v = np.array([[200.0], [400.0]])
    lam = np.array([0.632, 0.99])
    got = pdist.phi(v, lam, 0.95)
    assert got.shape == (2, 2)
    mu, beta = pc.predict_mu(v, lam), pc.predict_beta(v, lam)
    np.testing.assert_allclose(got, mu + beta * math.log(-1 / math.log(0.95)))
    # the predictor's own value at the characteristic point (Eq. 17 gives I_μv(400) = 1.02, not 1)
    assert pc.predict_mu(400, 0.632) == pytest.approx(1.2041, abs=1e-4)
    assert pc.predict_beta(400, 0.632) == pytest.approx(0.1180, abs=1e-4)
    # no speed, no dynamics
    assert pdist.phi(0.0, 0.99, 0.95) == pytest.approx(1.0)


def test_design_values():
    assert pdist.phi(300, 0.99, 0.95) == pytest.approx(1.87, abs=0.02)
    assert pdist.phi(300, 0.632, 0.75) == pytest.approx(1.27, abs=0.02)
    # Eq. 25 with the printed coefficients gives 2.135, 0.025 below the printed 2.16: the
    # p = 0.95 column of Table 9 sits 0.01-0.03 above the printed coefficients throughout,
    # i.e. the paper evaluated unrounded coefficients.
    assert pdist.phi(400, 0.99, 0.95) == pytest.approx(2.16, abs=0.03)
    assert pdist.phi(400, 0.99, 0.95) == pytest.approx(2.1355, abs=5e-4)
    assert pdist.phi(400, 0.632, 0.75) == pytest.approx(1.36, abs=0.02)


def test_phi_300_no_irregularity_is_1_03_not_1_08():
    # The text quotes φ(300, 0, 75 %) = 1.08; Eq. 25 with the printed coefficients gives 1.029:
    # β(300, 0) = 0 and μ = 1 + 0.82·(0.2403·I_μλ(0) + 0.1994) with I_μλ(0) = −0.683.
    assert pc.predict_beta(300, 0.0) == 0.0
    assert pdist.phi(300, 0.0, 0.75) == pytest.approx(1.029, abs=0.005)


@pytest.mark.parametrize("p", [0.95, 0.75])
def test_fig13_conditional_dafs(p):
    got = [float(pdist.conditional_quantile(p, 400, a, b)) for a, b in FIG13_INTERVALS]
    np.testing.assert_allclose(got, FIG13_EXPECTED[p], atol=0.005)
    np.testing.assert_allclose(got[:3], FIG13_PRINTED[p], atol=0.03)


def test_conditional_cdf_properties():
    x = np.linspace(0.9, 3.0, 50)
    F = pdist.conditional_cdf(x, 400)
    assert F.shape == x.shape and np.all(np.diff(F) >= 0) and F[0] < 1e-4 and F[-1] > 0.999
    # Eq. 26 is the mixture of the Eq. 27 intervals, weighted by their lengths
    parts = sum((b - a) * pdist.conditional_cdf(x, 400, a, b) for a, b in FIG13_INTERVALS[:3])
    np.testing.assert_allclose(parts + 0.25 * pdist.conditional_cdf(x, 400, 0.0, 0.25), F, atol=1e-9)
    # the Gumbel model puts a little mass below φ = 1 (left tail of the high-λ components)
    assert 0 < F[0]
    # a narrow interval reduces to the Gumbel CDF of its midpoint
    mu, beta = pc.predict_mu(400, 0.632), pc.predict_beta(400, 0.632)
    np.testing.assert_allclose(pdist.conditional_cdf(x, 400, 0.6319, 0.6321, n_quad=8), gumbel_cdf(x, mu, beta),
                               atol=1e-5)
    # quantile and CDF are inverse; v = 0 degenerates to a point mass at φ = 1
    q = pdist.conditional_quantile([0.1, 0.5, 0.9], 300, 0.5, 0.75)
    np.testing.assert_allclose(pdist.conditional_cdf(q, 300, 0.5, 0.75), [0.1, 0.5, 0.9], atol=1e-9)
    assert pdist.conditional_quantile(0.5, 0.0) == pytest.approx(1.0)
    # quadrature converged: doubling the nodes changes nothing visible
    np.testing.assert_allclose(pdist.conditional_cdf(x, 400, n_quad=512), F, atol=1e-6)


def test_cdf_crossing_near_0_83():
    model = pdist.cdf_crossing(400)
    assert model.p == pytest.approx(0.83, abs=0.02)
    assert model.p == pytest.approx(0.8405, abs=5e-4)
    # against the characteristic Gumbel (μ, β) = (1.1994, 0.1187) the crossing is the printed 0.83
    char = pdist.cdf_crossing(400, reference=(PAPER.mu_char_mid, PAPER.beta_char_mid))
    assert char.p == pytest.approx(0.8305, abs=5e-4)
    # at the crossing both CDFs agree
    mu, beta = pc.predict_mu(400, 0.632), pc.predict_beta(400, 0.632)
    assert pdist.conditional_cdf(model.phi, 400) == pytest.approx(float(gumbel_cdf(model.phi, mu, beta)), abs=1e-9)


# =========================================================================== validation


@pytest.mark.parametrize(
    "call, name",
    [
        (lambda: pdist.phi(300, 1.0, 0.95), "lam"),
        (lambda: pdist.phi(300, -0.1, 0.95), "lam"),
        (lambda: pdist.phi(300, 0.5, 1.0), "p must"),
        (lambda: pdist.phi(300, 0.5, 0.0), "p must"),
        (lambda: pdist.phi(-1.0, 0.5, 0.5), "v must"),
        (lambda: pc.predict_mu(-1.0, 0.5), "v must"),
        (lambda: pc.predict_beta(300, 1.2), "lam"),
        (lambda: pdist.conditional_cdf(1.2, 400, 0.5, 0.5), r"a < b"),
        (lambda: pdist.conditional_cdf(1.2, 400, 0.6, 0.5), r"a < b"),
        (lambda: pdist.conditional_cdf(1.2, 400, -0.1, 0.5), r"0 <= a"),
        (lambda: pdist.conditional_cdf(1.2, 400, 0.5, 1.1), r"b <= 1"),
        (lambda: pdist.conditional_cdf(1.2, -5.0), "v must"),
        (lambda: pdist.conditional_cdf(1.2, [300, 400]), "v must be a scalar"),
        (lambda: pdist.conditional_cdf(1.2, 400, n_quad=1), "n_quad"),
        (lambda: pdist.conditional_quantile(1.5, 400), "p must"),
        (lambda: pdist.conditional_quantile(0.5, 400, 0.9, 0.1), r"a < b"),
    ],
)
def test_invalid_arguments(call, name):
    with pytest.raises(ValueError, match=name):
        call()


def test_speed_beyond_fitted_range_warns():
    with pytest.warns(UserWarning, match="v_max"):
        pdist.phi(550, 0.632, 0.5)


def test_cdf_crossing_is_where_the_interval_daf_becomes_the_larger():
    # A fitted predictor (this workflow's, 2026-12-14) whose total-probability CDF also crosses the λ = 0.632
    # CDF in the lower tail, where smooth-rail values sit below the reference; Sec. 4.4's crossing is the
    # upper one, above which the total-probability DAF is the larger.
    c = pc.PredictorCoefficients(
        mu_v_slopes=(0.0, 0.0021472, 0.0050478), mu_v_intercepts=(0.0, -0.21472, -1.0849),
        beta_v_slopes=(0.0, 0.0033260, 0.0035329), beta_v_intercepts=(0.0, -0.41295, -0.48537),
        mu_lam_a=0.91972, mu_lam_b=0.013476, mu_lam_c=0.092113,
        beta_lam_c1=4.4677, beta_lam_c2=-8.0670, beta_lam_c3=5.4600,
        mu_char_high=1.36597, mu_char_mid=1.16520, beta_char_mid=0.116401)
    ref = (c.mu_char_mid, c.beta_char_mid)
    cross = pdist.cdf_crossing(400.0, c, reference=ref)
    assert cross.p > 0.5
    for dp, larger in ((-0.02, False), (0.02, True)):
        q_mix = pdist.conditional_quantile(cross.p + dp, 400.0, 0.0, 1.0, c)
        q_ref = float(gumbel_ppf(cross.p + dp, *ref))
        assert (q_mix > q_ref) == larger
