"""The model against the field columns of the paper's Table 4: the foundation surface's stress, displacement,
velocity and acceleration under passing trains, measured on three lines over their own speed ranges.

A *case* is a vehicle (a preset of :mod:`vtdaf.model.vehicles`) as one car or as a train, at one speed, over
several irregularity samples (λ, seed).  Each run gives, per quantity, four statistics (:data:`STATISTICS`):
the value at the monitored fastener (the middle of the stretch every bogie passes), and the median, the 95th
percentile and the maximum over that stretch.  The value at a fastener is the largest of the passage:

* ``stress_kPa``: the foundation-surface stress of paper Eq. 11's σ_d, the largest under any bogie;
  ``static_stress_kPa`` beside it is σ_0, the same train's quasi-static passage (the static part of it);
* ``displacement_mm``, ``velocity_mm_s``, ``acceleration_m_s2``: the base's under the fastener, the largest in magnitude;
* ``wheel_force_kN`` and ``rail_displacement_mm``: the largest of the whole run (statistic ``max`` only;
  Table 4 has no field range for them).

A field instrument has a bandwidth, the model's peaks are taken every 1e-4 s: velocity and acceleration are
given a second time after a causal Butterworth low-pass (:class:`Instrument`, ``filter`` column), from the
time histories of a sample of the stretch's fasteners (:func:`sample_fasteners`), so that their median,
95th percentile and maximum are over that sample.  The default instrument (80 Hz, 4th order) is the upper
edge of the 1-80 Hz band in which ground and building vibration is measured and assessed (ISO 2631-2; GB
10071-88, the Chinese standard method for environmental vibration); the paper does not give its
instruments' bandwidth, so this is an assumption, a config value (``validation.instrument``).

:func:`line_comparison` sets each line's field range beside the model's values over that line's speeds.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pandas as pd
from scipy import signal

from vtdaf import paper, tables
from vtdaf.model.kernels.layout import HIST_PER_FASTENER, HIST_WHEEL_COLS
from vtdaf.model.params import ConfigError, ModelConfig, from_dict, merge_overrides, train_track
from vtdaf.model.scenario import irregularity, reference
from vtdaf.model.simulate import Model, run_dynamic
from vtdaf.model.prepared import DynamicRun

__all__ = ["Instrument", "QUANTITIES", "STATISTICS", "samples", "case_config", "sample_fasteners", "fastener_peaks",
           "run_statistics", "run_case", "line_comparison"]

#: quantity -> (unit, Table 4's row it stands beside, or "" for none)
QUANTITIES = {
    "stress_kPa": ("kPa", "Surface stress of foundation"),
    "static_stress_kPa": ("kPa", ""),
    "displacement_mm": ("mm", "Displacement at foundation surface"),
    "velocity_mm_s": ("mm/s", "Velocity at foundation surface"),
    "acceleration_m_s2": ("m/s^2", "Surface acceleration of foundation"),
    "wheel_force_kN": ("kN", ""),
    "rail_displacement_mm": ("mm", ""),
}
#: the four statistics of a quantity over the stretch
STATISTICS = ("monitored", "median", "p95", "max")
#: the quantities with a field range in Table 4
FIELD_QUANTITIES = ("stress_kPa", "displacement_mm", "velocity_mm_s", "acceleration_m_s2")


@dataclass(frozen=True)
class Instrument:
    """A field instrument's bandwidth: a causal Butterworth low-pass of ``order`` at ``lowpass_Hz`` [Hz]."""

    lowpass_Hz: float = 80.0
    order: int = 4

    @property
    def name(self) -> str:
        return f"lowpass_{self.lowpass_Hz:g}Hz"

    def filter(self, x: np.ndarray, fs_Hz: float) -> np.ndarray:
        """``x`` sampled at ``fs_Hz`` [Hz] through the low-pass, from rest at x[0] (no start-up transient)."""
        if not 0.0 < self.lowpass_Hz < 0.5 * fs_Hz:
            raise ConfigError(f"validation.instrument.lowpass_Hz: {self.lowpass_Hz:g} Hz must lie below the "
                              f"histories' Nyquist frequency {0.5 * fs_Hz:g} Hz")
        sos = signal.butter(self.order, self.lowpass_Hz, fs=fs_Hz, output="sos")
        y, _ = signal.sosfilt(sos, x, zi=signal.sosfilt_zi(sos) * x[0])
        return y


def samples(lams, seeds: int) -> list[tuple[float, int]]:
    """The (λ, seed) runs of a case: seeds 0 ... ``seeds`` - 1 at every λ > 0, and seed 0 alone at λ = 0
    (no irregularity: every seed is the same smooth rail)."""
    return [(float(lam), seed) for lam in lams for seed in (range(int(seeds)) if float(lam) > 0 else [0])]


