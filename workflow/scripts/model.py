"""Stage 1b: the model prepared once per config (vtdaf.model.prepared): the kernel's track arrays, the stable
time step and the static start, for every dynamics job to load instead of building and checking the track;
and the explicit kernel compiled here once into numba's cache (a fresh clone's first dynamics jobs would each
compile it, two at a time on two cores)."""
from vtdaf import workflow_support as ws

cfg = ws.start_script(snakemake)
import sys

from vtdaf import io, tables
from vtdaf.model import prepared
from vtdaf.model.simulate import build_model

prep = build_model(cfg).prepared()
warm_s = prepared.warm_up(prep)
prepared.save(prep, snakemake.output.model)
io.write_columns(prepared.time_step_columns(prep, snakemake.params.speeds), snakemake.output.time_steps,
                 tables.TIME_STEPS, config=cfg)
lim = prep.stability
print(f"prepared model {cfg.config_hash()}: stable step {lim.dt_max_s:.4g} s ({lim.governing}, "
      f"{lim.omega_max_rad_s / 6.283185307179586:.0f} Hz); kernel compiled or loaded in {warm_s:.1f} s",
      file=sys.stderr)
