"""Stage 3: the quasi-static reference σ0 of Eq. 11 under every fastener (once for the whole grid)."""
from vtdaf import workflow_support as ws

cfg = ws.start_script(snakemake)
from vtdaf import io
from vtdaf.model.simulate import build_model

io.write_table(ws.reference_table(build_model(cfg)), snakemake.output.table, kind="reference",
               units=ws.REFERENCE_UNITS, config=cfg, extra={"method": "quasi_static"})
