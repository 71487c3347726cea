"""Every table vtdaf writes, declared once: its kind, its columns and their units, its key columns and its place.

A table is a Parquet file (:mod:`vtdaf.io`) whose metadata names its *kind* and whose every column carries a
unit.  This module is the contract between the code that writes a table and the code that reads it: a writer
passes the :class:`Table` (``io.write_table(df, path, tables.DAF, ...)``), which checks that every column is
declared and takes the units from here; a reader passes it too (``io.read_table(path, tables.DAF)``), which
checks the kind; the workflow's rules take their output paths from :meth:`Table.under`, the command line its
default files, ``vtdaf inspect`` a table's description and ``docs/tables.md`` the whole list.

Units are strings: SI and its usual multiples (``Pa``, ``km/h``, ``m/s^2``), ``-`` for dimensionless values,
labels and indices, ``varies`` where a ``unit`` column or the row says, ``unit column`` where the row's
``unit`` column gives it.  Column names end in their unit where one applies (``x_m``, ``sigma_d_Pa``).

A table's columns are fixed (:attr:`Table.columns`, in the order they are written) and, for the tables whose
width follows the run (the monitored fasteners of a history, the cars of a train, the free keys of a
calibration), families of columns whose names follow a pattern (:class:`Family`).
"""

from __future__ import annotations

import re
import string
from dataclasses import dataclass, field
from types import MappingProxyType
from typing import Iterable, Mapping

#: The folder the workflow writes its results to, relative to its working directory.
RESULTS = "results"


@dataclass(frozen=True)
class Family:
    """Columns whose names match ``pattern`` (a regular expression, matched whole), all in ``unit``."""

    pattern: str
    unit: str
    doc: str


@dataclass(frozen=True)
class Table:
    """One kind of table.

    ``kind`` is written into the table's metadata; ``columns`` maps each fixed column, in order, to its unit;
    ``keys`` are the columns that identify a row; ``path`` is where the workflow puts it, relative to the
    results folder, with the rule's wildcards in braces (None for tables only the command line writes or
    that live in memory only); ``families`` are the pattern-named columns some tables add.
    """

    kind: str
    doc: str
    columns: Mapping[str, str]
    keys: tuple[str, ...] = ()
    path: str | None = None
    families: tuple[Family, ...] = ()
    writer: str = ""
    _compiled: tuple = field(default=(), init=False, repr=False, compare=False)

    def __post_init__(self):
        object.__setattr__(self, "columns", MappingProxyType(dict(self.columns)))
        object.__setattr__(self, "_compiled", tuple((re.compile(f.pattern), f) for f in self.families))
        missing = [k for k in self.keys if k not in self.columns]
        if missing:
            raise ValueError(f"table {self.kind!r}: key column(s) {missing} are not among its columns")

    @property
    def units(self) -> dict[str, str]:
        """The fixed columns' units, in column order (a new dict)."""
        return dict(self.columns)

    def unit_of(self, name: str) -> str | None:
        """The unit of column ``name``: a fixed column's, else the first family's whose pattern it matches, else
        None (the column is not part of this table)."""
        if name in self.columns:
            return self.columns[name]
        for rx, fam in self._compiled:
            if rx.fullmatch(name):
                return fam.unit
        return None

    def units_for(self, names: Iterable[str]) -> dict[str, str]:
        """The units of the named columns; raises ``KeyError`` naming the columns this table does not declare."""
        names = list(names)
        units = {n: self.unit_of(str(n)) for n in names}
        unknown = [str(n) for n, u in units.items() if u is None]
        if unknown:
            raise KeyError(f"{self.kind}: column(s) {', '.join(unknown)} are not declared in vtdaf.tables")
        return units

    @property
    def folder(self) -> str:
        """The folder of the results the table lives in (the first part of its path)."""
        if self.path is None:
            raise ValueError(f"table {self.kind!r} has no place in the results folder")
        return self.path.split("/")[0]

    def under(self, results: str = RESULTS, **wildcards) -> str:
        """The table's path below ``results``, with the given wildcards filled in and the others left in braces
        (as a Snakemake rule wants them)."""
        if self.path is None:
            raise ValueError(f"table {self.kind!r} has no place in the results folder")
        filled = string.Formatter().vformat(self.path, (), _Keep(wildcards))
        return f"{results}/{filled}" if results else filled


