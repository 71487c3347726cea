"""One scenario end to end: its run, its DAF sample (paper Eq. 11) and the Gumbel fit of that sample
(Eq. 12), with the figures ``vtdaf scenario`` prints."""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np
import pandas as pd

from vtdaf.model.naming import scenario_id
from vtdaf.model.daf import passage_frame
from vtdaf.model.scenario import Reference, daf_table, irregularity, reference
from vtdaf.model.naming import check_scenario
from vtdaf.model.profile_run import run_profile
from vtdaf.model.prepared import DynamicRun, Prepared
from vtdaf.stats import extremes

if TYPE_CHECKING:  # a prepared model's scenario does without the model's build (scipy's solvers)
    from vtdaf.model.simulate import Model

__all__ = ["ScenarioResult", "run_scenario", "run_on_profile", "RECORD_SEED", "car_fits", "train_fit"]


@dataclass
class ScenarioResult:
    v_kmh: float
    lam: float
    seed: int
    run: DynamicRun
    reference: Reference
    daf: pd.DataFrame
    fit: extremes.GumbelFit
    stats: dict
    #: the passage statistic under each fastener (:func:`vtdaf.model.daf.passage_frame`)
    passage: pd.DataFrame | None = None
    #: a train's Gumbel fit of each car's own sample, car 1 first (:func:`car_fits`); one car: None
    car_fits: list | None = None

    def summary(self) -> dict:
        """The figures ``vtdaf scenario`` prints (SI units converted as the key names say)."""
        in_stretch = self.daf["fastener"].unique()
        r = self.run
        train = {}
        if self.car_fits is not None:
            mus = [f.mu for f in self.car_fits]
            train = {"cars": len(self.car_fits), "mu_car_min": float(min(mus)), "mu_car_max": float(max(mus))}
        if self.passage is not None:
            pf = extremes.fit_gumbel_lsq(self.passage["passage_daf"].to_numpy())
            train.update(passage_mu=float(pf.mu), passage_beta=float(pf.beta))
        peaks = r.bogie_peaks_Pa
        return {
            "v_kmh": self.v_kmh, "lam": self.lam, "seed": self.seed,
            "n": int(self.stats["n"]), "mean": float(self.stats["mean"]), "sd": float(self.stats["sd"]),
            "skew": float(self.stats["skew"]), "mu": float(self.fit.mu), "beta": float(self.fit.beta),
            "r2_gumbel": float(self.fit.r2),
            "wheel_force_max_kN": float(r.wheel_force_max_N) / 1e3, "wheel_force_min_kN": float(r.wheel_force_min_N) / 1e3,
            "rail_disp_max_mm": float(r.rail_disp_max_m) * 1e3,
            "stress_max_kPa": float(np.max(peaks[:, in_stretch])) / 1e3,
            "base_disp_max_mm": float(np.max(r.base_disp_max_m[in_stretch])) * 1e3,
            "base_vel_max_mm_s": float(np.max(r.base_vel_max_m_s[in_stretch])) * 1e3,
            "base_acc_max_m_s2": float(np.max(r.base_acc_max_m_s2[in_stretch])),
            "reference": self.reference.method, "steps": int(r.n_steps), "dt_s": r.dt_s, "wall_s": r.wall_s,
            **train,
        }

    def tables(self, model: Model | Prepared) -> list:
        """The run's tables as ``vtdaf scenario --out`` writes them, each ``(table, DataFrame)`` with its
        declaration of :mod:`vtdaf.tables`: the peaks at every fastener, the DAF sample, the monitored
        histories and, for a train, the passage statistic."""
        from vtdaf import tables
        from vtdaf.model.scenario import history_table, peaks_table

        out = [(tables.PEAKS, peaks_table(model, self.run, self.v_kmh, self.lam, self.seed)), (tables.DAF, self.daf),
               (tables.HISTORY, history_table(self.run, self.v_kmh, self.lam, self.seed)[0])]
        if self.passage is not None:
            out.append((tables.PASSAGE, self.passage))
        return out


