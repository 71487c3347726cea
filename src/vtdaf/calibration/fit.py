"""Weighted least squares of a site's targets over free config keys, with the uncertainty.

The problem
-----------
With targets ``y_i ± σ_i`` (:mod:`vtdaf.calibration.targets`) and the model's values ``m_i(θ)`` on fixed
seeds (:mod:`vtdaf.calibration.predictions`), the calibration minimises ``Σ r_i²``, ``r_i = (m_i(θ) - y_i) /
σ_i``, over the free keys ``θ`` within their bounds: scipy.optimize.least_squares (trust-region reflective),
forward-difference Jacobian.  A key whose bounds are both positive is searched in log space; every key is
scaled to [0, 1] between its bounds, so one relative step (``diff_step``) suits all.

The uncertainty
---------------
* ``se``: from the Jacobian ``J = ∂r/∂θ`` at the estimate, ``Cov = (JᵀJ)⁻¹`` (the targets' σ taken as they
  are given; ``chi2`` says whether they fit within them); ``correlation`` from the same matrix.
* ``se_seeds``: what the finite number of seeds adds.  The model's value is a mean over the seeds'
  passages; another set of as many seeds moves it by ``Δm`` with covariance ``Σ / n_seeds`` (``Σ`` the
  covariance of the per-seed values, estimated from the seeds run), and the estimate by
  ``Δθ = -(JᵀJ)⁻¹ Jᵀ W Δm`` (``W = diag(1/σ)``): ``Cov_seeds = A Σ Aᵀ / n_seeds``, ``A = (JᵀJ)⁻¹ Jᵀ W``.  With
  ``seed_sets = K`` the same shift is also computed on K further disjoint seed sets run at the estimate,
  and their spread reported (``se_seed_sets``; with one set, the size of its shift).
* ``se_total = sqrt(se² + se_seeds²)``.

Warnings: a key the targets do not constrain (its standard error spans more than half its bounds in the
searched scale, or no target depends on it at all), an estimate on a bound, and a target more than three
standard deviations from the calibrated model (targets that contradict each other, or the model, show
there: the fit does not compromise silently).
"""

from __future__ import annotations

import math
import sys
import time
from dataclasses import dataclass, field

import numpy as np

from vtdaf.calibration.predictions import Predictions, RecordCache, passages, predict
from vtdaf.calibration.targets import Target
from vtdaf.model.params import nested

__all__ = ["FreeKey", "config_values", "parse_free", "CalibrationResult", "calibrate", "most_workers",
           "RESIDUAL_WARN_SD"]

#: Stopping tolerances of the optimiser: relative step in the free keys scaled to their bounds (1e-4 of a
#: bound-to-bound range: far below any standard error a site's targets give) and relative change of chi².
XTOL, FTOL = 1e-4, 1e-6
#: A target this many of its standard deviations from the calibrated model is reported.
RESIDUAL_WARN_SD = 3.0
#: A key whose standard error, in the searched scale scaled to its bounds, exceeds this is unconstrained.
UNCONSTRAINED_SE = 0.5


@dataclass(frozen=True)
class FreeKey:
    """A free config key ``section.name`` with its bounds [the key's unit]; searched in log space when both
    bounds are > 0."""

    key: str
    low: float
    high: float

    @property
    def log(self) -> bool:
        return self.low > 0

    def to_unit(self, x: float) -> float:
        if self.log:
            return (math.log(x) - math.log(self.low)) / (math.log(self.high) - math.log(self.low))
        return (x - self.low) / (self.high - self.low)

    def from_unit(self, u: float) -> float:
        u = min(max(float(u), 0.0), 1.0)
        if self.log:
            return math.exp(math.log(self.low) + u * (math.log(self.high) - math.log(self.low)))
        return self.low + u * (self.high - self.low)

    def dx_du(self, x: float) -> float:
        """d(value)/d(scaled coordinate) at ``x``."""
        return x * (math.log(self.high) - math.log(self.low)) if self.log else self.high - self.low


def config_values(cfg, keys) -> dict[str, float]:
    """The values of the config keys ``keys`` (``"sec.key"``) in ``cfg``: the uncalibrated values."""
    return {k: float(getattr(getattr(cfg, k.split(".", 1)[0]), k.split(".", 1)[1])) for k in keys}


