"""A line's design DAF from its measured record: the workflow's ``site`` target.

A measured vertical-profile record (:func:`vtdaf.inspection.records.read_record`) is cut into *stretches*,
each as long as the model's track (``track.n_slabs`` × ``slab.pitch_m``, the length every generated profile
of the grid has), one every ``stretch_spacing_m`` from the record's first position and each wholly inside
the record.  For every stretch:

* its λ with a confidence interval: the maximum-likelihood estimate of
  :func:`vtdaf.inspection.lambda_fit.estimate` on the window of ``window_m`` centred on the stretch's centre
  (moved inwards where it would leave the record; the whole record when it is shorter) of the record made
  ready for the fit (:func:`vtdaf.inspection.line_profile.record_spectrum`: detrended and band-limited
  unless ``filtered`` is False), over the fit band with its long end cut to half the window
  (:func:`vtdaf.inspection.line_profile.stretch_lambda`, as :func:`vtdaf.inspection.lambda_fit.sliding_estimates`
  cuts it);
* λ for the DAF at every speed on the same window (:func:`effective_table`,
  :mod:`vtdaf.inspection.effective_lambda`);
* the profile the car runs over: the same prepared record under the model's track, on the model's grid
  (:func:`vtdaf.inspection.line_profile.stretch_for_model`), so that the λ of a stretch describes exactly
  the profile of its runs; with ``site.short_waves`` completed below its band K times
  (:func:`stretch_profiles`, :mod:`vtdaf.inspection.short_waves`), each completion a run of its own;
* one run per speed and profile (:func:`run_stretch`: :func:`vtdaf.model.profile_run.run_profile` on the
  prepared model, as the grid's runs), its DAF sample of paper Eq. 11 and that sample's fits
  (:func:`vtdaf.stats.study.fit_scenario`, the grid's);
* the comparison (:func:`comparison`): the sample's design DAF at ``p`` from its least-squares Gumbel fit
  (Eq. 12's quantile, the grid's estimator) beside the predictor φ(v, λ, p) of Eq. 25
  (:func:`vtdaf.inspection.design.design_at_lambda`) at the stretch's λ and at λ for the DAF, each with the
  ends of its interval; and the spread over the realisations (:func:`spread`).

The tables' ``seed`` is :data:`vtdaf.stats.scenario_fit.RECORD_SEED` (no random sample) and their ``lam``
the stretch's estimate.  Near the record's ends (within about the band's long end, 200 m by default) the
band-limited record keeps the filter's end transients (:func:`vtdaf.inspection.records.band_limit`); the
first and the last stretch run over them.

Everything here takes and returns arrays and tables; the workflow (``workflow/rules/site.smk``) knows the
file layout.  scipy and pandas are imported by the functions that use them, so a run job
(:func:`run_stretch`) loads neither.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from vtdaf import tables

__all__ = ["RecordSettings", "read_site_record", "read_short_record", "stretch_starts",
           "stretches", "profile_name", "profile_ids", "stretch_profiles", "effective_table", "run_stretch", "daf_sample",
           "fit_table", "comparison", "spread"]


@dataclass(frozen=True)
class RecordSettings:
    """How to read one record of config ``site.records``: its columns, the profile's unit (``mm`` or ``m``),
    an optional second rail's column (averaged with the first), the band the recording car measured
    (``band_m`` = (short, long) [m], None: none of its own), whether it is detrended and band-limited
    before the fit and the runs (``filtered``) and what the car's own filter did inside the band
    (``recording_filter``, :data:`vtdaf.inspection.records.RECORDING_FILTERS`)."""

    x_column: str = "position_m"
    z_column: str = "profile_mm"
    unit: str = "mm"
    second_z_column: str | None = None
    band_m: tuple[float, float] | None = None
    filtered: bool = True
    recording_filter: str = "none"

    @classmethod
    def from_config(cls, entry: dict) -> "RecordSettings":
        """From one validated entry of ``site.records`` (its ``path`` is the caller's)."""
        band = entry.get("band_m")
        return cls(x_column=entry["x_column"], z_column=entry["z_column"], unit=entry["unit"],
                   second_z_column=entry.get("second_z_column"),
                   band_m=None if band is None else (float(band[0]), float(band[1])), filtered=bool(entry["filter"]),
                   recording_filter=str(entry.get("recording_filter", "none")))


def read_site_record(path, settings: RecordSettings, cfg):
    """Read and check the record at ``path`` on its own spacing and make it ready for the fit
    (:func:`vtdaf.inspection.line_profile.load_record`).
    Returns the :class:`~vtdaf.inspection.line_profile.RecordSpectrum` (its ``record`` is the record as read)."""
    from vtdaf.inspection.line_profile import load_record

    return load_record(path, cfg, settings.band_m, filtered=settings.filtered,
                       recording_filter=settings.recording_filter, x_column=settings.x_column,
                       z_column=settings.z_column, unit=settings.unit, second_z_column=settings.second_z_column,
                       rails="average")


def read_short_record(path, entry: dict):
    """The measured short-wave record of config ``site.records.NAME.short_record`` (``entry``: its columns and
    unit) at ``path``, read and checked (:func:`vtdaf.inspection.records.read_record`), with its band
    ``band_m`` [m] as the :class:`vtdaf.inspection.short_waves.ShortWaves` of the site needs it."""
    from vtdaf.inspection.records import read_record

    return read_record(path, x_column=entry.get("x_column", "position_m"), z_column=entry.get("z_column", "profile_mm"),
                       unit=entry.get("unit", "mm"))


def _samples(length_m: float, dx_m: float) -> int:
    """Samples of a profile of ``length_m`` on a grid of ``dx_m``, as a generated profile has them."""
    from vtdaf.model.profile_run import track_samples

    return track_samples(length_m, dx_m)


def stretch_starts(x0_m: float, x1_m: float, spacing_m: float, length_m: float, dx_m: float) -> np.ndarray:
    """First positions [m] of the stretches of a record covering ``x0_m``-``x1_m`` [m]: ``x0_m + k spacing_m``
    for k = 0, 1, ... while the stretch, ``ceil(length_m / dx_m)`` steps of ``dx_m`` [m] (the model's track
    on its grid), ends inside the record.  ValueError when not even one fits."""
    if not (spacing_m > 0 and length_m > 0 and dx_m > 0):
        raise ValueError(f"stretch spacing, length and step must be > 0 m, got {spacing_m!r}, {length_m!r}, {dx_m!r}")
    span = (_samples(length_m, dx_m) - 1) * dx_m
    room = x1_m - x0_m - span
    if room < -1e-9:
        raise ValueError(f"the record covers {x1_m - x0_m:g} m ({x0_m:g}-{x1_m:g} m), less than the model's track "
                         f"({span:g} m): no stretch fits")
    n = int(math.floor(max(room, 0.0) / spacing_m + 1e-9)) + 1
    return x0_m + spacing_m * np.arange(n)


def stretches(spec, *, spacing_m: float, window_m: float, length_m: float, dx_m: float,
              confidence: float | None = None, taper: float | None = None) -> dict[str, np.ndarray]:
    """The stretches of a prepared record ``spec`` (:func:`read_site_record`) and the λ of each (module
    docstring): columns of :data:`vtdaf.tables.SITE_STRETCHES` (``from_m``-``to_m`` the stretch, ``window_from_m``-``window_to_m``
    the first and last sample λ is fitted on, ``band_min_m``-``band_max_m`` the band it is fitted in, ``scale``
    the spectrum scale s = -ln(1 - λ) of Eq. 7).  ``length_m`` [m] is the model's track
    (``cfg.track_length_m``), ``dx_m`` [m] its grid (``irregularity.dx_m``), ``window_m`` [m] the length
    λ is fitted over; ``confidence`` and ``taper`` default to :mod:`vtdaf.inspection.lambda_fit`'s."""
    from vtdaf.inspection import lambda_fit as lf
    from vtdaf.inspection.line_profile import LAM_FITTED_MAX, centred_window, stretch_lambda

    confidence = lf.CONFIDENCE if confidence is None else confidence
    taper = lf.TAPER if taper is None else taper
    if not window_m > 0:
        raise ValueError(f"the window must be > 0 m, got {window_m!r}")
    rec = spec.record
    x = rec.x_m
    starts = stretch_starts(float(x[0]), float(x[-1]), spacing_m, length_m, dx_m)
    span = (_samples(length_m, dx_m) - 1) * dx_m
    cols: dict[str, list] = {k: [] for k in tables.SITE_STRETCHES.columns}
    for k, start in enumerate(starts):
        centre = float(start + 0.5 * span)
        i0, n_win = centred_window(spec, centre, window_m)
        est = stretch_lambda(spec, centre, window_m, confidence=confidence, taper=taper)
        row = {"stretch": k, "from_m": float(start), "to_m": float(start + span), "centre_m": centre,
               "window_from_m": float(x[i0]), "window_to_m": float(x[i0 + n_win - 1]),
               "lam": est.lam, "lam_low": est.lam_low, "lam_high": est.lam_high, "scale": est.scale,
               "scale_low": est.scale_low, "scale_high": est.scale_high, "n_ordinates": est.n_ordinates,
               "band_min_m": est.wavelength_min_m, "band_max_m": est.wavelength_max_m,
               "confidence": est.confidence, "beyond_fitted_lam": bool(est.lam_high > LAM_FITTED_MAX)}
        for key, value in row.items():
            cols[key].append(value)
    out = {k: np.asarray(v, dtype=float) for k, v in cols.items()}
    out["stretch"] = np.asarray(cols["stretch"], dtype=np.int64)
    out["n_ordinates"] = np.asarray(cols["n_ordinates"], dtype=np.int64)
    out["beyond_fitted_lam"] = np.asarray(cols["beyond_fitted_lam"], dtype=bool)
    return out


def profile_name(stretch: int, realisation: int, completed: bool) -> str:
    """The name of one profile run in the site's file names: ``stretch007``, or ``stretch007_r02`` for
    realisation 2 of a completed record."""
    return f"stretch{int(stretch):03d}" + (f"_r{int(realisation):02d}" if completed else "")


def profile_ids(name: str) -> tuple[int, int]:
    """(stretch, realisation) of a profile run's name (:func:`profile_name`); ValueError for another name."""
    import re

    m = re.fullmatch(r"stretch(\d{3,})(?:_r(\d{2,}))?", name)
    if m is None:
        raise ValueError(f"{name!r} is not a profile run's name (stretchNNN or stretchNNN_rNN)")
    return int(m.group(1)), int(m.group(2) or 0)


def stretch_profiles(spec, from_m, *, length_m: float, dx_m: float, cfg=None, short_waves=None,
                     window_m: float | None = None, short_record=None):
    """The profile under the model's track of every stretch starting at ``from_m`` [m] (one run's
    irregularity): :func:`vtdaf.inspection.line_profile.stretch_for_model` of the prepared record
    (``record_eta_m``), plus, with ``short_waves`` (:class:`vtdaf.inspection.short_waves.ShortWaves`), the
    short waves the record lacks (``added_m``, :func:`vtdaf.inspection.short_waves.added_part`, at the level
    of the window of ``window_m`` [m] about the stretch), once per realisation; ``eta_m`` = record + added.
    ``x_m`` [m] from 0 every ``dx_m`` along the track, ``record_x_m`` [m] the same place on the record.
    Returns (profiles: columns of :data:`vtdaf.tables.SITE_PROFILES`, runs: one row per profile run, columns of
    :data:`vtdaf.tables.SITE_REALISATIONS`)."""
    from vtdaf.inspection.line_profile import stretch_for_model

    rec = spec.record
    n = _samples(length_m, dx_m)
    x = dx_m * np.arange(n)
    parts = {k: [] for k in tables.SITE_PROFILES.columns}
    runs = {k: [] for k in tables.SITE_REALISATIONS.columns}
    k_real = 1 if short_waves is None else short_waves.realisations
    for k, start in enumerate(np.asarray(from_m, dtype=float)):
        eta = stretch_for_model(spec.z_m, rec.x_m, rec.dx_m, float(start), length_m, dx_m)
        level = None
        if short_waves is not None and short_record is None:  # one level for all the stretch's realisations
            from vtdaf.inspection.short_waves import stretch_centre_m, stretch_level

            level = stretch_level(spec, short_waves.level, stretch_centre_m(float(start), length_m, dx_m), window_m)
        for r in range(k_real):
            if short_waves is None:
                added, info = np.zeros(n), ("none", float("nan"), -1, "none")
            else:
                from vtdaf.inspection.short_waves import added_part

                part = added_part(spec, cfg, short_waves, from_m=float(start), length_m=length_m, stretch=k,
                                  realisation=r, window_m=window_m, short_record=short_record, level=level)
                added, info = part.added_m, (part.level, part.level_lam, part.seed, part.source)
            parts["stretch"].append(np.full(n, k, dtype=np.int64))
            parts["realisation"].append(np.full(n, r, dtype=np.int64))
            parts["x_m"].append(x)
            parts["record_x_m"].append(start + x)
            parts["record_eta_m"].append(eta)
            parts["added_m"].append(added)
            parts["eta_m"].append(eta + added)
            for key, value in zip(("stretch", "realisation", "profile", "level", "level_lam", "seed", "source",
                                   "added_rms_m"),
                                  (k, r, profile_name(k, r, short_waves is not None), *info,
                                   float(np.sqrt(np.mean(added ** 2))))):
                runs[key].append(value)
    profiles = {k: np.concatenate(v) for k, v in parts.items()}
    table = {k: np.asarray(v) for k, v in runs.items()}
    for key in ("stretch", "realisation", "seed"):
        table[key] = table[key].astype(np.int64)
    for key in ("level_lam", "added_rms_m"):
        table[key] = table[key].astype(float)
    return profiles, table


def effective_table(spec, stretch_table, cfg, speeds_kmh, *, window_m: float, level="octave", model=None,
                    confidence: float | None = None) -> dict[str, np.ndarray]:
    """λ for the DAF (:mod:`vtdaf.inspection.effective_lambda`) of every stretch of ``stretch_table``
    (:func:`stretches`) at each speed [km/h], on the window of ``window_m`` [m] its λ is fitted on, the waves
    the record lacks at ``level``: columns of :data:`vtdaf.tables.SITE_EFFECTIVE`."""
    from vtdaf.inspection import lambda_fit as lf
    from vtdaf.inspection.effective_lambda import window_effective_lambdas
    from vtdaf.inspection.line_profile import centred_window
    from vtdaf.model.daf_wavelengths import config_weights

    confidence = lf.CONFIDENCE if confidence is None else confidence
    _, _, weights = config_weights(cfg, list(speeds_kmh), model)
    cols = {k: [] for k in tables.SITE_EFFECTIVE.columns}
    for k, centre in zip(stretch_table["stretch"], stretch_table["centre_m"]):
        i0, n_win = centred_window(spec, float(centre), window_m)
        for e in window_effective_lambdas(spec, i0, n_win, weights, level=level, confidence=confidence):
            row = {"stretch": int(k), "v_kmh": e.v_kmh, "lam_eff": e.lam, "lam_eff_low": e.lam_low,
                   "lam_eff_high": e.lam_high, "weight_measured": e.weight_measured,
                   "weight_unmeasured_short": e.weight_unmeasured_short,
                   "weight_unmeasured_long": e.weight_unmeasured_long, "level": e.level, "level_lam": e.level_lam,
                   "method": e.method, "confidence": e.confidence}
            for key, value in row.items():
                cols[key].append(value)
    out = {k: np.asarray(v) for k, v in cols.items()}
    out["stretch"] = out["stretch"].astype(np.int64)
    return out


def run_stretch(v_kmh: float, eta_m: np.ndarray, cfg, *, prepared=None, model=None, label: str = ""):
    """One run of the car at ``v_kmh`` [km/h] over a stretch's profile ``eta_m`` [m] on the track's grid
    (``irregularity.dx_m``, from 0): :func:`vtdaf.model.profile_run.run_profile` on ``prepared`` (e.g. the
    workflow's model stage) or ``model``, the same run :func:`vtdaf.stats.scenario_fit.run_on_profile`
    makes, bit for bit.  Returns (run, DAF fasteners)."""
    from vtdaf.model.profile_run import run_profile

    return run_profile(cfg, v_kmh, eta_m, prepared=prepared, model=model, label=f"scenario {label}", exact=True)


def daf_sample(peaks: dict, reference: dict, v_kmh: float, lam: float, sigma0: str = "per_fastener"):
    """The DAF sample of paper Eq. 11 (:func:`vtdaf.model.daf.daf_frame`, as
    :func:`vtdaf.workflow_support.daf_from_tables` takes it from the grid's tables) from a stretch run's peaks
    columns (:func:`vtdaf.model.prepared.peaks_columns`) and a reference's columns (``fastener``,
    ``peak_front_Pa``, ``peak_rear_Pa`` [Pa]: the quasi-static table or the peaks of the reference-speed run
    over the same stretch); ``seed`` :data:`vtdaf.stats.scenario_fit.RECORD_SEED`."""
    from vtdaf.model.daf import daf_frame
    from vtdaf.stats.scenario_fit import RECORD_SEED

    if not np.array_equal(np.asarray(peaks["fastener"]), np.asarray(reference["fastener"])):
        raise ValueError(f"v = {v_kmh:g} km/h: the run and the reference cover different fasteners")
    return daf_frame(np.flatnonzero(np.asarray(peaks["in_daf_stretch"])), peaks["x_m"], peaks["peak_front_Pa"],
                     peaks["peak_rear_Pa"], reference["peak_front_Pa"], reference["peak_rear_Pa"], v_kmh, lam,
                     RECORD_SEED, sigma0=sigma0)


def fit_table(dafs, stretch_ids, realisations=None):
    """The fits of :func:`vtdaf.stats.study.fit_scenario` (Gumbel least squares and ML, normal, K-S) of every
    (stretch, realisation, speed) DAF sample in ``dafs`` (DataFrames), ``stretch`` and ``realisation`` columns
    first (realisation 0 where ``realisations`` is None).  Returns (table, units)."""
    import pandas as pd

    from vtdaf.stats import study

    realisations = [0] * len(dafs) if realisations is None else list(realisations)
    rows, units = [], None
    for daf, k, r in zip(dafs, stretch_ids, realisations, strict=True):
        row, units = study.fit_scenario(daf)
        rows.append(pd.concat([pd.DataFrame({"stretch": [int(k)], "realisation": [int(r)]}), row], axis=1))
    return pd.concat(rows, ignore_index=True), {"stretch": "-", "realisation": "-", **units}


def comparison(stretch_table, fits, p: float, coef, critical=None, effective=None):
    """The design DAF along the line (module docstring): one row per (stretch, realisation, speed) of ``fits``
    (:func:`fit_table`) with the stretch's place and λ from ``stretch_table`` (:func:`stretches`), the
    sample's Gumbel μ, β (least squares), its design DAF ``daf_design`` = Eq. 12's p-quantile, the predictor's
    ``phi`` = φ(v, λ, p) of Eq. 25 with ``coef`` (:func:`vtdaf.inspection.design.load_coefficients`) at the
    stretch's whole-band λ and ``phi_low``, ``phi_high`` at the ends of its interval
    (:func:`vtdaf.inspection.design.design_at_lambda`), ``rel_diff`` = daf_design / phi - 1; the same at λ for
    the DAF at the speed (``lam_eff``, ``phi_eff``, ... from ``effective``, :func:`effective_table`; NaN
    without it); and two flags: λ's interval reaching beyond the grid the predictor is fitted on
    (:data:`vtdaf.inspection.line_profile.LAM_FITTED_MAX`) and a speed outside the coefficients' fitted
    range.  Returns (table, units :data:`vtdaf.tables.SITE_SUMMARY`)."""
    import pandas as pd

    from vtdaf.inspection.design import check_p, design_at_lambda
    from vtdaf.stats.extremes import gumbel_ppf

    p = check_p(p)
    st = pd.DataFrame(stretch_table).set_index("stretch")
    eff = None if effective is None else pd.DataFrame(effective).set_index(["stretch", "v_kmh"])
    nan = float("nan")
    rows = []
    for f in fits.itertuples(index=False):
        s = st.loc[int(f.stretch)]
        v = float(f.v_kmh)
        mu, beta = float(f.gumbel_lsq_mu), float(f.gumbel_lsq_beta)
        design = float(gumbel_ppf(p, mu, beta))
        whole = design_at_lambda(v, p, coef, float(s["lam"]), float(s["lam_low"]), float(s["lam_high"]),
                                 critical=critical)
        row = {"stretch": int(f.stretch), "realisation": int(getattr(f, "realisation", 0)),
               "from_m": float(s["from_m"]), "centre_m": float(s["centre_m"]),
               "lam": whole.lam, "lam_low": whole.lam_low, "lam_high": whole.lam_high,
               "v_kmh": v, "n": int(f.n), "mu": mu, "beta": beta, "r2_gumbel": float(f.gumbel_lsq_r2),
               "p": p, "daf_design": design, "phi": whole.phi, "phi_low": whole.phi_low, "phi_high": whole.phi_high,
               "rel_diff": design / whole.phi - 1.0, "lam_eff": nan, "lam_eff_low": nan, "lam_eff_high": nan,
               "phi_eff": nan, "phi_eff_low": nan, "phi_eff_high": nan, "rel_diff_eff": nan,
               "beyond_fitted_lam": bool(s["beyond_fitted_lam"]), "speed_outside_fit": whole.speed_outside_fit}
        if eff is not None:
            e = eff.loc[(int(f.stretch), v)]
            at = design_at_lambda(v, p, coef, float(e["lam_eff"]), float(e["lam_eff_low"]), float(e["lam_eff_high"]),
                                  critical=critical)
            row.update(lam_eff=at.lam, lam_eff_low=at.lam_low, lam_eff_high=at.lam_high, phi_eff=at.phi,
                       phi_eff_low=at.phi_low, phi_eff_high=at.phi_high, rel_diff_eff=design / at.phi - 1.0)
        rows.append(row)
    out = pd.DataFrame(rows, columns=list(tables.SITE_SUMMARY.columns))
    out = out.sort_values(["v_kmh", "stretch", "realisation"], kind="stable").reset_index(drop=True)
    return out, tables.SITE_SUMMARY.units


def spread(summary):
    """Per (stretch, speed) of a :func:`comparison` table, the spread of the DAF statistics over the
    realisations of the short waves a record lacks (one realisation without completion: sd NaN): columns of
    :data:`vtdaf.tables.SITE_SPREAD`.  Returns (table, units)."""
    import pandas as pd

    rows = []
    for (k, v), g in summary.groupby(["stretch", "v_kmh"], sort=True):
        ddof = 1 if len(g) > 1 else 0
        sd = (lambda c: float(g[c].std(ddof=1)) if ddof else float("nan"))  # noqa: E731
        rows.append({"stretch": int(k), "v_kmh": float(v), "realisations": int(len(g)),
                     "lam": float(g["lam"].iloc[0]), "lam_eff": float(g["lam_eff"].iloc[0]), "p": float(g["p"].iloc[0]),
                     "mu_mean": float(g["mu"].mean()), "mu_sd": sd("mu"), "mu_min": float(g["mu"].min()),
                     "mu_max": float(g["mu"].max()), "beta_mean": float(g["beta"].mean()), "beta_sd": sd("beta"),
                     "daf_design_mean": float(g["daf_design"].mean()), "daf_design_sd": sd("daf_design"),
                     "daf_design_min": float(g["daf_design"].min()), "daf_design_max": float(g["daf_design"].max()),
                     "phi": float(g["phi"].iloc[0]), "phi_eff": float(g["phi_eff"].iloc[0]),
                     "rel_diff_mean": float(g["daf_design"].mean() / g["phi"].iloc[0] - 1.0),
                     "rel_diff_eff_mean": float(g["daf_design"].mean() / g["phi_eff"].iloc[0] - 1.0)})
    out = pd.DataFrame(rows, columns=list(tables.SITE_SPREAD.columns)).sort_values(["v_kmh", "stretch"], kind="stable")
    return out.reset_index(drop=True), tables.SITE_SPREAD.units
