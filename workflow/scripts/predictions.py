"""Stage 7: predicted, simulated and empirical DAF quantiles (Table 9)."""
from vtdaf import workflow_support as ws

cfg = ws.start_script(snakemake)
from vtdaf import io, tables
from vtdaf.stats import comparison
from vtdaf.stats import predictor_curves as pc

coef = pc.PredictorCoefficients.from_table(io.read_table(snakemake.input.coefficients, tables.PREDICTOR_COEFFICIENTS))
dafs = [io.read_table(p, tables.DAF) for p in snakemake.input.dafs]
df, units = comparison.prediction_table(io.read_table(snakemake.input.fits, tables.FITS), coef, dafs)
io.write_table(df, snakemake.output.table, tables.TABLE9_PREDICTIONS, config=cfg)
