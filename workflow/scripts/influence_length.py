"""Sec. 3.1: the bogie influence length at the fastener and at the subgrade surface, from one history."""
from vtdaf import workflow_support as ws

cfg = ws.start_script(snakemake)
from vtdaf import io, tables
from vtdaf.stats import comparison

history = io.read_table(snakemake.input.history, tables.HISTORY)
peaks = io.read_table(snakemake.input.peaks, tables.PEAKS)
df, units = comparison.influence_length_rows(history, peaks)
io.write_table(df, snakemake.output.table, tables.INFLUENCE_LENGTH,
               config=cfg)
