"""The frequency diagnosis's figure, from the three tables of rule diagnosis."""
from vtdaf import workflow_support as ws

cfg = ws.start_script(snakemake)
from vtdaf import io, tables
from vtdaf.figures.diagnosis import fig_diagnosis

transfer, spectra, frequencies = (io.read_table(path, table) for path, table in (
    (snakemake.input.transfer, tables.DIAGNOSIS_TRANSFER), (snakemake.input.spectra, tables.DIAGNOSIS_SPECTRA),
    (snakemake.input.frequencies, tables.DIAGNOSIS_FREQUENCIES)))
fig_diagnosis(transfer, spectra, frequencies, ws.figure_paths(snakemake))
