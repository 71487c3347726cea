"""Stage 7: predicted, simulated and empirical DAF quantiles (Table 9)."""
from vtdaf import workflow_support as ws

cfg = ws.start_script(snakemake)
from vtdaf import io
from vtdaf.stats import comparison
from vtdaf.stats import predictor_curves as pc

coef = pc.PredictorCoefficients.from_table(io.read_table(snakemake.input.coefficients, kind="predictor_coefficients"))
dafs = [io.read_table(p, kind="daf") for p in snakemake.input.dafs]
df, units = comparison.prediction_table(io.read_table(snakemake.input.fits, kind="fits"), coef, dafs)
io.write_table(df, snakemake.output.table, kind="table9_predictions", units=units, config=cfg)
