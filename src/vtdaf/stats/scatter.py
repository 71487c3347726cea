"""Realisation scatter: how far μ(v, λ) and β(v, λ) move between irregularity samples, so that a difference from the paper can be judged against sampling noise.

With ``realisations: N`` the workflow runs seeds 0 … N−1 per (v, λ). This module gives, per (v, λ),

* the Gumbel least-squares fit (paper Eq. 12, the paper's estimator) of the DAF sample pooled over
  all seeds (:func:`pooled_fits`);
* the spread of the per-seed fits: mean, s.d., min, max and the standard error of the mean
  (:func:`seed_spread`);
* a percentile bootstrap interval of the pooled μ and β (:func:`bootstrap_intervals`);
* all three in one table (:func:`scatter_table`, ``results/tables/scatter.parquet``).

Bootstrap conventions
---------------------
* The resampled unit is the **realisation** (method ``"seeds"``): a resample draws N seeds with
  replacement and fits the pooled DAF values of the drawn seeds. The fasteners of one sample are
  not independent: neighbouring fasteners see the same irregularity wavelengths and the same
  vehicle response, so the DAF is correlated along the track, and resampling single fasteners would
  treat ~600 correlated values as ~600 independent ones and understate the spread.
* With a single seed there is nothing to resample between realisations; the fallback (method
  ``"fastener_blocks"``) is a block bootstrap: consecutive fasteners in blocks of ``block_size``
  (16 by default, a few slab lengths), both bogies' values of a fastener kept in the same block,
  blocks drawn with replacement up to the original number of blocks. It keeps the short-range
  correlation within a block but not beyond it, and it cannot see the variation between samples
  (long wavelengths that one sample holds once), so it is a lower bound on the seed-to-seed spread.
  It is there so that the table is always filled; trust the ``"seeds"`` rows more.
* With few seeds the seed bootstrap is coarse: N seeds give only C(2N−1, N) distinct resamples
  (3 for N = 2, 10 for N = 3), and a percentile interval from them is at best a rough guide.
* Estimator: the same least-squares Gumbel fit as the point estimate
  (:func:`vtdaf.stats.extremes.fit_gumbel_lsq`), not a faster MLE or moment proxy, so that interval and
  estimate describe the same statistic. A fit costs ≈ 2.5 ms (n ≈ 640, and barely more for pooled
  samples), so 200 resamples of the paper's 132 scenarios cost about a minute; in the seed
  bootstrap resamples that draw the same multiset of seeds give the same fit and are fitted once.
* Determinism: each (v, λ) draws from its own ``numpy.random.default_rng`` seeded with
  ``(rng_seed, v in m/h, λ × 10⁶)``, so a row does not depend on which other rows are in the
  table, and a rerun gives the same bytes.

No plotting and no I/O here.
"""

from __future__ import annotations

import numpy as np
import pandas as pd

from vtdaf import tables
from vtdaf.stats import extremes

__all__ = [
    "N_BOOT",
    "LEVEL",
    "RNG_SEED",
    "BLOCK_SIZE",
    "pooled_fits",
    "seed_spread",
    "bootstrap_intervals",
    "scatter_table",
]

#: Defaults of the bootstrap: resamples, two-sided level, seed of the generator, fasteners per block.
N_BOOT = 200
LEVEL = 0.95
RNG_SEED = 0
BLOCK_SIZE = 16

_GROUP = ["v_kmh", "lam"]


# =========================================================================== input checks


def _concat_dafs(dafs) -> pd.DataFrame:
    """All DAF tables in one frame; raises if a column is missing or a scenario appears twice."""
    dafs = list(dafs)
    if not dafs:
        raise ValueError("at least one DAF table is needed")
    df = pd.concat(dafs, ignore_index=True)
    missing = [c for c in ("v_kmh", "lam", "seed", "daf") if c not in df.columns]
    if missing:
        raise ValueError(f"DAF tables lack column(s) {missing}; they have {list(df.columns)}")
    keys = pd.concat([d[["v_kmh", "lam", "seed"]].drop_duplicates() for d in dafs], ignore_index=True)
    dup = keys.duplicated()
    if dup.any():
        raise ValueError(f"scenario(s) given twice: {keys[dup].to_dict('records')[:5]}")
    return df


