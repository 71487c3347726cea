"""Normalisation indices and the three-parameter DAF predictor (paper Sections 4.2–4.4).

The Gumbel parameters μ(v, λ) and β(v, λ) fitted to every (speed, irregularity) scenario are
normalised by speed (paper Eqs. 15–16) and by track-spectrum cumulative probability
(Eqs. 19–20); the indices are fitted by simple curves (Eqs. 17, 18, 21, 22) and recombined into
μ(v, λ) (Eq. 23) and β(v, λ) (Eq. 24), whose Gumbel quantile is the predictor
φ(v, λ, p) (Eq. 25). Integrating the conditional Gumbel CDF over λ gives the total-probability
and interval-conditional distributions of Eqs. 26–27. The quasi-static/dynamic boundaries of
Eqs. 13–14 are fitted from a (v, λ) grid of μ or β.

Symbols and units
-----------------
v : train speed [km h⁻¹];  λ : track-spectrum cumulative probability [-], 0 ≤ λ < 1;
p : non-exceedance probability of the DAF [-], 0 < p < 1;  φ, μ, β : DAF, Gumbel location
and scale [-]; I : a dimensionless index.

Piecewise speed indices use right-closed segments as printed in Eqs. 17–18: with breakpoints
b₁ < … < b_k, segment 0 covers [0, b₁], segment j covers (b_j, b_{j+1}], the last (b_k, ∞).

Pure numpy/scipy: no I/O, no plotting.
"""

from __future__ import annotations

import itertools
import warnings
from dataclasses import asdict, dataclass, fields
from functools import lru_cache

import numpy as np
from scipy import optimize

from vtdaf.stats.extremes import gumbel_cdf, gumbel_ppf

__all__ = [
    "EQ13_BOUNDARY",
    "EQ14_BOUNDARY",
    "FIRST_SEGMENT_MODES",
    "PredictorCoefficients",
    "PiecewiseLinearFit",
    "LinearExponentialFit",
    "CubicFit",
    "BoundaryFit",
    "CdfCrossing",
    "speed_index_mu",
    "speed_index_beta",
    "irregularity_index_mu",
    "irregularity_index_beta",
    "piecewise_linear",
    "linear_exponential",
    "cubic_through_origin",
    "boundary_lambda",
    "predict_mu",
    "predict_beta",
    "phi",
    "conditional_cdf",
    "conditional_quantile",
    "cdf_crossing",
    "fit_piecewise_linear",
    "fit_linear_exponential",
    "fit_cubic_through_origin",
    "fit_boundary",
]

#: (a [-], b [km h⁻¹], c [-]) of the μ = 1.01 boundary λ = a·exp(−v/b) + c, paper Eq. 13.
EQ13_BOUNDARY = (47.95, 27.23, 0.0)
#: (a [-], b [km h⁻¹], c [-]) of the β = 0.01 boundary λ = a·exp(−v/b) + c, paper Eq. 14.
EQ14_BOUNDARY = (26.36, 29.76, 0.025)

FIRST_SEGMENT_MODES = ("zero", "through_origin", "free")

_DEFAULT_N_QUAD = 256  # Gauss–Legendre nodes; agrees with adaptive quadrature to < 1e-7 at 400 km/h


# =========================================================================== coefficients