def parse_free(text: str, make_cfg) -> FreeKey:
    """``KEY=LOW:HIGH`` of ``--free``, checked: the key exists and is a real number, LOW < HIGH, and the
    config accepts both bounds (``make_cfg(values)`` builds a config with ``{"sec.key": value}``)."""
    from vtdaf.model.params import config_key
    from vtdaf.model.params import SPEC, ConfigError

    key, sep, rng = text.partition("=")
    key = key.strip()
    lo_s, sep2, hi_s = rng.partition(":")
    if not sep or not sep2:
        raise ValueError(f"--free expects SECTION.KEY=LOW:HIGH (e.g. subgrade.stiffness_N_m2=1e8:3e8), got {text!r}")
    sec, name = config_key(key, label="--free ")
    if SPEC[sec][name].kind is not float:
        raise ConfigError(f"--free {key}: a calibration frees real-valued keys only; {key} is "
                          f"{SPEC[sec][name].kind.__name__}")
    try:
        lo, hi = float(lo_s), float(hi_s)
    except ValueError:
        raise ValueError(f"--free {key}: bounds must be numbers, got {rng!r}") from None
    if not (math.isfinite(lo) and math.isfinite(hi) and lo < hi):
        raise ValueError(f"--free {key}: need finite LOW < HIGH, got {lo_s}:{hi_s}")
    for v in (lo, hi):
        make_cfg({key: v})  # ConfigError naming the key when a bound is outside what it allows
    return FreeKey(key, lo, hi)


@dataclass
class CalibrationResult:
    """The calibration's answer (module docstring); every dict of values is keyed by config key."""

    free: list[FreeKey]
    seeds: list[int]
    start: dict[str, float]
    estimates: dict[str, float]
    se: dict[str, float]
    se_seeds: dict[str, float]
    se_total: dict[str, float]
    se_seed_sets: dict[str, float] | None
    correlation: dict[str, dict[str, float]]
    residuals: list[dict]
    chi2: float
    dof: int
    warnings: list[str]
    evaluations: int
    runs: int
    wall_s: float
    converged: str
    history: list[dict] = field(default_factory=list)

    def as_json(self) -> dict:
        def clean(v):
            if isinstance(v, dict):
                return {k: clean(x) for k, x in v.items()}
            if isinstance(v, list):
                return [clean(x) for x in v]
            if isinstance(v, float) and not math.isfinite(v):
                return None
            return v

        return clean({"estimates": self.estimates, "se": self.se, "se_seeds": self.se_seeds,
                      "se_total": self.se_total, "se_seed_sets": self.se_seed_sets,
                      "correlation": self.correlation, "start": self.start,
                      "bounds": {f.key: [f.low, f.high] for f in self.free}, "residuals": self.residuals,
                      "chi2": self.chi2, "dof": self.dof, "seeds": self.seeds, "warnings": self.warnings,
                      "evaluations": self.evaluations, "runs": self.runs, "wall_s": self.wall_s,
                      "converged": self.converged})


