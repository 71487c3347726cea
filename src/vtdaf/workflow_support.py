"""What the Snakemake workflow needs from vtdaf beyond the science: its config schema, validation, the
scenario grid's file names, and small adapters between the per-stage Parquet tables and the library.

The JSON schema of the model sections is generated here from :data:`vtdaf.model.params.SPEC`, so that the
workflow's validation and :func:`vtdaf.model.config.load_config` can never disagree about a key, a unit or a range;
only the workflow's own sections (grid, realisations, figures) are written by hand, in
``workflow/schemas/config.schema.yaml``.

This module imports neither numba nor matplotlib at import time: a script sets ``NUMBA_NUM_THREADS``
(:func:`start_script`) before anything compiled is loaded.
"""

from __future__ import annotations

import copy
import math
import os
import re
import sys
from pathlib import Path
from typing import Any

import yaml

from vtdaf import tables
from vtdaf.model.config import WORKFLOW_SECTIONS
from vtdaf.model.naming import WILDCARD_PATTERNS, check_scenario, number_name, scenario_id
from vtdaf.model.params import SPEC, ConfigError, ModelConfig, Param, from_dict
from vtdaf.model.vehicles import DEFAULT_VEHICLE, VEHICLE_KEYS

# --- file names of the scenario grid: vtdaf.model.naming (light, no numba) ------------------------------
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


# --- config schema -------------------------------------------------------------------------------------

_JSON_TYPES = {float: "number", int: "integer", str: "string"}


def _param_schema(p: Param) -> dict:
    """JSON-schema of one :class:`vtdaf.model.params.Param`."""
    out: dict[str, Any] = {"description": f"{p.description} [{p.unit}]", "default": copy.deepcopy(p.default)}
    if p.kind is list:
        out.update(type="array", items={"type": "integer"})
        return out
    out["type"] = _JSON_TYPES[p.kind]
    if p.choices:
        out["enum"] = list(p.allowed())
    if p.minimum is not None:
        out["exclusiveMinimum" if p.exclusive_minimum else "minimum"] = p.minimum
    if p.maximum is not None:
        out["exclusiveMaximum" if p.exclusive_maximum else "maximum"] = p.maximum
    return out


def model_schema() -> dict:
    """JSON-schema ``properties`` of the model sections, generated from :data:`vtdaf.model.params.SPEC`.

    The keys a vehicle preset sets (:data:`vtdaf.model.vehicles.VEHICLE_KEYS`) have no schema default: their
    default is the preset's value, and a default filled in by the validation would override the preset that
    an overlay names (``vehicle: {preset: crh2}``).
    """
    out = {sec: {"type": "object", "description": f"model parameters: {sec}", "default": {},
                 "additionalProperties": False,
                 "properties": {key: _param_schema(p) for key, p in keys.items()}}
           for sec, keys in SPEC.items()}
    for key in VEHICLE_KEYS:
        sub = out["vehicle"]["properties"][key]
        sub["description"] += f"; default: vehicle.preset's value ({sub.pop('default')!r} for {DEFAULT_VEHICLE})"
    return out


def config_schema(workflow_schema: str | Path) -> dict:
    """The whole config schema: the hand-written workflow sections plus the generated model sections."""
    with open(workflow_schema) as fh:
        schema = yaml.safe_load(fh)
    clash = sorted(set(schema.get("properties", {})) & set(SPEC))
    if clash:
        raise ConfigError(f"{workflow_schema} declares model section(s) {clash}; they are generated from "
                          f"vtdaf.model.params.SPEC and must not be written by hand")
    schema.setdefault("properties", {}).update(model_schema())
    return schema


def _error_line(err) -> str:
    """One line naming the key of a jsonschema ValidationError."""
    path = ".".join(str(p) for p in err.absolute_path)
    if err.validator == "additionalProperties":
        allowed = sorted(err.schema.get("properties", {}))
        unknown = sorted(set(err.instance) - set(allowed))
        where = f"{path}." if path else ""
        return (f"unknown config key {', '.join(where + k for k in unknown)}; allowed"
                f"{' in ' + path if path else ''}: {', '.join(allowed)}")
    if err.validator == "uniqueItems":
        return f"{path}: duplicate values in {err.instance!r}; every value must appear once"
    return f"{path or 'config'}: {err.message}"