class _Keep(dict):
    """Format mapping that leaves an unknown field as ``{name}``."""

    def __missing__(self, key):
        return "{" + key + "}"


# --------------------------------------------------------------------------------------------------------------
# Stage 1-3: the model, the irregularity samples, the runs and the quasi-static reference
# --------------------------------------------------------------------------------------------------------------

TIME_STEPS = Table(
    "time_steps", "The time step of every run speed: the step used, the stable limit and the mode that sets it.",
    {"v_kmh": "km/h", "method": "-", "dt_s": "s", "n_steps": "-", "mass_scaling_Hz": "Hz", "stable_dt_s": "s",
     "highest_frequency_Hz": "Hz", "damping_ratio": "-", "governing": "-"},
    keys=("v_kmh",), path="model/time_steps.parquet", writer="workflow/scripts/model.py")

IRREGULARITY_PROFILE = Table(
    "irregularity_profile", "One irregularity sample: the vertical profile along the track.",
    {"lam": "-", "seed": "-", "x_m": "m", "eta_m": "m"},
    keys=("lam", "seed", "x_m"), path="irregularity/lam{lam}_s{seed}.parquet",
    writer="workflow/scripts/irregularity.py")

IRREGULARITY_PSD = Table(
    "irregularity_psd", "One irregularity sample's PSD beside the target spectrum (Fig. 2).",
    {"lam": "-", "seed": "-", "f_per_m": "1/m", "target_psd_m2_m": "m^2/(1/m)", "sample_psd_m2_m": "m^2/(1/m)"},
    keys=("lam", "seed", "f_per_m"), path="irregularity/psd_lam{lam}_s{seed}.parquet",
    writer="workflow/scripts/irregularity.py")

PEAKS = Table(
    "peaks", "One run's largest values at every fastener: the SCC stress peak under each bogie (Eq. 11's "
    "sigma_d) and the base's motion.",
    {"v_kmh": "km/h", "lam": "-", "seed": "-", "fastener": "-", "x_m": "m", "in_daf_stretch": "-",
     "peak_front_Pa": "Pa", "peak_rear_Pa": "Pa", "base_disp_max_m": "m", "base_vel_max_m_s": "m/s",
     "base_acc_max_m_s2": "m/s^2"},
    keys=("v_kmh", "lam", "seed", "fastener"), path="runs/v{v}_lam{lam}_s{seed}.parquet",
    families=(Family(r"peak_car\d+_(front|rear)_Pa", "Pa", "a train's car 2, 3, ...: its bogies' peaks"),),
    writer="workflow/scripts/dynamics.py")

HISTORY = Table(
    "history", "One run's monitored time histories: the wheels and, per monitored fastener i, the forces, "
    "stresses and base motion.",
    {"v_kmh": "km/h", "lam": "-", "seed": "-", "t_s": "s", "x_car_m": "m",
     **{f"wheel{j}_force_N": "N" for j in range(1, 5)}, **{f"wheel{j}_rail_disp_m": "m" for j in range(1, 5)}},
    keys=("v_kmh", "lam", "seed", "t_s"), path="histories/v{v}_lam{lam}_s{seed}.parquet",
    families=(Family(r"f\d+_fastener_force_N", "N", "fastener i's force"),
              Family(r"f\d+_(scc|subgrade)_stress_Pa", "Pa", "the stress on the SCC layer / subgrade under it"),
              Family(r"f\d+_base_disp_m", "m", "the base's displacement under it"),
              Family(r"f\d+_base_vel_m_s", "m/s", "the base's velocity"),
              Family(r"f\d+_base_acc_m_s2", "m/s^2", "the base's acceleration")),
    writer="workflow/scripts/dynamics.py")

REFERENCE = Table(
    "reference", "The quasi-static reference sigma_0 of Eq. 11 at every fastener (the load at rest on the "
    "smooth track).",
    {"fastener": "-", "x_m": "m", "peak_front_Pa": "Pa", "peak_rear_Pa": "Pa"},
    keys=("fastener",), path="reference/quasi_static.parquet", writer="workflow/scripts/reference.py")

# --------------------------------------------------------------------------------------------------------------
# Stage 4-5: the DAF samples and their fits
# --------------------------------------------------------------------------------------------------------------

