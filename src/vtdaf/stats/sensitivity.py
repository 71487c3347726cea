"""Sensitivity of the characteristic Gumbel parameters to the readings of the paper the model has to make.

A *variant* is one reading (the printed primary stiffness, per-rail layer values, a two-sided PSD, ...):
a name, a description and overrides of the model sections (or a ``combine`` of other variants).  Each is
run over a compact design of (v, λ, seed) and compared with the paper's characteristic values:
μ(400, 0.99) = 1.4397, μ(400, 0.632) = 1.1994, β(400, 0.632) = 0.1187 (the characteristic points of
Eqs. 23-24), and the smooth-rail value μ(400, 0) = 1.0354 that Eq. 23 gives with the printed coefficients.

Pure table functions; the workflow (``workflow/rules/sensitivity.smk``) runs them.  Nothing here imports
numba or matplotlib; the figure is :func:`vtdaf.figures.sensitivity.fig_sensitivity`.
"""

from __future__ import annotations

import copy
import re

from typing import TYPE_CHECKING

import numpy as np

from vtdaf import paper, tables
from vtdaf.stats import fidelity
from vtdaf.stats.predictor_curves import predict_mu
from vtdaf.model.params import ConfigError, ModelConfig, from_dict, merge_overrides
from vtdaf.model.naming import WILDCARD_PATTERNS, number_name

if TYPE_CHECKING:  # pandas where a table is made: the Snakefile reads this module's design for every start
    import pandas as pd

#: Most combinations of options (variants with ``combine``) the study runs: each one costs a full design.
MAX_COMBINATIONS = 5

#: Characteristic values of the paper (v [km/h], λ [-], quantity, value, where): the points of Eqs. 23-24 and
#: the smooth-rail μ(400, 0) that Eq. 23 gives with the printed coefficients (not printed itself).
PAPER_TARGETS = (
    (paper.V_CHAR_KMH, paper.LAM_MID, "mu", paper.MU_CHAR_MID, "Eq. 23 characteristic mu(400, 0.632)"),
    (paper.V_CHAR_KMH, paper.LAM_HIGH, "mu", paper.MU_CHAR_HIGH, "Eq. 23 characteristic mu(400, 0.99)"),
    (paper.V_CHAR_KMH, paper.LAM_MID, "beta", paper.BETA_CHAR_MID, "Eq. 24 characteristic beta(400, 0.632)"),
    (paper.V_CHAR_KMH, 0.0, "mu", round(float(predict_mu(paper.V_CHAR_KMH, 0.0)), 4),
     "Eq. 23 at lam = 0 (smooth rail) mu(400, 0)"),
)

#: Shapes the paper's fits imply, compared where the design has the points: the speed index of Eq. 15,
#: I_mu_v = (mu(v, lam) - 1) / (mu(400, lam) - 1), which Eq. 17 puts at about 0 up to 100 km/h; and the growth
#: of mu with lam at 400 km/h, (mu(400, 0.99) - 1) / (mu(400, 0.632) - 1) from the characteristic values of Eq. 23.
LOW_SPEED_KMH = 100.0
#: ``target`` of the rows that compare a design cell (v >= 150 km/h, λ > 0) with Eqs. 23-24, and of the
#: rows that summarise those cells per variant (:mod:`vtdaf.stats.fidelity`).
SURFACE_TARGET = "Eqs. 23-24 surface cell"
SURFACE_SUMMARY = "Eqs. 23-24 surface summary"
LAM_GROWTH = (paper.LAM_MID, paper.LAM_HIGH)
GROWTH_PAPER = (paper.MU_CHAR_HIGH - 1.0) / (paper.MU_CHAR_MID - 1.0)


DESIGN_KEYS = ("speeds_kmh", "lams", "seeds", "seeds_at_lam0", "extra_seeds")
_NAME = re.compile(r"[A-Za-z0-9_][A-Za-z0-9_.+-]*")
_KEYS = ["variant", "v_kmh", "lam", "seed"]


# =========================================================================== design and variants


def variant_design(sens: dict, name: str) -> dict:
    """The design of variant ``name``: ``sensitivity.design`` with the variant's own ``design`` keys (a
    costly variant may run fewer points) put over it."""
    design = copy.deepcopy(sens["design"])
    own = sens["variants"][name].get("design") or {}
    unknown = sorted(set(own) - set(DESIGN_KEYS))
    if unknown:
        raise ConfigError(f"sensitivity.variants.{name}.design: unknown key {unknown[0]!r}; allowed: "
                          f"{', '.join(DESIGN_KEYS)}")
    design.update(copy.deepcopy(own))
    return design


