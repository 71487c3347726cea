"""Reading vtdaf's tables
======================

vtdaf's Parquet tables read with pandas: the data, the unit of every column and the metadata.

Shows: ``pandas.read_parquet`` on a vtdaf table, the units and the ``vtdaf`` metadata key read with
pyarrow alone (no vtdaf needed to read a table), and the same through ``vtdaf.io`` (``read_table`` with a
check of the table's kind, ``read_units``, ``read_metadata``, ``describe_table`` as ``vtdaf inspect``).

Run from anywhere::

    python examples/read_tables.py                  # makes one irregularity sample's tables, then reads them
    python examples/read_tables.py results/daf      # any tables: a folder (searched for *.parquet) or files

Without arguments it writes the stage-1 tables of the workflow for λ = 0.632, seed 0 (the profile along
the track and its PSD, as rule ``irregularity`` does: no dynamic run) to a temporary folder; about 2 s.
"""

import json
import sys
import tempfile
from pathlib import Path

import pandas as pd
import pyarrow.parquet as pq

from vtdaf import io, tables
from vtdaf import workflow_support as ws
from vtdaf.config import load_config

CONFIG = Path(__file__).resolve().parents[1] / "config.yaml"


def make_sample_tables(folder: Path) -> list[Path]:
    """Write the workflow's tables of one irregularity sample (results/irregularity/ in a workflow run)."""
    cfg = load_config(CONFIG if CONFIG.exists() else None)
    lam, seed = 0.632, 0
    profile, psd = ws.irregularity_tables(cfg, lam, seed)
    meta = dict(config=cfg, scenario=ws.scenario_meta(lam=lam, seed=seed))
    return [
        io.write_table(profile, folder / "lam0.632_s0.parquet", tables.IRREGULARITY_PROFILE, **meta),
        io.write_table(psd, folder / "psd_lam0.632_s0.parquet", tables.IRREGULARITY_PSD, **meta),
    ]


def show(path: Path) -> None:
    # 1. pandas and pyarrow alone.
    df = pd.read_parquet(path)
    schema = pq.read_schema(path)
    units = {f.name: (f.metadata or {}).get(b"unit", b"").decode() for f in schema}
    meta = json.loads(schema.metadata[b"vtdaf"])
    print(f"== {path.parent.name}/{path.name}: a {meta['kind']!r} table, {len(df)} rows, vtdaf {meta['package_version']}, "
          f"config {meta['config_hash']}, scenario {meta['scenario']}")
    print("   columns: " + ", ".join(f"{c} [{units[c]}]" for c in df.columns))
    if "config" in meta:  # the resolved model values the table was made with
        print(f"   made with subgrade.stiffness_N_m2 = {meta['config']['subgrade']['stiffness_N_m2']:g}, "
              f"irregularity.wavelength_min_m = {meta['config']['irregularity']['wavelength_min_m']:g}")

    # 2. The same through vtdaf.io (read_table refuses a table of another kind).
    assert io.read_units(path) == units and io.read_metadata(path) == meta
    table = tables.of_kind(meta["kind"])  # the declared table: its columns, units, keys (vtdaf.tables)
    df = io.read_table(path, table)

    # 3. Ordinary pandas from here on.
    if table is tables.IRREGULARITY_PROFILE:
        print(f"   profile rms {df['eta_m'].std(ddof=0) * 1e3:.6f} mm, largest |eta| "
              f"{df['eta_m'].abs().max() * 1e3:.6f} mm over {df['x_m'].max():g} m")
    elif table is tables.IRREGULARITY_PSD:
        print(f"   {len(df)} in-band frequencies, wavelengths {1 / df['f_per_m'].max():.4g} to "
              f"{1 / df['f_per_m'].min():.4g} m")
    elif table is tables.DAF:
        print(df.groupby(["v_kmh", "lam", "seed"])["daf"].agg(["count", "mean", "std", "max"]).to_string())
    else:
        print(df.iloc[:3, :8].to_string(index=False))  # the first rows and columns


def main() -> None:
    if len(sys.argv) > 1:
        paths = []
        for arg in map(Path, sys.argv[1:]):
            if not arg.exists():
                sys.exit(f"read_tables.py: no such file or folder: {arg}")
            paths += sorted(arg.rglob("*.parquet")) if arg.is_dir() else [arg]
        for p in paths:
            show(p)
        return
    with tempfile.TemporaryDirectory() as tmp:
        paths = make_sample_tables(Path(tmp))
        for p in paths:
            show(p)
        print()
        print(io.describe_table(paths[0], n_rows=3))  # what `vtdaf inspect FILE` prints


# %%
# The script's entry point; below it, what it printed when the guide was built (without arguments: one
# irregularity sample's tables, written to a temporary folder and read back).

if __name__ == "__main__":
    main()
