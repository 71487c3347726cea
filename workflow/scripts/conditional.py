"""Stage 7: interval-conditional DAF quantiles and the CDF crossing of Fig. 13 (Eqs. 26-27)."""
from vtdaf import workflow_support as ws

cfg = ws.start_script(snakemake)
from vtdaf import io
from vtdaf.stats import comparison
from vtdaf.stats import predictor_curves as pc

coef = pc.PredictorCoefficients.from_table(io.read_table(snakemake.input.coefficients, kind="predictor_coefficients"))
df, units = comparison.conditional_table(coef, v=float(snakemake.params.v_kmh))
io.write_table(df, snakemake.output.table, kind="fig13_conditional", units=units, config=cfg)
