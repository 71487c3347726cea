"""The curves of the three-parameter DAF predictor (paper Sections 4.2–4.3): μ(v, λ), β(v, λ) and their
coefficients.

The Gumbel parameters μ(v, λ) and β(v, λ) fitted to every (speed, irregularity) scenario are normalised
by speed and by track-spectrum cumulative probability (Eqs. 15–20, :mod:`vtdaf.stats.normalisation`); the
indices are fitted by the simple curves here (Eqs. 17, 18, 21, 22, with the quasi-static/dynamic boundary
of Eqs. 13–14) and recombined into μ(v, λ) (Eq. 23) and β(v, λ) (Eq. 24).  The curves are fitted to a
(v, λ) grid by :mod:`vtdaf.stats.fitting`; the paper's printed coefficients come from :mod:`vtdaf.paper`.
The distributions of the DAF that μ and β give (φ of Eq. 25, Eqs. 26–27) are in
:mod:`vtdaf.stats.predictor_distributions`.

Symbols and units
-----------------
v : train speed [km h⁻¹];  λ : track-spectrum cumulative probability [-], 0 ≤ λ < 1;
μ, β : Gumbel location and scale of the DAF [-]; I : a dimensionless index.

Piecewise speed indices use right-closed segments as printed in Eqs. 17–18: with breakpoints
b₁ < … < b_k, segment 0 covers [0, b₁], segment j covers (b_j, b_{j+1}], the last (b_k, ∞).

The checks (:func:`check_speed`, :func:`check_lam`, :func:`check_piecewise`), :func:`coefficients_or_paper`
and μ, β on checked arguments (:func:`mu_unchecked`, :func:`beta_unchecked`) also serve the distributions and
the fits, which check their arguments once and then evaluate the curves at many points.

Pure numpy: no I/O, no plotting.
"""

from __future__ import annotations

import warnings
from dataclasses import asdict, dataclass, fields

import numpy as np

from vtdaf import paper

__all__ = [
    "PredictorCoefficients",
    "piecewise_linear",
    "linear_exponential",
    "cubic_through_origin",
    "boundary_lambda",
    "predict_mu",
    "predict_beta",
    # for the distributions and the fits, on arguments they have checked
    "coefficients_or_paper",
    "check_piecewise",
    "check_speed",
    "check_lam",
    "mu_unchecked",
    "beta_unchecked",
]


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
            check_piecewise(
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



def check_piecewise(breakpoints, slopes, intercepts, name: str = "piecewise") -> None:
    """Raise ValueError naming ``name`` unless ``breakpoints`` [km h⁻¹] are > 0 and strictly increasing and
    there is one more slope and intercept than breakpoints (the form of :func:`piecewise_linear`)."""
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


def coefficients_or_paper(coef: PredictorCoefficients | None) -> PredictorCoefficients:
    """``coef``, or the paper's printed coefficients (:meth:`PredictorCoefficients.paper`) when it is None."""
    return PredictorCoefficients.paper() if coef is None else coef


# =========================================================================== validation


def check_speed(v, coef: PredictorCoefficients | None = None) -> np.ndarray:
    """``v`` [km h⁻¹] as a float array; ValueError unless finite and ≥ 0.  With ``coef``, a speed above its
    ``v_max`` warns that the speed indices are extrapolated (the warning points at the caller's caller)."""
    v = np.asarray(v, dtype=float)
    if np.any(~np.isfinite(v)) or np.any(v < 0):
        raise ValueError("v must be finite and >= 0 km/h")
    if coef is not None and np.any(v > coef.v_max):
        warnings.warn(
            f"v > v_max = {coef.v_max} km/h: the speed indices are extrapolated beyond the fitted range",
            stacklevel=3,
        )
    return v


def check_lam(lam) -> np.ndarray:
    """``lam`` [-] as a float array; ValueError unless it lies in [0, 1)."""
    lam = np.asarray(lam, dtype=float)
    if np.any(~((lam >= 0) & (lam < 1))):
        raise ValueError("lam must lie in [0, 1) (track-spectrum cumulative probability)")
    return lam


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
    check_piecewise(breakpoints, slopes, intercepts)
    v = check_speed(v)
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


# =========================================================================== μ and β, Eqs. 23–24


def _speed_mu(v, c: PredictorCoefficients):
    return piecewise_linear(v, c.mu_v_breakpoints, c.mu_v_slopes, c.mu_v_intercepts)


def _speed_beta(v, c: PredictorCoefficients):
    return piecewise_linear(v, c.beta_v_breakpoints, c.beta_v_slopes, c.beta_v_intercepts)


def _irr_mu(lam, c: PredictorCoefficients):
    return linear_exponential(lam, c.mu_lam_a, c.mu_lam_b, c.mu_lam_c, c.lam_mid)


def _irr_beta(lam, c: PredictorCoefficients):
    return cubic_through_origin(lam, c.beta_lam_c1, c.beta_lam_c2, c.beta_lam_c3)


def mu_unchecked(v, lam, c):
    """μ(v, λ) of Eq. 23 for coefficients ``c`` and arguments already checked (:func:`check_speed`,
    :func:`check_lam`): :func:`predict_mu` without its checks, broadcast over v and λ."""
    i_v = _speed_mu(v, c)
    return i_v * _irr_mu(lam, c) * (c.mu_char_high - c.mu_char_mid) + i_v * (c.mu_char_mid - 1.0) + 1.0


def beta_unchecked(v, lam, c):
    """β(v, λ) of Eq. 24 for coefficients ``c`` and arguments already checked: :func:`predict_beta` without
    its checks, broadcast over v and λ."""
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
    c = coefficients_or_paper(coef)
    out = np.asarray(mu_unchecked(check_speed(v, c), check_lam(lam), c))
    return out[()] if out.ndim == 0 else out


def predict_beta(v, lam, coef: PredictorCoefficients | None = None):
    """Scale parameter β(v, λ) = I_βv I_βλ β(400, 0.632), paper Eq. 24.

    Parameters as :func:`predict_mu`. β = 0 at λ = 0 or v = 0 (no dispersion).
    """
    c = coefficients_or_paper(coef)
    out = np.asarray(beta_unchecked(check_speed(v, c), check_lam(lam), c))
    return out[()] if out.ndim == 0 else out

