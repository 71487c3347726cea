"""Fig. 6: the DAF along the track, front and rear bogie."""
from vtdaf import workflow_support as ws

cfg = ws.start_script(snakemake)
from vtdaf import io, tables
from vtdaf.figures.reproduction import fig6_daf_map

fig6_daf_map(io.read_table(snakemake.input.daf, tables.DAF), ws.figure_paths(snakemake))
