"""Sensitivity study: the per-job rows as one tidy table, and its summary against the paper's values."""
from vtdaf import workflow_support as ws

cfg = ws.start_script(snakemake)
from vtdaf import io, tables
from vtdaf.stats import sensitivity

table = sensitivity.run_table([io.read_table(p, tables.SENSITIVITY_RUN) for p in snakemake.input.tables])
io.write_table(table, snakemake.output.table, tables.SENSITIVITY,
               config=cfg)
io.write_table(sensitivity.summarise(table), snakemake.output.summary, tables.SENSITIVITY_SUMMARY, config=cfg)
