"""The DAF's own wavelengths: the share of the dynamic stress variance each octave of the profile carries at
each speed of the grid (vtdaf.model.daf_wavelengths), one table."""
from vtdaf import workflow_support as ws

cfg = ws.start_script(snakemake)
from vtdaf import io, tables
from vtdaf.model import daf_wavelengths as dw

table, info = dw.weight_table(cfg, snakemake.params.speeds)
io.write_columns(table, snakemake.output.table, tables.DAF_WAVELENGTH_WEIGHTS, config=cfg,
                 extra={"weights": info})
