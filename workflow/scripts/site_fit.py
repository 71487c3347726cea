"""Site 3: the fits of every (stretch, realisation, speed) DAF sample of a record (Gumbel least squares and ML, normal,
K-S; vtdaf.stats.study.fit_scenario, as the grid's), one table."""
from vtdaf import workflow_support as ws

cfg = ws.start_script(snakemake)
from vtdaf import io, tables
from vtdaf.inspection import site

paths = list(snakemake.input.dafs)
where = [io.read_metadata(p)["site"] for p in paths]
table, units = site.fit_table([io.read_table(p, tables.DAF) for p in paths], [w["stretch"] for w in where],
                              [w.get("realisation", 0) for w in where])
io.write_table(table, snakemake.output.table, tables.SITE_FITS, config=cfg,
               extra={"site": {"record": snakemake.wildcards.record}})