class _Evaluator:
    """The model's values at scaled coordinates ``u``, each point run once (the optimiser, the final
    Jacobian and the report share them), with a progress line per evaluation; with a ``pool``
    (:class:`vtdaf.calibration.parallel.PassagePool`) the passages of a batch of points run on its workers,
    and :meth:`map` is the optimiser's map of the Jacobian's points."""

    def __init__(self, make_cfg, targets, free, seeds, log, cache=None, pool=None):
        self.make_cfg, self.targets, self.free, self.seeds, self.log = make_cfg, targets, free, seeds, log
        self.pool = pool
        self.records = RecordCache()
        # what the model's values depend on: the passages and statistics, not the measured values or sd
        self.what = tuple((t.scenario, t.quantity, t.position_m) for t in targets)
        self.cache: dict[tuple, Predictions] = {} if cache is None else cache
        self.start = None  # (u0, values): set by calibrate
        self.count = 0
        self.runs = 0
        self.history: list[dict] = []
        self.y = np.array([t.value for t in targets])
        self.sd = np.array([t.sd for t in targets])

    def values(self, u) -> dict[str, float]:
        if self.start is not None and np.array_equal(np.asarray(u, dtype=float), self.start[0]):
            return dict(self.start[1])  # the start as given, not through the scaled coordinates and back
        return {f.key: f.from_unit(ui) for f, ui in zip(self.free, u)}

    def _key(self, values: dict, seeds) -> tuple:
        return (tuple(sorted(values.items())), tuple(seeds), self.what)

    def evaluate(self, points) -> None:
        """Run every point ``(values, seeds or None, what)`` not run yet, in the order given (the numbering
        and the log's): one after another, or as one batch on the pool's workers."""
        todo, seen = [], set()
        for values, seeds, what in points:
            seeds = list(self.seeds if seeds is None else seeds)
            key = self._key(values, seeds)
            if key not in self.cache and key not in seen:
                seen.add(key)
                todo.append((values, seeds, what, key))
        if self.pool is None:
            for values, seeds, what, key in todo:
                t0 = time.perf_counter()
                pred = predict(self.make_cfg(values), self.targets, seeds, records=self.records)
                self._record(values, seeds, what, key, pred, time.perf_counter() - t0)
        elif todo:
            out = self.pool.predict([(self.make_cfg(values), self.targets, seeds) for values, seeds, _, _ in todo])
            for (values, seeds, what, key), (pred, wall) in zip(todo, out):
                self._record(values, seeds, what, key, pred, wall)

    def _record(self, values, seeds, what, key, pred: Predictions, wall: float) -> None:
        self.count += 1
        self.runs += pred.runs
        chi2 = float(np.sum(((pred.mean - self.y) / self.sd) ** 2))
        shown = ", ".join(f"{k}={v:.6g}" for k, v in values.items())
        if self.log is not None:
            print(f"vtdaf: calibration evaluation {self.count}{what}: {shown}: chi2 = {chi2:.6g} "
                  f"({pred.runs} passages, {wall:.1f} s)", file=self.log, flush=True)
        self.history.append({"evaluation": self.count, **values, "chi2": chi2, "seeds": list(seeds),
                             "wall_s": wall})
        self.cache[key] = pred

    def at_values(self, values: dict[str, float], seeds=None, what: str = "") -> Predictions:
        self.evaluate([(values, seeds, what)])
        return self.cache[self._key(values, self.seeds if seeds is None else seeds)]

    def residuals(self, u) -> np.ndarray:
        return (self.at_values(self.values(u)).mean - self.y) / self.sd

    def map(self, fun, points):
        """``map(fun, points)`` for scipy's finite differences (least_squares' ``workers``): the points run
        as one batch, then ``fun`` at each, in order, from what they left."""
        points = [np.array(u, dtype=float) for u in points]
        self.evaluate([(self.values(u), None, "") for u in points])
        return [fun(u) for u in points]


def _inverse(jtj: np.ndarray) -> np.ndarray:
    """(JᵀJ)⁻¹, with infinite variance along directions no target sees (a zero or numerically zero
    singular value)."""
    w, v = np.linalg.eigh(jtj)
    tol = max(w.max(), 0.0) * 1e-12
    seen = w > tol
    cov = (v[:, seen] / w[seen]) @ v[:, seen].T
    # a direction of infinite variance makes every key that has a share in it unconstrained
    for j in np.flatnonzero(~seen):
        big = np.abs(v[:, j]) > 1e-9
        cov[np.ix_(big, big)] = np.inf
    return cov


def calibrate(make_cfg, targets: list[Target], free: list[FreeKey], seeds, *, start: dict | None = None,
              seed_sets: int = 0, diff_step: float = 1e-3, max_evaluations: int = 60, log=sys.stderr,
              base_values: dict | None = None, cache: dict | None = None, jobs: int = 1) -> CalibrationResult:
    """Fit the free keys to the targets (module docstring).

    ``make_cfg(values)`` builds the config with ``{"sec.key": value}`` put over the user's config;
    ``start`` the starting values (default: ``base_values``, the config's own values of the free keys,
    moved inside the bounds); ``seeds`` the passages' seeds (the same at every evaluation); ``seed_sets``
    further disjoint seed sets run at the estimate to show the seeds' share of the uncertainty;
    ``max_evaluations`` bounds the optimiser's steps (scipy's ``max_nfev``; each finite-difference Jacobian adds
    one model evaluation per free key on top).  ``cache`` (a dict) keeps the model's values
    by (free values, seeds, targets' passages and statistics) across calls: a calibration of the same
    targets with other measured values or sd (a repeated or corrected measurement) reruns no passage it has
    run already.  ``jobs`` > 1 runs the passages of each batch of evaluations (a point, a Jacobian's columns,
    the seed sets) on that many worker processes (:mod:`vtdaf.calibration.parallel`; no more than a batch can
    use), with the same results bit for bit; 1 runs them one after another in this process.  Every passage
    runs with one BLAS thread (:func:`vtdaf.calibration.parallel.one_blas_thread`).
    """
    from contextlib import nullcontext

    from vtdaf.calibration.parallel import PassagePool, check_jobs, one_blas_thread

    jobs = check_jobs(jobs)
    if not free:
        raise ValueError("nothing to calibrate: give at least one --free KEY=LOW:HIGH")
    keys = [f.key for f in free]
    if len(set(keys)) != len(keys):
        raise ValueError(f"a key is freed twice: {', '.join(keys)}")
    seeds = [int(s) for s in seeds]
    t_start = time.perf_counter()
    workers = min(jobs, most_workers(targets, len(free), seeds, seed_sets))
    # one BLAS thread in this process too: the same bits as on the workers, whatever the machine's cores
    with one_blas_thread(), PassagePool(workers) if workers > 1 else nullcontext() as pool:
        if pool is not None and log is not None:
            print(f"vtdaf: calibration on {workers} worker processes", file=log, flush=True)
        ev = _Evaluator(make_cfg, targets, free, seeds, log, cache, pool)
        return _calibrate(ev, targets, free, seeds, start, seed_sets, diff_step, max_evaluations, base_values,
                          t_start)


