"""A model config from its layers: the YAML file, the overlays put over it, the ``--set`` overrides.

Every command and the calibration build their config here (:func:`layered_config`, :func:`config_maker`);
the workflow reads the same file through Snakemake and checks it in :mod:`vtdaf.workflow_config` (the JSON
schema, its own sections), whose model sections go through the same :func:`vtdaf.model.params.from_dict`
(:data:`WORKFLOW_SECTIONS` are the sections it passes over).  The parameters themselves, their units, ranges and
defaults, the vehicle presets and how a preset layers are :mod:`vtdaf.model.params`.  What a command says
about the config it used (:func:`config_source`, :func:`reading_summary`) is here as well, so that every
command says it in the same words.
"""

from __future__ import annotations

from pathlib import Path
from typing import Callable

import yaml

from vtdaf.model.params import SPEC, ConfigError, ModelConfig, defaults, from_dict, merge_overrides

__all__ = ["WORKFLOW_SECTIONS", "DEFAULT_CONFIG", "load_config", "parse_set", "layered_config", "config_maker",
           "with_values", "config_key", "nested", "config_source", "READING_KEYS", "reading_summary"]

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


def config_key(key: str, label: str = "") -> tuple[str, str]:
    """``"section.key"`` split into its section and name, checked against :data:`vtdaf.model.params.SPEC`:
    ConfigError (prefixed with ``label``) naming the keys of the section, or the sections, otherwise."""
    sec, _, name = key.partition(".")
    if sec not in SPEC or name not in SPEC[sec]:
        known = f"; allowed in {sec}: {', '.join(SPEC[sec])}" if sec in SPEC else f"; sections: {', '.join(SPEC)}"
        raise ConfigError(f"{label}{key}: no such config key{known}")
    return sec, name


def nested(values: dict) -> dict:
    """``{"sec.key": v}`` as ``{"sec": {"key": v}}`` (the form of config overrides)."""
    out: dict = {}
    for k, v in values.items():
        sec, name = k.split(".", 1)
        out.setdefault(sec, {})[name] = v
    return out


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
