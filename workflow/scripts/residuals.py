"""Stage 7: residuals of Eqs. 23-24 against the simulated grid (Table 8)."""
from vtdaf import workflow_support as ws

cfg = ws.start_script(snakemake)
from vtdaf import io
from vtdaf.stats import comparison
from vtdaf.stats import predictor_curves as pc

coef = pc.PredictorCoefficients.from_table(io.read_table(snakemake.input.coefficients, kind="predictor_coefficients"))
df, units = comparison.residual_table(io.read_table(snakemake.input.fits, kind="fits"), coef)
io.write_table(df, snakemake.output.table, kind="table8_residuals", units=units, config=cfg)
