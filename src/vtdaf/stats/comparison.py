"""Tables 8–9, Fig. 13 and the comparison with the numbers the paper prints (Sections 3.1–4.4).

Residuals of the predictor against the simulated grid (Table 8), predicted, simulated and empirical DAF
quantiles (Table 9), the interval-conditional quantiles and the CDF crossing of Fig. 13 (Eqs. 26–27), and one
table with a row per printed number this run recomputes, beside the value of :mod:`vtdaf.paper`.

Every function takes and returns pandas DataFrames with a units dict.  No plotting and no I/O here.
"""

from __future__ import annotations

import warnings

import numpy as np
import pandas as pd

from vtdaf import paper, tables
from vtdaf.model.naming import monitored_fasteners
from vtdaf.stats import extremes
from vtdaf.stats import predictor_curves as pc
from vtdaf.stats import predictor_distributions as pdist
from vtdaf.stats.normalisation import PAPER_SEGMENTS, ratio
from vtdaf.stats.study import as_grid, check_columns

__all__ = [
    "residual_table",
    "prediction_table",
    "conditional_table",
    "paper_comparison",
    "table7_comparison_rows",
    "INFLUENCE_FRACTION",
    "influence_lengths",
    "influence_length_rows",
]


def residual_table(fits: pd.DataFrame, coef: pc.PredictorCoefficients, *, v_range=(100.0, 500.0),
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
    grid = as_grid(fits)
    sel = ((grid["v_kmh"] > v_range[0]) & (grid["v_kmh"] <= v_range[1])
           & (grid["lam"] >= lam_range[0]) & (grid["lam"] <= lam_range[1]))
    g = grid.loc[sel]
    if g.empty:
        raise ValueError(f"no grid point with v in ({v_range[0]}, {v_range[1]}] km/h and lam in {lam_range}")
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # v_max extrapolation warnings are the caller's concern
        pred = {"mu": pc.predict_mu(g["v_kmh"], g["lam"], coef), "beta": pc.predict_beta(g["v_kmh"], g["lam"], coef)}
    rows = []
    for name, p in pred.items():
        sim = g[name].to_numpy()
        res = np.asarray(p) - sim
        rel = ratio(res, sim, "relative residual", min_denominator=0.0)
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
    return pd.DataFrame(rows, columns=list(tables.TABLE8_RESIDUALS.columns)), tables.TABLE8_RESIDUALS.units


TABLE9_V, TABLE9_LAM, TABLE9_P = paper.TABLE9_SPEEDS_KMH, paper.TABLE9_LAMS, paper.TABLE9_PROBABILITIES


def prediction_table(fits: pd.DataFrame, coef: pc.PredictorCoefficients, dafs=None, *, speeds=TABLE9_V,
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
    grid = as_grid(fits)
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
                    pred = float(pdist.phi(v, lam, p, coef))
                sim = (float(extremes.gumbel_ppf(p, hit["mu"].iloc[0], hit["beta"].iloc[0]))
                       if len(hit) else np.nan)
                emp = float(np.quantile(sample, p)) if sample is not None else np.nan
                rows.append({"v_kmh": float(v), "lam": float(lam), "p": float(p), "prediction": pred,
                             "simulation": sim, "empirical": emp, "difference": pred - sim,
                             "rel_difference": (pred - sim) / sim})
    return pd.DataFrame(rows, columns=list(tables.TABLE9_PREDICTIONS.columns)), tables.TABLE9_PREDICTIONS.units


#: The λ intervals of Fig. 13 and the total probability [0, 1).
FIG13_INTERVALS = (*paper.FIG13_INTERVALS, (0.0, 1.0))


def conditional_table(coef: pc.PredictorCoefficients, v: float = paper.FIG13_SPEED_KMH, *, probabilities=(0.75, 0.95),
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
        q = pdist.conditional_quantile(np.asarray(probabilities, float), v, a, b, coef)
        for p, d in zip(probabilities, np.atleast_1d(q)):
            rows.append({"kind": "quantile", "a": a, "b": b, "reference": "", "v_kmh": float(v), "p": float(p),
                         "daf": float(d)})
    refs = [("model", None)]
    if np.isclose(v, coef.v_char):
        refs.append(("characteristic", (coef.mu_char_mid, coef.beta_char_mid)))
    for name, ref in refs:
        c = pdist.cdf_crossing(v, coef, 0.0, 1.0, reference=ref)
        rows.append({"kind": "crossing", "a": 0.0, "b": 1.0, "reference": name, "v_kmh": float(v), "p": c.p,
                     "daf": c.phi})
    return pd.DataFrame(rows, columns=list(tables.FIG13_CONDITIONAL.columns)), tables.FIG13_CONDITIONAL.units


# =========================================================================== paper comparison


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
        Columns quantity, where, unit, paper (from :data:`vtdaf.paper.COMPARISON_VALUES`), ours, difference
        (ours − paper) and rel_difference (difference / paper). The Fig. 13 crossing uses the
        ``characteristic`` reference of :func:`conditional_table` when present (the λ = 0.632
        Gumbel CDF with μ(400, 0.632), β(400, 0.632)), else the model's own λ = 0.632 CDF. The
        design values of Section 4.3 are read from the ``prediction`` column of ``predictions``.

    Raises
    ------
    KeyError
        If a recomputed row has no :data:`paper.COMPARISON_VALUES` entry (a programming error).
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
            label = PAPER_SEGMENTS[eq][seg]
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
    for v, lam, p in paper.SEC43_DESIGN:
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
    sel = fits[np.isclose(fits["v_kmh"], paper.V_CHAR_KMH) & np.isclose(fits["lam"], paper.LAM_MID)]
    add("DAF sample size at 400 km/h, lam = 0.632", "Sec. 3.2 sample count v=400 lam=0.632", "-",
        float(sel["n"].mean()) if len(sel) else np.nan)

    missing = [w for _, w, _, _ in rows if w not in paper.COMPARISON_VALUES]
    if missing:  # a programming error: every row must name a typed paper value
        raise KeyError(f"no paper.COMPARISON_VALUES entry for {missing}")
    df = pd.DataFrame(rows, columns=["quantity", "where", "unit", "ours"])
    df["paper"] = df["where"].map(paper.COMPARISON_VALUES).astype(float)

    if extra_rows is not None:
        extra = pd.DataFrame(extra_rows) if not isinstance(extra_rows, pd.DataFrame) else extra_rows.copy()
        check_columns(extra, ["quantity", "where", "paper", "ours"], "extra_rows")
        if "unit" not in extra:
            extra["unit"] = "-"
        df = pd.concat([df, extra[["quantity", "where", "unit", "paper", "ours"]]], ignore_index=True)
    df["paper"] = df["paper"].astype(float)
    df["ours"] = df["ours"].astype(float)
    df["difference"] = df["ours"] - df["paper"]
    with np.errstate(divide="ignore", invalid="ignore"):
        df["rel_difference"] = df["difference"] / df["paper"]
    return df[list(tables.PAPER_COMPARISON.columns)], tables.PAPER_COMPARISON.units


# =========================================================================== Sec. 3.1 influence length

#: Fraction of a bogie's peak above which the response counts as "influenced" (paper Sec. 3.1: 5.86 m at
#: the fastener, 9.03 m at the roadbed surface): the paper does not say; 10 % is our reading.
INFLUENCE_FRACTION = 0.10


def influence_lengths(history_df: pd.DataFrame, fastener_x_m: float, fastener: int,
                      fraction: float = INFLUENCE_FRACTION) -> dict:
    """Length [m] of car travel over which the leading bogie's response under ``fastener`` exceeds
    ``fraction`` of its peak: for the fastener force and for the subgrade stress.

    The leading bogie is the part of the history before the car centre reaches the fastener; the response
    is measured from its value before the car arrives.  Returns {"fastener": m, "subgrade": m}.
    """
    x = history_df["x_car_m"].to_numpy()
    lead = x < fastener_x_m
    out = {}
    for name, col in (("fastener", f"f{fastener}_fastener_force_N"), ("subgrade", f"f{fastener}_subgrade_stress_Pa")):
        y = history_df[col].to_numpy()[lead]
        y = y - y[0]
        above = np.flatnonzero(y >= fraction * y.max())
        out[name] = float(x[lead][above[-1]] - x[lead][above[0]]) if above.size else float("nan")
    return out


def influence_length_rows(history_df: pd.DataFrame, peaks_df: pd.DataFrame,
                          fraction: float = INFLUENCE_FRACTION) -> tuple[pd.DataFrame, dict]:
    """Rows for :func:`paper_comparison` (``extra_rows``): the bogie influence length at the fastener
    (fastener force) and at the subgrade surface, by :func:`influence_lengths`, beside Sec. 3.1's."""
    fastener = monitored_fasteners(history_df)[0]
    x_f = float(peaks_df.loc[peaks_df["fastener"] == fastener, "x_m"].iloc[0])
    ours = influence_lengths(history_df, x_f, fastener, fraction)
    v = float(history_df["v_kmh"].iloc[0])
    lam = float(history_df["lam"].iloc[0])
    where = {"fastener": "fastener force", "subgrade": "subgrade surface stress"}
    df = pd.DataFrame([{"quantity": f"bogie influence length, {where[k]} > {fraction:g} of its peak "
                                    f"(v = {v:g} km/h, lam = {lam:g})",
                        "where": f"Sec. 3.1 bogie influence length, {k}", "unit": "m",
                        "paper": paper.SEC31_INFLUENCE_LENGTH_M[k], "ours": ours[k], "fraction": fraction}
                       for k in ("fastener", "subgrade")])
    return df, tables.INFLUENCE_LENGTH.units