def _groups(df: pd.DataFrame):
    """(v, λ, frame) per grid point, sorted by (v, λ); seeds sorted inside each frame."""
    for (v, lam), g in df.groupby(_GROUP, sort=True):
        yield float(v), float(lam), g.sort_values("seed", kind="stable")


def _group_rng(rng_seed: int, v: float, lam: float) -> np.random.Generator:
    return np.random.default_rng([int(rng_seed), int(round(v * 1000.0)), int(round(lam * 1e6))])


# =========================================================================== pooled fits


def pooled_fits(dafs) -> tuple[pd.DataFrame, dict]:
    """Gumbel least-squares fit (paper Eq. 12) of the DAF sample pooled over the seeds of each (v, λ).

    Parameters
    ----------
    dafs : list of DataFrame
        DAF tables (:func:`vtdaf.model.scenario.daf_table`): ``v_kmh`` [km h⁻¹], ``lam`` [-], ``seed`` [-],
        ``daf`` [-]; any number of scenarios each.

    Returns
    -------
    (DataFrame, dict)
        One row per (v, λ), sorted: ``n_seeds``, ``n`` (pooled sample size), ``mu``, ``beta`` [-],
        ``r2`` [-] of the fitted CDF against the pooled ECDF; units :data:`vtdaf.tables.SCATTER_POOLED`.

    Raises
    ------
    ValueError
        For missing columns, a scenario given twice, or a sample :func:`~vtdaf.stats.extremes.fit_gumbel_lsq`
        rejects.
    """
    df = _concat_dafs(dafs)
    rows = []
    for v, lam, g in _groups(df):
        f = extremes.fit_gumbel_lsq(g["daf"].to_numpy(dtype=float))
        rows.append({"v_kmh": v, "lam": lam, "n_seeds": int(g["seed"].nunique()), "n": int(f.n),
                     "mu": f.mu, "beta": f.beta, "r2": f.r2})
    out = pd.DataFrame(rows, columns=list(tables.SCATTER_POOLED.columns))
    out[["n_seeds", "n"]] = out[["n_seeds", "n"]].astype(np.int64)
    return out, tables.SCATTER_POOLED.units


# =========================================================================== seed spread


def seed_spread(fits: pd.DataFrame) -> tuple[pd.DataFrame, dict]:
    """Spread of the per-seed Gumbel least-squares μ and β over the seeds of each (v, λ).

    Parameters
    ----------
    fits : DataFrame
        The combined fit table (:func:`vtdaf.stats.study.combine_fits`): ``v_kmh``, ``lam``, ``seed``,
        ``gumbel_lsq_mu``, ``gumbel_lsq_beta``.

    Returns
    -------
    (DataFrame, dict)
        One row per (v, λ), sorted: ``n_seeds`` and, for p in (mu, beta), ``p_seed_mean``,
        ``p_seed_sd`` (ddof = 1; NaN for one seed), ``p_seed_min``, ``p_seed_max``, ``p_seed_sem``
        (s.d./√n_seeds, the standard error of the seed mean that :func:`vtdaf.stats.study.parameter_grid`
        reports as μ, β); units :data:`vtdaf.tables.SCATTER_SPREAD`.
    """
    missing = [c for c in ("v_kmh", "lam", "seed", "gumbel_lsq_mu", "gumbel_lsq_beta") if c not in fits.columns]
    if missing:
        raise ValueError(f"fits lack column(s) {missing}; they have {list(fits.columns)}")
    dup = fits.duplicated(["v_kmh", "lam", "seed"])
    if dup.any():
        raise ValueError(f"scenario(s) fitted twice: {fits.loc[dup, ['v_kmh', 'lam', 'seed']].to_dict('records')[:5]}")
    rows = []
    for (v, lam), g in fits.groupby(_GROUP, sort=True):
        n = len(g)
        row = {"v_kmh": float(v), "lam": float(lam), "n_seeds": n}
        for p in ("mu", "beta"):
            x = g[f"gumbel_lsq_{p}"].to_numpy(dtype=float)
            sd = float(np.std(x, ddof=1)) if n > 1 else np.nan
            row.update({f"{p}_seed_mean": float(np.mean(x)), f"{p}_seed_sd": sd, f"{p}_seed_min": float(np.min(x)),
                        f"{p}_seed_max": float(np.max(x)), f"{p}_seed_sem": sd / np.sqrt(n)})
        rows.append(row)
    out = pd.DataFrame(rows, columns=list(tables.SCATTER_SPREAD.columns))
    out["n_seeds"] = out["n_seeds"].astype(np.int64)
    return out, tables.SCATTER_SPREAD.units


