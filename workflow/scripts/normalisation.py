"""Stages 6-7: normalisation indices (Eqs. 15-20), their regressions and the predictor coefficients."""
from vtdaf import workflow_support as ws

cfg = ws.start_script(snakemake)
from vtdaf import io
from vtdaf.stats import predictor_curves as pc
from vtdaf.stats.normalisation import normalisation

indices, units, regression, reg_units, coef = normalisation(io.read_table(snakemake.input.fits, kind="fits"))

io.write_table(indices, snakemake.output.indices, kind="normalisation_indices", units=units, config=cfg)
io.write_table(regression, snakemake.output.regression, kind="regression", units=reg_units, config=cfg)
io.write_table(coef.to_table(), snakemake.output.coefficients, kind="predictor_coefficients",
               units=pc.COEFFICIENT_UNITS, config=cfg)