@dataclass(frozen=True)
class PredictorCoefficients:
    """All coefficients of the three-parameter predictor (paper Eqs. 17, 18, 21–24).

    Attributes
    ----------
    mu_v_breakpoints : tuple of float
        Breakpoints of the location-speed index I_μv, Eq. 17 [km h⁻¹].
    mu_v_slopes, mu_v_intercepts : tuple of float
        Per-segment slope [h km⁻¹] and intercept [-] of Eq. 17, one more than the breakpoints.
    beta_v_breakpoints, beta_v_slopes, beta_v_intercepts : tuple of float
        The same for the scale-speed index I_βv, Eq. 18.
    mu_lam_a, mu_lam_b, mu_lam_c : float
        a [-], b [-], c [-] of the location-irregularity index, Eq. 21:
        I_μλ = a(λ − λ_mid) + b·exp((λ − λ_mid)/c).
    beta_lam_c1, beta_lam_c2, beta_lam_c3 : float
        Cubic coefficients of the scale-irregularity index, Eq. 22 [-].
    mu_char_high : float
        Characteristic location μ(v_char, λ_high), 1.4397 in the paper [-].
    mu_char_mid : float
        Characteristic location μ(v_char, λ_mid), 1.1994 in the paper [-].
    beta_char_mid : float
        Characteristic scale β(v_char, λ_mid), 0.1187 in the paper [-].
    v_char : float
        Speed of the characteristic points and of the speed normalisation [km h⁻¹].
    lam_mid : float
        Average irregularity level λ = 0.632 (mean of χ²₂), the centre of Eq. 21 [-].
    lam_high : float
        Upper characteristic irregularity level, 0.99 [-].
    v_min, v_max : float
        Speed range the indices were fitted over [km h⁻¹]; beyond v_max the last segment is
        extrapolated (with a warning: the paper cautions about critical-velocity effects).
    """

    mu_v_breakpoints: tuple = (100.0, 300.0)
    mu_v_slopes: tuple = (0.0, 0.0041, 0.002)
    mu_v_intercepts: tuple = (0.0, -0.41, 0.22)
    beta_v_breakpoints: tuple = (100.0, 350.0)
    beta_v_slopes: tuple = (0.0003, 0.0035, 0.0021)
    beta_v_intercepts: tuple = (0.0, -0.32, 0.17)
    mu_lam_a: float = 1.08
    mu_lam_b: float = 0.003
    mu_lam_c: float = 0.07
    beta_lam_c1: float = 3.91
    beta_lam_c2: float = -6.94
    beta_lam_c3: float = 5.09
    mu_char_high: float = 1.4397
    mu_char_mid: float = 1.1994
    beta_char_mid: float = 0.1187
    v_char: float = 400.0
    lam_mid: float = 0.632
    lam_high: float = 0.99
    v_min: float = 0.0
    v_max: float = 500.0

    def __post_init__(self):
        for f in fields(self):
            value = getattr(self, f.name)
            if isinstance(f.default, tuple):
                value = tuple(float(x) for x in np.atleast_1d(value))
            else:
                value = float(value)
            if not np.all(np.isfinite(value)):
                raise ValueError(f"{f.name} must be finite, got {value!r}")
            object.__setattr__(self, f.name, value)
        for idx in ("mu_v", "beta_v"):
            _check_piecewise(
                getattr(self, f"{idx}_breakpoints"),
                getattr(self, f"{idx}_slopes"),
                getattr(self, f"{idx}_intercepts"),
                name=idx,
            )
        if self.mu_lam_c <= 0:
            raise ValueError(f"mu_lam_c must be > 0, got {self.mu_lam_c}")
        if not 0 <= self.v_min < self.v_max:
            raise ValueError(f"need 0 <= v_min < v_max [km/h], got v_min={self.v_min}, v_max={self.v_max}")

    @classmethod
    def paper(cls) -> PredictorCoefficients:
        """The coefficients as printed in paper Eqs. 17, 18, 21, 22, 23 and 24."""
        return cls()

    def to_dict(self) -> dict:
        """JSON-friendly dict: floats and lists of floats, one key per attribute."""
        return {k: (list(v) if isinstance(v, tuple) else v) for k, v in asdict(self).items()}

    @classmethod
    def from_dict(cls, d: dict) -> PredictorCoefficients:
        """Inverse of :meth:`to_dict`; every key is required and unknown keys are rejected."""
        names = {f.name for f in fields(cls)}
        unknown = sorted(set(d) - names)
        missing = sorted(names - set(d))
        if unknown:
            raise ValueError(f"unknown PredictorCoefficients keys: {unknown}")
        if missing:
            raise ValueError(f"missing PredictorCoefficients keys: {missing}")
        return cls(**d)


def _check_piecewise(breakpoints, slopes, intercepts, name: str = "piecewise") -> None:
    bp = np.asarray(breakpoints, dtype=float)
    if bp.size and np.any(np.diff(bp) <= 0):
        raise ValueError(f"{name} breakpoints must be strictly increasing, got {bp.tolist()}")
    if bp.size and bp[0] <= 0:
        raise ValueError(f"{name} breakpoints must be > 0 km/h, got {bp.tolist()}")
    if len(slopes) != bp.size + 1 or len(intercepts) != bp.size + 1:
        raise ValueError(
            f"{name} needs {bp.size + 1} slopes and intercepts for {bp.size} breakpoints, "
            f"got {len(slopes)} and {len(intercepts)}"
        )


def _coef(coef: PredictorCoefficients | None) -> PredictorCoefficients:
    return PredictorCoefficients.paper() if coef is None else coef


# =========================================================================== validation


