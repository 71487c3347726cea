"""The DAF's distributions that the predictor's curves give (paper Sections 4.3–4.4): φ(v, λ, p), the
λ-integrated CDFs and their quantiles, and where two CDFs cross.

At one irregularity level the DAF is Gumbel with the location μ(v, λ) (Eq. 23) and scale β(v, λ) (Eq. 24)
of :mod:`vtdaf.stats.predictor_curves`; its p-quantile is the three-parameter predictor φ(v, λ, p)
(Eq. 25).  Integrating the conditional Gumbel CDF over λ gives the total-probability and
interval-conditional distributions of Eqs. 26–27, their quantiles, and the probability at which the
total-probability CDF crosses the Gumbel CDF of one λ (Section 4.4, Fig. 13).

Symbols and units
-----------------
v : train speed [km h⁻¹];  λ : track-spectrum cumulative probability [-], 0 ≤ λ < 1;
p : non-exceedance probability of the DAF [-], 0 < p < 1;  φ, μ, β : DAF, Gumbel location
and scale [-].

Pure numpy/scipy: no I/O, no plotting.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache

import numpy as np

from vtdaf.stats.extremes import gumbel_cdf, gumbel_ppf
from vtdaf.stats.predictor_curves import (
    PredictorCoefficients,
    beta_unchecked,
    check_lam,
    check_speed,
    coefficients_or_paper,
    mu_unchecked,
)

# scipy.optimize (12 MB of a process's RSS) is imported by the two functions that solve with it, so that a
# figure job drawing the predictor's curves does without it (as vtdaf.stats.extremes does).

__all__ = [
    "CdfCrossing",
    "phi",
    "conditional_cdf",
    "conditional_quantile",
    "cdf_crossing",
]

_DEFAULT_N_QUAD = 256  # Gauss–Legendre nodes; agrees with adaptive quadrature to < 1e-7 at 400 km/h


# =========================================================================== checks


def _check_p(p) -> np.ndarray:
    p = np.asarray(p, dtype=float)
    if np.any(~((p > 0) & (p < 1))):
        raise ValueError("p must lie in the open interval (0, 1)")
    return p


def _check_interval(a, b) -> tuple[float, float]:
    a, b = float(a), float(b)
    if not (0 <= a < b <= 1):
        raise ValueError(f"the lam interval [a, b) needs 0 <= a < b <= 1, got a={a}, b={b}")
    return a, b


def _check_scalar_v(v, coef) -> float:
    v = check_speed(v, coef)
    if v.ndim != 0:
        raise ValueError("v must be a scalar speed [km/h] for an integral over lam")
    return float(v)


# =========================================================================== φ, Eq. 25


def phi(v, lam, p, coef: PredictorCoefficients | None = None):
    """Three-parameter DAF predictor φ(v, λ, p) = μ(v, λ) + β(v, λ) ln(−1/ln p), paper Eq. 25.

    With the paper's coefficients this reproduces the Prediction columns of Table 9 to within
    0.030 (largest difference at v = 350 km/h, λ = 0.99, p = 0.95). The p = 0.95 column is
    systematically 0.01–0.03 above these coefficients (e.g. the design value φ(400, 0.99, 0.95)
    is 2.135 here against the printed 2.16), which suggests the paper evaluated coefficients with
    more digits than Eqs. 17–24 print. The text after Table 9 also quotes φ(300, 0, 0.75) = 1.08,
    but Eq. 25 with the printed coefficients gives 1.029: at λ = 0 the scale is zero (Eq. 22)
    and μ = 1 + 0.82·(0.2403·I_μλ(0) + 0.1994) with I_μλ(0) = −0.683. The 1.08 is the measured
    value the text compares against, not what the equation yields.

    Parameters
    ----------
    v : array_like
        Speed ≥ 0 [km h⁻¹].
    lam : array_like
        Track-spectrum cumulative probability in [0, 1) [-].
    p : array_like
        Non-exceedance probability in (0, 1) [-].
    coef : PredictorCoefficients, optional
        Defaults to :meth:`PredictorCoefficients.paper`.

    Returns
    -------
    ndarray or float
        DAF φ [-], broadcast over v, λ and p.

    Raises
    ------
    ValueError
        If v < 0, λ outside [0, 1) or p outside (0, 1).
    """
    c = coefficients_or_paper(coef)
    v, lam, p = check_speed(v, c), check_lam(lam), _check_p(p)
    return gumbel_ppf(p, mu_unchecked(v, lam, c), beta_unchecked(v, lam, c))


# =========================================================================== mixtures over λ, Eqs. 26–27


@lru_cache(maxsize=16)
def _leggauss(n: int):
    t, w = np.polynomial.legendre.leggauss(n)
    t.flags.writeable = False
    w.flags.writeable = False
    return t, w


def _nodes(a: float, b: float, n_quad: int):
    """Gauss–Legendre nodes on [a, b] and weights normalised to sum to 1.

    The normalisation is the 1/(b − a) of Eq. 27 for a uniform f_Λ. All nodes are interior,
    so neither λ = 1 nor the β = 0 point λ = 0 is ever evaluated.
    """
    if int(n_quad) != n_quad or n_quad < 2:
        raise ValueError(f"n_quad must be an integer >= 2, got {n_quad!r}")
    t, w = _leggauss(int(n_quad))
    return 0.5 * (b - a) * t + 0.5 * (a + b), 0.5 * w


def conditional_cdf(phi_value, v, a=0.0, b=1.0, coef: PredictorCoefficients | None = None,
                    n_quad: int = _DEFAULT_N_QUAD):
    """DAF distribution for λ in [a, b) at speed v, paper Eq. 27 (Eq. 26 for [0, 1)).

    F(φ | [a, b), v) = (1/(b − a)) ∫_a^b F_Gumbel(φ; μ(v, λ), β(v, λ)) dλ.

    f_Λ is uniform on [0, 1) exactly, not as an approximation: λ is itself the cumulative
    probability of the χ²₂-distributed spectrum, so by the probability integral transform it is
    uniform, and the normalising integral of Eq. 27 is b − a. The integral is evaluated by
    Gauss–Legendre quadrature, which is smooth and monotone in φ (handy for root finding).
    The integrand is bounded everywhere: the exponential of Eq. 21 is finite at λ = 1, and where
    β → 0 near λ = 0 the Gumbel CDF tends to a step at μ, handled by
    :func:`vtdaf.stats.extremes.gumbel_cdf`.

    Parameters
    ----------
    phi_value : array_like
        DAF value(s) φ [-].
    v : float
        Speed ≥ 0 [km h⁻¹].
    a, b : float
        Interval of λ, 0 ≤ a < b ≤ 1 [-]; (0, 1) is the total-probability CDF of Eq. 26.
    coef : PredictorCoefficients, optional
        Defaults to :meth:`PredictorCoefficients.paper`.
    n_quad : int
        Number of Gauss–Legendre nodes.

    Returns
    -------
    ndarray or float
        Non-exceedance probability [-], shape of ``phi_value``.
    """
    c = coefficients_or_paper(coef)
    v = _check_scalar_v(v, c)
    a, b = _check_interval(a, b)
    lam, w = _nodes(a, b, n_quad)
    x = np.asarray(phi_value, dtype=float)
    F = gumbel_cdf(x[..., None], mu_unchecked(v, lam, c), beta_unchecked(v, lam, c)) @ w
    return F[()] if np.ndim(F) == 0 else F


def conditional_quantile(p, v, a=0.0, b=1.0, coef: PredictorCoefficients | None = None,
                         n_quad: int = _DEFAULT_N_QUAD):
    """DAF with non-exceedance probability p for λ in [a, b) at speed v (inverse of Eq. 27).

    Solved with ``scipy.optimize.brentq``. The bracket is exact: the p-quantile of a mixture lies
    between the smallest and largest p-quantiles of its components (the quadrature nodes).

    Parameters
    ----------
    p : array_like
        Non-exceedance probability in (0, 1) [-].
    v, a, b, coef, n_quad
        As :func:`conditional_cdf`.

    Returns
    -------
    ndarray or float
        DAF φ [-], shape of ``p``.
    """
    c = coefficients_or_paper(coef)
    v = _check_scalar_v(v, c)
    a, b = _check_interval(a, b)
    p = _check_p(p)
    lam, w = _nodes(a, b, n_quad)
    mu, beta = mu_unchecked(v, lam, c), beta_unchecked(v, lam, c)
    from scipy import optimize

    def solve(pk: float) -> float:
        q = gumbel_ppf(pk, mu, beta)
        lo, hi = float(q.min()), float(q.max())
        if hi - lo <= 1e-14 * max(1.0, abs(hi)):
            return hi
        return optimize.brentq(lambda x: float(gumbel_cdf(x, mu, beta) @ w) - pk, lo, hi, xtol=1e-12)

    out = np.vectorize(solve, otypes=[float])(p)
    return out[()] if out.ndim == 0 else out


@dataclass(frozen=True)
class CdfCrossing:
    """Where an interval CDF (Eq. 26/27) crosses the Gumbel CDF of one reference λ.

    Attributes
    ----------
    p : float
        Common non-exceedance probability at the crossing [-].
    phi : float
        DAF at the crossing [-].
    """

    p: float
    phi: float


def cdf_crossing(v, coef: PredictorCoefficients | None = None, a=0.0, b=1.0, reference=None,
                 n_quad: int = _DEFAULT_N_QUAD) -> CdfCrossing:
    """Probability at which the total-probability CDF crosses the λ = 0.632 Gumbel CDF.

    Below the crossing the total-probability DAF (Eq. 26) is the smaller, above it the larger
    (paper Section 4.4 reads p ≈ 0.83 at 400 km/h off Fig. 13). With the paper's coefficients
    at 400 km/h this gives p = 0.8405 against the model's own λ = 0.632 Gumbel CDF
    (μ = 1.2041, β = 0.1180 from Eqs. 23–24) and p = 0.8305 against the characteristic
    parameters μ = 1.1994, β = 0.1187.

    Parameters
    ----------
    v : float
        Speed ≥ 0 [km h⁻¹].
    coef : PredictorCoefficients, optional
        Defaults to :meth:`PredictorCoefficients.paper`.
    a, b : float
        Interval of λ of the mixture CDF (Eq. 27); [0, 1) is the total probability.
    reference : (float, float), optional
        (μ, β) [-] of the reference Gumbel CDF; by default the model's μ(v, λ_mid),
        β(v, λ_mid).
    n_quad : int
        Gauss–Legendre nodes of the λ integral.

    Returns
    -------
    CdfCrossing
        The lowest crossing in p ∈ [0.001, 0.999] above which the interval DAF is the larger (the interval
        CDF passes below the reference).  A mixture that holds smooth-rail values (λ near 0) can also cross
        the reference once in the lower tail the other way; that crossing is not the one Sec. 4.4 reads.

    Raises
    ------
    ValueError
        If the two CDFs do not cross that way in that range.
    """
    c = coefficients_or_paper(coef)
    v = _check_scalar_v(v, c)
    if reference is None:
        mu_ref, beta_ref = float(mu_unchecked(v, c.lam_mid, c)), float(beta_unchecked(v, c.lam_mid, c))
    else:
        mu_ref, beta_ref = (float(x) for x in reference)
    if not beta_ref > 0:
        raise ValueError(f"reference beta must be > 0, got {beta_ref}")

    def diff(x):
        return conditional_cdf(x, v, a, b, c, n_quad) - gumbel_cdf(x, mu_ref, beta_ref)

    grid = gumbel_ppf(np.linspace(0.001, 0.999, 999), mu_ref, beta_ref)
    d = diff(grid)
    change = np.flatnonzero((d[:-1] > 0) & (d[1:] < 0))
    if change.size == 0:
        raise ValueError(f"the CDFs for lam in [{a}, {b}) and the reference Gumbel do not cross at v={v} km/h")
    k = change[0]
    from scipy import optimize

    x = optimize.brentq(lambda t: float(diff(t)), grid[k], grid[k + 1], xtol=1e-12)
    return CdfCrossing(p=float(gumbel_cdf(x, mu_ref, beta_ref)), phi=float(x))
