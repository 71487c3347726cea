"""The whole-study analysis: per-scenario fits, the (v, λ) parameter grid, the normalisation
and predictor fits, and the comparison with the numbers the paper prints (Sections 3.2–4.4).

Every function takes and returns pandas DataFrames; functions that return a table also return
its units dict (column -> unit string) for :func:`vtdaf.io.write_table`.

Conventions (choices the paper leaves open)
-------------------------------------------
* The grid μ(v, λ), β(v, λ) is the Gumbel least-squares fit of each scenario (paper Eq. 12,
  Section 3.2), averaged over seeds when a (v, λ) has several.
* v = 0 is implicit (μ(0, λ) = 1, β(0, λ) = 0, Eqs. 15–16); it is never added as a row.
* μ(v, 0.632), μ(v, 0.99), β(v, 0.632) are interpolated linearly in λ when the grid lacks
  those levels; μ(400, λ), β(400, λ) must be on the grid.
* Speed indices (Eqs. 15–16) are pooled over every λ whose normalising difference
  μ(400, λ) − 1 or β(400, λ) exceeds ``min_denominator``; λ = 0 drops out of Eq. 16 because
  β(400, 0) = 0 there.
* Irregularity indices (Eqs. 19–20) are pooled over speeds v > ``v_min_lambda_fit``
  (100 km/h): below it μ(v, 0.99) − μ(v, 0.632) and β(v, 0.632) are near zero (Eq. 17 sets
  I_μv = 0 there), so the ratios are noise over noise.
* Eq. 17/18 fits with the paper's breakpoints use independent segments (the form as printed);
  the extra rows with fitted breakpoints use continuous segments, for which the breakpoint
  search is well posed (see :func:`vtdaf.stats.predictor.fit_piecewise_linear`).

No plotting and no I/O here.
"""

from __future__ import annotations

import warnings

import numpy as np
import pandas as pd

from vtdaf.stats import extremes
from vtdaf.stats import predictor as pr

__all__ = [
    "PAPER_VALUES",
    "FIT_UNITS",
    "GRID_UNITS",
    "KEYS",
    "fit_scenario",
    "combine_fits",
    "parameter_grid",
    "normalisation",
    "residual_table",
    "prediction_table",
    "conditional_table",
    "paper_comparison",
    "table7_comparison_rows",
]

KEYS = ["v_kmh", "lam", "seed"]

#: Every number of the paper that this module recomputes, keyed by the ``where`` label of
#: :func:`paper_comparison`. Relative residuals of Table 8 are fractions (-0.80 % -> -0.0080).
PAPER_VALUES: dict[str, float] = {
    # Eqs. 13-14: boundaries lambda = a exp(-v/b) + c
    "Eq. 13 a": 47.95,
    "Eq. 13 b": 27.23,
    "Eq. 14 a": 26.36,
    "Eq. 14 b": 29.76,
    "Eq. 14 c": 0.025,
    # Eq. 17: location-speed index
    "Eq. 17 slope (100,300]": 0.0041,
    "Eq. 17 intercept (100,300]": -0.41,
    "Eq. 17 slope (300,500]": 0.002,
    "Eq. 17 intercept (300,500]": 0.22,
    # Eq. 18: scale-speed index
    "Eq. 18 slope (0,100]": 0.0003,
    "Eq. 18 slope (100,350]": 0.0035,
    "Eq. 18 intercept (100,350]": -0.32,
    "Eq. 18 slope (350,500]": 0.0021,
    "Eq. 18 intercept (350,500]": 0.17,
    # Eqs. 21-22: irregularity indices
    "Eq. 21 a": 1.08,
    "Eq. 21 b": 0.003,
    "Eq. 21 c": 0.07,
    "Eq. 21 R2": 0.9916,
    "Eq. 22 c1": 3.91,
    "Eq. 22 c2": -6.94,
    "Eq. 22 c3": 5.09,
    "Eq. 22 R2": 0.9856,
    # Eqs. 23-24: characteristic values
    "Eq. 23 mu(400,0.99)": 1.4397,
    "Eq. 23 mu(400,0.632)": 1.1994,
    "Eq. 23 mu(400,0.99)-mu(400,0.632)": 0.2403,
    "Eq. 23 mu(400,0.632)-1": 0.1994,
    "Eq. 24 beta(400,0.632)": 0.1187,
    # Table 8: residuals of Eqs. 23-24 (predicted - simulated)
    "Table 8 mu min residual": -0.0111,
    "Table 8 mu min relative residual": -0.0080,
    "Table 8 mu max residual": 0.0349,
    "Table 8 mu max relative residual": 0.0254,
    "Table 8 beta min residual": -0.0254,
    "Table 8 beta min relative residual": -0.0542,
    "Table 8 beta max residual": 0.0162,
    "Table 8 beta max relative residual": 0.0442,
    # Table 9: Prediction columns (Eq. 25)
    "Table 9 prediction v=200 lam=0.632 p=0.57": 1.11,
    "Table 9 prediction v=200 lam=0.632 p=0.75": 1.14,
    "Table 9 prediction v=200 lam=0.632 p=0.95": 1.21,
    "Table 9 prediction v=200 lam=0.99 p=0.57": 1.22,
    "Table 9 prediction v=200 lam=0.99 p=0.75": 1.28,
    "Table 9 prediction v=200 lam=0.99 p=0.95": 1.44,
    "Table 9 prediction v=300 lam=0.632 p=0.57": 1.22,
    "Table 9 prediction v=300 lam=0.632 p=0.75": 1.27,
    "Table 9 prediction v=300 lam=0.632 p=0.95": 1.43,
    "Table 9 prediction v=300 lam=0.99 p=0.57": 1.44,
    "Table 9 prediction v=300 lam=0.99 p=0.75": 1.56,
    "Table 9 prediction v=300 lam=0.99 p=0.95": 1.88,
    "Table 9 prediction v=350 lam=0.632 p=0.57": 1.25,
    "Table 9 prediction v=350 lam=0.632 p=0.75": 1.32,
    "Table 9 prediction v=350 lam=0.632 p=0.95": 1.51,
    "Table 9 prediction v=350 lam=0.99 p=0.57": 1.51,
    "Table 9 prediction v=350 lam=0.99 p=0.75": 1.66,
    "Table 9 prediction v=350 lam=0.99 p=0.95": 2.05,
    "Table 9 prediction v=400 lam=0.632 p=0.57": 1.27,
    "Table 9 prediction v=400 lam=0.632 p=0.75": 1.36,
    "Table 9 prediction v=400 lam=0.632 p=0.95": 1.57,
    "Table 9 prediction v=400 lam=0.99 p=0.57": 1.56,
    "Table 9 prediction v=400 lam=0.99 p=0.75": 1.73,
    "Table 9 prediction v=400 lam=0.99 p=0.95": 2.16,
    "Table 9 prediction v=500 lam=0.632 p=0.57": 1.33,
    "Table 9 prediction v=500 lam=0.632 p=0.75": 1.43,
    "Table 9 prediction v=500 lam=0.632 p=0.95": 1.68,
    "Table 9 prediction v=500 lam=0.99 p=0.57": 1.67,
    "Table 9 prediction v=500 lam=0.99 p=0.75": 1.87,
    "Table 9 prediction v=500 lam=0.99 p=0.95": 2.39,
    # Section 4.3 design values (Eq. 25)
    "Sec. 4.3 phi(300,0.99,0.95)": 1.87,
    "Sec. 4.3 phi(300,0.632,0.75)": 1.27,
    "Sec. 4.3 phi(400,0.99,0.95)": 2.16,
    "Sec. 4.3 phi(400,0.632,0.75)": 1.36,
    # Fig. 13 / Section 4.4 at 400 km/h (Eq. 27); the second interval is misprinted in the text
    "Fig. 13 p=0.95 lam in [0.25,0.5)": 1.42,
    "Fig. 13 p=0.95 lam in [0.5,0.75)": 1.58,
    "Fig. 13 p=0.95 lam in [0.75,1)": 1.91,
    "Fig. 13 p=0.75 lam in [0.25,0.5)": 1.25,
    "Fig. 13 p=0.75 lam in [0.5,0.75)": 1.36,
    "Fig. 13 p=0.75 lam in [0.75,1)": 1.55,
    "Fig. 13 crossing p": 0.83,
    # Sections 3.2 and 4.2
    "Sec. 4.2 min Gumbel R2": 0.95,
    "Sec. 3.2 sample count v=400 lam=0.632": 634,
}