DAF = Table(
    "daf", "The DAF samples of Eq. 11 over one irregularity sample: one row per fastener and bogie.",
    {"v_kmh": "km/h", "lam": "-", "seed": "-", "fastener": "-", "x_m": "m", "bogie": "-", "sigma_d_Pa": "Pa",
     "sigma_0_Pa": "Pa", "daf": "-"},
    keys=("v_kmh", "lam", "seed", "fastener", "bogie"), path="daf/v{v}_lam{lam}_s{seed}.parquet",
    families=(Family("car", "-", "a train's car (1 leads)"),), writer="workflow/scripts/daf.py")

PASSAGE = Table(
    "passage", "A train's passage: the largest stress under each fastener over every bogie of every car.",
    {"v_kmh": "km/h", "lam": "-", "seed": "-", "fastener": "-", "x_m": "m", "sigma_d_max_Pa": "Pa",
     "sigma_0_max_Pa": "Pa", "passage_daf": "-", "car_of_max": "-", "bogie_of_max": "-"},
    keys=("v_kmh", "lam", "seed", "fastener"), path="passage/v{v}_lam{lam}_s{seed}.parquet",
    writer="vtdaf scenario --out (a train)")

#: The goodness-of-fit numbers of every fitted distribution of the fit table (the fits' attribute names).
FIT_GOODNESS = ("sse", "r2", "rmse")
FIT = Table(
    "fit", "One scenario's DAF sample fitted: moments, Gumbel (least squares and maximum likelihood) and normal "
    "fits with their goodness of fit, K-S tests (Tables 5 and 6).",
    {"v_kmh": "km/h", "lam": "-", "seed": "-", "n": "-", "mean": "-", "sd": "-", "skew": "-",
     **{f"gumbel_lsq_{k}": "-" for k in ("mu", "beta", *FIT_GOODNESS)},
     **{f"gumbel_mle_{k}": "-" for k in ("mu", "beta", *FIT_GOODNESS)},
     **{f"normal_{k}": "-" for k in ("mean", "sd", *FIT_GOODNESS)},
     "ks_normal_d": "-", "ks_gumbel_d": "-", "ks_d_crit_95": "-", "ks_normal_reject": "-", "ks_gumbel_reject": "-"},
    keys=("v_kmh", "lam", "seed"), path="fits/v{v}_lam{lam}_s{seed}.parquet", writer="workflow/scripts/fit.py")

FITS = Table(
    "fits", "Every scenario's fit, sorted by (v, lambda, seed).", FIT.columns,
    keys=FIT.keys, path="tables/fits.parquet", writer="workflow/scripts/combine_fits.py")

GRID = Table(
    "grid", "The (v, lambda) grid of mu and beta, the mean over seeds (in memory: the normalisation's input).",
    {"v_kmh": "km/h", "lam": "-", "mu": "-", "beta": "-", "n_seeds": "-", "gumbel_lsq_r2_min": "-"},
    keys=("v_kmh", "lam"))

SCATTER_POOLED = Table(
    "scatter_pooled", "One Gumbel fit per (v, lambda) to the DAF samples of all seeds pooled (in memory).",
    {"v_kmh": "km/h", "lam": "-", "n_seeds": "-", "n": "-", "mu": "-", "beta": "-", "r2": "-"},
    keys=("v_kmh", "lam"))

_SEED_STATS = {f"{p}_seed_{s}": "-" for p in ("mu", "beta") for s in ("mean", "sd", "min", "max", "sem")}
SCATTER_SPREAD = Table(
    "scatter_spread", "The spread of the per-seed mu and beta at each (v, lambda) (in memory).",
    {"v_kmh": "km/h", "lam": "-", "n_seeds": "-", **_SEED_STATS}, keys=("v_kmh", "lam"))

SCATTER_BOOTSTRAP = Table(
    "scatter_bootstrap", "Bootstrap intervals of mu and beta at each (v, lambda) (in memory).",
    {"v_kmh": "km/h", "lam": "-", "n_seeds": "-", "mu_lo": "-", "mu_hi": "-", "beta_lo": "-", "beta_hi": "-",
     "n_boot": "-", "level": "-", "method": "-"}, keys=("v_kmh", "lam"))

