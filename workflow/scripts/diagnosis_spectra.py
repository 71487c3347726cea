"""The frequency diagnosis's spectra of the monitored histories (one table), each history read when its
spectra are due; the table's metadata names where the transfer was computed, as the other two do."""
from vtdaf import workflow_support as ws

cfg = ws.start_script(snakemake)
from vtdaf.model import history_spectra as hs
from vtdaf.model.naming import DIAGNOSIS_LAM, DIAGNOSIS_SEED
from vtdaf import io, tables

spectra = hs.spectra_table(io.read_table(p, tables.HISTORY) for p in snakemake.input.histories)
info = io.read_metadata(snakemake.input.transfer)["transfer_at"]
io.write_table(spectra, snakemake.output.spectra, tables.DIAGNOSIS_SPECTRA, config=cfg,
               scenario=ws.scenario_meta(lam=DIAGNOSIS_LAM, seed=DIAGNOSIS_SEED), extra={"transfer_at": info})
