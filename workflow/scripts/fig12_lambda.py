"""Fig. 12: μ, β (with the realisation bootstrap band) and their irregularity indices against λ with the
Eq. 21/22 curves."""
from vtdaf import workflow_support as ws

cfg = ws.start_script(snakemake)
from vtdaf import io, tables
from vtdaf.figures.reproduction import fig12_lambda
from vtdaf.stats import predictor_curves as pc
from vtdaf.stats import study

grid = study.parameter_grid(io.read_table(snakemake.input.fits, tables.FITS))
coef = pc.PredictorCoefficients.from_table(io.read_table(snakemake.input.coefficients, tables.PREDICTOR_COEFFICIENTS))
fig12_lambda(grid, io.read_table(snakemake.input.indices, tables.NORMALISATION_INDICES), coef,
                     ws.figure_paths(snakemake), band=io.read_table(snakemake.input.scatter, tables.SCATTER))