SCATTER = Table(
    "scatter", "The realisations' scatter at each (v, lambda): the pooled fit, the seeds' spread and the "
    "bootstrap interval.",
    {"v_kmh": "km/h", "lam": "-", "n_seeds": "-", "n": "-", "mu_pooled": "-", "beta_pooled": "-", "r2_pooled": "-",
     **_SEED_STATS, "mu_lo": "-", "mu_hi": "-", "beta_lo": "-", "beta_hi": "-", "n_boot": "-", "level": "-",
     "method": "-"},
    keys=("v_kmh", "lam"), path="tables/scatter.parquet", writer="workflow/scripts/scatter.py")

# --------------------------------------------------------------------------------------------------------------
# Stage 6-9: the normalisation, the predictor and the comparison with the paper
# --------------------------------------------------------------------------------------------------------------

NORMALISATION_INDICES = Table(
    "normalisation_indices", "The normalisation indices of Eqs. 13-16 at every grid point.",
    {"v_kmh": "km/h", "lam": "-", "mu": "-", "beta": "-", "mu_400": "-", "beta_400": "-", "mu_0632": "-",
     "mu_099": "-", "beta_0632": "-", "I_mu_v": "-", "I_beta_v": "-", "I_mu_lam": "-", "I_beta_lam": "-"},
    keys=("v_kmh", "lam"), path="tables/normalisation_indices.parquet", writer="workflow/scripts/normalisation.py")

REGRESSION = Table(
    "regression", "The regressions of the indices (Eqs. 17-24): every coefficient beside the paper's.",
    {"equation": "-", "variant": "-", "coefficient": "-", "segment": "-", "value": "varies", "unit": "-",
     "paper_value": "varies", "r2": "-", "sse": "-", "n": "-"},
    keys=("equation", "variant", "coefficient", "segment"), path="tables/regression.parquet",
    writer="workflow/scripts/normalisation.py")

PREDICTOR_COEFFICIENTS = Table(
    "predictor_coefficients", "The DAF predictor's coefficients (the fitted Eqs. 13-24), one value per row.",
    {"name": "-", "index": "-", "value": "varies"},
    keys=("name", "index"), path="tables/predictor_coefficients.parquet", writer="workflow/scripts/normalisation.py")

TABLE8_RESIDUALS = Table(
    "table8_residuals", "The predictor's residuals over the grid (the paper's Table 8).",
    {"parameter": "-", "min_residual": "-", "min_rel_residual": "-", "v_kmh_at_min": "km/h", "lam_at_min": "-",
     "max_residual": "-", "max_rel_residual": "-", "v_kmh_at_max": "km/h", "lam_at_max": "-", "min_rel_any": "-",
     "max_rel_any": "-", "n_points": "-", "v_set_kmh": "km/h", "lam_set": "-"},
    keys=("parameter",), path="tables/table8_residuals.parquet", writer="workflow/scripts/residuals.py")

TABLE9_PREDICTIONS = Table(
    "table9_predictions", "Predicted DAF quantiles beside the simulated and empirical ones (the paper's Table 9).",
    {"v_kmh": "km/h", "lam": "-", "p": "-", "prediction": "-", "simulation": "-", "empirical": "-",
     "difference": "-", "rel_difference": "-"},
    keys=("v_kmh", "lam", "p"), path="tables/table9_predictions.parquet", writer="workflow/scripts/predictions.py")

FIG13_CONDITIONAL = Table(
    "fig13_conditional", "Fig. 13's values: DAF quantiles for lambda in [a, b) and where the total-probability "
    "CDF crosses a reference.",
    {"kind": "-", "a": "-", "b": "-", "reference": "-", "v_kmh": "km/h", "p": "-", "daf": "-"},
    keys=("kind", "a", "b", "reference", "p"), path="tables/fig13_conditional.parquet",
    writer="workflow/scripts/conditional.py")

INFLUENCE_LENGTH = Table(
    "influence_length", "The length of track a bogie loads (the paper's section 3.1), beside the paper's.",
    {"quantity": "-", "where": "-", "unit": "-", "paper": "m", "ours": "m", "fraction": "-"},
    keys=("quantity", "where"), path="tables/influence_length.parquet", writer="workflow/scripts/influence_length.py")