def _set_defaults(schema: dict, data: dict) -> None:
    """Fill in the schema's defaults (objects recursively), in place."""
    for key, sub in schema.get("properties", {}).items():
        if key not in data and "default" in sub:
            data[key] = copy.deepcopy(sub["default"])
        if sub.get("type") == "object" and isinstance(data.get(key), dict):
            _set_defaults(sub, data[key])


def validate_config(config: dict, workflow_schema: str | Path, basedir: str | Path | None = None) -> ModelConfig:
    """Validate the workflow config in place (defaults filled in) and return its model part.

    Raises :class:`vtdaf.model.params.ConfigError` with one line naming the offending key: an unknown key, a value
    out of its range (a negative stiffness, λ >= 1), a duplicate speed, λ or figure scenario not in the grid, a
    ``site`` record or coefficients file that is not there (:func:`validate_site`; relative paths are looked up
    in the working directory, then in ``basedir``, the workflow's directory), a ``calibration`` targets file that
    is not there or has a bad row, or a free key that is not a real-valued model key or has bad bounds
    (:func:`validate_calibration`).
    """
    from jsonschema import Draft202012Validator

    schema = config_schema(workflow_schema)
    errors = sorted(Draft202012Validator(schema).iter_errors(config),
                    key=lambda e: (list(map(str, e.absolute_path)), e.validator))
    if errors:
        raise ConfigError(_error_line(errors[0]))
    _set_defaults(schema, config)
    grid = config["grid"]
    for key, pattern in (("speeds_kmh", WILDCARD_PATTERNS["v"]), ("lams", WILDCARD_PATTERNS["lam"])):
        _check_file_names(f"grid.{key}", grid[key], pattern)
    speeds = {number_name(v) for v in grid["speeds_kmh"]}
    lams = {number_name(x) for x in grid["lams"]}
    fig = config["figures"]
    for key in ("history_speeds_kmh", "longitudinal_speed_kmh", "daf_map_speed_kmh", "predictor_speed_kmh"):
        for v in (fig[key] if isinstance(fig[key], list) else [fig[key]]):
            if number_name(v) not in speeds:
                raise ConfigError(f"figures.{key}: {v:g} km/h is not a grid speed (grid.speeds_kmh)")
    for key in ("history_lam", "daf_map_lam", "sample_lam", "profile_lams"):
        for lam in (fig[key] if isinstance(fig[key], list) else [fig[key]]):
            if number_name(lam) not in lams:
                raise ConfigError(f"figures.{key}: {lam:g} is not a grid λ (grid.lams)")
    if "png" not in fig["formats"]:
        raise ConfigError(f"figures.formats: {fig['formats']!r} has no png; png is required (the report shows "
                          f"it), pdf and svg are written beside it")
    if fig["seed"] >= config["realisations"]:
        raise ConfigError(f"figures.seed: {fig['seed']} is not a realisation (realisations = "
                          f"{config['realisations']}: seeds 0 ... {config['realisations'] - 1})")
    validate_site(config, schema, basedir)
    model = model_config(config)
    if model.train.cars > 1:
        raise ConfigError(f"train.cars = {model.train.cars}: the grid, site and calibration stages run one car (the "
                          f"paper's model); a train runs in `vtdaf scenario` and in the validation target "
                          f"(validation.cars)")
    validate_calibration(config, model, basedir)
    validate_validation(config)
    return model


def validate_validation(config: dict) -> None:
    """The ``validation`` section (defaults filled in by the schema): presets that exist, and speeds and λ
    that name files plainly."""
    from vtdaf.model.vehicles import vehicle_names

    val = config.get("validation", {})
    for name in val.get("vehicles", []):
        if name not in vehicle_names():
            raise ConfigError(f"validation.vehicles: unknown vehicle {name!r}; allowed: {', '.join(vehicle_names())}")
    _check_file_names("validation.speeds_kmh", val.get("speeds_kmh", []), WILDCARD_PATTERNS["v"])
    _check_file_names("validation.lams", val.get("lams", []), WILDCARD_PATTERNS["lam"])