def _check_v(v, coef: PredictorCoefficients | None = None) -> np.ndarray:
    v = np.asarray(v, dtype=float)
    if np.any(~np.isfinite(v)) or np.any(v < 0):
        raise ValueError("v must be finite and >= 0 km/h")
    if coef is not None and np.any(v > coef.v_max):
        warnings.warn(
            f"v > v_max = {coef.v_max} km/h: the speed indices are extrapolated beyond the fitted range",
            stacklevel=3,
        )
    return v


def _check_lam(lam) -> np.ndarray:
    lam = np.asarray(lam, dtype=float)
    if np.any(~((lam >= 0) & (lam < 1))):
        raise ValueError("lam must lie in [0, 1) (track-spectrum cumulative probability)")
    return lam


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
    v = _check_v(v, coef)
    if v.ndim != 0:
        raise ValueError("v must be a scalar speed [km/h] for an integral over lam")
    return float(v)


# =========================================================================== index definitions


def _ratio(num, den, name: str):
    num, den = np.asarray(num, dtype=float), np.asarray(den, dtype=float)
    if np.any(den == 0):
        raise ValueError(f"{name}: the normalising difference is zero, the index is undefined")
    r = num / den
    return r[()] if r.ndim == 0 else r


def speed_index_mu(mu_v, mu_400):
    """Location-speed index I_μv = (μ(v, λ) − 1)/(μ(400, λ) − 1), paper Eq. 15.

    Uses μ(0, λ) = 1 (no dynamic effect at rest).

    Parameters
    ----------
    mu_v : array_like
        Location parameter at speed v [-].
    mu_400 : array_like
        Location parameter at the normalising speed 400 km/h, same λ [-].
    """
    return _ratio(np.asarray(mu_v, dtype=float) - 1.0, np.asarray(mu_400, dtype=float) - 1.0, "speed_index_mu")


def speed_index_beta(beta_v, beta_400):
    """Scale-speed index I_βv = β(v, λ)/β(400, λ), paper Eq. 16 (β(0, λ) = 0).

    Parameters
    ----------
    beta_v, beta_400 : array_like
        Scale parameters at speed v and at 400 km/h, same λ [-].
    """
    return _ratio(beta_v, beta_400, "speed_index_beta")


def irregularity_index_mu(mu_lam, mu_0632, mu_099):
    """Location-irregularity index I_μλ = (μ(v, λ) − μ(v, 0.632))/(μ(v, 0.99) − μ(v, 0.632)), Eq. 19.

    Parameters
    ----------
    mu_lam, mu_0632, mu_099 : array_like
        Location parameters at λ, at λ = 0.632 and at λ = 0.99, same speed [-].
    """
    mu_0632 = np.asarray(mu_0632, dtype=float)
    return _ratio(np.asarray(mu_lam, dtype=float) - mu_0632, np.asarray(mu_099, dtype=float) - mu_0632,
                  "irregularity_index_mu")


def irregularity_index_beta(beta_lam, beta_0632):
    """Scale-irregularity index I_βλ = β(v, λ)/β(v, 0.632), paper Eq. 20 (β(v, 0) = 0).

    Parameters
    ----------
    beta_lam, beta_0632 : array_like
        Scale parameters at λ and at λ = 0.632, same speed [-].
    """
    return _ratio(beta_lam, beta_0632, "irregularity_index_beta")


# =========================================================================== functional forms


def piecewise_linear(v, breakpoints, slopes, intercepts):
    """Piecewise-linear speed index, the form of paper Eqs. 17–18.

    Parameters
    ----------
    v : array_like
        Speed ≥ 0 [km h⁻¹].
    breakpoints : sequence of float
        Strictly increasing breakpoints b₁ … b_k [km h⁻¹]; segments are right-closed.
    slopes, intercepts : sequence of float
        k + 1 slopes [h km⁻¹] and intercepts [-], segment 0 first.

    Returns
    -------
    ndarray or float
        Index value [-].
    """
    _check_piecewise(breakpoints, slopes, intercepts)
    v = _check_v(v)
    # side="left": a speed equal to a breakpoint belongs to the segment it closes, as in "(100, 300]"
    seg = np.searchsorted(np.asarray(breakpoints, dtype=float), v, side="left")
    out = np.asarray(slopes, dtype=float)[seg] * v + np.asarray(intercepts, dtype=float)[seg]
    return out[()] if out.ndim == 0 else out


