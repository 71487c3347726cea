"""Normalisation indices and the three-parameter DAF predictor (paper Sections 4.2–4.4).

The Gumbel parameters μ(v, λ) and β(v, λ) fitted to every (speed, irregularity) scenario are
normalised by speed (paper Eqs. 15–16) and by track-spectrum cumulative probability
(Eqs. 19–20); the indices are fitted by simple curves (Eqs. 17, 18, 21, 22) and recombined into
μ(v, λ) (Eq. 23) and β(v, λ) (Eq. 24), whose Gumbel quantile is the predictor
φ(v, λ, p) (Eq. 25). Integrating the conditional Gumbel CDF over λ gives the total-probability
and interval-conditional distributions of Eqs. 26–27. The curves are fitted to a (v, λ) grid
by :mod:`vtdaf.stats.fitting`; the paper's printed coefficients come from :mod:`vtdaf.paper`.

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

import warnings
from dataclasses import asdict, dataclass, fields
from functools import lru_cache

import numpy as np

from vtdaf import paper
from vtdaf.stats.extremes import gumbel_cdf, gumbel_ppf

# scipy.optimize (12 MB of a process's RSS) is imported by the two functions that solve with it, so that a
# figure job drawing the predictor's curves does without it (as vtdaf.stats.extremes does).

__all__ = [
    "PredictorCoefficients",
    "COEFFICIENT_UNITS",
    "CdfCrossing",
    "ratio",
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
]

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

    mu_v_breakpoints: tuple = paper.EQ17["breakpoints"]
    mu_v_slopes: tuple = paper.EQ17["slopes"]
    mu_v_intercepts: tuple = paper.EQ17["intercepts"]
    beta_v_breakpoints: tuple = paper.EQ18["breakpoints"]
    beta_v_slopes: tuple = paper.EQ18["slopes"]
    beta_v_intercepts: tuple = paper.EQ18["intercepts"]
    mu_lam_a: float = paper.EQ21["a"]
    mu_lam_b: float = paper.EQ21["b"]
    mu_lam_c: float = paper.EQ21["c"]
    beta_lam_c1: float = paper.EQ22["c1"]
    beta_lam_c2: float = paper.EQ22["c2"]
    beta_lam_c3: float = paper.EQ22["c3"]
    mu_char_high: float = paper.MU_CHAR_HIGH
    mu_char_mid: float = paper.MU_CHAR_MID
    beta_char_mid: float = paper.BETA_CHAR_MID
    v_char: float = paper.V_CHAR_KMH
    lam_mid: float = paper.LAM_MID
    lam_high: float = paper.LAM_HIGH
    v_min: float = 0.0
    v_max: float = paper.V_MAX_KMH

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

    def to_table(self):
        """The coefficients as a tidy DataFrame, one row per number: ``name``, ``index`` (the position within
        a tuple-valued field, -1 for a scalar field) and ``value`` (units vary by field, see above)."""
        import pandas as pd

        rows = []
        for name, value in self.to_dict().items():
            if isinstance(value, list):
                rows += [{"name": name, "index": i, "value": float(x)} for i, x in enumerate(value)]
            else:
                rows.append({"name": name, "index": -1, "value": float(value)})
        df = pd.DataFrame(rows)
        df["index"] = df["index"].astype("int64")
        return df

    @classmethod
    def from_table(cls, df) -> PredictorCoefficients:
        """Inverse of :meth:`to_table`."""
        out: dict = {}
        for name, g in df.groupby("name", sort=False):
            g = g.sort_values("index")
            out[name] = float(g["value"].iloc[0]) if (g["index"] < 0).all() else [float(x) for x in g["value"]]
        return cls.from_dict(out)


#: Units of :meth:`PredictorCoefficients.to_table`.
COEFFICIENT_UNITS = {"name": "-", "index": "-", "value": "varies"}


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


def ratio(num, den, name: str, min_denominator: float | None = None):
    """num/den elementwise, the form of every index of Eqs. 15-20 (and of a relative residual): a zero
    denominator raises ValueError naming ``name``, or with ``min_denominator`` every ``|den| <= min_denominator``
    gives NaN."""
    num, den = np.broadcast_arrays(np.asarray(num, dtype=float), np.asarray(den, dtype=float))
    if min_denominator is None:
        if np.any(den == 0):
            raise ValueError(f"{name}: the normalising difference is zero, the index is undefined")
        r = num / den
    else:
        # A grid's normalising difference can be noise (μ(400, λ) - 1 near λ = 0): left out, not divided.
        r = np.full(num.shape, np.nan)
        ok = np.abs(den) > min_denominator
        r[ok] = num[ok] / den[ok]
    return r[()] if r.ndim == 0 else r


def speed_index_mu(mu_v, mu_400, *, min_denominator: float | None = None):
    """Location-speed index I_μv = (μ(v, λ) − 1)/(μ(400, λ) − 1), paper Eq. 15.

    Uses μ(0, λ) = 1 (no dynamic effect at rest).

    Parameters
    ----------
    mu_v : array_like
        Location parameter at speed v [-].
    mu_400 : array_like
        Location parameter at the normalising speed 400 km/h, same λ [-].
    min_denominator : float, optional
        Where the normalising difference is at most this in magnitude the index is NaN; by default a zero
        difference raises ``ValueError``.
    """
    return ratio(np.asarray(mu_v, dtype=float) - 1.0, np.asarray(mu_400, dtype=float) - 1.0, "speed_index_mu",
                  min_denominator)


def speed_index_beta(beta_v, beta_400, *, min_denominator: float | None = None):
    """Scale-speed index I_βv = β(v, λ)/β(400, λ), paper Eq. 16 (β(0, λ) = 0).

    Parameters
    ----------
    beta_v, beta_400 : array_like
        Scale parameters at speed v and at 400 km/h, same λ [-].
    min_denominator : float, optional
        As :func:`speed_index_mu`.
    """
    return ratio(beta_v, beta_400, "speed_index_beta", min_denominator)


def irregularity_index_mu(mu_lam, mu_0632, mu_099, *, min_denominator: float | None = None):
    """Location-irregularity index I_μλ = (μ(v, λ) − μ(v, 0.632))/(μ(v, 0.99) − μ(v, 0.632)), Eq. 19.

    Parameters
    ----------
    mu_lam, mu_0632, mu_099 : array_like
        Location parameters at λ, at λ = 0.632 and at λ = 0.99, same speed [-].
    min_denominator : float, optional
        As :func:`speed_index_mu`.
    """
    mu_0632 = np.asarray(mu_0632, dtype=float)
    return ratio(np.asarray(mu_lam, dtype=float) - mu_0632, np.asarray(mu_099, dtype=float) - mu_0632,
                  "irregularity_index_mu", min_denominator)


def irregularity_index_beta(beta_lam, beta_0632, *, min_denominator: float | None = None):
    """Scale-irregularity index I_βλ = β(v, λ)/β(v, 0.632), paper Eq. 20 (β(v, 0) = 0).

    Parameters
    ----------
    beta_lam, beta_0632 : array_like
        Scale parameters at λ and at λ = 0.632, same speed [-].
    min_denominator : float, optional
        As :func:`speed_index_mu`.
    """
    return ratio(beta_lam, beta_0632, "irregularity_index_beta", min_denominator)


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


def linear_exponential(lam, a, b, c, lam0=paper.LAM_MID):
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
    from scipy import optimize

    x = optimize.brentq(lambda t: float(diff(t)), grid[k], grid[k + 1], xtol=1e-12)
    return CdfCrossing(p=float(gumbel_cdf(x, mu_ref, beta_ref)), phi=float(x))
