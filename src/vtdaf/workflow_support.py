"""What the Snakemake workflow's scripts need from vtdaf beyond the science: the scenario grid, the set-up of
every script, small adapters between the per-stage Parquet tables and the library, and the run manifest.
The workflow's config (its schema and the checks of its sections) is :mod:`vtdaf.config`.

This module imports neither numba nor matplotlib at import time: a script sets ``NUMBA_NUM_THREADS``
(:func:`start_script`) before anything compiled is loaded.  Nor does it import the config's schema
(:mod:`vtdaf.config`, :mod:`vtdaf.model.params`): a script's process that hands its job to the warm job
server (:mod:`vtdaf.job_server`) has imported little more than Snakemake's preamble.
"""

from __future__ import annotations

import math
import os
import re
import sys
from pathlib import Path
from typing import TYPE_CHECKING

from vtdaf import job_server, tables
from vtdaf.process_exit import freeze_objects_at_exit
from vtdaf.model.naming import check_scenario, number_name, scenario_id

if TYPE_CHECKING:
    from vtdaf.model.params import ModelConfig

# --- the scenario grid: its file names are vtdaf.model.naming's (light, no numba) ----------------------

def run_speeds(config: dict, model: ModelConfig) -> list[float]:
    """Speeds run over every irregularity sample [km/h]: the grid's, plus the reference speed when sigma_0
    is a run (daf.reference = run_5kmh) at a speed the grid does not hold."""
    speeds = [float(v) for v in config["grid"]["speeds_kmh"]]
    if model.daf.reference == "run_5kmh" and float(model.daf.reference_speed_kmh) not in speeds:
        speeds.append(float(model.daf.reference_speed_kmh))
    return speeds


def history_samples(config: dict, also=()) -> dict[str, str]:
    """Wildcard constraints (regular expressions for ``lam`` and ``seed``) of the irregularity samples whose
    runs keep their monitored histories under ``output.histories = needed``: the figure sample
    (``figures.history_lam``, ``figures.seed``) and the (λ, seed) pairs in ``also`` that are on the grid
    (the diagnosis sample).  Every λ is matched with every seed listed: a superset when the pairs differ."""
    pairs = [(config["figures"]["history_lam"], config["figures"]["seed"])]
    lams = {number_name(x) for x in config["grid"]["lams"]}
    pairs += [(lam, seed) for lam, seed in also if number_name(lam) in lams and int(seed) < config["realisations"]]
    return {"lam": "|".join(re.escape(n) for n in sorted({number_name(lam) for lam, _ in pairs})),
            "seed": "|".join(sorted({str(int(seed)) for _, seed in pairs}))}


