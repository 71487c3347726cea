"""Fig. 10: μ (a) and β (b) against speed per λ, with the realisation bootstrap band."""
from vtdaf import workflow_support as ws

cfg = ws.start_script(snakemake)
from vtdaf import io, tables
from vtdaf.figures.reproduction import fig10_parameters_speed
from vtdaf.stats import study

grid = study.parameter_grid(io.read_table(snakemake.input.fits, tables.FITS))
fig10_parameters_speed(grid, ws.figure_paths(snakemake),
                               band=io.read_table(snakemake.input.scatter, tables.SCATTER))
