"""Fig. 13: CDFs of the DAF at one speed: total probability, λ intervals and λ = 0.632."""
from vtdaf import workflow_support as ws

cfg = ws.start_script(snakemake)
from vtdaf import io, tables
from vtdaf.figures.reproduction import fig13_cdfs
from vtdaf.stats import predictor_curves as pc

coef = pc.PredictorCoefficients.from_table(io.read_table(snakemake.input.coefficients, tables.PREDICTOR_COEFFICIENTS))
fig13_cdfs(coef, float(snakemake.params.v_kmh), ws.figure_paths(snakemake))