TABLE7_MANAGEMENT = Table(
    "table7_management", "The track management values of the paper's Table 7 against the irregularity level.",
    {"measure": "-", "method": "-", "level": "-", "value_mm": "mm", "lam_paper": "-", "lam": "-", "reached": "-",
     "lam_difference": "-", "statistic_at_lam_mid_mm": "mm", "statistic_at_lam_paper_mm": "mm", "statistic": "-",
     "sample_length_m": "m", "samples": "-"},
    keys=("measure", "method", "level"), path="tables/table7_management.parquet", writer="workflow/scripts/table7.py")

SURFACE_CELLS = Table(
    "surface_cells", "The simulated mu and beta surface beside the paper's at every grid cell.",
    {"v_kmh": "km/h", "lam": "-", "n_seeds": "-", "mu": "-", "mu_sd": "-", "beta": "-", "beta_sd": "-",
     "mu_paper": "-", "beta_paper": "-", "mu_rel": "-", "beta_rel": "-", "dyn_rel": "-"},
    keys=("v_kmh", "lam"), path="tables/surface_cells.parquet", writer="workflow/scripts/surface_fidelity.py")

SURFACE_SUMMARY = Table(
    "surface_summary", "How closely the surface follows the paper's: shares of cells within tolerance and worst "
    "cells.",
    {"quantity": "-", "value": "-", "v_kmh": "km/h", "lam": "-", "n_cells": "-"},
    keys=("quantity",), path="tables/surface_summary.parquet", writer="workflow/scripts/surface_fidelity.py")

PAPER_COMPARISON = Table(
    "paper_comparison", "Every number the paper prints beside ours.",
    {"quantity": "-", "where": "-", "unit": "-", "paper": "varies", "ours": "varies", "difference": "varies",
     "rel_difference": "-"},
    keys=("quantity", "where"), path="tables/paper_comparison.parquet", writer="workflow/scripts/paper_comparison.py")

# --------------------------------------------------------------------------------------------------------------
# The diagnosis of the model and the DAF's wavelengths
# --------------------------------------------------------------------------------------------------------------

DIAGNOSIS_TRANSFER = Table(
    "diagnosis_transfer", "The stress and wheel-force transfer functions (per mm of irregularity) at each speed.",
    {"v_kmh": "km/h", "f_Hz": "Hz", "wavelength_m": "m", "stress_transfer_kPa_mm": "kPa/mm",
     "stress_phase_rad": "rad", "wheel_force_transfer_kN_mm": "kN/mm", "wheel_force_phase_rad": "rad",
     "in_band": "-"},
    keys=("v_kmh", "f_Hz"), path="tables/diagnosis_transfer.parquet", writer="workflow/scripts/diagnosis_frequencies.py")

DIAGNOSIS_SPECTRA = Table(
    "diagnosis_spectra", "Amplitude spectra of the monitored stress and wheel force of the diagnosis sample.",
    {"v_kmh": "km/h", "lam": "-", "seed": "-", "fastener": "-", "signal": "-", "f_Hz": "Hz",
     "stress_amplitude_kPa": "kPa", "force_amplitude_kN": "kN"},
    keys=("v_kmh", "lam", "seed", "fastener", "signal", "f_Hz"), path="tables/diagnosis_spectra.parquet",
    writer="workflow/scripts/diagnosis_spectra.py")

DIAGNOSIS_FREQUENCIES = Table(
    "diagnosis_frequencies", "The model's characteristic frequencies (resonances, passing frequencies).",
    {"name": "-", "kind": "-", "f_Hz": "Hz", "v_kmh": "km/h"},
    keys=("name", "v_kmh"), path="tables/diagnosis_frequencies.parquet",
    writer="workflow/scripts/diagnosis_frequencies.py")

DAF_WAVELENGTH_WEIGHTS = Table(
    "daf_wavelength_weights", "How much of the stress variance each octave of wavelength makes, at each speed.",
    {"v_kmh": "km/h", "wavelength_min_m": "m", "wavelength_max_m": "m", "f_low_Hz": "Hz", "f_high_Hz": "Hz",
     "weight": "-", "cumulative_from_short": "-", "variance_kPa2": "kPa^2"},
    keys=("v_kmh", "wavelength_min_m"), path="tables/daf_wavelength_weights.parquet",
    writer="workflow/scripts/daf_wavelengths.py")

# --------------------------------------------------------------------------------------------------------------
# The sensitivity study
# --------------------------------------------------------------------------------------------------------------