_GOF = ("sse", "r2", "rmse")

FIT_UNITS: dict[str, str] = {
    "v_kmh": "km/h", "lam": "-", "seed": "-", "n": "-", "mean": "-", "sd": "-", "skew": "-",
    **{f"gumbel_lsq_{k}": "-" for k in ("mu", "beta", *_GOF)},
    **{f"gumbel_mle_{k}": "-" for k in ("mu", "beta", *_GOF)},
    **{f"normal_{k}": "-" for k in ("mean", "sd", *_GOF)},
    "ks_normal_d": "-", "ks_gumbel_d": "-", "ks_d_crit_95": "-", "ks_normal_reject": "-",
    "ks_gumbel_reject": "-",
}

GRID_UNITS: dict[str, str] = {"v_kmh": "km/h", "lam": "-", "mu": "-", "beta": "-", "n_seeds": "-",
                              "gumbel_lsq_r2_min": "-"}

_LAM_MID, _LAM_HIGH, _V_CHAR = 0.632, 0.99, 400.0


# =========================================================================== per scenario


def _check_columns(df: pd.DataFrame, cols, name: str) -> None:
    missing = [c for c in cols if c not in df.columns]
    if missing:
        raise ValueError(f"{name} lacks column(s) {missing}; it has {list(df.columns)}")


def fit_scenario(daf: pd.DataFrame) -> tuple[pd.DataFrame, dict]:
    """Gumbel and normal fits and K–S tests of one scenario's DAF sample (Tables 5 and 6).

    Parameters
    ----------
    daf : DataFrame
        The DAF table of one scenario (:func:`vtdaf.model.scenario.daf_table`): key columns
        ``v_kmh`` [km h⁻¹], ``lam`` [-], ``seed`` [-] with a single value each, and ``daf`` [-]
        (paper Eq. 11).

    Returns
    -------
    (DataFrame, dict)
        One row: keys; ``n``, ``mean``, ``sd``, ``skew``; Gumbel least-squares (the paper's
        estimator) and maximum-likelihood location/scale with SSE, R², RMSE against the ECDF;
        normal (moments) mean/sd with the same scores; K–S statistics of both, the 0.95 critical
        value 1.36/√n and the reject decisions. Units dict :data:`FIT_UNITS`.

    Raises
    ------
    ValueError
        If columns are missing or the table holds more than one scenario.
    """
    _check_columns(daf, KEYS + ["daf"], "daf table")
    keys = daf[KEYS].drop_duplicates()
    if len(keys) != 1:
        raise ValueError(f"daf table must hold one scenario, found {len(keys)}: {keys.to_dict('records')[:5]}")
    x = daf["daf"].to_numpy(dtype=float)
    d = extremes.describe(x)
    g = extremes.fit_gumbel_lsq(x)
    m = extremes.fit_gumbel_mle(x)
    nf = extremes.fit_normal(x)
    ks_n = extremes.ks_test(x, "normal", nf)
    ks_g = extremes.ks_test(x, "gumbel", g)
    k = keys.iloc[0]
    row = {"v_kmh": float(k["v_kmh"]), "lam": float(k["lam"]), "seed": int(k["seed"]),
           "n": int(d["n"]), "mean": d["mean"], "sd": d["sd"], "skew": d["skew"]}
    for prefix, fit in (("gumbel_lsq", g), ("gumbel_mle", m)):
        row.update({f"{prefix}_mu": fit.mu, f"{prefix}_beta": fit.beta})
        row.update({f"{prefix}_{s}": getattr(fit, s) for s in _GOF})
    row.update({"normal_mean": nf.mean, "normal_sd": nf.sd, **{f"normal_{s}": getattr(nf, s) for s in _GOF}})
    row.update({"ks_normal_d": ks_n.d, "ks_gumbel_d": ks_g.d, "ks_d_crit_95": ks_g.d_crit_95,
                "ks_normal_reject": ks_n.reject, "ks_gumbel_reject": ks_g.reject})
    df = pd.DataFrame([row])
    df["seed"] = df["seed"].astype(np.int64)
    return df, dict(FIT_UNITS)


