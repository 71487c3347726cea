"""The normalisation of the (v, λ) parameter grid and the predictor's fit (paper Sections 4.2–4.3): the
indices of Eqs. 15, 16, 19 and 20, the regressions of Eqs. 13, 14, 17, 18, 21 and 22 on them, and the
predictor coefficients those give.

The Gumbel parameters μ(v, λ) and β(v, λ) of the grid (:func:`vtdaf.stats.study.parameter_grid`) are
normalised by speed (Eqs. 15–16) and by track-spectrum cumulative probability (Eqs. 19–20); the indices
are fitted by the curves of :mod:`vtdaf.stats.predictor_curves` (:mod:`vtdaf.stats.fitting`), whose
coefficients, with the characteristic values read off the grid, are this run's predictor.
:func:`normalisation` returns the three: the index table, the tidy regression table and the
:class:`~vtdaf.stats.predictor_curves.PredictorCoefficients`.  Functions that return a table also return
its units dict (column -> unit string) for :func:`vtdaf.io.write_table`.

Conventions (choices the paper leaves open)
-------------------------------------------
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
  search is well posed (see :func:`vtdaf.stats.fitting.fit_piecewise_linear`).

No plotting and no I/O here.
"""

from __future__ import annotations

import warnings
from typing import NamedTuple

import numpy as np
import pandas as pd

from vtdaf import paper, tables
from vtdaf.stats import fitting
from vtdaf.stats.predictor_curves import PredictorCoefficients
from vtdaf.stats.study import as_grid

__all__ = [
    "ratio",
    "speed_index_mu",
    "speed_index_beta",
    "irregularity_index_mu",
    "irregularity_index_beta",
    "PAPER_SEGMENTS",
    "Normalisation",
    "normalisation",
    "boundary_coefficients",
]

_LAM_MID, _LAM_HIGH, _V_CHAR = paper.LAM_MID, paper.LAM_HIGH, paper.V_CHAR_KMH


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


# =========================================================================== the grid's indices, regressions and fit


def _pivot(grid: pd.DataFrame, col: str) -> pd.DataFrame:
    """(λ × v) table of one parameter; raises if the grid is not rectangular."""
    t = grid.pivot(index="lam", columns="v_kmh", values=col).sort_index().sort_index(axis=1)
    if t.isna().any().any():
        holes = [(v, lam) for lam, row in t.iterrows() for v, x in row.items() if np.isnan(x)]
        raise ValueError(f"the (v, lam) grid is not rectangular; missing (v_kmh, lam): {holes[:8]}")
    return t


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


#: The paper's segment labels of Eqs. 17-18, e.g. "(100,300]", which name the rows of the comparison.
PAPER_SEGMENTS = {"Eq. 17": paper.segment_labels(paper.EQ17["breakpoints"]),
                   "Eq. 18": paper.segment_labels(paper.EQ18["breakpoints"])}


def _piecewise_rows(eq, variant, fit: fitting.PiecewiseLinearFit, v_max, fitted_first) -> list[dict]:
    labels = paper.segment_labels(fit.breakpoints, v_max)
    paper_labels = PAPER_SEGMENTS[eq]
    rows = []
    base = {"equation": eq, "variant": variant, "r2": fit.r2, "sse": fit.sse, "n": fit.n}
    for j, (s, i) in enumerate(zip(fit.slopes, fit.intercepts)):
        for kind, val, unit in (("slope", s, "h/km"), ("intercept", i, "-")):
            if j == 0 and kind not in fitted_first:
                continue  # fixed by the constraint of the first segment, not fitted
            key = f"{eq} {kind} {paper_labels[j]}"
            paper_value = paper.COMPARISON_VALUES.get(key, np.nan) if variant == "paper_breakpoints" else np.nan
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
                     "value": float(val), "unit": unit, "paper_value": paper.COMPARISON_VALUES.get(f"{eq} {name}", np.nan),
                     "r2": r2, "sse": sse, "n": n})
    return rows


class Normalisation(NamedTuple):
    """What :func:`normalisation` returns, by name (a tuple too: ``indices, units, regression, reg_units,
    coef = normalisation(...)``)."""

    indices: pd.DataFrame            # one row per grid point, units ``units``
    units: dict
    regression: pd.DataFrame         # the fits' coefficients, tidy, units ``reg_units``
    reg_units: dict
    coef: PredictorCoefficients   # this run's predictor


