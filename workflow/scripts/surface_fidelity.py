"""The (v, λ) surface against the paper's Eqs. 23-24: one row per cell and a summary (vtdaf.stats.fidelity)."""
from vtdaf import workflow_support as ws

cfg = ws.start_script(snakemake)
from vtdaf import io, tables
from vtdaf.stats import fidelity

fits = io.read_table(snakemake.input.fits, tables.FITS)
cells = fidelity.surface_cells(fits, mu_col="gumbel_lsq_mu", beta_col="gumbel_lsq_beta")
summary = fidelity.surface_summary(cells)
meta = {"config": cfg}
io.write_table(cells, snakemake.output.cells, tables.SURFACE_CELLS, **meta)
io.write_table(summary, snakemake.output.summary, tables.SURFACE_SUMMARY, **meta)