def seeds_at(design: dict, lam: float) -> int:
    """Seeds run at every design speed at λ: ``seeds_at_lam0`` on the smooth rail (where the seed does not
    matter), ``seeds`` elsewhere."""
    return int(design["seeds_at_lam0"] if float(lam) == 0.0 else design["seeds"])


def job_speeds(design: dict, lam: float, seed: int) -> list[float]:
    """Speeds [km/h] one job (one irregularity sample λ, seed) runs: every design speed while the seed is
    one of the λ's ``seeds``, plus the extra-seed points at this λ while seed < ``extra_seeds.n``."""
    lam, seed = float(lam), int(seed)
    out = set()
    if number_name(lam) in {number_name(x) for x in design["lams"]} and seed < seeds_at(design, lam):
        out.update(float(v) for v in design["speeds_kmh"])
    extra = design.get("extra_seeds") or {}
    for v, lam_x in extra.get("points", []):
        if number_name(lam_x) == number_name(lam) and seed < int(extra["n"]):
            out.add(float(v))
    return sorted(out)


def design_jobs(design: dict) -> list[tuple[float, int, list[float]]]:
    """Every job (λ, seed, speeds) of a design, in λ then seed order."""
    extra = design.get("extra_seeds") or {}
    lams = sorted({float(x) for x in design["lams"]} | {float(p[1]) for p in extra.get("points", [])})
    n_max = max([int(design["seeds"]), int(design["seeds_at_lam0"]), int(extra.get("n", 0))])
    jobs = []
    for lam in lams:
        for seed in range(n_max):
            speeds = job_speeds(design, lam, seed)
            if speeds:
                jobs.append((lam, seed, speeds))
    return jobs


def variant_overrides(sens: dict, name: str) -> dict:
    """The model overrides of variant ``name``: its ``overrides``, or those of the variants it combines
    (merged in order; a key set twice to different values is an error)."""
    variants = sens["variants"]
    v = variants[name]
    if not v.get("combine"):
        return copy.deepcopy(v.get("overrides") or {})
    out: dict = {}
    for part in v["combine"]:
        if part not in variants:
            raise ConfigError(f"sensitivity.variants.{name}.combine: unknown variant {part!r}; defined: "
                              f"{', '.join(variants)}")
        if variants[part].get("combine"):
            raise ConfigError(f"sensitivity.variants.{name}.combine: {part!r} is itself a combination")
        for sec, vals in (variants[part].get("overrides") or {}).items():
            for key, value in (vals or {}).items():
                old = out.setdefault(sec, {}).get(key, value)
                if old != value:
                    raise ConfigError(f"sensitivity.variants.{name}.combine: {sec}.{key} is set to {old!r} and "
                                      f"{value!r} by the variants it combines")
                out[sec][key] = value
    return out


def variant_config(base: dict, sens: dict, name: str) -> ModelConfig:
    """The validated model of variant ``name``: the model sections ``base`` (e.g.
    :meth:`ModelConfig.to_dict` of the workflow's config) with the variant's overrides.

    Raises :class:`ConfigError` with one line naming the variant and the offending key.
    """
    try:
        return from_dict(merge_overrides(base, variant_overrides(sens, name)))
    except ConfigError as exc:
        msg = str(exc)
        prefix = f"sensitivity.variants.{name}"
        raise ConfigError(msg if msg.startswith(prefix) else f"{prefix}.overrides: {msg}") from None


def _check_design(design: dict, where: str) -> None:
    for key in ("speeds_kmh", "lams"):
        names = [number_name(x) for x in design[key]]
        if len(set(names)) != len(names):
            raise ConfigError(f"{where}.{key}: a value appears twice in {design[key]!r}")
    for lam in design["lams"]:
        if not 0.0 <= float(lam) < 1.0:
            raise ConfigError(f"{where}.lams: {lam!r} is not in [0, 1)")
    # λ names a file (lam0.632_s0): a value with no plain decimal name could never be asked for
    for lam in [*design["lams"], *(p[1] for p in (design.get("extra_seeds") or {}).get("points", []))]:
        if not re.fullmatch(WILDCARD_PATTERNS["lam"], number_name(lam)):
            raise ConfigError(f"{where}: lam {lam!r} has no plain decimal file name ({number_name(lam)}); choose another")
    for v in design["speeds_kmh"]:
        if not float(v) > 0.0:
            raise ConfigError(f"{where}.speeds_kmh: {v!r} is not > 0 km/h")
    for p in (design.get("extra_seeds") or {}).get("points", []):
        if len(p) != 2 or not float(p[0]) > 0.0 or not 0.0 <= float(p[1]) < 1.0:
            raise ConfigError(f"{where}.extra_seeds.points: {p!r} is not a [v_kmh > 0, 0 <= lam < 1] pair")


