"""Stage 1: the irregularity sample of one (λ, seed): profile along the track, target and sample PSD."""
from vtdaf import workflow_support as ws

cfg = ws.start_script(snakemake)
from vtdaf import io, tables

_, lam, seed = ws.wildcards_scenario(snakemake.wildcards)
profile, psd = ws.irregularity_tables(cfg, lam, seed)
meta = dict(config=cfg, scenario=ws.scenario_meta(lam=lam, seed=seed))
io.write_table(profile, snakemake.output.profile, tables.IRREGULARITY_PROFILE, **meta)
io.write_table(psd, snakemake.output.psd, tables.IRREGULARITY_PSD, **meta)