def linear_exponential(lam, a, b, c, lam0=0.632):
    """I_μλ = a(λ − λ₀) + b·exp((λ − λ₀)/c), the form of paper Eq. 21 [-].

    Finite for every λ in [0, 1]; at λ = 1 the paper's exponential term is 0.003·e^5.26 ≈ 0.58.
    """
    lam = np.asarray(lam, dtype=float)
    x = lam - lam0
    out = a * x + b * np.exp(x / c)
    return out[()] if out.ndim == 0 else out


def cubic_through_origin(lam, c1, c2, c3):
    """I_βλ = c₁λ + c₂λ² + c₃λ³, the form of paper Eq. 22 [-] (zero without irregularity)."""
    lam = np.asarray(lam, dtype=float)
    out = lam * (c1 + lam * (c2 + lam * c3))
    return out[()] if out.ndim == 0 else out


def boundary_lambda(v, a, b, c=0.0):
    """Quasi-static/dynamic boundary λ = a·exp(−v/b) + c, the form of paper Eqs. 13–14.

    Parameters
    ----------
    v : array_like
        Speed [km h⁻¹].
    a : float
        Amplitude [-].
    b : float
        Decay speed [km h⁻¹].
    c : float
        Offset [-]; 0 for Eq. 13, 0.025 for Eq. 14.
    """
    out = a * np.exp(-np.asarray(v, dtype=float) / b) + c
    return out[()] if np.ndim(out) == 0 else out


# =========================================================================== predictor


def _speed_mu(v, c: PredictorCoefficients):
    return piecewise_linear(v, c.mu_v_breakpoints, c.mu_v_slopes, c.mu_v_intercepts)


def _speed_beta(v, c: PredictorCoefficients):
    return piecewise_linear(v, c.beta_v_breakpoints, c.beta_v_slopes, c.beta_v_intercepts)


def _irr_mu(lam, c: PredictorCoefficients):
    return linear_exponential(lam, c.mu_lam_a, c.mu_lam_b, c.mu_lam_c, c.lam_mid)


def _irr_beta(lam, c: PredictorCoefficients):
    return cubic_through_origin(lam, c.beta_lam_c1, c.beta_lam_c2, c.beta_lam_c3)


def _mu_unchecked(v, lam, c):
    i_v = _speed_mu(v, c)
    return i_v * _irr_mu(lam, c) * (c.mu_char_high - c.mu_char_mid) + i_v * (c.mu_char_mid - 1.0) + 1.0


def _beta_unchecked(v, lam, c):
    # A cubic with other coefficients could dip below zero; a Gumbel scale cannot.
    return np.maximum(_speed_beta(v, c) * _irr_beta(lam, c) * c.beta_char_mid, 0.0)


def predict_mu(v, lam, coef: PredictorCoefficients | None = None):
    """Location parameter μ(v, λ), paper Eq. 23.

    μ = I_μv I_μλ [μ(400, 0.99) − μ(400, 0.632)] + I_μv [μ(400, 0.632) − 1] + 1.

    Parameters
    ----------
    v : array_like
        Speed ≥ 0 [km h⁻¹].
    lam : array_like
        Track-spectrum cumulative probability in [0, 1) [-].
    coef : PredictorCoefficients, optional
        Defaults to :meth:`PredictorCoefficients.paper`.

    Returns
    -------
    ndarray or float
        μ [-], broadcast over v and λ.
    """
    c = _coef(coef)
    out = np.asarray(_mu_unchecked(_check_v(v, c), _check_lam(lam), c))
    return out[()] if out.ndim == 0 else out


def predict_beta(v, lam, coef: PredictorCoefficients | None = None):
    """Scale parameter β(v, λ) = I_βv I_βλ β(400, 0.632), paper Eq. 24.

    Parameters as :func:`predict_mu`. β = 0 at λ = 0 or v = 0 (no dispersion).
    """
    c = _coef(coef)
    out = np.asarray(_beta_unchecked(_check_v(v, c), _check_lam(lam), c))
    return out[()] if out.ndim == 0 else out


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
    c = _coef(coef)
    v, lam, p = _check_v(v, c), _check_lam(lam), _check_p(p)
    return gumbel_ppf(p, _mu_unchecked(v, lam, c), _beta_unchecked(v, lam, c))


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
    c = _coef(coef)
    v = _check_scalar_v(v, c)
    a, b = _check_interval(a, b)
    lam, w = _nodes(a, b, n_quad)
    x = np.asarray(phi_value, dtype=float)
    F = gumbel_cdf(x[..., None], _mu_unchecked(v, lam, c), _beta_unchecked(v, lam, c)) @ w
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
    c = _coef(coef)
    v = _check_scalar_v(v, c)
    a, b = _check_interval(a, b)
    p = _check_p(p)
    lam, w = _nodes(a, b, n_quad)
    mu, beta = _mu_unchecked(v, lam, c), _beta_unchecked(v, lam, c)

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
    c = _coef(coef)
    v = _check_scalar_v(v, c)
    if reference is None:
        mu_ref, beta_ref = float(_mu_unchecked(v, c.lam_mid, c)), float(_beta_unchecked(v, c.lam_mid, c))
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
    x = optimize.brentq(lambda t: float(diff(t)), grid[k], grid[k + 1], xtol=1e-12)
    return CdfCrossing(p=float(gumbel_cdf(x, mu_ref, beta_ref)), phi=float(x))