def validate(base: dict, sens: dict) -> dict[str, ModelConfig]:
    """Check the ``sensitivity`` section against the model sections ``base`` (every variant, run or not)
    and return the validated model of every variant in ``sens['run']`` (all variants if ``run`` is
    empty), in run order.

    Raises :class:`ConfigError` with one line: an unknown variant in ``run`` or ``combine``, more than
    :data:`MAX_COMBINATIONS` combinations, an unknown or out-of-range model key (naming the variant), a bad
    design.
    """
    variants = sens["variants"]
    run = list(sens.get("run") or variants)
    for name in variants:
        if not _NAME.fullmatch(name):
            raise ConfigError(f"sensitivity.variants: {name!r} cannot name a directory (letters, digits, "
                              f"'_', '.', '+', '-')")
        if variants[name].get("combine") and variants[name].get("overrides"):
            raise ConfigError(f"sensitivity.variants.{name}: give either overrides or combine, not both")
    unknown = [r for r in run if r not in variants]
    if unknown:
        raise ConfigError(f"sensitivity.run: unknown variant {unknown[0]!r}; defined: {', '.join(variants)}")
    combos = [r for r in run if variants[r].get("combine")]
    if len(combos) > MAX_COMBINATIONS:
        raise ConfigError(f"sensitivity.run: {len(combos)} combinations ({', '.join(combos)}); at most "
                          f"{MAX_COMBINATIONS}")
    # every variant is checked, run or not, so that a typo shows before anyone asks for it
    models = {}
    for name in variants:
        _check_design(variant_design(sens, name), f"sensitivity.variants.{name}.design")
        models[name] = variant_config(base, sens, name)
    return {name: models[name] for name in run}


# =========================================================================== tables


def run_row(fit_row: dict, variant: str, description: str) -> dict:
    """One row of the sensitivity table from a :func:`vtdaf.stats.study.fit_scenario` row (least-squares
    Gumbel fit, the paper's estimator)."""
    return {"variant": variant, "description": description, "v_kmh": float(fit_row["v_kmh"]),
            "lam": float(fit_row["lam"]), "seed": int(fit_row["seed"]), "n": int(fit_row["n"]),
            "mean": float(fit_row["mean"]), "sd": float(fit_row["sd"]), "mu": float(fit_row["gumbel_lsq_mu"]),
            "beta": float(fit_row["gumbel_lsq_beta"]), "r2": float(fit_row["gumbel_lsq_r2"])}


def run_table(rows) -> pd.DataFrame:
    """Rows of :func:`run_row` (or frames of them) as the tidy sensitivity table, sorted by (variant, v, λ,
    seed) in the order variants first appear.  Raises ValueError on a scenario that appears twice."""
    import pandas as pd

    parts = [r if isinstance(r, pd.DataFrame) else pd.DataFrame([r]) for r in rows]
    if not parts:
        raise ValueError("the sensitivity table needs at least one row")
    df = pd.concat(parts, ignore_index=True)
    missing = [c for c in tables.SENSITIVITY_RUN.columns if c not in df.columns]
    if missing:
        raise ValueError(f"sensitivity rows lack column(s) {missing}")
    dup = df.duplicated(_KEYS)
    if dup.any():
        raise ValueError(f"scenario(s) twice in the sensitivity table: {df.loc[dup, _KEYS].to_dict('records')[:5]}")
    order = {v: i for i, v in enumerate(dict.fromkeys(df["variant"]))}
    df = df.assign(_o=df["variant"].map(order)).sort_values(["_o", "v_kmh", "lam", "seed"], kind="stable")
    df = df[list(tables.SENSITIVITY_RUN.columns)].reset_index(drop=True)
    df["seed"] = df["seed"].astype(np.int64)
    df["n"] = df["n"].astype(np.int64)
    return df


def _row(variant, desc, v, lam, q, value, seed_sd, n, target="", paper=np.nan) -> dict:
    paper = float(paper)
    ok = np.isfinite(paper) and np.isfinite(value)
    return {"variant": variant, "description": desc, "v_kmh": float(v), "lam": float(lam), "quantity": q,
            "value": float(value), "seed_sd": float(seed_sd), "n_seeds": int(n), "target": target,
            "paper": paper, "diff": float(value - paper) if ok else np.nan,
            "rel_diff": float(value / paper - 1.0) if ok and paper != 0.0 else np.nan}


