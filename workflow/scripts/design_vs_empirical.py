"""Design DAFs (Eq. 25) of this run's predictor beside Eisenmann's factor and the Chinese design values."""
from vtdaf import workflow_support as ws

cfg = ws.start_script(snakemake)
from vtdaf import io, tables
from vtdaf.figures.reproduction import fig_empirical_comparison
from vtdaf.stats import predictor_curves as pc

coef = pc.PredictorCoefficients.from_table(io.read_table(snakemake.input.coefficients, tables.PREDICTOR_COEFFICIENTS))
fig_empirical_comparison(coef, ws.figure_paths(snakemake), paper=pc.PredictorCoefficients.paper())