def run_scenario(model: Model | Prepared, v_kmh: float, lam: float, seed: int,
                 ref: Reference | None = None) -> ScenarioResult:
    """Run one scenario end to end.  ``ref`` may be passed in when it does not depend on lambda.

    ``model`` is a built model, or a prepared one (:class:`vtdaf.model.prepared.Prepared`, e.g. from
    :func:`vtdaf.model.model_cache.cached_model`): then the run is its explicit run where the config runs
    this speed so (the same bits), and ``ref`` should be given (else the model is built for it)."""
    v_kmh, lam, seed = check_scenario(v_kmh, lam, seed)
    # cfg.track_length_m is the track's length as build_track computes it (n_slabs * pitch, the same bits)
    _, eta = irregularity(model.cfg, model.cfg.track_length_m, lam, seed)
    return _run_profile(model, v_kmh, eta, lam, seed, scenario_id(v_kmh, lam, seed), ref)


#: The ``seed`` of a run over a measured record (no random sample).
RECORD_SEED = -1


def run_on_profile(model: Model, v_kmh: float, eta_m: np.ndarray, *, label: str, lam: float = float("nan"),
                   ref: Reference | None = None) -> ScenarioResult:
    """One scenario over a given profile ``eta_m`` [m] on the track's grid (``irregularity.dx_m``, as
    :func:`vtdaf.inspection.line_profile.stretch_for_model` cuts a measured record): the same run, reference,
    DAF sample and fit as :func:`run_scenario`.  ``lam`` is what the tables' ``lam`` column holds (the
    record's λ around the stretch, or NaN); their ``seed`` is :data:`RECORD_SEED`."""
    v_kmh, _, _ = check_scenario(v_kmh, 0.0, 0)
    return _run_profile(model, v_kmh, np.asarray(eta_m, dtype=float), float(lam), RECORD_SEED, label, ref)


def _run_profile(model, v_kmh, eta, lam, seed, label, ref):
    prepared = model if isinstance(model, Prepared) else None
    run, daf_fasteners = run_profile(model.cfg, v_kmh, eta, prepared=prepared,
                                     model=None if prepared is not None else model, label=f"scenario {label}")
    if ref is None:
        from vtdaf.model.simulate import build_model

        built = model if prepared is None else build_model(model.cfg)
        ref = reference(built, lam, seed, eta_m=None if seed != RECORD_SEED else eta, label=label)
    daf = daf_table(model, run, ref, v_kmh, lam, seed)
    sample = daf["daf"].to_numpy()
    if model.train.n_cars == 1:
        fit = extremes.fit_gumbel_lsq(sample)
        return ScenarioResult(v_kmh, lam, seed, run, ref, daf, fit, extremes.describe(sample))
    fits = car_fits(daf)
    passage = passage_frame(daf_fasteners, run.fastener_x_m, run.bogie_peaks_Pa,
                            ref.bogie_peaks_Pa, v_kmh, lam, seed)
    return ScenarioResult(v_kmh, lam, seed, run, ref, daf, train_fit(fits), extremes.describe(sample),
                          passage=passage, car_fits=fits)


def car_fits(daf: pd.DataFrame) -> list[extremes.GumbelFit]:
    """A train's Gumbel fit (Eq. 12) of each car's own DAF sample (its two bogies over the stretch, as the
    paper's one car), car 1 first, from a DAF table with a ``car`` column."""
    return [extremes.fit_gumbel_lsq(g["daf"].to_numpy()) for _, g in daf.groupby("car", sort=True)]


def train_fit(fits: list[extremes.GumbelFit]) -> extremes.GumbelFit:
    """A train's μ and β: the means over its cars' fits (:func:`car_fits`), with a car's sample size.

    The cars run over one profile, so that they give nearly the same peaks at each fastener: their samples
    are one sample repeated with small differences, not independent ones.  Pooling them in one fit would
    count each fastener 2 n_cars times and shrink any standard error by the square root of the cars; the
    mean of the per-car fits keeps the one car's sample size ``n`` (and so its uncertainty), while the cars'
    differences (the car ends' overlap) still move μ and β.
    """
    mean = lambda name: float(np.mean([getattr(f, name) for f in fits]))  # noqa: E731
    return extremes.GumbelFit(mean("mu"), mean("beta"), mean("sse"), mean("r2"), mean("rmse"), int(fits[0].n),
                              "lsq, mean over cars")
