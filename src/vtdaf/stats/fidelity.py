"""Fidelity on the (v, λ) surface: this run's Gumbel parameters against the paper's Eqs. 23-24.

The paper's printed predictor (Eqs. 17-24 with its coefficients) stands for its simulations: it says the
predictor is within 6 % of them (its Table 8).  A reading of the paper is judged on every cell of the grid
with v >= 150 km/h and λ > 0, not on one point: the share of cells whose μ is within 3 % and whose β is
within 15 % of Eqs. 23-24, the rms of the relative differences, the worst cell, and the dynamic part
μ - 1 against Eq. 23's where that is at least 0.04 (below it the relative error of a small difference
says little).  :mod:`vtdaf.stats.study` puts these rows in the paper comparison, :mod:`vtdaf.stats.sensitivity` in the
summary of every reading.

Pure table functions: no numba, no matplotlib.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np
  #: Cells of the surface: v >= V_MIN_KMH and λ > 0 (paper Secs. 4.2-4.3: the speeds with a dynamic zone).
from vtdaf import tables
from vtdaf.stats import predictor_curves as pc

if TYPE_CHECKING:  # pandas where a table is made (the Snakefile imports this module through the sensitivity)
    import pandas as pd
V_MIN_KMH = 150.0
#: The goals of a reading over the whole speed range: ``|μ/μ_paper - 1| <= MU_TOL``,
#: ``|β/β_paper - 1| <= BETA_TOL``, and ``|(μ - 1)/(μ_paper - 1) - 1| <= DYN_TOL`` where μ_paper - 1 >= DYN_MIN.
MU_TOL, BETA_TOL, DYN_TOL, DYN_MIN = 0.03, 0.15, 0.30, 0.04


def surface_cells(table: pd.DataFrame, *, mu_col: str = "mu", beta_col: str = "beta",
                  v_min_kmh: float = V_MIN_KMH, coef: pc.PredictorCoefficients | None = None) -> pd.DataFrame:
    """Seed means of μ and β per (v, λ) cell beside Eqs. 23-24.

    Parameters
    ----------
    table : DataFrame
        One row per (v_kmh, lam, seed) with the Gumbel parameters in ``mu_col`` and ``beta_col`` (the
        workflow's fit table: ``gumbel_lsq_mu``, ``gumbel_lsq_beta``; the sensitivity table: ``mu``,
        ``beta``).
    v_min_kmh : float
        Smallest speed of the surface [km/h]; cells with λ = 0 are left out (Eq. 24 is 0 there).
    coef : PredictorCoefficients, optional
        The predictor compared with; default the paper's printed one.

    Returns
    -------
    DataFrame
        Columns of :data:`vtdaf.tables.SURFACE_CELLS`: seed mean and standard deviation (ddof = 1, NaN for one seed) of μ
        and β, Eqs. 23-24 at the cell, ``mu_rel`` = μ/μ_paper - 1, ``beta_rel`` = β/β_paper - 1 and
        ``dyn_rel`` = (μ - 1)/(μ_paper - 1) - 1 where μ_paper - 1 >= :data:`DYN_MIN` (else NaN).
    """
    import pandas as pd

    for c in ("v_kmh", "lam", mu_col, beta_col):
        if c not in table.columns:
            raise ValueError(f"surface_cells: the table has no column {c!r}")
    t = table[(table["v_kmh"] >= v_min_kmh) & (table["lam"] > 0.0)]
    rows = []
    for (v, lam), g in t.groupby(["v_kmh", "lam"], sort=True):
        mu, beta = g[mu_col].to_numpy(float), g[beta_col].to_numpy(float)
        mu_p = float(pc.predict_mu(v, lam, coef))
        beta_p = float(pc.predict_beta(v, lam, coef))
        dyn = (mu.mean() - 1.0) / (mu_p - 1.0) - 1.0 if mu_p - 1.0 >= DYN_MIN else np.nan
        rows.append({"v_kmh": float(v), "lam": float(lam), "n_seeds": int(mu.size), "mu": float(mu.mean()),
                     "mu_sd": float(mu.std(ddof=1)) if mu.size > 1 else np.nan, "beta": float(beta.mean()),
                     "beta_sd": float(beta.std(ddof=1)) if beta.size > 1 else np.nan, "mu_paper": mu_p,
                     "beta_paper": beta_p, "mu_rel": float(mu.mean() / mu_p - 1.0),
                     "beta_rel": float(beta.mean() / beta_p - 1.0), "dyn_rel": float(dyn)})
    df = pd.DataFrame(rows, columns=list(tables.SURFACE_CELLS.columns))
    df["n_seeds"] = df["n_seeds"].astype(np.int64)
    return df


def _worst(cells: pd.DataFrame, col: str) -> tuple[float, float, float]:
    x = cells[col].abs()
    if not x.notna().any():
        return np.nan, np.nan, np.nan
    r = cells.loc[x.idxmax()]
    return float(r[col]), float(r["v_kmh"]), float(r["lam"])


def surface_summary(cells: pd.DataFrame) -> pd.DataFrame:
    """The surface in a few numbers (one row each; columns of :data:`vtdaf.tables.SURFACE_SUMMARY`).

    ``share_mu_within_3pct``, ``share_beta_within_15pct``, ``share_dyn_within_30pct`` (of the cells where
    Eq. 23's μ - 1 >= 0.04) [-]; ``rms_mu_rel``, ``rms_beta_rel``, ``rms_dyn_rel`` [-]; ``worst_mu_rel``,
    ``worst_beta_rel``, ``worst_dyn_rel`` (signed, with the cell's v and λ); and per speed
    ``rms_mu_rel_at_v`` and ``rms_beta_rel_at_v`` (v in ``v_kmh``).
    """
    import pandas as pd

    rows = []

    def add(q, value, n, v=np.nan, lam=np.nan):
        rows.append({"quantity": q, "value": float(value), "v_kmh": float(v), "lam": float(lam), "n_cells": int(n)})

    dyn = cells["dyn_rel"].dropna()
    for name, col, tol, x in (("mu", "mu_rel", MU_TOL, cells["mu_rel"]), ("beta", "beta_rel", BETA_TOL, cells["beta_rel"]),
                              ("dyn", "dyn_rel", DYN_TOL, dyn)):
        n = int(x.size)
        add(f"share_{name}_within_{round(100 * tol)}pct", float((x.abs() <= tol).mean()) if n else np.nan, n)
        add(f"rms_{name}_rel", float(np.sqrt(np.mean(np.square(x)))) if n else np.nan, n)
        value, v, lam = _worst(cells, col)
        add(f"worst_{name}_rel", value, n, v, lam)
    for v, g in cells.groupby("v_kmh", sort=True):
        add("rms_mu_rel_at_v", np.sqrt(np.mean(np.square(g["mu_rel"]))), len(g), v)
        add("rms_beta_rel_at_v", np.sqrt(np.mean(np.square(g["beta_rel"]))), len(g), v)
    df = pd.DataFrame(rows, columns=list(tables.SURFACE_SUMMARY.columns))
    df["n_cells"] = df["n_cells"].astype(np.int64)
    return df


def comparison_rows(cells: pd.DataFrame, summary: pd.DataFrame) -> list[dict]:
    """Rows of the paper comparison (:func:`vtdaf.stats.comparison.paper_comparison`'s ``extra_rows``): μ and β of
    every surface cell against Eqs. 23-24, then the summary rows (``paper`` NaN: they are measures of the
    match, not numbers the paper prints)."""
    rows = []
    for r in cells.itertuples():
        cell = f"v={r.v_kmh:g} lam={r.lam:g}"
        rows.append({"quantity": "surface mu(v, lam) against Eq. 23 (paper coefficients)",
                     "where": f"Eq. 23 surface {cell}", "unit": "-", "paper": r.mu_paper, "ours": r.mu})
        rows.append({"quantity": "surface beta(v, lam) against Eq. 24 (paper coefficients)",
                     "where": f"Eq. 24 surface {cell}", "unit": "-", "paper": r.beta_paper, "ours": r.beta})
    for r in summary.itertuples():
        at = f" v={r.v_kmh:g}" if np.isfinite(r.v_kmh) else ""
        at += f" lam={r.lam:g}" if np.isfinite(r.lam) else ""
        rows.append({"quantity": f"surface summary {r.quantity} over {r.n_cells} cells (v >= {V_MIN_KMH:g} km/h, lam > 0)",
                     "where": f"Eqs. 23-24 surface {r.quantity}{at}", "unit": "-", "paper": np.nan, "ours": r.value})
    return rows
