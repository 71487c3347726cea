"""The model's value of every target for one config: the same statistic the target measured
(:mod:`vtdaf.calibration.targets`), on fixed seeds, so that a calibration sees the same random profiles at
every evaluation (common random numbers) and its objective is a smooth function of the free keys.

Every passage a target needs (speed, λ or record) is run once per seed and shared by all the targets on it;
a passage over a measured record is the same for every seed and is run once.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from vtdaf.calibration.targets import DAF_QUANTITIES, PEAK_QUANTITIES, Target

__all__ = ["Predictions", "predict", "daf_stretch_m", "RecordCache", "Passage", "passages", "SharedModel", "prepare",
           "needs_daf", "run_passage", "assemble"]


@dataclass
class Predictions:
    """``per_seed[k, j]``: target j's statistic on the passage of seed k (record targets repeat theirs);
    ``mean[j]`` the model's value of target j, the mean over the seeds; ``runs`` the passages run and
    ``wall_s`` their time stepping [s]."""

    per_seed: np.ndarray
    mean: np.ndarray
    runs: int
    wall_s: float


def daf_stretch_m(model) -> tuple[float, float]:
    """First and last fastener position [m] of the model's DAF stretch (where a peak target may be)."""
    x = model.track.fastener_x[model.daf_fasteners()]
    return float(x[0]), float(x[-1])


class RecordCache:
    """Measured records read once (as ``vtdaf profile`` reads them, with its defaults) and the stretch of each
    under the model's track; the stretch depends only on the track's length and grid, not on the free keys."""

    def __init__(self):
        self._specs = {}

    def stretch(self, path: str, from_m: float | None, cfg, length_m: float) -> np.ndarray:
        from vtdaf.inspection.line_profile import load_record, stretch_for_model

        if path not in self._specs:
            self._specs[path] = load_record(path, cfg, fitted=False)
        spec = self._specs[path]
        rec = spec.record
        x0 = float(rec.x_m[0]) if from_m is None else float(from_m)
        return stretch_for_model(spec.z_m, rec.x_m, rec.dx_m, x0, length_m, cfg.irregularity.dx_m)


def _statistic(t: Target, run, daf: np.ndarray, fastener: int | None) -> float:
    if t.quantity in PEAK_QUANTITIES:
        f = fastener
        if t.quantity == "stress_peak_kPa":
            return float(max(run.peak_front_Pa[f], run.peak_rear_Pa[f])) / 1e3
        if t.quantity == "base_disp_peak_mm":
            return float(run.base_disp_max_m[f]) * 1e3
        if t.quantity == "base_vel_peak_mm_s":
            return float(run.base_vel_max_m_s[f]) * 1e3
        return float(run.base_acc_max_m_s2[f])
    from vtdaf.stats import extremes

    if t.quantity in ("mu", "beta"):
        fit = extremes.fit_gumbel_lsq(daf)
        return float(fit.mu if t.quantity == "mu" else fit.beta)
    if t.quantity == "mean":
        return float(np.mean(daf))
    if t.quantity == "sd":
        return float(np.std(daf, ddof=1))
    assert t.quantity in DAF_QUANTITIES
    return float(np.quantile(daf, 0.95))


@dataclass(frozen=True)
class Passage:
    """One passage a prediction runs: over ``scenario`` (:attr:`Target.scenario`: speed [km/h], λ or record,
    from [m]) on the ``k``-th seed ``seed``, for the targets ``idx`` (their places in the targets' list)."""

    scenario: tuple
    k: int
    seed: int
    idx: tuple


def passages(targets: list[Target], seeds) -> list[Passage]:
    """Every passage :func:`predict` runs, in its order: scenario by scenario (as the targets first name
    them), seed by seed; a record's on the first seed only."""
    scenarios: dict[tuple, list[int]] = {}
    for j, t in enumerate(targets):
        scenarios.setdefault(t.scenario, []).append(j)
    return [Passage(sc, k, int(seed), tuple(idx)) for sc, idx in scenarios.items() for k, seed in enumerate(seeds)
            if sc[2] is None or k == 0]