def _check_file_names(key: str, values, pattern: str) -> None:
    """Values named in file names (number_name) must have a plain decimal name, each once."""
    names = [number_name(x) for x in values]
    bad = [n for n in names if not re.fullmatch(pattern, n)]
    if bad:
        raise ConfigError(f"{key}: {bad[0]} has no plain decimal file name (6 significant digits, "
                          f"no exponent); choose another value")
    dup = sorted({n for n in names if names.count(n) > 1})
    if dup:
        raise ConfigError(f"{key}: {dup[0]} appears twice (values are named with 6 significant digits)")


# --- the site section: measured records of a line (workflow/rules/site.smk) ------------------------------

#: ``site.coefficients`` values that name no file.
SITE_COEFFICIENTS = ("fitted", "paper")
#: Where the workflow's own fit of the predictor lands (rule normalisation), for ``site.coefficients: fitted``.


def site_path(path: str, basedir: str | Path | None = None) -> str | None:
    """The file a ``site`` path names: as given when it exists (absolute, or relative to the working
    directory), else ``basedir / path`` when that exists (the workflow's directory, where the shipped example
    lives), else None."""
    p = Path(path)
    if p.exists():
        return str(p)
    if not p.is_absolute() and basedir is not None and (Path(basedir) / p).exists():
        return str(Path(basedir) / p)
    return None


def site_records(config: dict) -> list[str]:
    """The records the ``site`` target runs: ``site.run`` in its order, or every record of ``site.records``."""
    site = config["site"]
    return list(site["run"]) or list(site["records"])


def validate_site(config: dict, schema: dict, basedir: str | Path | None = None) -> None:
    """The checks of the ``site`` section beyond its schema, in place: every record's defaults filled in, its
    file there, its band in order, ``site.run`` naming records, the speeds' file names, the coefficients one
    of :data:`SITE_COEFFICIENTS` or an existing ``.parquet`` or ``.json`` file.  One line naming the key."""
    site = config["site"]
    entry_schema = schema["properties"]["site"]["properties"]["records"]["additionalProperties"]["properties"]
    for name, entry in site["records"].items():
        key = f"site.records.{name}"
        for k, sub in entry_schema.items():
            if k not in entry and "default" in sub:
                entry[k] = copy.deepcopy(sub["default"])
        if site_path(entry["path"], basedir) is None:
            where = "the working directory" + (f" or {basedir}" if basedir is not None else "")
            raise ConfigError(f"{key}.path: no such file {entry['path']} (looked in {where})")
        if Path(entry["path"]).suffix.lower() not in (".csv", ".parquet", ".pq"):
            raise ConfigError(f"{key}.path: {entry['path']} is not a .csv or .parquet file")
        band = entry["band_m"]
        if band is not None and not band[0] < band[1]:
            raise ConfigError(f"{key}.band_m: {band!r}; allowed: [short, long] with 0 < short < long [m]")
        short = entry.get("short_record")
        if short:
            if site_path(short["path"], basedir) is None:
                raise ConfigError(f"{key}.short_record.path: no such file {short['path']}")
            if not short["band_m"][0] < short["band_m"][1]:
                raise ConfigError(f"{key}.short_record.band_m: {short['band_m']!r}; allowed: [short, long] with "
                                  f"0 < short < long [m]")
            if band is not None and not short["band_m"][0] < band[0]:
                raise ConfigError(f"{key}.short_record.band_m: {short['band_m']!r} overlaps none of the waves the "
                                  f"record lacks (shorter than its band's {band[0]:g} m)")
    waves_schema = schema["properties"]["site"]["properties"]["short_waves"]["properties"]
    waves = site.setdefault("short_waves", {})
    for k, sub in waves_schema.items():
        waves.setdefault(k, copy.deepcopy(sub["default"]))
    unknown = [r for r in site["run"] if r not in site["records"]]
    if unknown:
        raise ConfigError(f"site.run: {unknown[0]!r} is not a record of site.records "
                          f"({', '.join(site['records']) or 'none'})")
    _check_file_names("site.speeds_kmh", site["speeds_kmh"], WILDCARD_PATTERNS["v"])
    coef = site["coefficients"]
    if coef not in SITE_COEFFICIENTS:
        if Path(coef).suffix.lower() not in (".parquet", ".json"):
            raise ConfigError(f"site.coefficients: {coef!r}; allowed: {', '.join(SITE_COEFFICIENTS)} or a .parquet "
                              f"or .json file of predictor coefficients")
        if site_path(coef, basedir) is None:
            raise ConfigError(f"site.coefficients: no such file {coef}")