def normalisation(fits: pd.DataFrame, *, v_min_lambda_fit: float = 100.0, min_denominator: float = 1e-6,
                  continuous_speed_fits: bool = True, speed_breakpoints: str = "fitted") -> Normalisation:
    """Indices of Eqs. 15, 16, 19, 20 and the fits of Eqs. 13, 14, 17, 18, 21, 22.

    Parameters
    ----------
    fits : DataFrame
        The combined fit table (:func:`vtdaf.stats.study.combine_fits`) or a parameter grid
        (:func:`vtdaf.stats.study.parameter_grid`, columns ``v_kmh``, ``lam``, ``mu``, ``beta``) on a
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
    Normalisation
        A named tuple of the five below.
    indices : DataFrame
        One row per grid point: μ, β, the normalising values μ(400, λ), β(400, λ),
        μ(v, 0.632), μ(v, 0.99), β(v, 0.632) and the four indices; units :data:`vtdaf.tables.NORMALISATION_INDICES`.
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
    grid = as_grid(fits)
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
    I_mu_v = speed_index_mu(MU, M400, min_denominator=min_denominator)
    I_beta_v = speed_index_beta(BETA, B400, min_denominator=min_denominator)
    I_mu_lam = irregularity_index_mu(MU, M632, M99, min_denominator=min_denominator)
    I_beta_lam = irregularity_index_beta(BETA, B632, min_denominator=min_denominator)
    bcast = np.broadcast_to
    idx = pd.DataFrame({
        "v_kmh": V.ravel(), "lam": L.ravel(), "mu": MU.ravel(), "beta": BETA.ravel(),
        "mu_400": bcast(M400, MU.shape).ravel(), "beta_400": bcast(B400, MU.shape).ravel(),
        "mu_0632": bcast(M632, MU.shape).ravel(), "mu_099": bcast(M99, MU.shape).ravel(),
        "beta_0632": bcast(B632, MU.shape).ravel(),
        "I_mu_v": I_mu_v.ravel(), "I_beta_v": I_beta_v.ravel(),
        "I_mu_lam": I_mu_lam.ravel(), "I_beta_lam": I_beta_lam.ravel(),
    }).sort_values(["v_kmh", "lam"]).reset_index(drop=True)

    printed = PredictorCoefficients.paper()
    v_max = float(v.max())
    rows: list[dict] = []

    # Eqs. 17-18: pooled over λ
    def non_negative_fit(vv, yy, bp, mode, continuous, **kw):
        fit = fitting.fit_piecewise_linear(vv, yy, bp, mode, continuous=continuous, **kw)
        if mode == "through_origin" and fit.slopes[0] < 0:
            # β cannot be negative: with s₀ ≥ 0 imposed the least-squares optimum (a convex problem with one
            # violated bound) lies on the bound, s₀ = 0, which is the "zero" first segment.
            fit = fitting.fit_piecewise_linear(vv, yy, bp, "zero", continuous=continuous, **kw)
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

    f17 = speed_fits("I_mu_v", "Eq. 17", printed.mu_v_breakpoints, "zero", ())
    f18 = speed_fits("I_beta_v", "Eq. 18", printed.beta_v_breakpoints, "through_origin", ("slope",))

    # Eqs. 21-22: pooled over v > v_min_lambda_fit
    sel = idx["v_kmh"] > v_min_lambda_fit
    ok = sel & idx["I_mu_lam"].notna()
    f21 = fitting.fit_linear_exponential(idx.loc[ok, "lam"], idx.loc[ok, "I_mu_lam"], lam0=_LAM_MID)
    rows += _simple_rows("Eq. 21", [("a", f21.a, "-"), ("b", f21.b, "-"), ("c", f21.c, "-"), ("R2", f21.r2, "-")],
                         f21.r2, f21.sse, f21.n)
    ok = sel & idx["I_beta_lam"].notna()
    f22 = fitting.fit_cubic_through_origin(idx.loc[ok, "lam"], idx.loc[ok, "I_beta_lam"])
    rows += _simple_rows("Eq. 22", [("c1", f22.c1, "-"), ("c2", f22.c2, "-"), ("c3", f22.c3, "-"),
                                    ("R2", f22.r2, "-")], f22.r2, f22.sse, f22.n)

    # Eqs. 13-14: boundaries from the grid
    for eq, table, thr, offset in (("Eq. 13", mu_t, paper.EQ13_THRESHOLD_MU, False),
                                   ("Eq. 14", beta_t, paper.EQ14_THRESHOLD_BETA, True)):
        names = ("a", "b", "c") if offset else ("a", "b")
        try:
            bf = fitting.fit_boundary(v, lam, table.to_numpy(), thr, fit_offset=offset)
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

    reg = pd.DataFrame(rows, columns=list(tables.REGRESSION.columns))
    reg["segment"] = reg["segment"].astype(np.int64)
    reg["n"] = reg["n"].astype(np.int64)

    coef = PredictorCoefficients(
        mu_v_breakpoints=f17.breakpoints, mu_v_slopes=f17.slopes, mu_v_intercepts=f17.intercepts,
        beta_v_breakpoints=f18.breakpoints, beta_v_slopes=f18.slopes, beta_v_intercepts=f18.intercepts,
        mu_lam_a=f21.a, mu_lam_b=f21.b, mu_lam_c=f21.c,
        beta_lam_c1=f22.c1, beta_lam_c2=f22.c2, beta_lam_c3=f22.c3,
        mu_char_high=m99, mu_char_mid=m632, beta_char_mid=b632,
        v_char=_V_CHAR, lam_mid=_LAM_MID, lam_high=_LAM_HIGH, v_min=0.0, v_max=v_max,
    )
    return Normalisation(idx, tables.NORMALISATION_INDICES.units, reg, tables.REGRESSION.units, coef)


def boundary_coefficients(regression_df: pd.DataFrame, equation: str) -> tuple[float, float, float]:
    """(a, b, c) of a boundary λ = a exp(-v/b) + c (paper Eqs. 13-14) from the regression table of
    :func:`normalisation`; c = 0 when the equation has no offset."""
    r = regression_df[regression_df["equation"] == equation].set_index("coefficient")["value"]
    return tuple(float(r.get(k, 0.0)) for k in ("a", "b", "c"))