def most_workers(targets: list[Target], n_free: int, seeds, seed_sets: int = 0) -> int:
    """The most worker processes a calibration can keep busy: the passages of its largest batch of
    evaluations, a Jacobian's ``n_free`` columns or the final points (the estimate, its ``seed_sets`` and the
    uncalibrated config)."""
    return len(passages(targets, list(seeds))) * max(n_free, seed_sets + 2)


def _calibrate(ev: _Evaluator, targets, free, seeds, start, seed_sets, diff_step, max_evaluations, base_values,
               t_start) -> CalibrationResult:
    from scipy.optimize import least_squares

    keys = [f.key for f in free]
    base_values = base_values or {}
    start = dict(start or {})
    for f in free:
        x = start.get(f.key, base_values.get(f.key, f.from_unit(0.5)))
        start[f.key] = min(max(float(x), f.low), f.high)
    u0 = np.array([f.to_unit(start[f.key]) for f in free])
    ev.start = (u0.copy(), {f.key: start[f.key] for f in free})
    # with workers, scipy asks for a Jacobian's points as one map (the same points, the same arithmetic)
    parallel = {} if ev.pool is None else {"workers": ev.map}
    res = least_squares(ev.residuals, u0, bounds=(0.0, 1.0), method="trf", jac="2-point", diff_step=diff_step,
                        x_scale=1.0, max_nfev=max_evaluations, xtol=XTOL, ftol=FTOL, gtol=1e-8, **parallel)
    est = ev.values(res.x)
    # the points after the fit, in the order the report reads them: one batch on the workers
    others = [[s + k * (max(seeds) + 1) for s in seeds] for k in range(1, seed_sets + 1)]
    uncalibrated = {k: base_values.get(k, start[k]) for k in keys}
    ev.evaluate([(est, None, ""), *((est, o, f" (seed set {k})") for k, o in enumerate(others, 1)),
                 (uncalibrated, None, " (uncalibrated)")])
    pred = ev.at_values(est)
    j_u = np.asarray(res.jac, dtype=float)
    dxdu = np.array([f.dx_du(est[f.key]) for f in free])
    cov_u = _inverse(j_u.T @ j_u)
    cov_x = cov_u * np.outer(dxdu, dxdu)
    se = np.sqrt(np.diag(cov_x))
    # the seeds' share: the per-seed spread of the model's values, carried through the linearised fit
    n_s = len(seeds)
    a_u = np.where(np.isfinite(cov_u), cov_u, 0.0) @ j_u.T / ev.sd  # Δu = -A Δm
    if n_s >= 2:
        sig_m = np.cov(pred.per_seed, rowvar=False, ddof=1).reshape(len(targets), len(targets)) / n_s
        cov_seeds_u = a_u @ sig_m @ a_u.T
        se_seeds = np.sqrt(np.maximum(np.diag(cov_seeds_u), 0.0)) * np.abs(dxdu)
    else:
        se_seeds = np.full(len(free), math.nan)
    se_seeds = np.where(np.isfinite(se), se_seeds, math.inf)
    se_sets = None
    if seed_sets > 0:
        shifts = []
        for k, other in enumerate(others, 1):
            alt = ev.at_values(est, seeds=other, what=f" (seed set {k})")
            shifts.append(-(a_u @ (alt.mean - pred.mean)) * dxdu)
        se_sets = np.std(np.array(shifts), axis=0, ddof=1) if seed_sets >= 2 else np.abs(np.array(shifts[0]))
    with np.errstate(invalid="ignore"):
        corr = cov_x / np.outer(se, se)
    r = (pred.mean - ev.y) / ev.sd
    start_pred = ev.at_values(uncalibrated, what=" (uncalibrated)")
    warnings = []
    se_u = np.sqrt(np.diag(cov_u))
    if n_s == 1 and any(t.profile is None for t in targets):
        warnings.append("one seed: the passages' scatter is not estimated, so se_seeds is NaN and se_total is the "
                        "targets' share alone; use --seeds 2 or more for targets on generated profiles")
    for i, f in enumerate(free):
        col = j_u[:, i]
        if not np.any(col):
            warnings.append(f"{f.key}: no target depends on it (the model's values do not move with it): it is "
                            f"not calibrated; fix it or add targets that see it")
        elif not se_u[i] <= UNCONSTRAINED_SE:
            warnings.append(f"{f.key}: the targets do not constrain it: its standard error spans more than half "
                            f"its bounds {f.low:g}-{f.high:g}")
        elif res.x[i] <= 1e-9 or res.x[i] >= 1 - 1e-9:
            side = "lower" if res.x[i] <= 1e-9 else "upper"
            warnings.append(f"{f.key}: the estimate is on its {side} bound ({est[f.key]:g}): the targets pull it "
                            f"beyond; widen the bounds or check the targets")
    residuals = []
    for j, t in enumerate(targets):
        residuals.append({"row": t.row, "target": t.label(), "quantity": t.quantity, "unit": t.unit,
                          "speed_kmh": t.speed_kmh, "lam": None if t.profile else t.lam, "profile": t.profile,
                          "position_m": t.position_m, "value": t.value, "sd": t.sd,
                          "model": float(pred.mean[j]), "model_uncalibrated": float(start_pred.mean[j]),
                          "residual_sd": float(r[j])})
        if abs(r[j]) > RESIDUAL_WARN_SD:
            warnings.append(f"target row {t.row} ({t.label()}): the calibrated model gives {pred.mean[j]:.6g} "
                            f"{t.unit}, {r[j]:+.1f} sd from {t.value:g} {t.unit}: the targets contradict each other "
                            f"or the model")
    chi2 = float(np.sum(r ** 2))

    def by_key(arr):
        return {f.key: float(v) for f, v in zip(free, arr)}

    return CalibrationResult(
        free=list(free), seeds=seeds, start=start, estimates=est, se=by_key(se), se_seeds=by_key(se_seeds),
        se_total=by_key(np.hypot(se, np.nan_to_num(se_seeds, nan=0.0, posinf=np.inf))),
        se_seed_sets=None if se_sets is None else by_key(se_sets),
        correlation={f.key: {g.key: float(corr[i, j]) for j, g in enumerate(free)} for i, f in enumerate(free)},
        residuals=residuals, chi2=chi2, dof=len(targets) - len(free), warnings=warnings, evaluations=ev.count,
        runs=ev.runs, wall_s=time.perf_counter() - t_start, converged=str(res.message), history=ev.history)


