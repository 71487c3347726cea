"""Stage 7: interval-conditional DAF quantiles and the CDF crossing of Fig. 13 (Eqs. 26-27)."""
from vtdaf import workflow_support as ws

cfg = ws.start_script(snakemake)
from vtdaf import io, tables
from vtdaf.stats import comparison
from vtdaf.stats import predictor_curves as pc

coef = pc.PredictorCoefficients.from_table(io.read_table(snakemake.input.coefficients, tables.PREDICTOR_COEFFICIENTS))
df, units = comparison.conditional_table(coef, v=float(snakemake.params.v_kmh))
io.write_table(df, snakemake.output.table, tables.FIG13_CONDITIONAL, config=cfg)