# --- the calibration section: free keys fitted to a site's targets (workflow/rules/calibration.smk) ----------

#: Where the calibration target writes (rule calibrate, fig_calibration) and the calibrated grid's working
#: directory (rule calibrated_grid: the workflow run again there, under the overlay; its tables land in
#: ``CALIBRATION_DIR/grid/results/``).
CALIBRATION_DIR = f"{tables.RESULTS}/{tables.CALIBRATION_RESIDUALS.folder}"
CALIBRATED_GRID_DIR = f"{CALIBRATION_DIR}/grid"


def calibration_make_cfg(model: ModelConfig):
    """``make_cfg(values)`` of the workflow's calibration: the workflow's model config with ``{"sec.key":
    value}`` put over it (what :func:`vtdaf.calibration.fit.calibrate` and ``parse_free`` call)."""
    from vtdaf.calibration.fit import nested
    from vtdaf.model.params import merge_overrides

    base = model.to_dict()

    def make_cfg(values: dict) -> ModelConfig:
        return from_dict(merge_overrides(base, nested(values)) if values else base)

    return make_cfg


def calibration_free(free: list, make_cfg) -> list:
    """The :class:`vtdaf.calibration.fit.FreeKey` of every ``calibration.free`` entry (``SECTION.KEY=LOW:HIGH``),
    checked by :func:`vtdaf.calibration.fit.parse_free`; ConfigError naming ``calibration.free`` and the key."""
    from vtdaf.calibration.fit import parse_free

    out = []
    for text in free:
        try:
            f = parse_free(str(text), make_cfg)
        except (ConfigError, ValueError) as exc:  # parse_free speaks of the command's --free
            msg = str(exc)
            raise ConfigError(f"calibration.free: {msg[len('--free '):] if msg.startswith('--free ') else msg}") \
                from None
        if any(g.key == f.key for g in out):
            raise ConfigError(f"calibration.free: {f.key} is freed twice; give each key once")
        out.append(f)
    return out


def calibration_records(targets_path: str) -> list[str]:
    """The measured records the targets' passages run over (their ``profile`` column: absolute paths), sorted."""
    from vtdaf.calibration.targets import read_targets

    return sorted({t.profile for t in read_targets(targets_path) if t.profile is not None})


def validate_calibration(config: dict, model: ModelConfig, basedir: str | Path | None = None) -> None:
    """The checks of the ``calibration`` section beyond its schema: the targets file there (looked up as a
    ``site`` record is, :func:`site_path`), a ``.csv`` whose every row :func:`vtdaf.calibration.targets.read_targets`
    accepts, at least as many targets as free keys, and every free key a real-valued model key with bounds
    LOW < HIGH that the key allows (:func:`calibration_free`).  One line naming the key.  That a peak target's
    position lies in the stretch the car passes whole needs the model built; the calibration job checks it."""
    from vtdaf.calibration.targets import TargetError, read_targets

    cal = config["calibration"]
    path = site_path(cal["targets"], basedir)
    if path is None:
        where = "the working directory" + (f" or {basedir}" if basedir is not None else "")
        raise ConfigError(f"calibration.targets: no such file {cal['targets']} (looked in {where})")
    if Path(path).suffix.lower() != ".csv":
        raise ConfigError(f"calibration.targets: {cal['targets']} is not a .csv file (vtdaf.calibration.targets)")
    try:
        targets = read_targets(path)
    except TargetError as exc:
        head, *rows = str(exc).splitlines()
        raise ConfigError(f"calibration.targets: {head}{' ' if rows else ''}{'; '.join(r.strip() for r in rows)}") \
            from None
    free = calibration_free(cal["free"], calibration_make_cfg(model))
    if len(targets) < len(free):
        raise ConfigError(f"calibration.free: {len(free)} free keys but {len(targets)} target"
                          f"{'' if len(targets) == 1 else 's'} in {cal['targets']}; give at least as many targets "
                          f"as free keys")


