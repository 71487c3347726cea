"""Stage 4: the DAF samples of paper Eq. 11 over one irregularity sample, one table per scenario."""
from vtdaf import workflow_support as ws

cfg = ws.start_script(snakemake)
from vtdaf import io, tables

lam, seed = float(snakemake.wildcards.lam), int(snakemake.wildcards.seed)
reference = io.read_table(snakemake.input.reference)
for v, peaks_path, out in zip(snakemake.params.speeds, snakemake.input.peaks, snakemake.output.tables, strict=True):
    daf = ws.daf_from_tables(io.read_table(peaks_path, tables.PEAKS), reference, v, lam, seed,
                             sigma0=cfg.daf.sigma0)
    io.write_table(daf, out, tables.DAF, config=cfg,
                   scenario=ws.scenario_meta(v, lam, seed), extra={"reference": cfg.daf.reference})
