"""Stage 2: the dynamic runs over one irregularity sample, every speed: per-fastener peaks, and the monitored
histories where the rule asks for them (output.histories), one table (or pair) per scenario."""
from vtdaf import workflow_support as ws

cfg = ws.start_script(snakemake)
import sys
import time

from vtdaf import io
from vtdaf.model.scenario import PEAKS_UNITS
from vtdaf.model.simulate import build_model

lam, seed = float(snakemake.wildcards.lam), int(snakemake.wildcards.seed)
profile = io.read_table(snakemake.input.profile, kind="irregularity_profile")
model = build_model(cfg)
speeds = snakemake.params.speeds
history_paths = snakemake.output.history if hasattr(snakemake.output, "history") else [None] * len(speeds)
for k, (v, peaks_path, history_path) in enumerate(zip(speeds, snakemake.output.peaks, history_paths, strict=True)):
    t0 = time.perf_counter()
    peaks, history, history_units = ws.run_tables(model, v, lam, seed, profile)
    meta = dict(config=cfg, scenario=ws.scenario_meta(v, lam, seed))
    io.write_table(peaks, peaks_path, kind="peaks", units=PEAKS_UNITS, **meta)
    if history_path is not None:
        io.write_table(history, history_path, kind="history", units=history_units, **meta)
    print(f"[{k + 1}/{len(speeds)}] {ws.scenario_id(v, lam, seed)}: {time.perf_counter() - t0:.1f} s",
          file=sys.stderr)
