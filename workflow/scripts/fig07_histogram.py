"""Fig. 7: histogram and ECDF of one DAF sample with its Gumbel and normal fits."""
from vtdaf import workflow_support as ws

cfg = ws.start_script(snakemake)
from vtdaf import io, tables
from vtdaf.figures.reproduction import fig7_histogram

daf = io.read_table(snakemake.input.daf, tables.DAF)
fit = io.read_table(snakemake.input.fit, tables.FIT).iloc[0]
fig7_histogram(daf["daf"].to_numpy(), fit, ws.figure_paths(snakemake))
