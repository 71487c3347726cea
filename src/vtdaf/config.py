"""vtdaf's config, in one place: a config from its file, overlays and ``--set``, the workflow's schema and the
checks of its own sections, and what a command says about the config it used.

* **A model config from its layers** (every command, the calibration): :func:`load_config` reads a YAML file's
  model sections, puts the ``overlays`` over it in order, key by key, as ``snakemake --configfile`` does, then
  the ``--set`` overrides (:func:`parse_set`); :func:`layered_config` adds the ``./config.yaml`` default,
  :func:`config_maker` and :func:`with_values` a calibration's trial values.  A layer that names a
  ``vehicle.preset`` replaces the vehicle values of the layers before it
  (:func:`vtdaf.model.params.merge_overrides`); what each key allows is :data:`vtdaf.model.params.SPEC`.
* **The workflow's config** (``workflow/rules/common.smk``): the JSON schema of ``config.yaml``, its model
  sections generated from ``SPEC`` so that the workflow and :func:`load_config` never disagree about a key, a
  unit or a range (:func:`config_schema`); :func:`validate_config`, and the checks of the site, calibration
  (its free keys, through :func:`vtdaf.calibration.fit.parse_free`), sensitivity and validation sections,
  each error one line naming the key.
* **What a command used**: :func:`config_source` (the ``config`` entry of every command's JSON) and
  :func:`reading_summary` (which reading of the paper a config is).

Light: no numba, no pandas at import time.
"""

from __future__ import annotations

import copy
import re
import sys
from pathlib import Path
from typing import Any, Callable

import yaml

from vtdaf import tables
from vtdaf.model.naming import WILDCARD_PATTERNS, number_name
from vtdaf.model.params import (SPEC, ConfigError, ModelConfig, Param, defaults, from_dict, merge_overrides,
                                nested)
from vtdaf.model.vehicles import DEFAULT_VEHICLE, VEHICLE_KEYS


# --- a model config from its layers --------------------------------------------------------------------------

#: The config file a command reads when none is named, if the working directory has one.
DEFAULT_CONFIG = "config.yaml"

WORKFLOW_SECTIONS = ("grid", "realisations", "figures", "sensitivity", "output", "site", "calibration",
                     "validation")


def _read_model_sections(path: str | Path) -> dict:
    """The model sections of a YAML config or overlay (workflow sections passed over)."""
    try:
        with open(path) as fh:
            values = yaml.safe_load(fh) or {}
    except FileNotFoundError:
        raise ConfigError(f"config file not found: {path}") from None
    except yaml.YAMLError as exc:
        raise ConfigError(f"config file {path} is not valid YAML: {exc}") from None
    if not isinstance(values, dict):
        raise ConfigError(f"config file {path} must hold a mapping of sections")
    return model_sections(values)


def model_sections(values: dict) -> dict:
    """The model sections of a config mapping: the workflow's own sections (:data:`WORKFLOW_SECTIONS`) passed
    over."""
    return {k: v for k, v in values.items() if k not in WORKFLOW_SECTIONS}


def load_config(path: str | Path | None = None, overrides: dict | None = None,
                overlays: list | tuple = ()) -> ModelConfig:
    """Read a YAML config (model sections only; workflow sections are passed over) and validate it.

    ``overlays`` are further YAML files put over it in order, key by key, as ``snakemake --configfile``
    does (e.g. ``overlays/band_2_200m.yaml``); ``overrides`` (a nested dict, ``--set``) come last.
    """
    values: dict = _read_model_sections(path) if path is not None else {}
    for extra in overlays:
        try:
            values = merge_overrides(values, _read_model_sections(extra))
        except ConfigError as exc:  # name the overlay whose key it is (a read error names it already)
            raise ConfigError(str(exc) if str(extra) in str(exc) else f"{extra}: {exc}") from None
    if overrides:
        values = merge_overrides(merge_overrides(defaults(), values), overrides)
    return from_dict(values)



def parse_set(items) -> dict:
    """``--set section.key=value`` pairs as a nested dict (values parsed as YAML scalars)."""
    out: dict = {}
    for item in items or []:
        if "=" not in item or "." not in item.split("=", 1)[0]:
            raise ValueError(f"--set expects section.key=value, got {item!r}")
        key, value = item.split("=", 1)
        sec, name = key.split(".", 1)
        parsed = yaml.safe_load(value)
        if isinstance(parsed, str):  # YAML 1.1 reads 5e-4 (no dot) as a string
            try:
                parsed = float(parsed)
            except ValueError:
                pass
        out.setdefault(sec, {})[name] = parsed
    return out


def layered_config(path: str | Path | None = None, overlays=(), sets=()) -> tuple[ModelConfig, str | None]:
    """The config of a command: ``path`` (default: ./config.yaml if there is one, else the built-in defaults),
    the ``overlays`` over it in order, then the ``--set`` items ``sets``; returns it with the file used."""
    if path is None and Path(DEFAULT_CONFIG).exists():
        path = DEFAULT_CONFIG
    return load_config(path, overrides=parse_set(sets), overlays=overlays or ()), path


