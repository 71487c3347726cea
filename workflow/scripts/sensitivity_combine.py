"""Sensitivity study: the per-job rows as one tidy table, and its summary against the paper's values."""
from vtdaf import workflow_support as ws

cfg = ws.start_script(snakemake)
from vtdaf import io
from vtdaf.stats import sensitivity

table = sensitivity.run_table([io.read_table(p, kind="sensitivity_run") for p in snakemake.input.tables])
io.write_table(table, snakemake.output.table, kind="sensitivity", units=sensitivity.RUN_UNITS,
               config=cfg)
io.write_table(sensitivity.summarise(table), snakemake.output.summary, kind="sensitivity_summary",
               units=sensitivity.SUMMARY_UNITS, config=cfg)
