"""Names of scenarios and irregularity samples, as they appear in file names and logs, and of the
monitored fasteners in a history table's columns.

One spelling per number: ``f"{x:g}"`` (6 significant digits, no trailing zeros), so 400 and 400.0 name the
same file.  Light on purpose (no numpy, no numba): the workflow's Snakefile imports it to build its file
names before any compiled code is loaded.
"""

from __future__ import annotations

import math
import re

__all__ = ["WILDCARD_PATTERNS", "number_name", "scenario_id", "record_scenario_id", "sample_name", "monitored_fasteners", "check_scenario",
           "DIAGNOSIS_SPEEDS_KMH", "DIAGNOSIS_LAM", "DIAGNOSIS_SEED", "diagnosis_speeds"]

#: The canonical spellings :func:`number_name` writes (no trailing zeros, no exponent, no leading zeros), as
#: regular expressions; the workflow uses them as Snakemake ``wildcard_constraints`` so that ``v400`` and
#: ``v400.0`` never name two files.
WILDCARD_PATTERNS = {
    "v": r"(0|[1-9][0-9]*)(\.[0-9]*[1-9])?",
    "lam": r"0(\.[0-9]*[1-9])?",
    "seed": r"0|[1-9][0-9]*",
}


def number_name(x: float) -> str:
    """The name a speed [km/h] or a λ [-] takes in file names: ``f"{x:g}"``."""
    return f"{float(x):g}"


def scenario_id(v_kmh: float, lam: float, seed: int) -> str:
    """Stable file stem of a scenario, e.g. ``v400_lam0.632_s0`` (400 and 400.0 give the same name)."""
    return f"v{number_name(v_kmh)}_lam{number_name(lam)}_s{int(seed)}"


def record_scenario_id(v_kmh: float, record: str, from_m: float) -> str:
    """File stem of a run over a measured record, e.g. ``v350_line7_x1500`` (the record's name, the record
    position [m] where the model's track starts)."""
    return f"v{number_name(v_kmh)}_{record}_x{number_name(from_m)}"


def sample_name(lam: float, seed: int) -> str:
    """File stem of an irregularity sample, e.g. ``lam0.632_s0``."""
    return f"lam{number_name(lam)}_s{int(seed)}"


def monitored_fasteners(history) -> list[int]:
    """Indices of the fasteners a history table monitors, from its ``f<i>_...`` column names (the names of
    :func:`vtdaf.model.prepared.history_columns`): ``history`` is the table (a DataFrame) or its column names
    (:func:`vtdaf.io.column_names`, for a job that reads columns without pandas)."""
    names = history.columns if hasattr(history, "columns") else history
    found = {int(m.group(1)) for c in names if (m := re.fullmatch(r"f(\d+)_.*", c))}
    return sorted(found)


def check_scenario(v_kmh, lam, seed) -> tuple[float, float, int]:
    """Validate a scenario's numbers; raise ValueError naming the bad one."""
    try:
        v = float(v_kmh)
    except (TypeError, ValueError):
        raise ValueError(f"speed must be a number in km/h, got {v_kmh!r}") from None
    if not math.isfinite(v) or v <= 0:
        raise ValueError(f"speed must be > 0 km/h, got {v_kmh!r}")
    try:
        lam_f = float(lam)
    except (TypeError, ValueError):
        raise ValueError(f"lam must be a number in [0, 1), got {lam!r}") from None
    if not (0.0 <= lam_f < 1.0):
        raise ValueError(f"lam must be in [0, 1), got {lam!r} (lam -> 1 is an infinitely rough track)")
    if isinstance(seed, bool) or int(seed) != seed or int(seed) < 0:
        raise ValueError(f"seed must be a non-negative integer, got {seed!r}")
    return v, lam_f, int(seed)


# --- the diagnosis sample (vtdaf.model.diagnosis): which runs' histories it reads --------------------------

#: Speeds of the diagnosis [km/h] (those on the config's grid are used), and the sample whose histories
#: give the run spectra.
DIAGNOSIS_SPEEDS_KMH = (150.0, 200.0, 300.0, 400.0, 500.0)
DIAGNOSIS_LAM = 0.632
DIAGNOSIS_SEED = 0


def diagnosis_speeds(grid_speeds_kmh) -> list[float]:
    """The diagnosis speeds [km/h] that the grid runs (``DIAGNOSIS_SPEEDS_KMH`` in grid order)."""
    grid = {float(v) for v in grid_speeds_kmh}
    return [v for v in DIAGNOSIS_SPEEDS_KMH if v in grid]