# =========================================================================== fitting


def _as_xy(x, y, xname: str, yname: str, min_n: int):
    x = np.asarray(x, dtype=float).ravel()
    y = np.asarray(y, dtype=float).ravel()
    if x.size != y.size:
        raise ValueError(f"{xname} and {yname} must have the same length, got {x.size} and {y.size}")
    if not (np.all(np.isfinite(x)) and np.all(np.isfinite(y))):
        raise ValueError(f"{xname} and {yname} must be finite (no NaN)")
    if x.size < min_n:
        raise ValueError(f"need at least {min_n} ({xname}, {yname}) points, got {x.size}")
    return x, y


def _r2(y: np.ndarray, sse: float) -> float:
    """R² = 1 − SSE/SST with SST about the mean of y (also for fits through the origin)."""
    sst = float(np.sum((y - y.mean()) ** 2))
    return 1.0 - sse / sst if sst > 0 else float("nan")


def _lstsq(X: np.ndarray, y: np.ndarray):
    coef, *_ = np.linalg.lstsq(X, y, rcond=None)
    sse = float(np.sum((X @ coef - y) ** 2))
    return coef, sse


@dataclass(frozen=True)
class PiecewiseLinearFit:
    """Least-squares piecewise-linear speed index (form of paper Eqs. 17–18).

    Attributes
    ----------
    breakpoints : tuple of float
        [km h⁻¹].
    slopes, intercepts : tuple of float
        Per segment [h km⁻¹] and [-].
    first_segment : str
        Constraint on segment 0 (``"zero"``, ``"through_origin"``, ``"free"``).
    continuous : bool
        Whether adjacent segments were forced to meet at the breakpoints.
    sse, r2 : float
        Residual sum of squares and R² (about the mean) of the index [-].
    n : int
        Number of points.
    """

    breakpoints: tuple
    slopes: tuple
    intercepts: tuple
    first_segment: str
    continuous: bool
    sse: float
    r2: float
    n: int

    def __call__(self, v):
        """Evaluate the fitted index at speed(s) v [km h⁻¹]."""
        return piecewise_linear(v, self.breakpoints, self.slopes, self.intercepts)


def _first_columns(v: np.ndarray, mode: str) -> list[np.ndarray]:
    """Design columns (intercept, slope) of segment 0 for a first-segment constraint."""
    if mode == "zero":
        return []
    if mode == "through_origin":
        return [v]
    return [np.ones_like(v), v]


def _piecewise_design(v, bp, mode, continuous):
    """Design matrix and a map from its coefficients to per-segment (slopes, intercepts)."""
    seg = np.searchsorted(bp, v, side="left")
    k = bp.size
    if continuous:
        cols = _first_columns(v, mode) + [np.maximum(v - b, 0.0) for b in bp]
    else:
        m0 = (seg == 0).astype(float)
        cols = [c * m0 for c in _first_columns(v, mode)]
        for j in range(1, k + 1):
            m = (seg == j).astype(float)
            cols += [m, m * v]
    n0 = len(_first_columns(v, mode))

    def to_segments(beta):
        if mode == "zero":
            s0, i0 = 0.0, 0.0
        elif mode == "through_origin":
            s0, i0 = beta[0], 0.0
        else:
            i0, s0 = beta[0], beta[1]
        slopes, intercepts = [s0], [i0]
        for j in range(k):
            if continuous:
                # each hinge (v − b_j)₊ adds its slope and keeps the line continuous at b_j
                slopes.append(slopes[-1] + beta[n0 + j])
                intercepts.append(intercepts[-1] - beta[n0 + j] * bp[j])
            else:
                intercepts.append(beta[n0 + 2 * j])
                slopes.append(beta[n0 + 2 * j + 1])
        return tuple(float(s) for s in slopes), tuple(float(i) for i in intercepts)

    return np.column_stack(cols) if cols else np.zeros((v.size, 0)), seg, to_segments