def combine_fits(fits: list[pd.DataFrame]) -> tuple[pd.DataFrame, dict]:
    """Concatenate per-scenario fit rows, sorted by (v, λ, seed).

    Raises
    ------
    ValueError
        If the list is empty or a scenario appears twice.
    """
    if len(fits) == 0:
        raise ValueError("combine_fits needs at least one fit table")
    df = pd.concat(list(fits), ignore_index=True)
    _check_columns(df, FIT_UNITS, "fit table")
    dup = df.duplicated(KEYS)
    if dup.any():
        raise ValueError(f"scenario(s) fitted twice: {df.loc[dup, KEYS].to_dict('records')[:5]}")
    df = df.sort_values(KEYS, kind="stable").reset_index(drop=True)
    return df[list(FIT_UNITS)], dict(FIT_UNITS)


def parameter_grid(fits: pd.DataFrame) -> pd.DataFrame:
    """μ(v, λ) and β(v, λ): the Gumbel least-squares parameters, mean over seeds.

    Returns
    -------
    DataFrame
        Columns ``v_kmh`` [km h⁻¹], ``lam`` [-], ``mu`` [-], ``beta`` [-], ``n_seeds`` [-],
        ``gumbel_lsq_r2_min`` [-], sorted by (v, λ); units :data:`GRID_UNITS`. The implicit
        v = 0 point (μ = 1, β = 0) is not added.
    """
    _check_columns(fits, ["v_kmh", "lam", "gumbel_lsq_mu", "gumbel_lsq_beta"], "fits")
    r2 = fits["gumbel_lsq_r2"] if "gumbel_lsq_r2" in fits else pd.Series(np.nan, index=fits.index)
    g = (fits.assign(_r2=r2).groupby(["v_kmh", "lam"], sort=True)
         .agg(mu=("gumbel_lsq_mu", "mean"), beta=("gumbel_lsq_beta", "mean"),
              n_seeds=("gumbel_lsq_mu", "size"), gumbel_lsq_r2_min=("_r2", "min"))
         .reset_index())
    g["n_seeds"] = g["n_seeds"].astype(np.int64)
    return g


def _as_grid(fits_or_grid: pd.DataFrame) -> pd.DataFrame:
    if {"mu", "beta"} <= set(fits_or_grid.columns):
        return fits_or_grid
    return parameter_grid(fits_or_grid)


def _pivot(grid: pd.DataFrame, col: str) -> pd.DataFrame:
    """(λ × v) table of one parameter; raises if the grid is not rectangular."""
    t = grid.pivot(index="lam", columns="v_kmh", values=col).sort_index().sort_index(axis=1)
    if t.isna().any().any():
        holes = [(v, lam) for lam, row in t.iterrows() for v, x in row.items() if np.isnan(x)]
        raise ValueError(f"the (v, lam) grid is not rectangular; missing (v_kmh, lam): {holes[:8]}")
    return t


# =========================================================================== normalisation


def _at_lam(table: pd.DataFrame, lam0: float, what: str) -> pd.Series:
    """Values at λ = lam0 for every speed, interpolated linearly in λ if lam0 is not on the grid."""
    lam = table.index.to_numpy(dtype=float)
    hit = np.isclose(lam, lam0, rtol=0, atol=1e-9)
    if hit.any():
        return table.iloc[int(np.argmax(hit))]
    if not lam.min() < lam0 < lam.max():
        raise ValueError(f"{what} needs lam = {lam0}, which lies outside the grid's lam range "
                         f"[{lam.min()}, {lam.max()}]; add it to the scenario grid")
    return pd.Series({v: float(np.interp(lam0, lam, table[v].to_numpy())) for v in table.columns})


def _at_v(table: pd.DataFrame, v0: float, what: str) -> pd.Series:
    v = table.columns.to_numpy(dtype=float)
    hit = np.isclose(v, v0, rtol=0, atol=1e-9)
    if not hit.any():
        raise ValueError(f"{what} needs v = {v0:g} km/h on the grid (the normalising speed of Eqs. 15-16); "
                         f"grid speeds are {v.tolist()}")
    return table.iloc[:, int(np.argmax(hit))]


def _safe_ratio(num: np.ndarray, den: np.ndarray, min_den: float) -> np.ndarray:
    num, den = np.broadcast_arrays(np.asarray(num, float), np.asarray(den, float))
    out = np.full(num.shape, np.nan)
    ok = np.abs(den) > min_den
    out[ok] = num[ok] / den[ok]
    return out


INDEX_UNITS = {"v_kmh": "km/h", "lam": "-", "mu": "-", "beta": "-", "mu_400": "-", "beta_400": "-",
               "mu_0632": "-", "mu_099": "-", "beta_0632": "-", "I_mu_v": "-", "I_beta_v": "-",
               "I_mu_lam": "-", "I_beta_lam": "-"}

REGRESSION_UNITS = {"equation": "-", "variant": "-", "coefficient": "-", "segment": "-", "value": "varies",
                    "unit": "-", "paper_value": "varies", "r2": "-", "sse": "-", "n": "-"}

_PAPER_SEGMENTS = {"Eq. 17": ["(0,100]", "(100,300]", "(300,500]"],
                   "Eq. 18": ["(0,100]", "(100,350]", "(350,500]"]}


def _segment_labels(bp, v_max) -> list[str]:
    edges = [0.0, *bp, v_max]
    return [f"({edges[i]:g},{edges[i + 1]:g}]" for i in range(len(edges) - 1)]