def calibration_tables(result, targets: list, base_values: dict, targets_path: str | Path):
    """The residual and estimate tables of a calibration (:class:`vtdaf.calibration.fit.CalibrationResult` of
    ``targets``), with the units of their columns: (residuals, residual_units, estimates, estimate_units).

    Residuals, one row per target: its ``row`` in the file, label, quantity and ``unit``, where the passages run
    (``speed_kmh``, ``lam`` or ``profile`` relative to the targets file, ``from_m``, ``position_m``), the
    measured ``value`` and ``sd``, the calibrated ``model`` and the ``model_uncalibrated`` (the config's own
    values of the free keys), both on the calibration's seeds, and ``residual_sd`` = (model - value) / sd.
    Estimates, one row per free key: its unit, ``estimate``, ``se`` (the targets' sd), ``se_seeds`` (the seeds'
    share), ``se_total``, ``se_seed_sets`` (NaN without seed sets), the bounds ``low``, ``high``, the ``start``
    of the search, the config's value ``uncalibrated``, the scale searched, and ``corr_<key>``, the correlation
    with each free key.  Columns of values in the quantity's or key's unit say ``varies`` (see ``unit``).
    """
    import os

    import pandas as pd

    from vtdaf.model.params import SPEC

    base_dir = Path(targets_path).resolve().parent
    by_row = {t.row: t for t in targets}
    rows = []
    for r in result.residuals:
        t = by_row[r["row"]]
        rows.append({"row": int(r["row"]), "target": r["target"], "quantity": r["quantity"], "unit": r["unit"],
                     "speed_kmh": float(r["speed_kmh"]),
                     "lam": float("nan") if r["lam"] is None else float(r["lam"]),
                     "profile": None if t.profile is None else os.path.relpath(t.profile, base_dir),
                     "from_m": float("nan") if t.from_m is None else float(t.from_m),
                     "position_m": float("nan") if r["position_m"] is None else float(r["position_m"]),
                     "value": float(r["value"]), "sd": float(r["sd"]), "model": float(r["model"]),
                     "model_uncalibrated": float(r["model_uncalibrated"]), "residual_sd": float(r["residual_sd"])})
    residuals = pd.DataFrame(rows).astype({"profile": "string"})
    keys = [f.key for f in result.free]
    nan = float("nan")
    est = []
    for f in result.free:
        k = f.key
        sec, name = k.split(".", 1)
        row = {"key": k, "unit": SPEC[sec][name].unit, "estimate": result.estimates[k], "se": result.se[k],
               "se_seeds": result.se_seeds[k], "se_total": result.se_total[k],
               "se_seed_sets": nan if result.se_seed_sets is None else result.se_seed_sets[k],
               "low": f.low, "high": f.high, "start": result.start[k], "uncalibrated": float(base_values[k]),
               "searched": "log" if f.log else "linear"}
        row.update({f"corr_{g}": result.correlation[k][g] for g in keys})
        est.append({c: (float(v) if isinstance(v, (int, float)) else v) for c, v in row.items()})
    estimates = pd.DataFrame(est)
    return (residuals, tables.CALIBRATION_RESIDUALS.units_for(residuals.columns), estimates,
            tables.CALIBRATION_ESTIMATES.units_for(estimates.columns))


def calibration_metadata(result, cal: dict, targets_hash: str, calibrated_hash: str) -> dict:
    """The ``calibration`` entry of the calibration tables' metadata: the section as configured, the targets'
    hash, chi², its degrees of freedom and chi²/dof, the evaluations (each one's values and chi², no times:
    the same config gives the same bytes), the warnings and the calibrated config's hash."""
    def finite(x):
        return float(x) if math.isfinite(x) else None

    return {"targets": cal["targets"], "targets_hash": targets_hash, "free": list(cal["free"]),
            "seeds": list(result.seeds), "seed_sets": int(cal["seed_sets"]),
            "max_evaluations": int(cal["max_evaluations"]), "chi2": finite(result.chi2), "dof": int(result.dof),
            "chi2_dof": finite(result.chi2 / result.dof) if result.dof > 0 else None,
            "evaluations": int(result.evaluations), "passages": int(result.runs), "converged": result.converged,
            "warnings": list(result.warnings), "calibrated_config_hash": calibrated_hash,
            "history": [{k: v for k, v in h.items() if k != "wall_s"} for h in result.history]}


def scenarios(config: dict) -> list[dict]:
    """Every (v, λ, seed) of the grid, with its file stem, in grid order."""
    return [{"v": float(v), "lam": float(lam), "seed": s, "name": scenario_id(v, lam, s)}
            for s in range(config["realisations"]) for lam in config["grid"]["lams"]
            for v in config["grid"]["speeds_kmh"]]


# --- script set-up -------------------------------------------------------------------------------------

def start_script(smk) -> ModelConfig:
    """First call of every workflow script: numba's threads from the rule's ``threads``, pyarrow's buffers
    from the system allocator, the job handed to the warm job server where one listens
    (:mod:`vtdaf.job_server`: this process then exits with the job's status), stderr (and warnings) to the
    rule's log, the interpreter's teardown without its garbage collection (:mod:`vtdaf.process_exit`:
    0.2-0.5 s of every job), and the validated model config."""
    freeze_objects_at_exit()
    os.environ["NUMBA_NUM_THREADS"] = str(max(1, int(smk.threads)))
    # pyarrow's default pool (mimalloc) keeps what its reads freed: 20 MB of a job's RSS after one history
    # table, 48 MB after ten (8 and 15 MB with malloc's).  pyarrow reads this when first imported, after this
    # call in every script; a pool named in the environment wins.
    os.environ.setdefault("ARROW_DEFAULT_MEMORY_POOL", "system")
    # on a local run the job runs in a fork of the warm job server, if one is listening, and this process
    # waits for it (vtdaf.job_server); the fork runs this script again from its first line
    status = job_server.forward(smk.threads)
    if status is not None:
        sys.stdout.flush()
        sys.stderr.flush()
        os._exit(status)
    if smk.log:
        sys.stderr = open(smk.log[0], "w", buffering=1)
    from vtdaf.config import model_config  # here, after the hand-over: the config's schema takes 0.05-0.1 s

    return model_config(smk.config)


