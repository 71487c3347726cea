"""Validation 3: the model's foundation response against the field ranges of the paper's Table 4, over speed."""
from vtdaf import workflow_support as ws

cfg = ws.start_script(snakemake)
from vtdaf import io, tables
from vtdaf.figures.validation import fig_validation

fig_validation(io.read_table(snakemake.input.table, tables.VALIDATION), ws.figure_paths(snakemake))
