"""Figs. 8-9: contours of μ or β over (v, λ) with the Eq. 13/14 boundary."""
from vtdaf import workflow_support as ws

cfg = ws.start_script(snakemake)
from vtdaf import io, tables
from vtdaf.figures.reproduction import fig8_9_contours
from vtdaf.stats import study
from vtdaf.stats.normalisation import boundary_coefficients

which = snakemake.wildcards.which
grid = study.parameter_grid(io.read_table(snakemake.input.fits, tables.FITS))
boundary = boundary_coefficients(io.read_table(snakemake.input.regression, tables.REGRESSION),
                                 {"mu": "Eq. 13", "beta": "Eq. 14"}[which])
fig8_9_contours(grid, which, boundary, ws.figure_paths(snakemake))