def figure_paths(smk) -> list[str]:
    """The files a figure script writes, for :mod:`vtdaf.figures`: the rule's output ``figure`` (the PNG the
    report shows) and its ``vector`` copies in the other formats of config ``figures.formats``."""
    return [smk.output.figure, *getattr(smk.output, "vector", [])]


def wildcards_scenario(wc) -> tuple[float, float, int]:
    """(v [km/h], λ [-], seed) of a rule's wildcards; absent ones are NaN (or -1 for the seed)."""
    return (float(getattr(wc, "v", "nan")), float(getattr(wc, "lam", "nan")), int(getattr(wc, "seed", -1)))


def scenario_meta(v_kmh: float | None = None, lam: float | None = None, seed: int | None = None) -> dict:
    """The ``scenario`` entry of a table's metadata (only the keys that apply)."""
    out = {}
    if v_kmh is not None:
        out["v_kmh"] = float(v_kmh)
    if lam is not None:
        out["lam"] = float(lam)
    if seed is not None:
        out["seed"] = int(seed)
    return out


# --- stage adapters ------------------------------------------------------------------------------------


def irregularity_tables(cfg: ModelConfig, lam: float, seed: int):
    """The profile of a sample along the whole track and its PSD: target (paper Eq. 7) and periodogram
    (Eq. 4) at the periodogram's in-band frequencies.  Returns (profile_df, psd_df)."""
    import numpy as np
    import pandas as pd

    # not vtdaf.model.scenario's: that module loads the dynamics, so that its sources would rerun this job
    from vtdaf.model.irregularity import config_profile, periodogram, spectrum_options, target_psd

    ir = cfg.irregularity
    x, eta = config_profile(ir, cfg.track_length_m, lam, seed)
    f, s = periodogram(eta, ir.dx_m)
    opts = spectrum_options(ir)
    band = (f >= 1.0 / opts["wavelength_max_m"]) & (f <= 1.0 / opts["wavelength_min_m"])
    f = f[band]
    target = target_psd(f, lam, opts)
    keys = {"lam": float(lam), "seed": int(seed)}
    profile = pd.DataFrame({**{k: np.full(x.size, v) for k, v in keys.items()}, "x_m": x, "eta_m": eta})
    spec = pd.DataFrame({**{k: np.full(f.size, v) for k, v in keys.items()}, "f_per_m": f,
                         "target_psd_m2_m": target, "sample_psd_m2_m": s[band]})
    return profile, spec


def scenario_run(v_kmh: float, lam: float, seed: int, x, eta, cfg: ModelConfig, prepared=None, model=None):
    """Run one scenario over its irregularity sample (``x`` [m] from 0 every ``irregularity.dx_m``, ``eta`` [m]).

    The run is :func:`vtdaf.model.profile_run.run_profile`'s: on ``prepared`` (a
    :class:`vtdaf.model.prepared.Prepared`, e.g. the model stage's file, no scipy or pandas needed) when the
    config's method at this speed is the explicit one, else on ``model`` (a :class:`vtdaf.model.simulate.Model`,
    built there when not given).  Returns (peaks columns, history
    columns, history units) for :func:`vtdaf.io.write_columns`; the peaks carry
    :data:`vtdaf.model.prepared.PEAKS_UNITS`.
    """
    from vtdaf.model import prepared as prep_mod

    v_kmh, lam, seed = check_scenario(v_kmh, lam, seed)
    dx = cfg.irregularity.dx_m
    label = f"scenario {scenario_id(v_kmh, lam, seed)}"
    if x.size < 2 or not math.isclose(x[1] - x[0], dx, rel_tol=1e-12) or x[0] != 0.0:
        raise prep_mod.SimulationError(f"{scenario_id(v_kmh, lam, seed)}: the irregularity table is not sampled "
                                       f"from 0 every irregularity.dx_m = {dx:g} m")
    from vtdaf.model.profile_run import run_profile

    run, daf_fasteners = run_profile(cfg, v_kmh, eta, prepared=prepared, model=model, label=label)
    hist, hist_units = prep_mod.history_table_columns(run, v_kmh, lam, seed)
    return prep_mod.peaks_columns(run, daf_fasteners, v_kmh, lam, seed), hist, hist_units