def _piecewise_lsq(v, y, bp, mode, continuous):
    """(sse, slopes, intercepts) for fixed breakpoints, or None when a segment is underdetermined."""
    X, seg, to_segments = _piecewise_design(v, bp, mode, continuous)
    if not continuous:
        need0 = {"zero": 0, "through_origin": 1, "free": 2}[mode]
        counts = [np.unique(v[seg == j]).size for j in range(bp.size + 1)]
        if counts[0] < need0 or any(cnt < 2 for cnt in counts[1:]):
            return None
    if X.shape[1] and np.linalg.matrix_rank(X) < X.shape[1]:
        return None
    beta, sse = _lstsq(X, y) if X.shape[1] else (np.zeros(0), float(np.sum(y**2)))
    return (sse, *to_segments(beta))


def fit_piecewise_linear(v, I, breakpoints, first_segment: str = "zero", *, continuous: bool = False,
                         optimise_breakpoints: bool = False, candidates=None) -> PiecewiseLinearFit:
    """Least-squares piecewise-linear speed index I(v), the form of paper Eqs. 17–18.

    Segment 0 ([0, b₁]) is constrained by ``first_segment``: ``"zero"`` (I ≡ 0, Eq. 17, where the
    dynamic effect below 100 km/h is neglected), ``"through_origin"`` (I = s₀v, Eq. 18, since
    β(0, λ) = 0), or ``"free"``. The other segments are free lines, fitted independently to
    their own points unless ``continuous`` forces adjacent segments to meet at the breakpoints
    (the printed Eqs. 17–18 happen to be continuous).

    Parameters
    ----------
    v : array_like
        Speeds ≥ 0 [km h⁻¹].
    I : array_like
        Index values at those speeds [-] (e.g. from :func:`speed_index_mu`), same length.
    breakpoints : sequence of float or int
        Breakpoints [km h⁻¹]; with ``optimise_breakpoints`` only their number is used (an int
        is accepted).
    first_segment : {"zero", "through_origin", "free"}
        Constraint on segment 0.
    continuous : bool
        Force continuity at the breakpoints (hinge basis) instead of independent segments.
    optimise_breakpoints : bool
        Choose the breakpoints that minimise SSE by exhaustive search over ``candidates``.
    candidates : array_like, optional
        Candidate breakpoints [km h⁻¹]; by default the distinct speeds in ``v`` except the
        largest. With independent segments SSE only changes when a breakpoint passes a data
        speed, so the data speeds are the complete candidate set; with ``continuous`` a finer
        grid can lower SSE further. Prefer ``continuous=True`` for the search: with independent
        segments the data speed at a kink of continuous data lies on both lines, so breakpoints
        one data speed apart fit equally well and the search cannot tell them apart.

    Returns
    -------
    PiecewiseLinearFit

    Raises
    ------
    ValueError
        For mismatched or non-finite input, an unknown ``first_segment``, or a segment with
        too few distinct speeds to fit.
    """
    if first_segment not in FIRST_SEGMENT_MODES:
        raise ValueError(f"first_segment must be one of {FIRST_SEGMENT_MODES}, got {first_segment!r}")
    v, y = _as_xy(v, I, "v", "I", 3)
    _check_v(v)

    if optimise_breakpoints:
        k = int(breakpoints) if np.ndim(breakpoints) == 0 else len(breakpoints)
        cand = np.unique(v)[:-1] if candidates is None else np.unique(np.asarray(candidates, dtype=float))
        cand = cand[cand > 0]
        n_combos = sum(1 for _ in itertools.combinations(range(cand.size), k)) if cand.size < 60 else None
        if n_combos is None or n_combos > 200_000:
            raise ValueError(f"too many breakpoint combinations for {cand.size} candidates; pass fewer candidates")
        best = None
        for combo in itertools.combinations(cand, k):
            res = _piecewise_lsq(v, y, np.asarray(combo), first_segment, continuous)
            if res is not None and (best is None or res[0] < best[1][0]):
                best = (np.asarray(combo), res)
        if best is None:
            raise ValueError("no breakpoint combination leaves every segment with enough distinct speeds")
        bp, (sse, slopes, intercepts) = best
    else:
        bp = np.asarray(breakpoints, dtype=float).ravel()
        _check_piecewise(bp, [0] * (bp.size + 1), [0] * (bp.size + 1), name="breakpoints")
        res = _piecewise_lsq(v, y, bp, first_segment, continuous)
        if res is None:
            raise ValueError(
                f"breakpoints {bp.tolist()} leave a segment with too few distinct speeds "
                f"(a free segment needs 2, a through-origin first segment 1)"
            )
        sse, slopes, intercepts = res
    return PiecewiseLinearFit(tuple(float(b) for b in bp), slopes, intercepts, first_segment, bool(continuous),
                              sse, _r2(y, sse), v.size)


