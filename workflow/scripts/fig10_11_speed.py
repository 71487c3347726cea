"""Figs. 10-11: μ or β against speed per λ (with the realisation bootstrap band), and the speed index with
the Eq. 17/18 fit."""
from vtdaf import workflow_support as ws

cfg = ws.start_script(snakemake)
from vtdaf import figures, io
from vtdaf.stats import predictor as pr
from vtdaf.stats import study

grid = study.parameter_grid(io.read_table(snakemake.input.fits, kind="fits"))
coef = pr.PredictorCoefficients.from_table(io.read_table(snakemake.input.coefficients, kind="predictor_coefficients"))
figures.fig10_11_speed(grid, io.read_table(snakemake.input.indices, kind="normalisation_indices"), coef,
                       snakemake.wildcards.which, snakemake.output.figure,
                       band=io.read_table(snakemake.input.scatter, kind="scatter"))