SENSITIVITY_RUN = Table(
    "sensitivity_run", "One variant's DAF statistics over one irregularity sample.",
    {"variant": "-", "description": "-", "v_kmh": "km/h", "lam": "-", "seed": "-", "n": "-", "mean": "-",
     "sd": "-", "mu": "-", "beta": "-", "r2": "-"},
    keys=("variant", "v_kmh", "lam", "seed"), path="sensitivity/{variant}/lam{lam}_s{seed}.parquet",
    writer="workflow/scripts/sensitivity_run.py")

SENSITIVITY = Table(
    "sensitivity", "Every variant's runs together.", SENSITIVITY_RUN.columns, keys=SENSITIVITY_RUN.keys,
    path="sensitivity/sensitivity.parquet", writer="workflow/scripts/sensitivity_combine.py")

SENSITIVITY_SUMMARY = Table(
    "sensitivity_summary", "Each variant's statistics over the seeds, beside the reference model's and the "
    "paper's.",
    {"variant": "-", "description": "-", "v_kmh": "km/h", "lam": "-", "quantity": "-", "value": "-",
     "seed_sd": "-", "n_seeds": "-", "target": "-", "paper": "-", "diff": "-", "rel_diff": "-"},
    keys=("variant", "v_kmh", "lam", "quantity"), path="sensitivity/summary.parquet",
    writer="workflow/scripts/sensitivity_combine.py")

# --------------------------------------------------------------------------------------------------------------
# A measured line: the site workflow and ``vtdaf profile``
# --------------------------------------------------------------------------------------------------------------

SITE_STRETCHES = Table(
    "site_stretches", "A measured record's stretches: where each lies and its fitted lambda.",
    {"stretch": "-", "from_m": "m", "to_m": "m", "centre_m": "m", "window_from_m": "m", "window_to_m": "m",
     "lam": "-", "lam_low": "-", "lam_high": "-", "scale": "-", "scale_low": "-", "scale_high": "-",
     "n_ordinates": "-", "band_min_m": "m", "band_max_m": "m", "confidence": "-", "beyond_fitted_lam": "-"},
    keys=("stretch",), path="site/{record}/stretches.parquet", writer="workflow/scripts/site_stretches.py")

SITE_PROFILES = Table(
    "site_profiles", "The profiles the car runs over: the record's part and what completion added.",
    {"stretch": "-", "realisation": "-", "x_m": "m", "record_x_m": "m", "record_eta_m": "m", "added_m": "m",
     "eta_m": "m"},
    keys=("stretch", "realisation", "x_m"), path="site/{record}/profiles.parquet",
    writer="workflow/scripts/site_stretches.py and vtdaf scenario --record --out")

SITE_REALISATIONS = Table(
    "site_realisations", "How each stretch's profiles were completed (the short waves a record lacks).",
    {"stretch": "-", "realisation": "-", "profile": "-", "level": "-", "level_lam": "-", "seed": "-",
     "source": "-", "added_rms_m": "m"},
    keys=("stretch", "realisation"), path="site/{record}/realisations.parquet",
    writer="workflow/scripts/site_stretches.py")

SITE_EFFECTIVE = Table(
    "site_effective", "Each stretch's effective lambda at each speed (the octaves weighed as the DAF weighs them).",
    {"stretch": "-", "v_kmh": "km/h", "lam_eff": "-", "lam_eff_low": "-", "lam_eff_high": "-",
     "weight_measured": "-", "weight_unmeasured_short": "-", "weight_unmeasured_long": "-", "level": "-",
     "level_lam": "-", "method": "-", "confidence": "-"},
    keys=("stretch", "v_kmh"), path="site/{record}/effective.parquet", writer="workflow/scripts/site_stretches.py")

SITE_FITS = Table(
    "site_fits", "Each stretch's DAF sample fitted, per realisation.",
    {"stretch": "-", "realisation": "-", **FIT.columns},
    keys=("stretch", "realisation", "v_kmh"), path="site/{record}/fits.parquet", writer="workflow/scripts/site_fit.py")

