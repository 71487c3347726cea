"""Stage 2: the dynamic run of one scenario (v, λ, seed) on the prepared model of the model stage: its
per-fastener peaks, and its monitored histories where the rule asks for them (output.histories).

The job imports numpy, numba's kernels and pyarrow only (no scipy, no pandas, no model build) unless the
config runs this speed by another method than the explicit one (solver.low_speed_method)."""
from vtdaf import workflow_support as ws

cfg = ws.start_script(snakemake)
import sys
import time

from vtdaf import io, tables
from vtdaf.model import prepared
from vtdaf.model import naming

t0 = time.perf_counter()
v, lam, seed = ws.wildcards_scenario(snakemake.wildcards)
prep = prepared.load(snakemake.input.model, cfg)
x, eta = io.read_columns(snakemake.input.profile, ["x_m", "eta_m"], tables.IRREGULARITY_PROFILE)
peaks, history, history_units = ws.scenario_run(v, lam, seed, x, eta, cfg, prepared=prep)
meta = dict(config=cfg, scenario=ws.scenario_meta(v, lam, seed))
io.write_columns(peaks, snakemake.output.peaks, tables.PEAKS, **meta)
if hasattr(snakemake.output, "history"):
    io.write_columns(history, snakemake.output.history, tables.HISTORY, **meta)
print(f"{naming.scenario_id(v, lam, seed)}: {time.perf_counter() - t0:.1f} s", file=sys.stderr)
