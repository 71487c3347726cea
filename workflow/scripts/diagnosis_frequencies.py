"""The frequency diagnosis: moving-roughness transfer, run spectra and characteristic frequencies (three
tables), and the figure that draws them."""
from vtdaf import workflow_support as ws

cfg = ws.start_script(snakemake)
from vtdaf.model import diagnosis as dg
from vtdaf import figures, io
from vtdaf.model.simulate import build_model

histories = [io.read_table(p, kind="history") for p in snakemake.input.histories]
transfer, spectra, frequencies, info = dg.diagnosis_tables(build_model(cfg), histories,
                                                           speeds_kmh=snakemake.params.speeds)
meta = dict(config=cfg, scenario=ws.scenario_meta(lam=dg.DIAGNOSIS_LAM, seed=dg.DIAGNOSIS_SEED),
            extra={"transfer_at": info})
for df, path, kind, units in ((transfer, snakemake.output.transfer, "diagnosis_transfer", dg.TRANSFER_UNITS),
                              (spectra, snakemake.output.spectra, "diagnosis_spectra", dg.SPECTRA_UNITS),
                              (frequencies, snakemake.output.frequencies, "diagnosis_frequencies", dg.FREQUENCY_UNITS)):
    io.write_table(df, path, kind=kind, units=units, **meta)
figures.fig_diagnosis(transfer, spectra, frequencies, ws.figure_paths(snakemake))
