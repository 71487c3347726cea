"""The frequency diagnosis's model part: the moving-roughness transfer and the characteristic frequencies
(two tables; rule diagnosis_spectra makes the spectra of the runs, rule fig_diagnosis the figure)."""
from vtdaf import workflow_support as ws

cfg = ws.start_script(snakemake)
from vtdaf.model import diagnosis as dg
from vtdaf.model.naming import DIAGNOSIS_LAM, DIAGNOSIS_SEED
from vtdaf import io, tables
from vtdaf.model.simulate import build_model

transfer, frequencies, info = dg.frequency_tables(build_model(cfg), speeds_kmh=snakemake.params.speeds)
meta = dict(config=cfg, scenario=ws.scenario_meta(lam=DIAGNOSIS_LAM, seed=DIAGNOSIS_SEED),
            extra={"transfer_at": info})
io.write_table(transfer, snakemake.output.transfer, tables.DIAGNOSIS_TRANSFER, **meta)
io.write_table(frequencies, snakemake.output.frequencies, tables.DIAGNOSIS_FREQUENCIES,
               **meta)
