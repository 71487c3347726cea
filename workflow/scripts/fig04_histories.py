"""Fig. 4: time histories at the monitored fastener, per speed."""
from vtdaf import workflow_support as ws

cfg = ws.start_script(snakemake)
from vtdaf import io, tables
from vtdaf.figures.reproduction import fig4_histories
from vtdaf.model import naming

histories = {float(h["v_kmh"].iloc[0]): h for h in (io.read_table(p, tables.HISTORY) for p in snakemake.input.histories)}
fastener = naming.monitored_fasteners(next(iter(histories.values())))[0]
peaks = io.read_table(snakemake.input.peaks, tables.PEAKS)
x_f = float(peaks.loc[peaks["fastener"] == fastener, "x_m"].iloc[0])
fig4_histories(histories, fastener, ws.figure_paths(snakemake),
                       x_fastener_m=x_f)
