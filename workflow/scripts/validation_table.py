"""Validation 2: every case's statistics in one table, and each field line of the paper's Table 4 beside the
model over that line's speeds (vtdaf.stats.field_validation.line_comparison)."""
from vtdaf import workflow_support as ws

cfg = ws.start_script(snakemake)
import pandas as pd

from vtdaf import io, tables
from vtdaf.stats import field_validation as fv

table = pd.concat([io.read_table(p, tables.VALIDATION_CASE) for p in snakemake.input.stats], ignore_index=True)
lines = fv.line_comparison(table)
io.write_table(table, snakemake.output.table, tables.VALIDATION, config=cfg)
io.write_csv(table, snakemake.output.csv)
io.write_table(lines, snakemake.output.lines, tables.VALIDATION_LINES, config=cfg)
io.write_csv(lines, snakemake.output.lines_csv)