def calibrated_grid_config(config: dict, basedir: str | Path | None = None) -> dict:
    """The workflow config as it stands, for the calibrated grid's run in another working directory
    (:data:`CALIBRATED_GRID_DIR`): every file it names (the site records and coefficients, the calibration's
    targets) made absolute, as found from here (:func:`site_path`)."""
    out = copy.deepcopy(config)

    def absolute(path):
        found = site_path(path, basedir)
        return str(Path(found).resolve()) if found is not None else path

    for entry in out["site"]["records"].values():
        entry["path"] = absolute(entry["path"])
    if out["site"]["coefficients"] not in SITE_COEFFICIENTS:
        out["site"]["coefficients"] = absolute(out["site"]["coefficients"])
    out["calibration"]["targets"] = absolute(out["calibration"]["targets"])
    return out


def calibrated_grid_command(snakefile, directory, configfiles, jobs: int, extra=()) -> list[str]:
    """The command of the calibrated grid: this workflow's default target (the paper's grid) run with
    ``configfiles`` (the config as it stands, then the overlay) in the working directory ``directory``."""
    return [sys.executable, "-m", "snakemake", "-s", str(Path(snakefile).resolve()), "--directory", str(directory),
            "--configfile", *(str(Path(c).resolve()) for c in configfiles), "-j", str(int(jobs)), *extra]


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


def model_config(config: dict) -> ModelConfig:
    """The validated model parameters of a workflow config (the workflow's own sections passed over)."""
    return from_dict({k: v for k, v in config.items() if k not in WORKFLOW_SECTIONS})


def scenarios(config: dict) -> list[dict]:
    """Every (v, λ, seed) of the grid, with its file stem, in grid order."""
    return [{"v": float(v), "lam": float(lam), "seed": s, "name": scenario_id(v, lam, s)}
            for s in range(config["realisations"]) for lam in config["grid"]["lams"]
            for v in config["grid"]["speeds_kmh"]]


# --- script set-up -------------------------------------------------------------------------------------

def start_script(smk) -> ModelConfig:
    """First call of every workflow script: stderr (and warnings) to the rule's log, numba's threads from
    the rule's ``threads``, pyarrow's buffers from the system allocator, and the validated model config."""
    os.environ["NUMBA_NUM_THREADS"] = str(max(1, int(smk.threads)))
    # pyarrow's default pool (mimalloc) keeps what its reads freed: 20 MB of a job's RSS after one history
    # table, 48 MB after ten (8 and 15 MB with malloc's).  pyarrow reads this when first imported, after this
    # call in every script; a pool named in the environment wins.
    os.environ.setdefault("ARROW_DEFAULT_MEMORY_POOL", "system")
    if smk.log:
        sys.stderr = open(smk.log[0], "w", buffering=1)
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
    from vtdaf.model.config import reading_summary

    def git(*args):
        try:
            r = subprocess.run(["git", "-C", str(repo_dir), *args], capture_output=True, text=True, timeout=20)
        except (OSError, subprocess.SubprocessError):
            return None
        return r.stdout.strip() if r.returncode == 0 else None

    revision = git("rev-parse", "HEAD")
    status = git("status", "--porcelain", "--untracked-files=no")
    cfg = model_config(config)
    manifest = {"vtdaf_version": __version__, "snakemake_version": snakemake.__version__,
                "git_revision": revision or "unknown",
                "git_uncommitted_changes": (bool(status) if status is not None else None),
                "date_utc": datetime.datetime.now(datetime.timezone.utc).isoformat(timespec="seconds"),
                "config_hash": cfg.config_hash(), "reading": reading_summary(cfg), "config": config}
    text = json.dumps(manifest, indent=1, sort_keys=True, default=str) + "\n"
    return atomic_write(path, lambda tmp: Path(tmp).write_text(text))
