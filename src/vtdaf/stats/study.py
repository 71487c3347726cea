"""The whole study's Gumbel fits: each scenario's DAF sample fitted (Tables 5–6), the fits of the grid
combined, and the (v, λ) parameter grid μ(v, λ), β(v, λ) (Section 3.2).  The grid's normalisation and the
predictor's fit are in :mod:`vtdaf.stats.normalisation`; Tables 8–9, Fig. 13 and the comparison with the
numbers the paper prints in :mod:`vtdaf.stats.comparison`.

Every function takes and returns pandas DataFrames; functions that return a table also return
its units dict (column -> unit string) for :func:`vtdaf.io.write_table`.

Conventions (choices the paper leaves open)
-------------------------------------------
* The grid μ(v, λ), β(v, λ) is the Gumbel least-squares fit of each scenario (paper Eq. 12,
  Section 3.2), averaged over seeds when a (v, λ) has several.
* v = 0 is implicit (μ(0, λ) = 1, β(0, λ) = 0, Eqs. 15–16); it is never added as a row.

No plotting and no I/O here.
"""

from __future__ import annotations

import numpy as np
import pandas as pd

from vtdaf import tables
from vtdaf.stats import extremes

__all__ = [
    "KEYS",
    "fit_scenario",
    "combine_fits",
    "parameter_grid",
    "as_grid",
    "check_columns",
]

KEYS = ["v_kmh", "lam", "seed"]



# =========================================================================== per scenario


def check_columns(df: pd.DataFrame, cols, name: str) -> None:
    """Raise ValueError naming ``name`` and the columns of ``cols`` that ``df`` lacks."""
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
        value 1.36/√n and the reject decisions. Units dict :data:`vtdaf.tables.FIT`.

    Raises
    ------
    ValueError
        If columns are missing or the table holds more than one scenario.
    """
    check_columns(daf, KEYS + ["daf"], "daf table")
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
        row.update({f"{prefix}_{s}": getattr(fit, s) for s in tables.FIT_GOODNESS})
    row.update({"normal_mean": nf.mean, "normal_sd": nf.sd, **{f"normal_{s}": getattr(nf, s) for s in tables.FIT_GOODNESS}})
    row.update({"ks_normal_d": ks_n.d, "ks_gumbel_d": ks_g.d, "ks_d_crit_95": ks_g.d_crit_95,
                "ks_normal_reject": ks_n.reject, "ks_gumbel_reject": ks_g.reject})
    df = pd.DataFrame([row])
    df["seed"] = df["seed"].astype(np.int64)
    return df, tables.FIT.units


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
    check_columns(df, tables.FIT.columns, "fit table")
    dup = df.duplicated(KEYS)
    if dup.any():
        raise ValueError(f"scenario(s) fitted twice: {df.loc[dup, KEYS].to_dict('records')[:5]}")
    df = df.sort_values(KEYS, kind="stable").reset_index(drop=True)
    return df[list(tables.FIT.columns)], tables.FIT.units


def parameter_grid(fits: pd.DataFrame) -> pd.DataFrame:
    """μ(v, λ) and β(v, λ): the Gumbel least-squares parameters, mean over seeds.

    Returns
    -------
    DataFrame
        Columns ``v_kmh`` [km h⁻¹], ``lam`` [-], ``mu`` [-], ``beta`` [-], ``n_seeds`` [-],
        ``gumbel_lsq_r2_min`` [-], sorted by (v, λ); units :data:`vtdaf.tables.GRID`. The implicit
        v = 0 point (μ = 1, β = 0) is not added.
    """
    check_columns(fits, ["v_kmh", "lam", "gumbel_lsq_mu", "gumbel_lsq_beta"], "fits")
    r2 = fits["gumbel_lsq_r2"] if "gumbel_lsq_r2" in fits else pd.Series(np.nan, index=fits.index)
    g = (fits.assign(_r2=r2).groupby(["v_kmh", "lam"], sort=True)
         .agg(mu=("gumbel_lsq_mu", "mean"), beta=("gumbel_lsq_beta", "mean"),
              n_seeds=("gumbel_lsq_mu", "size"), gumbel_lsq_r2_min=("_r2", "min"))
         .reset_index())
    g["n_seeds"] = g["n_seeds"].astype(np.int64)
    return g


def as_grid(fits_or_grid: pd.DataFrame) -> pd.DataFrame:
    """A parameter grid (columns v_kmh, lam, mu, beta) as it is, or that of a fit table (:func:`parameter_grid`)."""
    if {"mu", "beta"} <= set(fits_or_grid.columns):
        return fits_or_grid
    return parameter_grid(fits_or_grid)