# =========================================================================== bootstrap


def _fit_mu_beta(x: np.ndarray) -> tuple[float, float]:
    f = extremes.fit_gumbel_lsq(x)
    return f.mu, f.beta


def _boot_seeds(g: pd.DataFrame, n_boot: int, rng: np.random.Generator) -> np.ndarray:
    """(n_boot, 2) μ, β of pooled fits of seed resamples; one fit per distinct multiset of seeds."""
    samples = [s["daf"].to_numpy(dtype=float) for _, s in g.groupby("seed", sort=True)]
    draws = np.sort(rng.integers(0, len(samples), size=(n_boot, len(samples))), axis=1)
    cache: dict[tuple, tuple[float, float]] = {}
    out = np.empty((n_boot, 2))
    for b, d in enumerate(draws):
        key = tuple(d.tolist())
        if key not in cache:
            cache[key] = _fit_mu_beta(np.concatenate([samples[k] for k in key]))
        out[b] = cache[key]
    return out


def _boot_blocks(g: pd.DataFrame, n_boot: int, block_size: int, rng: np.random.Generator) -> np.ndarray:
    """(n_boot, 2) μ, β of block-bootstrap resamples of one seed's fasteners (both bogies per fastener)."""
    if "fastener" not in g.columns:
        raise ValueError("the single-seed block bootstrap needs the DAF table's 'fastener' column")
    fast = g["fastener"].to_numpy(dtype=np.int64)
    # blocks of consecutive fastener numbers; the front and rear bogie rows of a fastener share its block
    block = (fast - fast.min()) // block_size
    x = g["daf"].to_numpy(dtype=float)
    members = [x[block == k] for k in np.unique(block)]
    n_blocks = len(members)
    if n_blocks < 2:
        raise ValueError(f"only {n_blocks} block of {block_size} fasteners; the block bootstrap needs at least 2")
    out = np.empty((n_boot, 2))
    for b, d in enumerate(rng.integers(0, n_blocks, size=(n_boot, n_blocks))):
        out[b] = _fit_mu_beta(np.concatenate([members[k] for k in d]))
    return out


