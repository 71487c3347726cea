"""Fig. 3: vertical irregularity profiles along the track."""
from vtdaf import workflow_support as ws

cfg = ws.start_script(snakemake)
from vtdaf import io, tables
from vtdaf.figures.reproduction import fig3_profiles

tables = [io.read_table(p, tables.IRREGULARITY_PROFILE) for p in snakemake.input.profiles]
profiles = {f"λ = {t['lam'].iloc[0]:g}, seed {t['seed'].iloc[0]}": t["eta_m"].to_numpy() for t in tables}
fig3_profiles(tables[0]["x_m"].to_numpy(), profiles, ws.figure_paths(snakemake))
