"""Fig. 11: the speed indices I_μv (a) and I_βv (b) per λ with the Eq. 17/18 fits."""
from vtdaf import workflow_support as ws

cfg = ws.start_script(snakemake)
from vtdaf import io, tables
from vtdaf.figures.reproduction import fig11_indices_speed
from vtdaf.stats import predictor_curves as pc

coef = pc.PredictorCoefficients.from_table(io.read_table(snakemake.input.coefficients, tables.PREDICTOR_COEFFICIENTS))
fig11_indices_speed(io.read_table(snakemake.input.indices, tables.NORMALISATION_INDICES), coef,
                            ws.figure_paths(snakemake))