@dataclass
class SharedModel:
    """What every passage of one config shares: the model (its time steps checked) and, when a DAF statistic
    is asked for, the reference σ0 of the quasi-static reading (None otherwise: each passage makes its own)."""

    model: object
    needs_daf: bool
    ref: object

    def fastener(self, t: Target) -> int | None:
        """The fastener of the DAF stretch nearest the target's position (None: a DAF statistic)."""
        if t.position_m is None:
            return None
        x = self.model.track.fastener_x
        stretch = self.model.daf_fasteners()
        return int(stretch[np.argmin(np.abs(x[stretch] - t.position_m))])


def prepare(cfg, needs_daf: bool, model=None) -> SharedModel:
    """The :class:`SharedModel` of ``cfg`` (``model`` built here when None); ``needs_daf``: a DAF statistic is
    among the targets, so every passage runs with its DAF sample."""
    from vtdaf.model.scenario import reference
    from vtdaf.model.simulate import build_model

    if model is None:
        model = build_model(cfg)
        model.verify_time_steps()  # one spectral radius, not the bisection: the calibration builds many models
    # σ0 only for the DAF statistics (the peaks are stresses and motions in their own units)
    ref = reference(model) if cfg.daf.reference == "quasi_static" and needs_daf else None
    return SharedModel(model, needs_daf, ref)


def needs_daf(targets: list[Target]) -> bool:
    """Whether a DAF statistic is among the targets (then every passage runs with its DAF sample)."""
    return any(t.quantity in DAF_QUANTITIES for t in targets)


def run_passage(cfg, prep: SharedModel, targets: list[Target], p: Passage, records: RecordCache) -> tuple[list, float]:
    """One passage: the statistic of each of its targets (``targets[j]`` for ``j`` in ``p.idx``), and its
    time stepping [s]."""
    from vtdaf.model.naming import scenario_id
    from vtdaf.model.profile_run import run_profile
    from vtdaf.model.scenario import irregularity
    from vtdaf.stats.scenario_fit import run_on_profile

    v, lam, profile, from_m = p.scenario
    model = prep.model
    if profile is None:
        eta = irregularity(cfg, model.track.length_m, lam, p.seed)[1]
        label = f"calibration {scenario_id(v, lam, p.seed)}"
    else:
        eta = records.stretch(profile, from_m, cfg, model.track.length_m)
        label = f"calibration {v:g} km/h over {profile}"
    if prep.needs_daf:
        res = run_on_profile(model, v, eta, label=label, lam=0.0 if lam is None else lam, ref=prep.ref)
        run, daf = res.run, res.daf["daf"].to_numpy()
    else:
        run, daf = run_profile(cfg, v, eta, model=model, label=label)[0], None
    return [_statistic(targets[j], run, daf, prep.fastener(targets[j])) for j in p.idx], run.wall_s


def assemble(targets: list[Target], seeds, done: list[Passage], results: list[tuple[list, float]]) -> Predictions:
    """The :class:`Predictions` of the passages ``done`` (:func:`passages`) from their ``results``
    (:func:`run_passage`, in the same order); a record's passage stands for every seed."""
    per_seed = np.full((len(seeds), len(targets)), math.nan)
    wall = 0.0
    for p, (values, wall_s) in zip(done, results):
        per_seed[p.k, list(p.idx)] = values
        wall += wall_s
    for p in done:
        if p.scenario[2] is not None:  # a record is one passage, whatever the seed
            per_seed[1:, list(p.idx)] = per_seed[0, list(p.idx)]
    return Predictions(per_seed, per_seed.mean(axis=0), len(done), wall)


def predict(cfg, targets: list[Target], seeds, *, records: RecordCache | None = None, model=None) -> Predictions:
    """The model's value of every target under ``cfg`` on the passages of ``seeds`` (module docstring), one
    passage after another (:mod:`vtdaf.calibration.parallel` runs them on worker processes)."""
    seeds = [int(s) for s in seeds]
    if not seeds:
        raise ValueError("at least one seed is needed")
    records = records or RecordCache()
    prep = prepare(cfg, needs_daf(targets), model)
    done = passages(targets, seeds)
    return assemble(targets, seeds, done, [run_passage(cfg, prep, targets, p, records) for p in done])