def summarise(table: pd.DataFrame, targets=PAPER_TARGETS) -> pd.DataFrame:
    """Per variant and (v, λ): μ and β averaged over seeds, their seed standard deviation (ddof = 1; NaN
    for one seed) and the number of seeds; long format, one row per quantity.

    Where the paper gives a characteristic value (``targets``) the row carries it (``target``, ``paper``),
    the difference ``diff`` = value - paper and ``rel_diff`` = value / paper - 1; a target the table has
    no run for gives a row with ``value`` NaN, so a missing comparison shows.  Two derived quantities
    follow when the design has their points (from the seed means): ``I_mu_v`` at 100 km/h for every λ > 0
    (Eq. 15; Eq. 17 puts it at 0) and ``mu_growth_lam`` at 400 km/h, (μ(0.99) - 1) / (μ(0.632) - 1)
    against :data:`GROWTH_PAPER`.

    The surface (:mod:`vtdaf.stats.fidelity`): each cell with v >= 150 km/h and λ > 0 has Eqs. 23-24 as its
    ``paper`` value (target :data:`SURFACE_TARGET`, unless it is a characteristic point), and each variant
    gets the rows ``surface_<quantity>`` of :func:`vtdaf.stats.fidelity.surface_summary` (target
    :data:`SURFACE_SUMMARY`; their ``n_seeds`` holds the number of cells, ``v_kmh``/``lam`` the worst cell or
    the speed of a per-speed rms).
    """
    import pandas as pd

    rows = []
    tmap = {(number_name(v), number_name(lam), q): (p, w) for v, lam, q, p, w in targets}
    for variant in dict.fromkeys(table["variant"]):
        t = table[table["variant"] == variant]
        desc = str(t["description"].iloc[0])
        means = {}
        cells = fidelity.surface_cells(t)
        surface = {(number_name(r.v_kmh), number_name(r.lam), q): getattr(r, f"{q}_paper")
                   for r in cells.itertuples() for q in ("mu", "beta")}
        for (v, lam), g in t.groupby(["v_kmh", "lam"], sort=True):
            for q in ("mu", "beta"):
                x = g[q].to_numpy(dtype=float)
                key = (number_name(v), number_name(lam), q)
                paper, where = tmap.get(key, (surface.get(key, np.nan), SURFACE_TARGET if key in surface else ""))
                means[(number_name(v), number_name(lam), q)] = (float(x.mean()), x.size)
                rows.append(_row(variant, desc, v, lam, q, x.mean(), x.std(ddof=1) if x.size > 1 else np.nan,
                                 x.size, where, paper))
        for v, lam, q, p, w in targets:
            if (number_name(v), number_name(lam), q) not in means:
                rows.append(_row(variant, desc, v, lam, q, np.nan, np.nan, 0, w, p))
        for lam in sorted({float(x) for x in t["lam"]} - {0.0}):
            lo, hi = means.get((number_name(LOW_SPEED_KMH), number_name(lam), "mu")), means.get(("400", number_name(lam), "mu"))
            if lo and hi and hi[0] != 1.0:
                rows.append(_row(variant, desc, LOW_SPEED_KMH, lam, "I_mu_v", (lo[0] - 1.0) / (hi[0] - 1.0),
                                 np.nan, min(lo[1], hi[1]), f"Eq. 17 I_mu_v({LOW_SPEED_KMH:g}, {lam:g}) ~ 0", 0.0))
        lo, hi = (means.get(("400", number_name(x), "mu")) for x in LAM_GROWTH)
        if lo and hi and lo[0] != 1.0:
            rows.append(_row(variant, desc, 400.0, LAM_GROWTH[1], "mu_growth_lam", (hi[0] - 1.0) / (lo[0] - 1.0),
                             np.nan, min(lo[1], hi[1]), "Eq. 23 (mu(400, 0.99) - 1) / (mu(400, 0.632) - 1)",
                             GROWTH_PAPER))
        # the reading judged on the surface (vtdaf.stats.fidelity): shares, rms, worst cell, rms per speed
        for r in fidelity.surface_summary(cells).itertuples():
            rows.append(_row(variant, desc, r.v_kmh, r.lam, f"surface_{r.quantity}", r.value, np.nan, r.n_cells,
                             SURFACE_SUMMARY))
    df = pd.DataFrame(rows, columns=list(tables.SENSITIVITY_SUMMARY.columns))
    df["n_seeds"] = df["n_seeds"].astype(np.int64)
    return df


def paper_rows(summary: pd.DataFrame) -> pd.DataFrame:
    """The rows of a summary that compare with a paper value."""
    return summary[summary["target"] != ""].reset_index(drop=True)
