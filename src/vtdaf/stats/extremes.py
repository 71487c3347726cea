"""Statistics of one sample of dynamic amplification factors (paper Section 3.2).

A sample is the set of DAFs φ = σ_d/σ_0 (paper Eq. 11) taken at every fastener of one simulated
run (one speed v, one irregularity level λ). This module fits the Gumbel (extreme value type I)
distribution of paper Eq. 12 and, for comparison, the normal distribution to that sample, scores
both fits against the empirical distribution function the way Table 6 does, and runs the
Kolmogorov–Smirnov test of Table 5.

Goodness-of-fit convention (used by every fit here, Table 6 reading)
--------------------------------------------------------------------
All three goodness-of-fit numbers compare the fitted CDF with the ECDF ordinates F_i at the
sorted sample values x_(i), i.e. they score the curve fitted in paper Fig. 7, not a histogram:

* SSE  = Σ_i (F_fit(x_(i)) − F_i)²
* R²   = 1 − SSE/SST, with SST = Σ_i (F_i − mean(F))² taken about the mean ECDF ordinate
* RMSE = sqrt(SSE / (n − k)), with k = 2 fitted parameters (location and scale)

Dividing by the residual degrees of freedom n − k is the convention of curve-fitting tools that
report exactly the (SSE, R², RMSE) triple of Table 6; for n = 634 it differs from sqrt(SSE/n)
by 0.16 %.

Pure numpy/scipy: no I/O, no plotting.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

# scipy.stats and scipy.optimize (36 and 12 MB of a process's RSS) are imported by the functions that call
# them, so that a figure job drawing gumbel_cdf, the ECDF or the predictor's curves does without them.

__all__ = [
    "EULER_GAMMA",
    "KS_COEFF_95",
    "PLOTTING_POSITIONS",
    "GumbelFit",
    "NormalFit",
    "KSResult",
    "gumbel_cdf",
    "gumbel_ppf",
    "ecdf",
    "fit_gumbel_lsq",
    "fit_gumbel_mle",
    "fit_normal",
    "describe",
    "skew_unbiased",
    "ks_test",
]

#: Euler–Mascheroni constant to the precision the method-of-moments start uses.
EULER_GAMMA = 0.5772

#: Asymptotic Kolmogorov coefficient for a two-sided test at the 0.95 level (Table 5 style).
KS_COEFF_95 = 1.36

#: Plotting positions accepted by :func:`ecdf`; i is the 1-based rank, n the sample size.
PLOTTING_POSITIONS = ("i/n", "(i-0.5)/n", "i/(n+1)")

_N_PARAMS = 2  # both candidate distributions have a location and a scale parameter
_MIN_SAMPLE = 3


@dataclass(frozen=True)
class GumbelFit:
    """A Gumbel distribution fitted to one DAF sample (paper Eq. 12).

    Attributes
    ----------
    mu : float
        Location parameter μ [-].
    beta : float
        Scale parameter β [-].
    sse, r2, rmse : float
        Goodness of fit of the fitted CDF against the ECDF ordinates (module docstring).
    n : int
        Sample size.
    method : str
        ``"lsq"`` (least squares on the ECDF, the paper's method) or ``"mle"``.
    """

    mu: float
    beta: float
    sse: float
    r2: float
    rmse: float
    n: int
    method: str


@dataclass(frozen=True)
class NormalFit:
    """A normal distribution fitted to one DAF sample (the comparison of Table 6).

    Attributes
    ----------
    mean : float
        Mean [-].
    sd : float
        Standard deviation [-].
    sse, r2, rmse : float
        Goodness of fit of the fitted CDF against the ECDF ordinates (module docstring).
    n : int
        Sample size.
    method : str
        ``"moments"`` (sample mean and ddof = 1 standard deviation) or ``"lsq"``.
    """

    mean: float
    sd: float
    sse: float
    r2: float
    rmse: float
    n: int
    method: str = "moments"


@dataclass(frozen=True)
class KSResult:
    """Result of a one-sample Kolmogorov–Smirnov test (Table 5).

    Attributes
    ----------
    d : float
        Two-sided statistic ``D_N = sup |F_N(x) − F(x)|`` [-].
    d_crit_95 : float
        Asymptotic critical value 1.36/√n at the 0.95 level [-].
    reject : bool
        True when d > d_crit_95, i.e. the distribution is rejected at the 0.05 level.
    p_value : float
        scipy's p-value for d (exact for moderate n), under fully specified parameters.
    """

    d: float
    d_crit_95: float
    reject: bool
    p_value: float


# --------------------------------------------------------------------------- validation


def _as_sample(sample, name: str = "sample") -> np.ndarray:
    """Return the sample as a 1-D float array, or raise ValueError naming the problem."""
    x = np.asarray(sample, dtype=float)
    if x.ndim != 1:
        x = x.ravel()
    if x.size == 0:
        raise ValueError(f"{name} is empty; at least {_MIN_SAMPLE} values are needed")
    if np.isnan(x).any():
        raise ValueError(f"{name} contains NaN at positions {np.flatnonzero(np.isnan(x))[:10].tolist()}")
    if not np.isfinite(x).all():
        raise ValueError(f"{name} contains infinite values")
    if x.size < _MIN_SAMPLE:
        raise ValueError(f"{name} has n={x.size} values; at least {_MIN_SAMPLE} are needed")
    return x


def _check_spread(x: np.ndarray, name: str = "sample") -> float:
    s = float(np.std(x, ddof=1))
    if s == 0.0:
        raise ValueError(f"{name} has zero spread (all values equal to {x[0]!r}); no scale can be fitted")
    return s


# --------------------------------------------------------------------------- distribution


def gumbel_cdf(x, mu, beta):
    """Gumbel cumulative distribution function (paper Eq. 12).

    F(φ; μ, β) = exp(−exp(−(φ − μ)/β)).

    Parameters
    ----------
    x : array_like
        DAF value φ [-].
    mu : array_like
        Location parameter μ [-].
    beta : array_like
        Scale parameter β ≥ 0 [-]. β = 0 is the no-dispersion limit (no irregularity, paper
        Eq. 20 with β(v, 0) = 0): the distribution is a point mass at μ and the CDF a
        right-continuous step, 0 below μ and 1 from μ on.

    Returns
    -------
    ndarray or float
        F [-], broadcast over the inputs.

    Raises
    ------
    ValueError
        If any β is negative or NaN.
    """
    x, mu, beta = np.broadcast_arrays(*(np.asarray(a, dtype=float) for a in (x, mu, beta)))
    if np.any(~(beta >= 0)):
        raise ValueError("beta must be >= 0 (Gumbel scale parameter)")
    degenerate = beta == 0
    safe_beta = np.where(degenerate, 1.0, beta)
    # exp overflows to inf far below μ, which correctly gives exp(-inf) = 0
    with np.errstate(over="ignore"):
        f = np.exp(-np.exp(-(x - mu) / safe_beta))
    f = np.where(degenerate, (x >= mu).astype(float), f)
    return f[()] if f.ndim == 0 else f


def gumbel_ppf(p, mu, beta):
    """Gumbel quantile function, the inverse of paper Eq. 12 in the form of paper Eq. 25.

    φ = μ + β ln(−1/ln p).

    Parameters
    ----------
    p : array_like
        Non-exceedance probability, 0 < p < 1 [-].
    mu : array_like
        Location parameter μ [-].
    beta : array_like
        Scale parameter β ≥ 0 [-]; β = 0 returns μ for every p.

    Returns
    -------
    ndarray or float
        Quantile φ [-], broadcast over the inputs.

    Raises
    ------
    ValueError
        If p is outside (0, 1) or β is negative.
    """
    p, mu, beta = np.broadcast_arrays(*(np.asarray(a, dtype=float) for a in (p, mu, beta)))
    if np.any(~((p > 0) & (p < 1))):
        raise ValueError("p must lie in the open interval (0, 1)")
    if np.any(~(beta >= 0)):
        raise ValueError("beta must be >= 0 (Gumbel scale parameter)")
    q = mu + beta * np.log(-1.0 / np.log(p))
    return q[()] if q.ndim == 0 else q


def ecdf(sample, plotting_position: str = "i/n"):
    """Empirical distribution function of a sample at its sorted values.

    Parameters
    ----------
    sample : array_like
        DAF sample φ [-], at least 3 finite values.
    plotting_position : {"i/n", "(i-0.5)/n", "i/(n+1)"}
        Ordinate given to the i-th smallest value (1-based rank i of n). ``"i/n"`` is the
        ordinary right-continuous ECDF evaluated at its jumps, the curve of paper Fig. 7, and is
        the default. ``"(i-0.5)/n"`` (Hazen) and ``"i/(n+1)"`` (Weibull) avoid the ordinate 1
        at the sample maximum, where a fitted CDF can never reach the ECDF.

    Returns
    -------
    x : ndarray
        Sorted sample [-].
    F : ndarray
        ECDF ordinates [-], same length. Tied values keep their positional ranks, which is
        immaterial for continuous DAF data.

    Raises
    ------
    ValueError
        For an empty sample, NaN, fewer than 3 values or an unknown plotting position.
    """
    x = np.sort(_as_sample(sample))
    n = x.size
    i = np.arange(1, n + 1, dtype=float)
    if plotting_position == "i/n":
        F = i / n
    elif plotting_position == "(i-0.5)/n":
        F = (i - 0.5) / n
    elif plotting_position == "i/(n+1)":
        F = i / (n + 1)
    else:
        raise ValueError(f"plotting_position must be one of {PLOTTING_POSITIONS}, got {plotting_position!r}")
    return x, F


# --------------------------------------------------------------------------- goodness of fit


def _gof(F_fit: np.ndarray, F_emp: np.ndarray) -> tuple[float, float, float]:
    """SSE, R² and RMSE of a fitted CDF against ECDF ordinates (module docstring)."""
    resid = F_fit - F_emp
    sse = float(np.sum(resid**2))
    sst = float(np.sum((F_emp - F_emp.mean()) ** 2))
    r2 = 1.0 - sse / sst
    rmse = float(np.sqrt(sse / (F_emp.size - _N_PARAMS)))
    return sse, r2, rmse


def _moment_start(x: np.ndarray) -> tuple[float, float]:
    """Method-of-moments Gumbel parameters, the starting point of the least-squares fit."""
    beta0 = _check_spread(x) * np.sqrt(6.0) / np.pi
    mu0 = float(np.mean(x)) - EULER_GAMMA * beta0
    return mu0, beta0


def _lsq_cdf(cdf, x: np.ndarray, F: np.ndarray, start: tuple[float, float]) -> np.ndarray:
    """Least-squares (location, scale) of a two-parameter CDF against ECDF ordinates."""
    from scipy import optimize

    loc0, scale0 = start
    # Working in log(scale) keeps the scale positive without a bound the solver could sit on.
    res = optimize.least_squares(
        lambda q: cdf(x, q[0], np.exp(q[1])) - F,
        x0=[loc0, np.log(scale0)],
        method="lm",
        xtol=1e-12,
        ftol=1e-12,
    )
    if not res.success:
        raise RuntimeError(f"least-squares CDF fit did not converge: {res.message}")
    return np.array([res.x[0], np.exp(res.x[1])])


# --------------------------------------------------------------------------- fits


def fit_gumbel_lsq(sample, plotting_position: str = "i/n") -> GumbelFit:
    """Fit the Gumbel CDF (paper Eq. 12) to the ECDF by nonlinear least squares.

    This is the paper's estimator (Section 3.2): μ and β minimise Σ (F(x_(i); μ, β) − F_i)²
    over the ECDF ordinates F_i. The iteration starts from the method of moments,
    β₀ = s√6/π and μ₀ = x̄ − 0.5772 β₀, with s the ddof = 1 standard deviation.

    Parameters
    ----------
    sample : array_like
        DAF sample φ [-], at least 3 finite values with non-zero spread.
    plotting_position : str
        ECDF ordinates, see :func:`ecdf`; ``"i/n"`` (the paper's ECDF) by default.

    Returns
    -------
    GumbelFit
        μ, β [-] and SSE, R², RMSE against the same ECDF ordinates, ``method="lsq"``.

    Raises
    ------
    ValueError
        For an empty sample, NaN, fewer than 3 values or zero spread.
    """
    x, F = ecdf(sample, plotting_position)
    mu, beta = _lsq_cdf(gumbel_cdf, x, F, _moment_start(x))
    sse, r2, rmse = _gof(gumbel_cdf(x, mu, beta), F)
    return GumbelFit(float(mu), float(beta), sse, r2, rmse, x.size, "lsq")


def fit_gumbel_mle(sample, plotting_position: str = "i/n") -> GumbelFit:
    """Fit the Gumbel distribution (paper Eq. 12) by maximum likelihood.

    Uses ``scipy.stats.gumbel_r.fit``; offered as a check on the paper's least-squares estimator,
    which it should agree with to within sampling error.

    Parameters
    ----------
    sample : array_like
        DAF sample φ [-], at least 3 finite values with non-zero spread.
    plotting_position : str
        ECDF ordinates used only for the goodness-of-fit columns, see :func:`ecdf`.

    Returns
    -------
    GumbelFit
        μ, β [-] and SSE, R², RMSE against the ECDF ordinates, ``method="mle"``.
    """
    x, F = ecdf(sample, plotting_position)
    _check_spread(x)
    from scipy import stats

    mu, beta = stats.gumbel_r.fit(x)
    sse, r2, rmse = _gof(gumbel_cdf(x, mu, beta), F)
    return GumbelFit(float(mu), float(beta), sse, r2, rmse, x.size, "mle")


def _normal_cdf(x, mean, sd):
    from scipy import stats

    return stats.norm.cdf(x, loc=mean, scale=sd)


def fit_normal(sample, plotting_position: str = "i/n", method: str = "moments") -> NormalFit:
    """Fit a normal distribution to a DAF sample (the alternative rejected in Tables 5 and 6).

    Parameters
    ----------
    sample : array_like
        DAF sample φ [-], at least 3 finite values with non-zero spread.
    plotting_position : str
        ECDF ordinates, see :func:`ecdf`.
    method : {"moments", "lsq"}
        ``"moments"``: sample mean and ddof = 1 standard deviation, the Mean and S.D. columns of
        Table 6. ``"lsq"``: least squares of the normal CDF to the ECDF, the same estimator as
        :func:`fit_gumbel_lsq`, for a like-for-like SSE comparison.

    Returns
    -------
    NormalFit
        Mean, sd [-] and SSE, R², RMSE against the ECDF ordinates.

    Raises
    ------
    ValueError
        For an invalid sample or an unknown method.
    """
    if method not in ("moments", "lsq"):
        raise ValueError(f"method must be 'moments' or 'lsq', got {method!r}")
    x, F = ecdf(sample, plotting_position)
    start = (float(np.mean(x)), _check_spread(x))
    mean, sd = start if method == "moments" else _lsq_cdf(_normal_cdf, x, F, start)
    sse, r2, rmse = _gof(_normal_cdf(x, mean, sd), F)
    return NormalFit(float(mean), float(sd), sse, r2, rmse, x.size, method)


def describe(sample) -> dict:
    """Summary statistics of a DAF sample (the moments quoted for paper Fig. 7).

    Parameters
    ----------
    sample : array_like
        DAF sample φ [-], at least 3 finite values.

    Returns
    -------
    dict
        ``n``; ``mean`` [-]; ``sd`` [-], the sample standard deviation with ddof = 1;
        ``skew`` [-], the adjusted Fisher–Pearson coefficient (:func:`skew_unbiased`, scipy's ``skew(bias=False)``),
        i.e. G₁ = g₁ √(n(n−1))/(n−2), which is unbiased for normal data (the Gumbel value is
        1.1395); ``min`` and ``max`` [-].
    """
    x = _as_sample(sample)
    return {
        "n": int(x.size),
        "mean": float(np.mean(x)),
        "sd": float(np.std(x, ddof=1)),
        "skew": skew_unbiased(x),
        "min": float(np.min(x)),
        "max": float(np.max(x)),
    }


def skew_unbiased(x: np.ndarray) -> float:
    """The adjusted Fisher-Pearson skewness G1 = sqrt(n (n - 1)) / (n - 2) m3 / m2^1.5 of a 1-d sample of n >= 3
    values (m2, m3 its central moments); NaN for a constant sample.  The same operations in the same order as
    ``scipy.stats.skew(x, bias=False)`` (scipy 1.17: m3 by squaring, then multiplying), so the same bits
    (tests/test_extremes.py), without importing scipy.stats (0.8 s of a command's start)."""
    n = x.size
    mean = np.mean(x, keepdims=True)
    d = x - mean
    m2 = np.mean(d ** 2)
    m3 = np.mean(d.copy() ** 2 * d)
    if m2 <= (np.finfo(m2.dtype).eps * mean[0]) ** 2:
        return float("nan")
    return float(((n - 1.0) * n) ** 0.5 / (n - 2.0) * m3 / m2 ** 1.5)


_KS_DISTS = {"normal": "norm", "norm": "norm", "gumbel": "gumbel_r", "gumbel_r": "gumbel_r"}


def ks_test(sample, dist: str, params) -> KSResult:
    """One-sample Kolmogorov–Smirnov test of a DAF sample (Table 5).

    D_N is scipy's two-sided statistic, ``sup |F_N(x) − F(x)|``, against the normal or Gumbel
    distribution with the given parameters. The decision uses the asymptotic critical value
    D_N,0.95 = 1.36/√n, the form of Table 5; scipy's p-value (exact for moderate n) is reported
    alongside.

    Both the critical value and the p-value assume fully specified parameters. When the
    parameters were fitted to the same sample the true null distribution of D_N is shifted
    down (Lilliefors), so this test is conservative: it rejects less often than the nominal
    5 %. A rejection (as for the normal in Table 5) is therefore all the stronger.

    Parameters
    ----------
    sample : array_like
        DAF sample φ [-], at least 3 finite values.
    dist : {"normal", "gumbel"}
        Distribution under test (``"norm"`` and ``"gumbel_r"`` are accepted too).
    params : (float, float) or GumbelFit or NormalFit
        (location, scale) — (mean, sd) or (μ, β) [-] — or a fit object.

    Returns
    -------
    KSResult

    Raises
    ------
    ValueError
        For an invalid sample, unknown ``dist`` or a non-positive scale.
    """
    x = _as_sample(sample)
    if dist not in _KS_DISTS:
        raise ValueError(f"dist must be 'normal' or 'gumbel', got {dist!r}")
    if isinstance(params, GumbelFit):
        params = (params.mu, params.beta)
    elif isinstance(params, NormalFit):
        params = (params.mean, params.sd)
    loc, scale = (float(p) for p in params)
    if not scale > 0:
        raise ValueError(f"params scale must be > 0, got {scale!r}")
    from scipy import stats

    res = stats.kstest(x, _KS_DISTS[dist], args=(loc, scale))
    d_crit = KS_COEFF_95 / np.sqrt(x.size)
    return KSResult(float(res.statistic), float(d_crit), bool(res.statistic > d_crit), float(res.pvalue))
