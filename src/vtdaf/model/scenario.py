"""One scenario (v, lambda, seed): irregularity, dynamic run, reference sigma_0 and the DAF sample of Eq. 11
(:mod:`vtdaf.model.daf`; its Gumbel fit, end to end, is :func:`vtdaf.stats.scenario_fit.run_scenario`).

The tables built here are what the workflow and ``vtdaf scenario --out`` write; their columns carry the
units declared in :mod:`vtdaf.tables`.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np
import pandas as pd

from vtdaf.model.irregularity import config_profile
from vtdaf.model.naming import scenario_id
from vtdaf.model.params import ModelConfig
from vtdaf.model.daf import daf_frame, train_daf_frame
from vtdaf.model.prepared import BogiePeaks, DynamicRun, Prepared, history_table_columns, peaks_columns

if TYPE_CHECKING:  # the model's build (scipy's sparse and dense solvers) is imported where a run needs it
    from vtdaf.model.simulate import Model


def daf_stretch(model: Model | Prepared) -> np.ndarray:
    """The DAF stretch's fasteners of a built model (:meth:`vtdaf.model.simulate.Model.daf_fasteners`) or of
    a prepared one (:attr:`vtdaf.model.prepared.Prepared.daf_fasteners`, the same indices)."""
    return model.daf_fasteners if isinstance(model, Prepared) else model.daf_fasteners()


def irregularity(cfg: ModelConfig, length_m: float, lam: float, seed: int) -> tuple[np.ndarray, np.ndarray]:
    """The vertical profile (x [m], eta [m]) of a scenario along the whole track."""
    return config_profile(cfg.irregularity, length_m, lam, seed)


@dataclass
class Reference(BogiePeaks):
    """sigma_0 of paper Eq. 11 under every fastener, front and rear bogie [Pa] (the lead car's), and under
    every bogie of a train (``bogie_peaks_Pa`` (2 n_cars, n_f), rows as the run's)."""

    method: str
    bogie_peaks_Pa: np.ndarray
    wall_s: float
    depends_on_lam: bool


def reference(model: Model, lam: float = 0.0, seed: int = 0, eta_m: np.ndarray | None = None,
              label: str | None = None) -> Reference:
    """The reference stress as ``daf.reference`` says: the exact quasi-static solve (independent of lambda:
    in the v -> 0 limit every wheel carries its static load) or a run at ``daf.reference_speed_kmh`` over
    the scenario's own profile (the paper's sigma_5): the sample (``lam``, ``seed``), or ``eta_m`` [m] on
    the track's grid (a measured record's stretch, named ``label`` in the log) when given."""
    from vtdaf.model.simulate import quasi_static_reference, run_dynamic

    cfg = model.cfg
    if cfg.daf.reference == "quasi_static":
        qs = quasi_static_reference(model)
        return Reference("quasi_static", qs.bogie_peaks_Pa, qs.wall_s, False)
    if eta_m is None:
        _, eta_m = irregularity(cfg, model.track.length_m, lam, seed)
        label = scenario_id(cfg.daf.reference_speed_kmh, lam, seed)
    run = run_dynamic(model, cfg.daf.reference_speed_kmh, eta_m, cfg.irregularity.dx_m,
                      label=f"reference {label}")
    return Reference("run_5kmh", run.bogie_peaks_Pa, run.wall_s, True)


def daf_table(model: Model | Prepared, run: DynamicRun, ref: Reference, v_kmh: float, lam: float,
              seed: int) -> pd.DataFrame:
    """The DAF sample of paper Eq. 11: one row per (fastener, bogie) in the DAF stretch; for a train one row
    per (fastener, car, bogie) (:func:`train_daf_frame`).  ``model`` built or prepared."""
    if model.train.n_cars > 1:
        return train_daf_frame(daf_stretch(model), run.fastener_x_m, run.bogie_peaks_Pa,
                               ref.bogie_peaks_Pa, v_kmh, lam, seed, sigma0=model.cfg.daf.sigma0)
    return daf_frame(daf_stretch(model), run.fastener_x_m, run.peak_front_Pa, run.peak_rear_Pa,
                     ref.peak_front_Pa, ref.peak_rear_Pa, v_kmh, lam, seed, sigma0=model.cfg.daf.sigma0)


def peaks_table(model: Model | Prepared, run: DynamicRun, v_kmh: float, lam: float, seed: int) -> pd.DataFrame:
    """Per-fastener peaks of the dynamic run (every fastener; -inf where the car never came near), units
    :data:`vtdaf.tables.PEAKS` (:func:`vtdaf.model.prepared.peaks_columns`); ``model`` built or prepared."""
    return pd.DataFrame(peaks_columns(run, daf_stretch(model), v_kmh, lam, seed))


def history_table(run: DynamicRun, v_kmh: float, lam: float, seed: int) -> tuple[pd.DataFrame, dict]:
    """Monitored time histories as a tidy-wide table (one row per stored time) and their units
    (:func:`vtdaf.model.prepared.history_table_columns`)."""
    columns, units = history_table_columns(run, v_kmh, lam, seed)
    return pd.DataFrame(columns), units
