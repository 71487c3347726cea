"""Fig. 11: the speed indices I_μv (a) and I_βv (b) per λ with the Eq. 17/18 fits."""
from vtdaf import workflow_support as ws

cfg = ws.start_script(snakemake)
from vtdaf import io
from vtdaf.figures.reproduction import fig11_indices_speed
from vtdaf.stats import predictor_curves as pc

coef = pc.PredictorCoefficients.from_table(io.read_table(snakemake.input.coefficients, kind="predictor_coefficients"))
fig11_indices_speed(io.read_table(snakemake.input.indices, kind="normalisation_indices"), coef,
                            ws.figure_paths(snakemake))