def _piecewise_rows(eq, variant, fit: pr.PiecewiseLinearFit, v_max, fitted_first) -> list[dict]:
    labels = _segment_labels(fit.breakpoints, v_max)
    paper_labels = _PAPER_SEGMENTS[eq]
    rows = []
    base = {"equation": eq, "variant": variant, "r2": fit.r2, "sse": fit.sse, "n": fit.n}
    for j, (s, i) in enumerate(zip(fit.slopes, fit.intercepts)):
        for kind, val, unit in (("slope", s, "h/km"), ("intercept", i, "-")):
            if j == 0 and kind not in fitted_first:
                continue  # fixed by the constraint of the first segment, not fitted
            key = f"{eq} {kind} {paper_labels[j]}"
            paper_value = PAPER_VALUES.get(key, np.nan) if variant == "paper_breakpoints" else np.nan
            rows.append({**base, "coefficient": f"{kind} {labels[j]}", "segment": j, "value": float(val),
                         "unit": unit, "paper_value": paper_value})
    if variant == "fitted_breakpoints":
        for j, b in enumerate(fit.breakpoints):
            rows.append({**base, "coefficient": f"breakpoint {j + 1}", "segment": j + 1, "value": float(b),
                         "unit": "km/h", "paper_value": np.nan})
    return rows


def _simple_rows(eq, names_values_units, r2, sse, n) -> list[dict]:
    rows = []
    for name, val, unit in names_values_units:
        rows.append({"equation": eq, "variant": "paper_form", "coefficient": name, "segment": -1,
                     "value": float(val), "unit": unit, "paper_value": PAPER_VALUES.get(f"{eq} {name}", np.nan),
                     "r2": r2, "sse": sse, "n": n})
    return rows


