"""Stage 3: the quasi-static reference σ0 of Eq. 11 under every fastener (once for the whole grid)."""
from vtdaf import workflow_support as ws

cfg = ws.start_script(snakemake)
from vtdaf import io, tables
from vtdaf.model.simulate import build_model

io.write_table(ws.reference_table(build_model(cfg)), snakemake.output.table, tables.REFERENCE, config=cfg, extra={"method": "quasi_static"})
