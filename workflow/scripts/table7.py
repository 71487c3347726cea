"""Paper Table 7: the λ of each management value, by bisection over λ on generated samples."""
import sys

from vtdaf import workflow_support as ws

cfg = ws.start_script(snakemake)
from vtdaf import io, tables
from vtdaf.inspection import management

df, units = management.table7(cfg, progress=lambda line: print(line, file=sys.stderr))
io.write_table(df, snakemake.output.table, tables.TABLE7_MANAGEMENT, config=cfg)
