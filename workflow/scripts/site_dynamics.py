"""Site 2: one speed over one profile run of a record (a stretch, completed or not) on the prepared model: its
per-fastener peaks and its DAF sample of Eq. 11 (rule site_dynamics), or the run at daf.reference_speed_kmh
that gives σ0 where daf.reference is run_5kmh (rule site_reference, its peaks only)."""
from vtdaf import workflow_support as ws

cfg = ws.start_script(snakemake)
import sys
import time

from vtdaf import io, tables
from vtdaf.inspection import site
from vtdaf.model import prepared
from vtdaf.stats.scenario_fit import RECORD_SEED
from vtdaf.model import naming

t0 = time.perf_counter()
wc = snakemake.wildcards
v = float(wc.v) if hasattr(wc, "v") else float(cfg.daf.reference_speed_kmh)
k, r = site.profile_ids(wc.profile)
sid, rid, eta = io.read_columns(snakemake.input.profiles, ["stretch", "realisation", "eta_m"], tables.SITE_PROFILES)
eta = eta[(sid == k) & (rid == r)]
ids, lams, froms = io.read_columns(snakemake.input.stretches, ["stretch", "lam", "from_m"], tables.SITE_STRETCHES)
lam, from_m = float(lams[ids == k][0]), float(froms[ids == k][0])
label = f"{wc.record}/{wc.profile}_v{naming.number_name(v)}"
run, daf_fasteners = site.run_stretch(v, eta, cfg, prepared=prepared.load(snakemake.input.model, cfg), label=label)
peaks = prepared.peaks_columns(run, daf_fasteners, v, lam, RECORD_SEED)
where = {"record": wc.record, "record_path": snakemake.params.entry["path"], "stretch": k, "realisation": r,
         "profile": wc.profile, "from_m": from_m}
meta = dict(config=cfg, scenario=ws.scenario_meta(v, lam, RECORD_SEED), extra={"site": where})
io.write_columns(peaks, snakemake.output.peaks, tables.PEAKS, **meta)
if hasattr(snakemake.output, "daf"):
    ref = dict(zip(("fastener", "peak_front_Pa", "peak_rear_Pa"),
                   io.read_columns(snakemake.input.reference, ["fastener", "peak_front_Pa", "peak_rear_Pa"])))
    daf = site.daf_sample(peaks, ref, v, lam, sigma0=cfg.daf.sigma0)
    io.write_table(daf, snakemake.output.daf, tables.DAF, config=cfg,
                   scenario=meta["scenario"], extra={"reference": cfg.daf.reference, "site": where})
print(f"{label}: {time.perf_counter() - t0:.1f} s ({run.wall_s:.2f} s of time stepping)", file=sys.stderr)