def bootstrap_intervals(dafs, n_boot: int = N_BOOT, level: float = LEVEL, rng_seed: int = RNG_SEED,
                        block_size: int = BLOCK_SIZE) -> tuple[pd.DataFrame, dict]:
    """Percentile bootstrap intervals of the pooled Gumbel least-squares μ and β per (v, λ).

    Seeds (whole realisations) are resampled when a (v, λ) has at least two; with one seed, blocks of
    ``block_size`` consecutive fasteners are (module docstring for why, and the caveats).

    Parameters
    ----------
    dafs : list of DataFrame
        DAF tables as for :func:`pooled_fits`; the block fallback also needs ``fastener``.
    n_boot : int
        Resamples per (v, λ), ≥ 10.
    level : float
        Two-sided coverage of the interval, 0 < level < 1 [-]; the bounds are the (1 − level)/2 and
        (1 + level)/2 quantiles (numpy's linear interpolation) of the resampled estimates.
    rng_seed : int
        Seed of the generators (one per (v, λ), module docstring).
    block_size : int
        Fasteners per block of the single-seed fallback, ≥ 1.

    Returns
    -------
    (DataFrame, dict)
        One row per (v, λ), sorted: ``n_seeds``, ``mu_lo``, ``mu_hi``, ``beta_lo``, ``beta_hi`` [-],
        ``n_boot``, ``level``, ``method`` (``"seeds"`` or ``"fastener_blocks"``); units :data:`vtdaf.tables.SCATTER_BOOTSTRAP`.

    Raises
    ------
    ValueError
        For an invalid ``n_boot``, ``level`` or ``block_size``, or invalid DAF tables.
    """
    if int(n_boot) != n_boot or n_boot < 10:
        raise ValueError(f"n_boot must be an integer >= 10, got {n_boot!r}")
    if not 0.0 < level < 1.0:
        raise ValueError(f"level must lie in (0, 1), got {level!r}")
    if int(block_size) != block_size or block_size < 1:
        raise ValueError(f"block_size must be an integer >= 1, got {block_size!r}")
    n_boot, block_size = int(n_boot), int(block_size)
    q = [(1.0 - level) / 2.0, (1.0 + level) / 2.0]
    df = _concat_dafs(dafs)
    rows = []
    for v, lam, g in _groups(df):
        rng = _group_rng(rng_seed, v, lam)
        n_seeds = int(g["seed"].nunique())
        if n_seeds >= 2:
            est, method = _boot_seeds(g, n_boot, rng), "seeds"
        else:
            est, method = _boot_blocks(g, n_boot, block_size, rng), "fastener_blocks"
        (mu_lo, beta_lo), (mu_hi, beta_hi) = np.quantile(est, q, axis=0)
        rows.append({"v_kmh": v, "lam": lam, "n_seeds": n_seeds, "mu_lo": float(mu_lo), "mu_hi": float(mu_hi),
                     "beta_lo": float(beta_lo), "beta_hi": float(beta_hi), "n_boot": n_boot, "level": float(level),
                     "method": method})
    out = pd.DataFrame(rows, columns=list(tables.SCATTER_BOOTSTRAP.columns))
    out[["n_seeds", "n_boot"]] = out[["n_seeds", "n_boot"]].astype(np.int64)
    return out, tables.SCATTER_BOOTSTRAP.units


# =========================================================================== combined table


def scatter_table(dafs, fits: pd.DataFrame, n_boot: int = N_BOOT, level: float = LEVEL, rng_seed: int = RNG_SEED,
                  block_size: int = BLOCK_SIZE) -> tuple[pd.DataFrame, dict]:
    """The table ``results/tables/scatter.parquet``: per (v, λ) the pooled fit, the seed spread and the
    bootstrap interval.

    Parameters
    ----------
    dafs : list of DataFrame
        Every scenario's DAF table.
    fits : DataFrame
        The combined per-seed fit table of the same scenarios (:func:`vtdaf.stats.study.combine_fits`).
    n_boot, level, rng_seed, block_size
        As for :func:`bootstrap_intervals`.

    Returns
    -------
    (DataFrame, dict)
        Columns :data:`vtdaf.tables.SCATTER`: keys, ``n_seeds``, ``n``, ``mu_pooled``, ``beta_pooled``,
        ``r2_pooled``, the :func:`seed_spread` columns, the :func:`bootstrap_intervals` columns.

    Raises
    ------
    ValueError
        If the DAF tables and the fits do not cover the same (v, λ, seed) scenarios.
    """
    dafs = list(dafs)
    df = _concat_dafs(dafs)
    have = set(map(tuple, df[["v_kmh", "lam", "seed"]].drop_duplicates().astype(float).to_numpy().tolist()))
    fitted = set(map(tuple, fits[["v_kmh", "lam", "seed"]].astype(float).to_numpy().tolist()))
    if have != fitted:
        raise ValueError(f"DAF tables and fits cover different scenarios: only DAF {sorted(have - fitted)[:5]}, "
                         f"only fits {sorted(fitted - have)[:5]}")
    pooled, _ = pooled_fits(dafs)
    pooled = pooled.rename(columns={"mu": "mu_pooled", "beta": "beta_pooled", "r2": "r2_pooled"})
    spread, _ = seed_spread(fits)
    boot, _ = bootstrap_intervals(dafs, n_boot=n_boot, level=level, rng_seed=rng_seed, block_size=block_size)
    out = (pooled.merge(spread.drop(columns="n_seeds"), on=_GROUP, how="inner", validate="1:1")
           .merge(boot.drop(columns="n_seeds"), on=_GROUP, how="inner", validate="1:1"))
    return out[list(tables.SCATTER.columns)].reset_index(drop=True), tables.SCATTER.units
