"""Stage 7: residuals of Eqs. 23-24 against the simulated grid (Table 8)."""
from vtdaf import workflow_support as ws

cfg = ws.start_script(snakemake)
from vtdaf import io, tables
from vtdaf.stats import comparison
from vtdaf.stats import predictor_curves as pc

coef = pc.PredictorCoefficients.from_table(io.read_table(snakemake.input.coefficients, tables.PREDICTOR_COEFFICIENTS))
df, units = comparison.residual_table(io.read_table(snakemake.input.fits, tables.FITS), coef)
io.write_table(df, snakemake.output.table, tables.TABLE8_RESIDUALS, config=cfg)
