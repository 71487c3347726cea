"""Sensitivity study: μ and β of every variant against the paper's characteristic values."""
from vtdaf import workflow_support as ws

ws.start_script(snakemake)
from vtdaf import io, tables
from vtdaf.figures.sensitivity import fig_sensitivity

fig_sensitivity(io.read_table(snakemake.input.summary, tables.SENSITIVITY_SUMMARY), ws.figure_paths(snakemake))
