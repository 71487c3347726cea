"""One scenario end to end: its run, its DAF sample (paper Eq. 11) and the Gumbel fit of that sample
(Eq. 12), with the figures ``vtdaf scenario`` prints."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pandas as pd

from vtdaf.model.naming import scenario_id
from vtdaf.model.scenario import Reference, check_scenario, daf_table, irregularity, reference
from vtdaf.model.profile_run import run_profile
from vtdaf.model.simulate import DynamicRun, Model
from vtdaf.stats import extremes

__all__ = ["ScenarioResult", "run_scenario", "run_on_profile", "RECORD_SEED"]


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

    def summary(self) -> dict:
        """The figures ``vtdaf scenario`` prints (SI units converted as the key names say)."""
        in_stretch = self.daf["fastener"].unique()
        r = self.run
        return {
            "v_kmh": self.v_kmh, "lam": self.lam, "seed": self.seed,
            "n": int(self.stats["n"]), "mean": float(self.stats["mean"]), "sd": float(self.stats["sd"]),
            "skew": float(self.stats["skew"]), "mu": float(self.fit.mu), "beta": float(self.fit.beta),
            "r2_gumbel": float(self.fit.r2),
            "wheel_force_max_kN": float(r.wheel_force_max_N) / 1e3, "wheel_force_min_kN": float(r.wheel_force_min_N) / 1e3,
            "rail_disp_max_mm": float(r.rail_disp_max_m) * 1e3,
            "stress_max_kPa": float(np.max(np.maximum(r.peak_front_Pa[in_stretch], r.peak_rear_Pa[in_stretch]))) / 1e3,
            "base_disp_max_mm": float(np.max(r.base_disp_max_m[in_stretch])) * 1e3,
            "base_vel_max_mm_s": float(np.max(r.base_vel_max_m_s[in_stretch])) * 1e3,
            "base_acc_max_m_s2": float(np.max(r.base_acc_max_m_s2[in_stretch])),
            "reference": self.reference.method, "steps": int(r.n_steps), "dt_s": r.dt_s, "wall_s": r.wall_s,
        }


def run_scenario(model: Model, v_kmh: float, lam: float, seed: int, ref: Reference | None = None) -> ScenarioResult:
    """Run one scenario end to end.  ``ref`` may be passed in when it does not depend on lambda."""
    v_kmh, lam, seed = check_scenario(v_kmh, lam, seed)
    _, eta = irregularity(model.cfg, model.track.length_m, lam, seed)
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
    run, _ = run_profile(model.cfg, v_kmh, eta, model=model, label=f"scenario {label}")
    if ref is None:
        ref = reference(model, lam, seed, eta_m=None if seed != RECORD_SEED else eta, label=label)
    daf = daf_table(model, run, ref, v_kmh, lam, seed)
    sample = daf["daf"].to_numpy()
    fit = extremes.fit_gumbel_lsq(sample)
    return ScenarioResult(v_kmh, lam, seed, run, ref, daf, fit, extremes.describe(sample))
