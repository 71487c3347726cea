"""Site 5: the design DAF along a record's line (the samples' and the predictor's, with the band of λ's interval)
and λ along it."""
from vtdaf import workflow_support as ws

cfg = ws.start_script(snakemake)
from vtdaf import io, tables
from vtdaf.figures.site import fig_site

fig_site(io.read_table(snakemake.input.summary, tables.SITE_SUMMARY),
                 io.read_table(snakemake.input.stretches, tables.SITE_STRETCHES), ws.figure_paths(snakemake),
                 record=snakemake.wildcards.record,
                 coefficients=io.read_metadata(snakemake.input.summary)["site"]["coefficients_source"])