def _fit_exp_separable(x, y, basis, sign, scale_range):
    """Least squares of y = basis·θ + A·exp(sign·x/s) by variable projection on s.

    For fixed s the model is linear in (θ, A), so only the scale s is searched: a log grid
    followed by a bounded scalar refinement. Returns (theta, A, s, sse).
    """
    def solve(log_s):
        e = np.exp(sign * x / np.exp(log_s))
        norm = np.max(np.abs(e))  # keep the exponential column O(1) for a well-conditioned lstsq
        if not np.isfinite(norm) or norm == 0.0:
            return np.inf, None, None  # scale so extreme that the column under- or overflows
        X = np.column_stack(basis + [e / norm])
        coef, sse = _lstsq(X, y)
        return sse, coef[:-1], coef[-1] / norm

    lo, hi = np.log(scale_range[0]), np.log(scale_range[1])
    grid = np.linspace(lo, hi, 241)
    sses = np.array([solve(g)[0] for g in grid])
    i = int(np.argmin(sses))
    bracket = (grid[max(i - 1, 0)], grid[min(i + 1, grid.size - 1)])
    res = optimize.minimize_scalar(lambda g: solve(g)[0], bounds=bracket, method="bounded",
                                   options={"xatol": 1e-10})
    log_s = res.x if res.fun <= sses[i] else grid[i]
    sse, theta, amp = solve(log_s)
    return theta, amp, float(np.exp(log_s)), sse


@dataclass(frozen=True)
class LinearExponentialFit:
    """Least-squares I_μλ = a(λ − λ₀) + b·exp((λ − λ₀)/c), form of paper Eq. 21.

    Attributes
    ----------
    a, b, c : float
        Coefficients [-].
    lam0 : float
        Centre λ₀ [-].
    sse, r2 : float
        Residual sum of squares and R² of the index [-].
    n : int
        Number of points.
    """

    a: float
    b: float
    c: float
    lam0: float
    sse: float
    r2: float
    n: int

    def __call__(self, lam):
        return linear_exponential(lam, self.a, self.b, self.c, self.lam0)


def fit_linear_exponential(lam, I, lam0: float = 0.632, c_range=(1e-3, 10.0)) -> LinearExponentialFit:
    """Fit the location-irregularity index of paper Eq. 21 (a, b, c) by least squares.

    Parameters
    ----------
    lam : array_like
        Track-spectrum cumulative probabilities [-].
    I : array_like
        Index values I_μλ [-] (e.g. from :func:`irregularity_index_mu`).
    lam0 : float
        Centre of the form, the characteristic λ = 0.632 [-].
    c_range : (float, float)
        Search range of the exponential scale c [-].

    Returns
    -------
    LinearExponentialFit
    """
    lam, y = _as_xy(lam, I, "lam", "I", 4)
    x = lam - lam0
    (a,), b, c, sse = _fit_exp_separable(x, y, [x], +1.0, c_range)
    return LinearExponentialFit(float(a), float(b), c, float(lam0), sse, _r2(y, sse), lam.size)


@dataclass(frozen=True)
class CubicFit:
    """Least-squares I_βλ = c₁λ + c₂λ² + c₃λ³, form of paper Eq. 22.

    Attributes
    ----------
    c1, c2, c3 : float
        Coefficients [-].
    sse, r2 : float
        Residual sum of squares and R² (about the mean, although the fit has no intercept).
    n : int
        Number of points.
    """

    c1: float
    c2: float
    c3: float
    sse: float
    r2: float
    n: int

    def __call__(self, lam):
        return cubic_through_origin(lam, self.c1, self.c2, self.c3)