SITE_SUMMARY = Table(
    "site_summary", "Each stretch's simulated design DAF beside the predictor's at its lambda and effective "
    "lambda.",
    {"stretch": "-", "realisation": "-", "from_m": "m", "centre_m": "m", "lam": "-", "lam_low": "-",
     "lam_high": "-", "v_kmh": "km/h", "n": "-", "mu": "-", "beta": "-", "r2_gumbel": "-", "p": "-",
     "daf_design": "-", "phi": "-", "phi_low": "-", "phi_high": "-", "rel_diff": "-", "lam_eff": "-",
     "lam_eff_low": "-", "lam_eff_high": "-", "phi_eff": "-", "phi_eff_low": "-", "phi_eff_high": "-",
     "rel_diff_eff": "-", "beyond_fitted_lam": "-", "speed_outside_fit": "-"},
    keys=("stretch", "realisation", "v_kmh"), path="site/{record}/summary.parquet",
    writer="workflow/scripts/site_summary.py")

SITE_SPREAD = Table(
    "site_spread", "The spread of each stretch's design DAF over its realisations.",
    {"stretch": "-", "v_kmh": "km/h", "realisations": "-", "lam": "-", "lam_eff": "-", "p": "-", "mu_mean": "-",
     "mu_sd": "-", "mu_min": "-", "mu_max": "-", "beta_mean": "-", "beta_sd": "-", "daf_design_mean": "-",
     "daf_design_sd": "-", "daf_design_min": "-", "daf_design_max": "-", "phi": "-", "phi_eff": "-",
     "rel_diff_mean": "-", "rel_diff_eff_mean": "-"},
    keys=("stretch", "v_kmh"), path="site/{record}/spread.parquet", writer="workflow/scripts/site_summary.py")

_ESTIMATE = {"wavelength_min_m": "m", "wavelength_max_m": "m", "lam": "-", "lam_low": "-", "lam_high": "-",
             "scale": "-", "scale_low": "-", "scale_high": "-", "n_ordinates": "-", "n_effective": "-",
             "confidence": "-"}

RECORD_WINDOWS = Table(
    "record_windows", "A measured record's lambda window by window along the line.",
    {"start_m": "m", "end_m": "m", "centre_m": "m", "lam": "-", "lam_low": "-", "lam_high": "-", "n_ordinates": "-"},
    keys=("start_m",), writer="vtdaf profile --out")

RECORD_BANDS = Table(
    "record_bands", "A measured record's lambda over the whole band, then octave by octave.",
    {"band": "-", **_ESTIMATE}, keys=("band", "wavelength_min_m"), writer="vtdaf profile --out")

RECORD_PSD = Table(
    "record_psd", "A measured record's Welch PSD beside the mean and fitted spectra.",
    {"f_per_m": "1/m", "wavelength_m": "m"}, keys=("f_per_m",),
    families=(Family(r".+_psd_m2_m", "m^2/(1/m)", "a spectrum: the record's, the mean, the fitted"),),
    writer="vtdaf profile --out")

RECORD_PER_KM = Table(
    "record_per_km", "The largest Table 7 measures of a measured record, stretch by stretch.", {},
    families=(Family(r".+_m", "m", "where the stretch lies"), Family(r".+", "mm", "a Table 7 measure")),
    writer="vtdaf profile --out")

RECORD_CLASSES = Table(
    "record_classes", "The rows of the paper's Table 7 a measured line meets.",
    {"measure": "-", "method": "-", "level": "-", "value_mm": "mm", "stretches": "-", "stretches_meeting": "-",
     "meets": "-", "worst_mm": "mm", "lam_paper": "-"},
    keys=("measure", "method", "level"), writer="vtdaf profile --out")

# --------------------------------------------------------------------------------------------------------------
# Calibration and the validation against field measurements
# --------------------------------------------------------------------------------------------------------------

CALIBRATION_RESIDUALS = Table(
    "calibration_residuals", "One row per calibration target: where it was measured, its value, the model's "
    "before and after calibration.",
    {"row": "-", "target": "-", "quantity": "-", "unit": "-", "speed_kmh": "km/h", "lam": "-", "profile": "-",
     "from_m": "m", "position_m": "m", "value": "varies", "sd": "varies", "model": "varies",
     "model_uncalibrated": "varies", "residual_sd": "-"},
    keys=("row",), path="calibration/residuals.parquet", writer="workflow/scripts/calibration.py")

