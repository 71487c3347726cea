"""Stage 6b: realisation scatter of μ and β per (v, λ): pooled fit, seed spread, bootstrap interval."""
from vtdaf import workflow_support as ws

cfg = ws.start_script(snakemake)
from vtdaf import io, tables
from vtdaf.stats import scatter

dafs = [io.read_table(p, tables.DAF) for p in snakemake.input.dafs]
df, units = scatter.scatter_table(dafs, io.read_table(snakemake.input.fits, tables.FITS),
                                  n_boot=snakemake.params.n_boot, level=snakemake.params.level,
                                  rng_seed=snakemake.params.rng_seed, block_size=snakemake.params.block_size)
io.write_table(df, snakemake.output.table, tables.SCATTER, config=cfg)