def normalisation(fits: pd.DataFrame, *, v_min_lambda_fit: float = 100.0, min_denominator: float = 1e-6,
                  continuous_speed_fits: bool = True, speed_breakpoints: str = "fitted"):
    """Indices of Eqs. 15, 16, 19, 20 and the fits of Eqs. 13, 14, 17, 18, 21, 22.

    Parameters
    ----------
    fits : DataFrame
        The combined fit table (:func:`combine_fits`) or a parameter grid
        (:func:`parameter_grid`, columns ``v_kmh``, ``lam``, ``mu``, ``beta``) on a
        rectangular (v, λ) grid that includes v = 400 km/h.
    v_min_lambda_fit : float
        Only speeds v > this [km h⁻¹] enter the Eq. 21/22 fits (module docstring).
    min_denominator : float
        An index whose normalising difference is at most this [-] is left NaN and out of the fits.
    continuous_speed_fits : bool
        Fit Eqs. 17–18 at the paper's breakpoints as continuous piecewise lines (default), as the printed
        coefficients are (their segments meet at 100, 300 and 350 km/h to the printed digits); otherwise
        each segment is fitted to its own points and the predictor, hence every design DAF, jumps at the
        breakpoints.
    speed_breakpoints : {"fitted", "paper"}
        Which Eq. 17–18 fit the predictor takes: the continuous one whose two breakpoints are chosen by
        least squares over the grid speeds (default; the paper's 100/300 and 100/350 km/h came from its own
        data), or the one at the paper's breakpoints.  Both are in ``regression``; the fitted one falls back
        to the paper's breakpoints when the grid has too few speeds to search.

    Returns
    -------
    indices : DataFrame
        One row per grid point: μ, β, the normalising values μ(400, λ), β(400, λ),
        μ(v, 0.632), μ(v, 0.99), β(v, 0.632) and the four indices; units :data:`INDEX_UNITS`.
    units : dict
    regression : DataFrame
        Tidy rows (equation, variant, coefficient, segment, value, unit, paper_value, r2, sse, n).
        Variants: ``paper_breakpoints`` (Eqs. 17–18 with 100/300 and 100/350 km/h, continuous unless
        ``continuous_speed_fits`` is False),
        ``fitted_breakpoints`` (two breakpoints searched over the grid speeds, continuous),
        ``paper_form`` (Eqs. 13, 14, 21, 22) and ``characteristic`` (Eqs. 23–24 points).
    reg_units : dict
    coef : PredictorCoefficients
        This run's predictor: the Eq. 17/18 fits chosen by ``speed_breakpoints``, Eq. 21/22 fits and the
        characteristic values μ(400, 0.99), μ(400, 0.632), β(400, 0.632) read off the grid.

    Raises
    ------
    ValueError
        If 400 km/h is not on the grid, λ = 0.632 or 0.99 cannot be interpolated, the grid is
        not rectangular, or a segment has too few speeds to fit.
    """
    if speed_breakpoints not in ("fitted", "paper"):
        raise ValueError(f"speed_breakpoints must be 'fitted' or 'paper', got {speed_breakpoints!r}")
    grid = _as_grid(fits)
    mu_t, beta_t = _pivot(grid, "mu"), _pivot(grid, "beta")
    v = mu_t.columns.to_numpy(dtype=float)
    lam = mu_t.index.to_numpy(dtype=float)

    mu400 = _at_v(mu_t, _V_CHAR, "normalisation")
    beta400 = _at_v(beta_t, _V_CHAR, "normalisation")
    mu632 = _at_lam(mu_t, _LAM_MID, "normalisation (Eq. 19)")
    mu99 = _at_lam(mu_t, _LAM_HIGH, "normalisation (Eq. 19)")
    beta632 = _at_lam(beta_t, _LAM_MID, "normalisation (Eq. 20)")

    V, L = np.meshgrid(v, lam)  # shape (lam, v)
    MU, BETA = mu_t.to_numpy(), beta_t.to_numpy()
    M400 = mu400.to_numpy()[:, None]
    B400 = beta400.to_numpy()[:, None]
    M632, M99, B632 = (s.reindex(mu_t.columns).to_numpy()[None, :] for s in (mu632, mu99, beta632))
    I_mu_v = _safe_ratio(MU - 1.0, M400 - 1.0, min_denominator)
    I_beta_v = _safe_ratio(BETA, B400, min_denominator)
    I_mu_lam = _safe_ratio(MU - M632, M99 - M632, min_denominator)
    I_beta_lam = _safe_ratio(BETA, B632, min_denominator)
    bcast = np.broadcast_to
    idx = pd.DataFrame({
        "v_kmh": V.ravel(), "lam": L.ravel(), "mu": MU.ravel(), "beta": BETA.ravel(),
        "mu_400": bcast(M400, MU.shape).ravel(), "beta_400": bcast(B400, MU.shape).ravel(),
        "mu_0632": bcast(M632, MU.shape).ravel(), "mu_099": bcast(M99, MU.shape).ravel(),
        "beta_0632": bcast(B632, MU.shape).ravel(),
        "I_mu_v": I_mu_v.ravel(), "I_beta_v": I_beta_v.ravel(),
        "I_mu_lam": I_mu_lam.ravel(), "I_beta_lam": I_beta_lam.ravel(),
    }).sort_values(["v_kmh", "lam"]).reset_index(drop=True)

    paper = pr.PredictorCoefficients.paper()
    v_max = float(v.max())
    rows: list[dict] = []

    # Eqs. 17-18: pooled over λ
    def non_negative_fit(vv, yy, bp, mode, continuous, **kw):
        fit = pr.fit_piecewise_linear(vv, yy, bp, mode, continuous=continuous, **kw)
        if mode == "through_origin" and fit.slopes[0] < 0:
            # β cannot be negative: with s₀ ≥ 0 imposed the least-squares optimum (a convex problem with one
            # violated bound) lies on the bound, s₀ = 0, which is the "zero" first segment.
            fit = pr.fit_piecewise_linear(vv, yy, bp, "zero", continuous=continuous, **kw)
        return fit

    def speed_fits(col, eq, bp, mode, fitted_first):
        ok = idx[col].notna()
        vv, yy = idx.loc[ok, "v_kmh"].to_numpy(), idx.loc[ok, col].to_numpy()
        fixed = non_negative_fit(vv, yy, bp, mode, continuous_speed_fits)
        rows.extend(_piecewise_rows(eq, "paper_breakpoints", fixed, v_max, fitted_first))
        free = None
        try:
            free = non_negative_fit(vv, yy, len(bp), mode, True, optimise_breakpoints=True)
            rows.extend(_piecewise_rows(eq, "fitted_breakpoints", free, v_max, fitted_first))
        except ValueError as err:
            warnings.warn(f"{eq} with fitted breakpoints skipped: {err}", stacklevel=3)
        if speed_breakpoints == "fitted" and free is not None:
            return free
        return fixed

    f17 = speed_fits("I_mu_v", "Eq. 17", paper.mu_v_breakpoints, "zero", ())
    f18 = speed_fits("I_beta_v", "Eq. 18", paper.beta_v_breakpoints, "through_origin", ("slope",))

    # Eqs. 21-22: pooled over v > v_min_lambda_fit
    sel = idx["v_kmh"] > v_min_lambda_fit
    ok = sel & idx["I_mu_lam"].notna()
    f21 = pr.fit_linear_exponential(idx.loc[ok, "lam"], idx.loc[ok, "I_mu_lam"], lam0=_LAM_MID)
    rows += _simple_rows("Eq. 21", [("a", f21.a, "-"), ("b", f21.b, "-"), ("c", f21.c, "-"), ("R2", f21.r2, "-")],
                         f21.r2, f21.sse, f21.n)
    ok = sel & idx["I_beta_lam"].notna()
    f22 = pr.fit_cubic_through_origin(idx.loc[ok, "lam"], idx.loc[ok, "I_beta_lam"])
    rows += _simple_rows("Eq. 22", [("c1", f22.c1, "-"), ("c2", f22.c2, "-"), ("c3", f22.c3, "-"),
                                    ("R2", f22.r2, "-")], f22.r2, f22.sse, f22.n)

    # Eqs. 13-14: boundaries from the grid
    for eq, table, thr, offset in (("Eq. 13", mu_t, 1.01, False), ("Eq. 14", beta_t, 0.01, True)):
        names = ("a", "b", "c") if offset else ("a", "b")
        try:
            bf = pr.fit_boundary(v, lam, table.to_numpy(), thr, fit_offset=offset)
            vals, r2, sse, n = (bf.a, bf.b, bf.c), bf.r2, bf.sse, bf.n
        except ValueError as err:
            warnings.warn(f"{eq} boundary not fitted: {err}", stacklevel=2)
            vals, r2, sse, n = (np.nan,) * 3, np.nan, np.nan, 0
        units = {"a": "-", "b": "km/h", "c": "-"}
        rows += _simple_rows(eq, [(k, x, units[k]) for k, x in zip(names, vals)], r2, sse, n)

    # Eqs. 23-24: characteristic points of this run
    m99 = float(mu99[mu400.name])
    m632 = float(mu632[mu400.name])
    b632 = float(beta632[beta400.name])
    for eq, name, val in (("Eq. 23", "mu(400,0.99)", m99), ("Eq. 23", "mu(400,0.632)", m632),
                          ("Eq. 23", "mu(400,0.99)-mu(400,0.632)", m99 - m632),
                          ("Eq. 23", "mu(400,0.632)-1", m632 - 1.0), ("Eq. 24", "beta(400,0.632)", b632)):
        rows += _simple_rows(eq, [(name, val, "-")], np.nan, np.nan, 1)
        rows[-1]["variant"] = "characteristic"

    reg = pd.DataFrame(rows, columns=list(REGRESSION_UNITS))
    reg["segment"] = reg["segment"].astype(np.int64)
    reg["n"] = reg["n"].astype(np.int64)

    coef = pr.PredictorCoefficients(
        mu_v_breakpoints=f17.breakpoints, mu_v_slopes=f17.slopes, mu_v_intercepts=f17.intercepts,
        beta_v_breakpoints=f18.breakpoints, beta_v_slopes=f18.slopes, beta_v_intercepts=f18.intercepts,
        mu_lam_a=f21.a, mu_lam_b=f21.b, mu_lam_c=f21.c,
        beta_lam_c1=f22.c1, beta_lam_c2=f22.c2, beta_lam_c3=f22.c3,
        mu_char_high=m99, mu_char_mid=m632, beta_char_mid=b632,
        v_char=_V_CHAR, lam_mid=_LAM_MID, lam_high=_LAM_HIGH, v_min=0.0, v_max=v_max,
    )
    return idx, dict(INDEX_UNITS), reg, dict(REGRESSION_UNITS), coef


