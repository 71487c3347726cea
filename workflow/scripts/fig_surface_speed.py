"""μ(v) and β(v) of the run beside the paper's Eqs. 23-24 for λ = 0.25, 0.632, 0.99, with the seed bands."""
from vtdaf import workflow_support as ws

cfg = ws.start_script(snakemake)
from vtdaf import io, tables
from vtdaf.figures.reproduction import fig_surface_speed
from vtdaf.config import reading_summary

fig_surface_speed(io.read_table(snakemake.input.cells, tables.SURFACE_CELLS), ws.figure_paths(snakemake),
                          label=reading_summary(cfg))
