"""Stage 5b: every scenario's fit row in one table."""
from vtdaf import workflow_support as ws

cfg = ws.start_script(snakemake)
from vtdaf import io, tables
from vtdaf.stats import study

df, units = study.combine_fits([io.read_table(p, tables.FIT) for p in snakemake.input.fits])
io.write_table(df, snakemake.output.table, tables.FITS, config=cfg)