# =========================================================================== Tables 8 and 9, Fig. 13

RESIDUAL_UNITS = {"parameter": "-", "min_residual": "-", "min_rel_residual": "-", "v_kmh_at_min": "km/h",
                  "lam_at_min": "-", "max_residual": "-", "max_rel_residual": "-", "v_kmh_at_max": "km/h",
                  "lam_at_max": "-", "min_rel_any": "-", "max_rel_any": "-", "n_points": "-",
                  "v_set_kmh": "km/h", "lam_set": "-"}


def residual_table(fits: pd.DataFrame, coef: pr.PredictorCoefficients, *, v_range=(100.0, 500.0),
                   lam_range=(0.0, 0.99)) -> tuple[pd.DataFrame, dict]:
    """Residuals of Eqs. 23–24 against the simulated grid, Table 8.

    Residual = predicted − simulated; relative residual = residual / simulated. The set is every
    grid point with v_range[0] < v ≤ v_range[1] (default (100, 500] km/h: below 100 km/h
    Eq. 17 sets I_μv = 0 by construction) and lam_range[0] ≤ λ ≤ lam_range[1] (default all
    λ of the paper's grid). Relative residuals are undefined where the simulated value is 0
    (β at λ = 0 on a noise-free grid); such points are left out of the extremes. On simulated
    data β(v, 0) > 0 while Eq. 24 gives 0, so λ = 0 then yields relative β residuals of −100 %;
    pass ``lam_range=(0.1, 0.99)`` to leave it out.

    Returns
    -------
    (DataFrame, dict)
        Rows ``mu`` and ``beta``: the smallest and largest residual with its relative residual
        and location, the extreme relative residuals over the set, the point count and the
        speeds/λ of the set (as ``;``-joined strings).
    """
    grid = _as_grid(fits)
    sel = ((grid["v_kmh"] > v_range[0]) & (grid["v_kmh"] <= v_range[1])
           & (grid["lam"] >= lam_range[0]) & (grid["lam"] <= lam_range[1]))
    g = grid.loc[sel]
    if g.empty:
        raise ValueError(f"no grid point with v in ({v_range[0]}, {v_range[1]}] km/h and lam in {lam_range}")
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # v_max extrapolation warnings are the caller's concern
        pred = {"mu": pr.predict_mu(g["v_kmh"], g["lam"], coef), "beta": pr.predict_beta(g["v_kmh"], g["lam"], coef)}
    rows = []
    for name, p in pred.items():
        sim = g[name].to_numpy()
        res = np.asarray(p) - sim
        rel = _safe_ratio(res, sim, 0.0)
        # points with a zero simulated value (β at λ = 0) have no relative residual; they are
        # left out of the extremes unless nothing else is left
        cand = np.flatnonzero(np.isfinite(rel)) if np.isfinite(rel).any() else np.arange(res.size)
        i, j = int(cand[np.argmin(res[cand])]), int(cand[np.argmax(res[cand])])
        rows.append({"parameter": name,
                     "min_residual": res[i], "min_rel_residual": rel[i], "v_kmh_at_min": g["v_kmh"].iloc[i],
                     "lam_at_min": g["lam"].iloc[i],
                     "max_residual": res[j], "max_rel_residual": rel[j], "v_kmh_at_max": g["v_kmh"].iloc[j],
                     "lam_at_max": g["lam"].iloc[j],
                     "min_rel_any": np.nanmin(rel) if np.isfinite(rel).any() else np.nan,
                     "max_rel_any": np.nanmax(rel) if np.isfinite(rel).any() else np.nan,
                     "n_points": int(res.size),
                     "v_set_kmh": ";".join(f"{x:g}" for x in sorted(g["v_kmh"].unique())),
                     "lam_set": ";".join(f"{x:g}" for x in sorted(g["lam"].unique()))})
    return pd.DataFrame(rows, columns=list(RESIDUAL_UNITS)), dict(RESIDUAL_UNITS)


PREDICTION_UNITS = {"v_kmh": "km/h", "lam": "-", "p": "-", "prediction": "-", "simulation": "-",
                    "empirical": "-", "difference": "-", "rel_difference": "-"}

TABLE9_V = (200.0, 300.0, 350.0, 400.0, 500.0)
TABLE9_LAM = (0.632, 0.99)
TABLE9_P = (0.57, 0.75, 0.95)


def prediction_table(fits: pd.DataFrame, coef: pr.PredictorCoefficients, dafs=None, *, speeds=TABLE9_V,
                     lams=TABLE9_LAM, probabilities=TABLE9_P) -> tuple[pd.DataFrame, dict]:
    """Predicted and simulated DAF quantiles, Table 9.

    Parameters
    ----------
    fits : DataFrame
        Fit table or parameter grid; ``simulation`` is the Gumbel quantile (Eq. 25 form) of the
        scenario's own μ, β (mean over seeds), NaN where the scenario was not run.
    coef : PredictorCoefficients
        Predictor for the ``prediction`` column (Eq. 25).
    dafs : DataFrame or list of DataFrame, optional
        DAF tables; ``empirical`` is then the p-quantile of the pooled sample (linear
        interpolation, ``numpy.quantile``), else NaN.

    Returns
    -------
    (DataFrame, dict)
        One row per (v, λ, p); ``difference`` = prediction − simulation, ``rel_difference`` =
        difference / simulation.
    """
    grid = _as_grid(fits)
    if dafs is not None and not isinstance(dafs, pd.DataFrame):
        dafs = pd.concat(list(dafs), ignore_index=True)
    rows = []
    for v in speeds:
        for lam in lams:
            hit = grid[np.isclose(grid["v_kmh"], v) & np.isclose(grid["lam"], lam)]
            sample = None
            if dafs is not None:
                s = dafs.loc[np.isclose(dafs["v_kmh"], v) & np.isclose(dafs["lam"], lam), "daf"]
                sample = s.to_numpy(dtype=float) if len(s) else None
            for p in probabilities:
                with warnings.catch_warnings():
                    warnings.simplefilter("ignore")
                    pred = float(pr.phi(v, lam, p, coef))
                sim = (float(extremes.gumbel_ppf(p, hit["mu"].iloc[0], hit["beta"].iloc[0]))
                       if len(hit) else np.nan)
                emp = float(np.quantile(sample, p)) if sample is not None else np.nan
                rows.append({"v_kmh": float(v), "lam": float(lam), "p": float(p), "prediction": pred,
                             "simulation": sim, "empirical": emp, "difference": pred - sim,
                             "rel_difference": (pred - sim) / sim})
    return pd.DataFrame(rows, columns=list(PREDICTION_UNITS)), dict(PREDICTION_UNITS)