def fit_cubic_through_origin(lam, I) -> CubicFit:
    """Fit the scale-irregularity index of paper Eq. 22 by linear least squares.

    The cubic has no constant term because β(v, 0) = 0 makes I_βλ(0) = 0 (Eq. 20).

    Parameters
    ----------
    lam : array_like
        Track-spectrum cumulative probabilities [-].
    I : array_like
        Index values I_βλ [-] (e.g. from :func:`irregularity_index_beta`).
    """
    lam, y = _as_xy(lam, I, "lam", "I", 4)
    (c1, c2, c3), sse = _lstsq(np.column_stack([lam, lam**2, lam**3]), y)
    return CubicFit(float(c1), float(c2), float(c3), sse, _r2(y, sse), lam.size)


@dataclass(frozen=True)
class BoundaryFit:
    """Least-squares boundary λ = a·exp(−v/b) + c, form of paper Eqs. 13–14.

    Attributes
    ----------
    a : float
        Amplitude [-].
    b : float
        Decay speed [km h⁻¹].
    c : float
        Offset [-] (0 unless fitted).
    sse, r2 : float
        Residual sum of squares and R² in λ [-].
    n : int
        Number of crossing points used.
    v_cross, lam_cross : tuple of float
        The crossing speeds [km h⁻¹] and their λ [-] the curve was fitted to.
    """

    a: float
    b: float
    c: float
    sse: float
    r2: float
    n: int
    v_cross: tuple
    lam_cross: tuple

    def __call__(self, v):
        return boundary_lambda(v, self.a, self.b, self.c)


def _first_crossing(v: np.ndarray, y: np.ndarray, threshold: float):
    """Speed where y(v) first rises through threshold, linearly interpolated; None if it does not."""
    above = y >= threshold
    if above[0] or not above.any():
        return None  # dynamic already at the lowest speed, or never: the crossing is not bracketed
    j = int(np.argmax(above))
    return v[j - 1] + (threshold - y[j - 1]) * (v[j] - v[j - 1]) / (y[j] - y[j - 1])


def fit_boundary(v, lam, values, threshold: float, *, fit_offset: bool = False,
                 b_range=(1.0, 1.0e4)) -> BoundaryFit:
    """Quasi-static/dynamic boundary from a (λ, v) grid of μ or β, form of paper Eqs. 13–14.

    For each λ the speed where ``values`` first rises through ``threshold`` (μ = 1.01 for
    Eq. 13, β = 0.01 for Eq. 14) is found by linear interpolation in v; λ = a·exp(−v/b) + c is
    then fitted to those (v, λ) points by least squares in λ. Rows that never cross, or are
    already above the threshold at the lowest speed, have no bracketed crossing and are left out.

    Parameters
    ----------
    v : array_like
        Strictly increasing speeds of the grid columns [km h⁻¹].
    lam : array_like
        λ of the grid rows [-].
    values : array_like
        Grid of μ or β, shape (len(lam), len(v)) [-].
    threshold : float
        Level that defines the boundary [-].
    fit_offset : bool
        Fit c as well (Eq. 14) instead of fixing c = 0 (Eq. 13).
    b_range : (float, float)
        Search range of the decay speed b [km h⁻¹].

    Returns
    -------
    BoundaryFit

    Raises
    ------
    ValueError
        For a malformed grid or too few crossings to fit.
    """
    v = np.asarray(v, dtype=float).ravel()
    lam = np.asarray(lam, dtype=float).ravel()
    values = np.asarray(values, dtype=float)
    if values.shape != (lam.size, v.size):
        raise ValueError(f"values must have shape (len(lam), len(v)) = {(lam.size, v.size)}, got {values.shape}")
    if v.size < 2 or np.any(np.diff(v) <= 0):
        raise ValueError("v must hold at least 2 strictly increasing speeds [km/h]")
    if not np.all(np.isfinite(values)):
        raise ValueError("values must be finite (no NaN)")
    pts = [(vc, lk) for lk, row in zip(lam, values) if (vc := _first_crossing(v, row, threshold)) is not None]
    n_par = 3 if fit_offset else 2
    if len(pts) <= n_par:
        raise ValueError(f"only {len(pts)} lam rows cross threshold={threshold}; need more than {n_par}")
    vc, lc = (np.array(t) for t in zip(*pts))
    basis = [np.ones_like(vc)] if fit_offset else []
    theta, a, b, sse = _fit_exp_separable(vc, lc, basis, -1.0, b_range)
    c = float(theta[0]) if fit_offset else 0.0
    return BoundaryFit(float(a), b, c, sse, _r2(lc, sse), vc.size, tuple(vc.tolist()), tuple(lc.tolist()))
