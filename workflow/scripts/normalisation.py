"""Stages 6-7: normalisation indices (Eqs. 15-20), their regressions and the predictor coefficients."""
from vtdaf import workflow_support as ws

cfg = ws.start_script(snakemake)
from vtdaf import io, tables
from vtdaf.stats.normalisation import normalisation

indices, units, regression, reg_units, coef = normalisation(io.read_table(snakemake.input.fits, tables.FITS))

io.write_table(indices, snakemake.output.indices, tables.NORMALISATION_INDICES, config=cfg)
io.write_table(regression, snakemake.output.regression, tables.REGRESSION, config=cfg)
io.write_table(coef.to_table(), snakemake.output.coefficients, tables.PREDICTOR_COEFFICIENTS, config=cfg)