def overlay_text(result: CalibrationResult, targets_path: str, targets_hash: str,
                 origin: str = "vtdaf calibrate") -> str:
    """The fitted values as a config overlay (YAML), with what they were fitted to (and by what: ``origin``)
    in its comments."""
    import yaml

    lines = [f"# Calibrated overlay written by `{origin}`: put it over config.yaml with --configfile",
             "# (vtdaf scenario, vtdaf predict, snakemake).",
             f"# Targets: {targets_path} (sha256 {targets_hash}); seeds: {result.seeds}.",
             f"# Weighted least squares: chi2 = {result.chi2:.6g} on {result.dof} degrees of freedom, "
             f"{result.evaluations} model evaluations ({result.converged}).",
             "# Estimates +- standard error (targets' sd; seeds' share; total):"]
    for f in result.free:
        k = f.key
        lines.append(f"#   {k} = {result.estimates[k]:.6g} +- {result.se[k]:.3g} (seeds {result.se_seeds[k]:.3g}; "
                     f"total {result.se_total[k]:.3g}); bounds {f.low:g}-{f.high:g}, started at {result.start[k]:.6g}")
    for w in result.warnings:
        lines.append(f"# warning: {w}")
    body = yaml.safe_dump(nested({k: float(v) for k, v in result.estimates.items()}), sort_keys=True)
    return "\n".join(lines) + "\n" + body
