"""The DAF's own wavelengths, the figure of rule daf_wavelengths's table."""
from vtdaf import workflow_support as ws

cfg = ws.start_script(snakemake)
from vtdaf import io, tables
from vtdaf.figures.diagnosis import fig_daf_wavelengths

fig_daf_wavelengths(io.read_table(snakemake.input.table, tables.DAF_WAVELENGTH_WEIGHTS),
                            ws.figure_paths(snakemake))
