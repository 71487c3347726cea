"""Sensitivity study: one variant over one irregularity sample, every speed of the sample's design; one
row per scenario (DAF statistics and the least-squares Gumbel fit), the DAF samples themselves not kept."""
from vtdaf import workflow_support as ws

base = ws.start_script(snakemake)
import sys
import time

from vtdaf import io, tables

from vtdaf.stats import sensitivity

from vtdaf.stats import study
from vtdaf.model.scenario import reference
from vtdaf.stats.scenario_fit import run_scenario
from vtdaf.model.simulate import build_model
from vtdaf.model import naming

variant = snakemake.wildcards.variant
lam, seed = float(snakemake.wildcards.lam), int(snakemake.wildcards.seed)
cfg = sensitivity.variant_config(base.to_dict(), snakemake.config["sensitivity"], variant)
t0 = time.perf_counter()
model = build_model(cfg)
ref = reference(model, lam, seed)  # quasi-static: 0.3 s; run_5kmh: a run over this sample's profile
print(f"{variant} {naming.sample_name(lam, seed)}: model and reference {time.perf_counter() - t0:.1f} s",
      file=sys.stderr)
rows = []
for v in snakemake.params.speeds:
    t0 = time.perf_counter()
    res = run_scenario(model, v, lam, seed, ref=ref)
    fit, _ = study.fit_scenario(res.daf)
    rows.append(sensitivity.run_row(fit.iloc[0], variant, snakemake.params.description))
    print(f"{variant} {naming.scenario_id(v, lam, seed)}: {time.perf_counter() - t0:.1f} s", file=sys.stderr)
io.write_table(sensitivity.run_table(rows), snakemake.output.table, tables.SENSITIVITY_RUN, config=cfg,
               scenario=ws.scenario_meta(lam=lam, seed=seed), extra={"variant": variant})