CONDITIONAL_UNITS = {"kind": "-", "a": "-", "b": "-", "reference": "-", "v_kmh": "km/h", "p": "-", "daf": "-"}

FIG13_INTERVALS = ((0.25, 0.5), (0.5, 0.75), (0.75, 1.0), (0.0, 1.0))


def conditional_table(coef: pr.PredictorCoefficients, v: float = 400.0, *, probabilities=(0.75, 0.95),
                      intervals=FIG13_INTERVALS) -> tuple[pd.DataFrame, dict]:
    """Interval-conditional DAF quantiles and the CDF crossing of Fig. 13 (Eqs. 26–27).

    Returns
    -------
    (DataFrame, dict)
        ``kind == "quantile"`` rows: DAF with non-exceedance p for λ in [a, b) at speed v.
        ``kind == "crossing"`` rows: where the total-probability CDF ([0, 1)) crosses the
        λ = 0.632 Gumbel CDF, against the model's own μ(v, 0.632), β(v, 0.632)
        (``reference == "model"``) and, at the characteristic speed, against the characteristic
        μ(400, 0.632), β(400, 0.632) of the coefficients (``"characteristic"``): p and the DAF there.
    """
    rows = []
    for a, b in intervals:
        q = pr.conditional_quantile(np.asarray(probabilities, float), v, a, b, coef)
        for p, d in zip(probabilities, np.atleast_1d(q)):
            rows.append({"kind": "quantile", "a": a, "b": b, "reference": "", "v_kmh": float(v), "p": float(p),
                         "daf": float(d)})
    refs = [("model", None)]
    if np.isclose(v, coef.v_char):
        refs.append(("characteristic", (coef.mu_char_mid, coef.beta_char_mid)))
    for name, ref in refs:
        c = pr.cdf_crossing(v, coef, 0.0, 1.0, reference=ref)
        rows.append({"kind": "crossing", "a": 0.0, "b": 1.0, "reference": name, "v_kmh": float(v), "p": c.p,
                     "daf": c.phi})
    return pd.DataFrame(rows, columns=list(CONDITIONAL_UNITS)), dict(CONDITIONAL_UNITS)


# =========================================================================== paper comparison

COMPARISON_UNITS = {"quantity": "-", "where": "-", "unit": "-", "paper": "varies", "ours": "varies",
                    "difference": "varies", "rel_difference": "-"}


def _reg_value(reg: pd.DataFrame, eq: str, coefficient: str | None = None, variant=None, segment=None,
               kind=None) -> float:
    r = reg[reg["equation"] == eq]
    if variant is not None:
        r = r[r["variant"] == variant]
    if segment is not None:
        r = r[(r["segment"] == segment) & r["coefficient"].str.startswith(kind)]
    else:
        r = r[r["coefficient"] == coefficient]
    return float(r["value"].iloc[0]) if len(r) else np.nan


def _lookup(df: pd.DataFrame, **conds) -> float:
    m = np.ones(len(df), bool)
    col = conds.pop("col")
    for k, val in conds.items():
        m &= np.isclose(df[k], val) if isinstance(val, float) else (df[k] == val).to_numpy()
    return float(df.loc[m, col].iloc[0]) if m.any() else np.nan


def table7_comparison_rows(table7: pd.DataFrame) -> list[dict]:
    """Paper-comparison rows of Table 7 (:func:`vtdaf.inspection.management.table7`): the λ of each management value."""
    return [{"quantity": f"lambda of a management value ({r.level})", "where": f"Table 7 {r.measure} = {r.value_mm:g} mm",
             "unit": "-", "paper": float(r.lam_paper), "ours": float(r.lam)} for r in table7.itertuples()]


