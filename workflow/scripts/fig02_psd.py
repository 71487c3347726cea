"""Fig. 2: target PSDs per λ (Eq. 7) and one sample periodogram."""
from vtdaf import workflow_support as ws

cfg = ws.start_script(snakemake)
import numpy as np

from vtdaf import io, tables
from vtdaf.figures.reproduction import fig2_psd

tables = [io.read_table(p, tables.IRREGULARITY_PSD) for p in snakemake.input.psd]
mm2 = 1e6  # m^2/(1/m) -> mm^2/(1/m)
targets = {float(t["lam"].iloc[0]): t["target_psd_m2_m"].to_numpy() * mm2 for t in tables}
sample = next(t for t in tables if np.isclose(t["lam"].iloc[0], snakemake.params.sample_lam))
from vtdaf.model.irregularity import spectrum_options

opts = spectrum_options(cfg.irregularity)
fig2_psd(tables[0]["f_per_m"].to_numpy(), targets, sample["f_per_m"].to_numpy(),
                 sample["sample_psd_m2_m"].to_numpy() * mm2, ws.figure_paths(snakemake),
                 band_m=(opts["wavelength_min_m"], opts["wavelength_max_m"]))