CALIBRATION_ESTIMATES = Table(
    "calibration_estimates", "One row per free key of the calibration: its estimate, standard errors, bounds "
    "and correlations.",
    {"key": "-", "unit": "-", "estimate": "varies", "se": "varies", "se_seeds": "varies", "se_total": "varies",
     "se_seed_sets": "varies", "low": "varies", "high": "varies", "start": "varies", "uncalibrated": "varies",
     "searched": "-"},
    keys=("key",), path="calibration/estimates.parquet",
    families=(Family(r"corr_.+", "-", "the correlation with each free key"),),
    writer="workflow/scripts/calibration.py")

_VALUE = {"vehicle": "-", "cars": "-", "v_kmh": "km/h", "lam": "-", "seed": "-", "quantity": "-", "unit": "-",
          "filter": "-", "statistic": "-", "value": "unit column"}

VALIDATION_PEAKS = Table(
    "validation_peaks", "One validation case's largest values at every fastener of every run.",
    {"vehicle": "-", "cars": "-", "v_kmh": "km/h", "lam": "-", "seed": "-", "fastener": "-", "x_m": "m",
     "monitored": "-", "sampled": "-", "stress_max_Pa": "Pa", "sigma0_max_Pa": "Pa", "base_disp_max_m": "m",
     "base_vel_max_m_s": "m/s", "base_acc_max_m_s2": "m/s^2", "base_vel_filtered_max_m_s": "m/s",
     "base_acc_filtered_max_m_s2": "m/s^2", "wheel_force_max_N": "N", "rail_disp_max_m": "m"},
    keys=("vehicle", "cars", "v_kmh", "lam", "seed", "fastener"),
    path="validation/cases/{vehicle}/c{cars}_v{v}_peaks.parquet", writer="workflow/scripts/validation_case.py")

VALIDATION_CASE = Table(
    "validation_case", "One validation case's statistics, the quantities of the paper's Table 4.", _VALUE,
    keys=("vehicle", "cars", "v_kmh", "lam", "seed", "quantity", "filter", "statistic"),
    path="validation/cases/{vehicle}/c{cars}_v{v}.parquet", writer="workflow/scripts/validation_case.py")

VALIDATION = Table(
    "validation", "Every statistic of every validation run.", _VALUE, keys=VALIDATION_CASE.keys,
    path="validation/validation.parquet", writer="workflow/scripts/validation_table.py")

VALIDATION_LINES = Table(
    "validation_lines", "Each field line of the paper's Table 4: its measured range beside the model's over its "
    "speeds.",
    {"line": "-", "line_name": "-", "speed_low_kmh": "km/h", "speed_high_kmh": "km/h", "vehicle": "-", "cars": "-",
     "lam": "-", "quantity": "-", "unit": "-", "filter": "-", "statistic": "-", "field_low": "unit column",
     "field_high": "unit column", "model_min": "unit column", "model_median": "unit column",
     "model_max": "unit column", "share_within": "-", "above_by": "-", "n_runs": "-"},
    keys=("line", "vehicle", "cars", "quantity", "filter", "statistic"), path="validation/field_lines.parquet",
    writer="workflow/scripts/validation_table.py")


#: Every declared table by kind.
TABLES: dict[str, Table] = {t.kind: t for t in globals().values() if isinstance(t, Table)}


def of_kind(kind: str) -> Table:
    """The declared table of ``kind``; ``KeyError`` naming the kinds there are."""
    try:
        return TABLES[kind]
    except KeyError:
        raise KeyError(f"no table of kind {kind!r}; the kinds are {', '.join(sorted(TABLES))}") from None


def markdown(level: int = 2) -> str:
    """The list of tables as Markdown, a section of heading ``level`` per table (the guide's page "Tables and
    their columns")."""
    out = []
    for t in TABLES.values():
        out += [f"{'#' * level} `{t.kind}`", "", t.doc, ""]
        where = f"`{RESULTS}/{t.path}`" if t.path else "not in the results folder"
        out += [f"- **Where:** {where}" + (f"; written by `{t.writer}`" if t.writer else ""),
                f"- **Keys:** {', '.join(f'`{k}`' for k in t.keys) or '-'}", "",
                "| column | unit |", "|---|---|"]
        out += [f"| `{c}` | {u} |" for c, u in t.columns.items()]
        # a bar inside a pattern would end the Markdown table's cell
        out += ["| `" + f.pattern.replace("|", "\\|") + f"` (pattern: {f.doc}) | {f.unit} |" for f in t.families]
        out.append("")
    return "\n".join(out)
