"""Stage 5: Gumbel and normal fits and K-S tests of the DAF samples over one irregularity sample."""
from vtdaf import workflow_support as ws

cfg = ws.start_script(snakemake)
from vtdaf import io, tables
from vtdaf.stats import study

lam, seed = float(snakemake.wildcards.lam), int(snakemake.wildcards.seed)
for v, daf_path, out in zip(snakemake.params.speeds, snakemake.input.dafs, snakemake.output.tables, strict=True):
    df, units = study.fit_scenario(io.read_table(daf_path, tables.DAF))
    io.write_table(df, out, tables.FIT, config=cfg,
                   scenario=ws.scenario_meta(v, lam, seed))