def paper_comparison(regression_df: pd.DataFrame, residuals: pd.DataFrame, predictions: pd.DataFrame,
                     conditional: pd.DataFrame, fits: pd.DataFrame, extra_rows=None) -> tuple[pd.DataFrame, dict]:
    """One row per number the paper prints and this run recomputes.

    Parameters
    ----------
    regression_df, residuals, predictions, conditional : DataFrame
        Outputs of :func:`normalisation`, :func:`residual_table`, :func:`prediction_table` and
        :func:`conditional_table`.
    fits : DataFrame
        Combined fit table (for the smallest Gumbel R² and the sample count at 400 km/h, λ = 0.632).
    extra_rows : list of dict or DataFrame, optional
        Further rows with at least ``quantity``, ``where``, ``paper``, ``ours`` (``unit`` optional).

    Returns
    -------
    (DataFrame, dict)
        Columns quantity, where, unit, paper (from :data:`PAPER_VALUES`), ours, difference
        (ours − paper) and rel_difference (difference / paper). The Fig. 13 crossing uses the
        ``characteristic`` reference of :func:`conditional_table` when present (the λ = 0.632
        Gumbel CDF with μ(400, 0.632), β(400, 0.632)), else the model's own λ = 0.632 CDF. The
        design values of Section 4.3 are read from the ``prediction`` column of ``predictions``.

    Raises
    ------
    KeyError
        If a recomputed row has no :data:`PAPER_VALUES` entry (a programming error).
    """
    rows: list[tuple[str, str, str, float]] = []  # (quantity, where, unit, ours)

    def add(quantity, where, unit, ours):
        rows.append((quantity, where, unit, float(ours)))

    add("boundary mu = 1.01: amplitude", "Eq. 13 a", "-", _reg_value(regression_df, "Eq. 13", "a"))
    add("boundary mu = 1.01: decay speed", "Eq. 13 b", "km/h", _reg_value(regression_df, "Eq. 13", "b"))
    for k, u in (("a", "-"), ("b", "km/h"), ("c", "-")):
        add(f"boundary beta = 0.01: {k}", f"Eq. 14 {k}", u, _reg_value(regression_df, "Eq. 14", k))
    for eq, name, segs in (("Eq. 17", "location-speed index I_mu_v", ((1, "slope"), (1, "intercept"),
                                                                       (2, "slope"), (2, "intercept"))),
                           ("Eq. 18", "scale-speed index I_beta_v", ((0, "slope"), (1, "slope"), (1, "intercept"),
                                                                     (2, "slope"), (2, "intercept")))):
        for seg, kind in segs:
            label = _PAPER_SEGMENTS[eq][seg]
            add(f"{name} {kind}", f"{eq} {kind} {label}", "h/km" if kind == "slope" else "-",
                _reg_value(regression_df, eq, variant="paper_breakpoints", segment=seg, kind=kind))
    for k in ("a", "b", "c", "R2"):
        add(f"location-irregularity index I_mu_lam {k}", f"Eq. 21 {k}", "-", _reg_value(regression_df, "Eq. 21", k))
    for k in ("c1", "c2", "c3", "R2"):
        add(f"scale-irregularity index I_beta_lam {k}", f"Eq. 22 {k}", "-", _reg_value(regression_df, "Eq. 22", k))
    for eq, k in (("Eq. 23", "mu(400,0.99)"), ("Eq. 23", "mu(400,0.632)"), ("Eq. 23", "mu(400,0.99)-mu(400,0.632)"),
                  ("Eq. 23", "mu(400,0.632)-1"), ("Eq. 24", "beta(400,0.632)")):
        add(f"characteristic value {k}", f"{eq} {k}", "-", _reg_value(regression_df, eq, k))

    for par in ("mu", "beta"):
        for ext in ("min", "max"):
            add(f"{ext} residual of {par}, Eqs. 23-24", f"Table 8 {par} {ext} residual", "-",
                _lookup(residuals, parameter=par, col=f"{ext}_residual"))
            add(f"{ext} relative residual of {par}, Eqs. 23-24", f"Table 8 {par} {ext} relative residual", "-",
                _lookup(residuals, parameter=par, col=f"{ext}_rel_residual"))

    for v in TABLE9_V:
        for lam in TABLE9_LAM:
            for p in TABLE9_P:
                add("predicted DAF phi(v, lam, p), Eq. 25",
                    f"Table 9 prediction v={v:g} lam={lam:g} p={p:g}", "-",
                    _lookup(predictions, v_kmh=v, lam=lam, p=p, col="prediction"))
    for v, lam, p in ((300.0, 0.99, 0.95), (300.0, 0.632, 0.75), (400.0, 0.99, 0.95), (400.0, 0.632, 0.75)):
        add("design DAF, Eq. 25", f"Sec. 4.3 phi({v:g},{lam:g},{p:g})", "-",
            _lookup(predictions, v_kmh=v, lam=lam, p=p, col="prediction"))

    q = conditional[conditional["kind"] == "quantile"]
    for p in (0.95, 0.75):
        for a, b in FIG13_INTERVALS[:3]:
            add("interval-conditional DAF at 400 km/h, Eq. 27", f"Fig. 13 p={p:g} lam in [{a:g},{b:g})", "-",
                _lookup(q, a=float(a), b=float(b), p=float(p), col="daf"))
    cr = conditional[conditional["kind"] == "crossing"]
    pick = cr[cr["reference"] == "characteristic"]
    pick = pick if len(pick) else cr
    add("p where the total-probability CDF crosses the lam = 0.632 Gumbel CDF", "Fig. 13 crossing p", "-",
        float(pick["p"].iloc[0]) if len(pick) else np.nan)

    add("smallest R2 of the Gumbel fits", "Sec. 4.2 min Gumbel R2", "-", float(fits["gumbel_lsq_r2"].min()))
    sel = fits[np.isclose(fits["v_kmh"], 400.0) & np.isclose(fits["lam"], 0.632)]
    add("DAF sample size at 400 km/h, lam = 0.632", "Sec. 3.2 sample count v=400 lam=0.632", "-",
        float(sel["n"].mean()) if len(sel) else np.nan)

    missing = [w for _, w, _, _ in rows if w not in PAPER_VALUES]
    if missing:  # a programming error: every row must name a typed paper value
        raise KeyError(f"no PAPER_VALUES entry for {missing}")
    df = pd.DataFrame(rows, columns=["quantity", "where", "unit", "ours"])
    df["paper"] = df["where"].map(PAPER_VALUES).astype(float)

    if extra_rows is not None:
        extra = pd.DataFrame(extra_rows) if not isinstance(extra_rows, pd.DataFrame) else extra_rows.copy()
        _check_columns(extra, ["quantity", "where", "paper", "ours"], "extra_rows")
        if "unit" not in extra:
            extra["unit"] = "-"
        df = pd.concat([df, extra[["quantity", "where", "unit", "paper", "ours"]]], ignore_index=True)
    df["paper"] = df["paper"].astype(float)
    df["ours"] = df["ours"].astype(float)
    df["difference"] = df["ours"] - df["paper"]
    with np.errstate(divide="ignore", invalid="ignore"):
        df["rel_difference"] = df["difference"] / df["paper"]
    return df[list(COMPARISON_UNITS)], dict(COMPARISON_UNITS)