def case_config(base: ModelConfig, vehicle: str, cars: int, history_samples: int = 2_000_000) -> ModelConfig:
    """The config of a case: ``base`` with the vehicle preset ``vehicle`` as ``cars`` cars, on the shortest
    track that holds them with the single car's end margins and its run centred
    (:func:`vtdaf.model.params.train_track`), and histories at every step (``history_samples``), which the
    instrument's filter reads."""
    values = merge_overrides(base.to_dict(), {"vehicle": {"preset": vehicle}, "train": {"cars": int(cars)}})
    n_slabs, start = train_track(values, int(cars))
    return from_dict(merge_overrides(values, {"track": {"n_slabs": n_slabs},
                                              "solver": {"start_offset_m": start,
                                                         "max_history_samples": int(history_samples)}}))


def sample_fasteners(stretch: np.ndarray, n: int) -> np.ndarray:
    """The monitored fastener (the middle of the stretch, as ``solver.monitored_fasteners = -1``) first, then
    ``n`` fasteners evenly spread over the stretch (the sample the filtered statistics are taken over; it
    holds the monitored one when ``n`` is odd)."""
    stretch = np.asarray(stretch, dtype=np.int64)
    mid = stretch[stretch.size // 2]
    spread = stretch[np.unique(np.round(np.linspace(0, stretch.size - 1, n)).astype(int))]
    return np.concatenate([[mid], spread[spread != mid]]).astype(np.int64)


def _four(values: np.ndarray, at_monitored: float) -> dict[str, float]:
    return {"monitored": float(at_monitored), "median": float(np.median(values)),
            "p95": float(np.percentile(values, 95)), "max": float(np.max(values))}


def fastener_peaks(model: Model, run: DynamicRun, sigma0_bogies: np.ndarray, instrument: Instrument) -> dict:
    """The largest values of one run under every fastener of the stretch (``model.daf_fasteners()``), as
    columns of :data:`vtdaf.tables.VALIDATION_PEAKS` less the case's keys: the stress under any bogie and the quasi-static
    one (``sigma0_bogies`` (2 n_cars, n_f) [Pa]), the base's largest displacement, velocity and acceleration in magnitude, the
    filtered velocity and acceleration at the run's monitored fasteners (:func:`sample_fasteners`; NaN at
    the others), and the run's largest wheel force and rail displacement (the same on every row)."""
    idx = model.daf_fasteners()
    mon = np.asarray(run.monitored)
    if not np.isin(mon, idx).all():
        raise ValueError("fastener_peaks: the run's monitored fasteners must lie in the stretch")
    hist = run.history[~np.isnan(run.history[:, 0])]
    fs = 1.0 / float(hist[1, 0] - hist[0, 0])
    filtered = {}
    for name, col in (("base_vel_filtered_max_m_s", 4), ("base_acc_filtered_max_m_s2", 5)):
        out = np.full(idx.size, np.nan)
        for m, i in enumerate(mon):
            x = hist[:, HIST_WHEEL_COLS + HIST_PER_FASTENER * m + col]
            out[np.searchsorted(idx, i)] = np.max(np.abs(instrument.filter(x, fs)))
        filtered[name] = out
    n = idx.size
    return {"fastener": idx.astype(np.int64), "x_m": run.fastener_x_m[idx], "monitored": idx == mon[0],
            "sampled": np.isin(idx, mon), "stress_max_Pa": run.bogie_peaks_Pa[:, idx].max(axis=0),
            "sigma0_max_Pa": np.asarray(sigma0_bogies)[:, idx].max(axis=0), "base_disp_max_m": run.base_disp_max_m[idx],
            "base_vel_max_m_s": run.base_vel_max_m_s[idx], "base_acc_max_m_s2": run.base_acc_max_m_s2[idx],
            **filtered, "wheel_force_max_N": np.full(n, run.wheel_force_max_N),
            "rail_disp_max_m": np.full(n, run.rail_disp_max_m)}


#: quantity, filtered or not -> (column of the per-fastener table, scale to the quantity's unit)
_COLUMNS = {("stress_kPa", False): ("stress_max_Pa", 1e-3), ("static_stress_kPa", False): ("sigma0_max_Pa", 1e-3),
            ("displacement_mm", False): ("base_disp_max_m", 1e3), ("velocity_mm_s", False): ("base_vel_max_m_s", 1e3),
            ("acceleration_m_s2", False): ("base_acc_max_m_s2", 1.0),
            ("velocity_mm_s", True): ("base_vel_filtered_max_m_s", 1e3),
            ("acceleration_m_s2", True): ("base_acc_filtered_max_m_s2", 1.0)}


def run_statistics(peaks: pd.DataFrame, instrument: Instrument) -> list[dict]:
    """The statistics of one run from its per-fastener table (:func:`fastener_peaks`): rows of quantity,
    unit, filter, statistic and value; the filtered quantities over the sampled fasteners only."""
    rows = []
    mon = peaks["monitored"].to_numpy()
    for (q, filtered), (col, scale) in _COLUMNS.items():
        part = peaks[peaks["sampled"]] if filtered else peaks
        vals = part[col].to_numpy() * scale
        at = float(peaks.loc[mon, col].iloc[0]) * scale
        for stat, value in _four(vals, at).items():
            rows.append({"quantity": q, "filter": instrument.name if filtered else "none", "statistic": stat,
                         "value": value})
    rows.append({"quantity": "wheel_force_kN", "filter": "none", "statistic": "max",
                 "value": float(peaks["wheel_force_max_N"].iloc[0]) / 1e3})
    rows.append({"quantity": "rail_displacement_mm", "filter": "none", "statistic": "max",
                 "value": float(peaks["rail_disp_max_m"].iloc[0]) * 1e3})
    for r in rows:
        r["unit"] = QUANTITIES[r["quantity"]][0]
    return rows


def _with_case(df: pd.DataFrame, keys: dict, order) -> pd.DataFrame:
    out = pd.concat([pd.DataFrame({k: [v] * len(df) for k, v in keys.items()}), df.reset_index(drop=True)], axis=1)
    for k in ("cars", "seed"):
        out[k] = out[k].astype(np.int64)
    return out[list(order)]


def run_case(model: Model, vehicle: str, v_kmh: float, samples, instrument: Instrument, n_sample: int = 16,
             log=None) -> tuple[pd.DataFrame, pd.DataFrame]:
    """Every (λ, seed) of ``samples`` at ``v_kmh`` [km/h] on ``model`` (:func:`case_config`'s): the
    per-fastener tables of the runs (units :data:`vtdaf.tables.VALIDATION_PEAKS`) and the long table of their statistics
    (:func:`run_statistics`, units :data:`vtdaf.tables.VALIDATION`), both with the case's keys."""
    cfg = model.cfg
    sigma0 = reference(model).bogie_peaks_Pa
    mon = sample_fasteners(model.daf_fasteners(), n_sample)
    peaks_frames, stat_frames = [], []
    for lam, seed in samples:
        _, eta = irregularity(cfg, model.track.length_m, lam, seed)
        run = run_dynamic(model, float(v_kmh), eta, cfg.irregularity.dx_m, monitored=list(mon),
                          label=f"{vehicle} x{cfg.train.cars} v={v_kmh:g} lam={lam:g} seed={seed}")
        keys = {"vehicle": vehicle, "cars": int(cfg.train.cars), "v_kmh": float(v_kmh), "lam": float(lam),
                "seed": int(seed)}
        peaks = pd.DataFrame(fastener_peaks(model, run, sigma0, instrument))
        peaks_frames.append(_with_case(peaks, keys, tables.VALIDATION_PEAKS.columns))
        stat_frames.append(_with_case(pd.DataFrame(run_statistics(peaks, instrument)), keys, tables.VALIDATION.columns))
        if log is not None:
            print(f"{vehicle} x{keys['cars']} v={v_kmh:g} km/h lam={lam:g} seed={seed}: {run.wall_s:.1f} s of "
                  f"stepping", file=log)
    return pd.concat(peaks_frames, ignore_index=True), pd.concat(stat_frames, ignore_index=True)


def line_comparison(table: pd.DataFrame, field: dict | None = None) -> pd.DataFrame:
    """Each field line's range (paper Table 4, :data:`vtdaf.paper.TABLE4_FIELD`) beside the model's values at
    the speeds within that line's speed range, per vehicle, cars, λ, quantity, filter and statistic: the
    model's least, median and largest value over those speeds and seeds, the share of them within the field
    range and how far the largest lies above its top (``above_by`` = model_max / field_high - 1; <= 0 when
    within).  Units :data:`vtdaf.tables.VALIDATION_LINES`."""
    field = paper.TABLE4_FIELD if field is None else field
    rows = []
    for line, f in field.items():
        lo_v, hi_v = f["speed_kmh"]
        sub = table[(table["v_kmh"] >= lo_v) & (table["v_kmh"] <= hi_v)]
        for q in FIELD_QUANTITIES:
            rng = f.get(q)
            if rng is None:
                continue
            part = sub[sub["quantity"] == q]
            for key, g in part.groupby(["vehicle", "cars", "lam", "filter", "statistic"], sort=True):
                vals = g["value"].to_numpy()
                rows.append({"line": line, "line_name": f["name"], "speed_low_kmh": lo_v, "speed_high_kmh": hi_v,
                             "vehicle": key[0], "cars": int(key[1]), "lam": float(key[2]), "quantity": q,
                             "unit": QUANTITIES[q][0], "filter": key[3], "statistic": key[4],
                             "field_low": rng[0], "field_high": rng[1], "model_min": float(vals.min()),
                             "model_median": float(np.median(vals)), "model_max": float(vals.max()),
                             "share_within": float(np.mean((vals >= rng[0]) & (vals <= rng[1]))),
                             "above_by": float(vals.max() / rng[1] - 1.0), "n_runs": int(vals.size)})
    out = pd.DataFrame(rows, columns=list(tables.VALIDATION_LINES.columns))
    out["cars"] = out["cars"].astype(np.int64)
    out["n_runs"] = out["n_runs"].astype(np.int64)
    return out
