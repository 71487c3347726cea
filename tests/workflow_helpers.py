"""What the workflow tests share: the Snakemake beside this Python, a run of the project's Snakefile, and the
merge of a config overlay as ``snakemake --configfile`` does it."""

from __future__ import annotations

import copy
import os
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
SMALL = ROOT / "tests" / "workflow_small.yaml"
SNAKEMAKE = str(Path(sys.executable).with_name("snakemake"))
SCHEMA = ROOT / "workflow/schemas/config.schema.yaml"
needs_snakemake = pytest.mark.skipif(not Path(SNAKEMAKE).exists(), reason="snakemake is not installed beside python")


def snakemake(*args, cwd=ROOT, timeout=900, env=None):
    """``snakemake -s Snakefile ARGS`` from ``cwd``, output captured; ``env``: variables added to this
    process's environment."""
    return subprocess.run([SNAKEMAKE, "-s", str(ROOT / "Snakefile"), *args], capture_output=True, text=True,
                          cwd=cwd, timeout=timeout, env={**os.environ, **env} if env else None)


def merge_config(base: dict, over: dict) -> dict:
    """Snakemake's --configfile merge: mappings key by key, everything else replaced."""
    out = copy.deepcopy(base)
    for k, v in over.items():
        out[k] = merge_config(out[k], v) if isinstance(v, dict) and isinstance(out.get(k), dict) else copy.deepcopy(v)
    return out


# --- time limits that follow the machine ---------------------------------------------------------------
# The project's machines differ about 2x in speed (docs/benchmarks.md, "Test suite").  A time limit inside a
# test is therefore max(floor, k x a run measured in the same session on the same machine), never a bare
# number of seconds fitted to one machine; a limit with nothing to scale against is a hang guard of at least
# ten times what the run takes on the slowest machine measured.

def time_limit(measured_s: float, k: float, floor_s: float) -> float:
    """max(floor_s, k * measured_s) [s]: a limit that a machine twice as slow still meets when k >= 2 x
    (the run's time / the measured run's time) on the machine where k was chosen."""
    return max(float(floor_s), float(k) * float(measured_s))


# The small grid (tests/workflow_small.yaml) with -j2 takes 40-105 s on the project's machines (Intel Xeon,
# AMD EPYC, alone or beside another test worker); a hung run fails after this.
SMALL_GRID_HANG_S = 900