def reference_table(model):
    """σ0 of paper Eq. 11 by the exact quasi-static solve, under every fastener (no λ, no seed: in the
    v -> 0 limit every wheel carries its static load)."""
    import pandas as pd

    from vtdaf.model.scenario import reference

    ref = reference(model)
    return pd.DataFrame({"fastener": range(model.track.n_dst), "x_m": model.track.fastener_x,
                         "peak_front_Pa": ref.peak_front_Pa, "peak_rear_Pa": ref.peak_rear_Pa})


def daf_from_tables(peaks_df, reference_df, v_kmh: float, lam: float, seed: int, sigma0: str = "per_fastener"):
    """The DAF sample of paper Eq. 11 from a run's peaks table and a reference table (quasi-static, or the
    peaks table of the reference-speed run), by :func:`vtdaf.model.daf.daf_frame` (the function behind :func:`vtdaf.model.scenario.daf_table`)."""
    import numpy as np

    from vtdaf.model.daf import daf_frame

    fast = peaks_df["fastener"].to_numpy()
    ref_fast = reference_df["fastener"].to_numpy()
    if not np.array_equal(fast, ref_fast):
        raise ValueError(f"{scenario_id(v_kmh, lam, seed)}: the run and the reference cover different "
                         f"fasteners ({fast.size} vs {ref_fast.size})")
    return daf_frame(np.flatnonzero(peaks_df["in_daf_stretch"].to_numpy()), peaks_df["x_m"].to_numpy(),
                     peaks_df["peak_front_Pa"].to_numpy(), peaks_df["peak_rear_Pa"].to_numpy(),
                     reference_df["peak_front_Pa"].to_numpy(), reference_df["peak_rear_Pa"].to_numpy(),
                     v_kmh, lam, seed, sigma0=sigma0)


def write_run_manifest(config: dict, path, repo_dir) -> Path:
    """The run manifest of a workflow run (``results/run_manifest.json``, written when a run succeeds): what
    the tables' metadata leaves out so that their bytes do not change with the commit or the day.

    The git revision of ``repo_dir`` (and whether its work tree had uncommitted changes; "unknown" outside a
    git checkout), the date and time (UTC), the vtdaf and Snakemake versions, the model config's hash and
    reading, and the whole resolved workflow config (grid, realisations, model values).
    """
    import datetime
    import json
    import subprocess

    import snakemake

    from vtdaf import __version__
    from vtdaf.io import atomic_write
    from vtdaf.config import reading_summary

    def git(*args):
        try:
            r = subprocess.run(["git", "-C", str(repo_dir), *args], capture_output=True, text=True, timeout=20)
        except (OSError, subprocess.SubprocessError):
            return None
        return r.stdout.strip() if r.returncode == 0 else None

    revision = git("rev-parse", "HEAD")
    status = git("status", "--porcelain", "--untracked-files=no")
    from vtdaf.config import model_config

    cfg = model_config(config)
    manifest = {"vtdaf_version": __version__, "snakemake_version": snakemake.__version__,
                "git_revision": revision or "unknown",
                "git_uncommitted_changes": (bool(status) if status is not None else None),
                "date_utc": datetime.datetime.now(datetime.timezone.utc).isoformat(timespec="seconds"),
                "config_hash": cfg.config_hash(), "reading": reading_summary(cfg), "config": config}
    text = json.dumps(manifest, indent=1, sort_keys=True, default=str) + "\n"
    return atomic_write(path, lambda tmp: Path(tmp).write_text(text))