def config_maker(path: str | Path | None, overlays=(), sets=()) -> Callable[[dict], ModelConfig]:
    """``make_cfg(values)`` for a calibration: the config of :func:`layered_config` (``path`` as found there)
    with ``{"section.key": value}`` put over it last."""
    fixed = parse_set(sets)

    def make_cfg(values: dict) -> ModelConfig:
        return load_config(path, overrides=merge_overrides(fixed, nested(values)) if values else fixed or None,
                           overlays=overlays or ())

    return make_cfg


def with_values(base: dict, values: dict | None) -> ModelConfig:
    """The validated config of the model sections ``base`` (e.g. :meth:`ModelConfig.to_dict`) with
    ``{"section.key": value}`` put over it: a calibration's trial values."""
    return from_dict(merge_overrides(base, nested(values)) if values else base)


#: The keys that hold a reading of what the paper leaves unstated (docs/model-form.md), in the order
#: :func:`reading_summary` names them.
READING_KEYS = (("irregularity", "spectrum"), ("irregularity", "wavelength_min_m"), ("irregularity", "spectrum_statistic"),
                ("irregularity", "coefficients"), ("irregularity", "psd_sided"), ("irregularity", "psd_unit"),
                ("irregularity", "generation_length_m"), ("track", "layer_values"), ("track", "base_continuity"),
                ("vehicle", "primary_stiffness_N_m"), ("contact", "hertz_formula"), ("daf", "reference"),
                ("daf", "sigma0"))


def config_source(cfg: ModelConfig, path: str | None, overlays=(), sets=()) -> dict:
    """Which config a command used, as its JSON says it: the ``file`` (None: the built-in defaults), the
    ``overlays`` put over it and the ``set`` overrides, in order, the resolved config's ``hash`` and the
    ``reading`` of the paper it is (:func:`reading_summary`)."""
    return {"file": None if path is None else str(path), "overlays": [str(o) for o in overlays],
            "set": list(sets), "hash": cfg.config_hash(), "reading": reading_summary(cfg)}


def reading_summary(cfg: ModelConfig) -> str:
    """One line saying which reading of the paper ``cfg`` is: the irregularity band it generates, then
    either "default reading" or every reading key (:data:`READING_KEYS`) that differs from its default,
    e.g. ``band 2-200 m; irregularity.wavelength_min_m=2.0 (default 0.0)``."""
    from vtdaf.model.irregularity import shortest_wavelength

    ir = cfg.irregularity
    short = shortest_wavelength(ir.wavelength_min_m, ir.dx_m)
    band = f"band {short:g}-{ir.wavelength_max_m:g} m" + (" (Table 3 open)" if ir.wavelength_min_m == 0 else "")
    # another vehicle preset is named, not read key by key: its values are its source's, not a reading of Table 1
    preset = cfg.vehicle.preset
    other_car = preset != SPEC["vehicle"]["preset"].default
    changed = [f"{sec}.{key}={getattr(getattr(cfg, sec), key)!r} (default {SPEC[sec][key].default!r})"
               for sec, key in READING_KEYS if getattr(getattr(cfg, sec), key) != SPEC[sec][key].default
               and not (other_car and sec == "vehicle")]
    car = f"; vehicle {preset}" if other_car else ""
    return f"{band}{car}; " + ("; ".join(changed) if changed else "default reading")


# --- the workflow's config: its schema and the checks of its own sections ----------------------------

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


# --- the sensitivity section: readings of the paper run side by side (workflow/rules/sensitivity.smk) -------

def validate_sensitivity(model: ModelConfig, section: dict) -> dict:
    """The validated model of every variant the ``sensitivity`` section runs, by name
    (:func:`vtdaf.stats.sensitivity.validate`: each variant's overrides put over ``model``); ConfigError naming
    the variant and the key."""
    from vtdaf.stats import sensitivity

    return sensitivity.validate(model.to_dict(), section)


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
    base = model.to_dict()

    def make_cfg(values: dict) -> ModelConfig:
        return with_values(base, values)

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


def calibration_workers(cal: dict, targets_path: str) -> int:
    """The most worker processes the workflow's calibration can keep busy, the rule's threads
    (:func:`vtdaf.calibration.fit.most_workers` of the section's free keys, seeds and seed sets)."""
    from vtdaf.calibration.fit import most_workers
    from vtdaf.calibration.targets import read_targets

    return most_workers(read_targets(targets_path), len(cal["free"]), range(int(cal["seeds"])), int(cal["seed_sets"]))


#: Memory of the calibration job [MB]: the job alone (its peak with one model on the paper's track, 382 MB, and
#: room), and what each worker process adds when it has threads (its imports and two models).
CALIBRATION_MEM_MB, CALIBRATION_WORKER_MEM_MB = 1000, 400


def calibration_mem_mb(threads: int) -> int:
    """The calibration job's memory [MB] with ``threads`` worker processes (one: none, the job runs them)."""
    return CALIBRATION_MEM_MB + (CALIBRATION_WORKER_MEM_MB * int(threads) if int(threads) > 1 else 0)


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


def model_config(config: dict) -> ModelConfig:
    """The validated model parameters of a workflow config (the workflow's own sections passed over)."""
    return from_dict(model_sections(config))
