# The frequency diagnosis: which frequencies make the foundation stress at each speed.  The model's own
# moving-roughness transfer from irregularity to subgrade stress and wheel force (vtdaf.model.diagnosis), the
# spectra of the grid's monitored histories at λ = 0.632, seed 0, and the natural and passing frequencies
# with the band the irregularity excites.  Speeds: vtdaf.model.naming.DIAGNOSIS_SPEEDS_KMH on the grid.
# Three jobs, so that each stays under 300 MB of peak RSS: the model's two tables (the model and its complex
# solves, numba's kernels imported with it), the spectra (scipy.signal and the history tables) and the
# figure (matplotlib).  On the paper's grid they peak at 265, 270 and 218 MB; one job making all of it took
# 400 MB, and one making the three tables 291 MB (2026-12-15).
DIAGNOSIS_SPEEDS = naming.diagnosis_speeds(SPEEDS) or list(naming.DIAGNOSIS_SPEEDS_KMH)
DIAGNOSIS_HISTORIES = [
    scenario_file(tables.HISTORY, v, naming.DIAGNOSIS_LAM, naming.DIAGNOSIS_SEED)
    for v in naming.diagnosis_speeds(SPEEDS)
    if naming.number_name(naming.DIAGNOSIS_LAM) in {naming.number_name(lam) for lam in config["grid"]["lams"]}
]


rule diagnosis:
    input:
        sources=sources_of("diagnosis_frequencies.py"),
    output:
        transfer=tables.DIAGNOSIS_TRANSFER.under(),
        frequencies=tables.DIAGNOSIS_FREQUENCIES.under(),
    params:
        config_hash=CONFIG_HASH,
        speeds=DIAGNOSIS_SPEEDS,
    log:
        "logs/diagnosis/diagnosis.log",
    benchmark:
        "benchmarks/out/diagnosis/diagnosis.tsv"
    threads: 1
    script:
        "../scripts/diagnosis_frequencies.py"


# The spectra table carries the metadata of the other two (where the transfer was computed), read from the
# transfer table.
rule diagnosis_spectra:
    input:
        histories=DIAGNOSIS_HISTORIES,
        transfer=rules.diagnosis.output.transfer,
        sources=sources_of("diagnosis_spectra.py"),
    output:
        spectra=tables.DIAGNOSIS_SPECTRA.under(),
    params:
        config_hash=CONFIG_HASH,
    log:
        "logs/diagnosis/diagnosis_spectra.log",
    benchmark:
        "benchmarks/out/diagnosis/diagnosis_spectra.tsv"
    threads: 1
    script:
        "../scripts/diagnosis_spectra.py"


rule fig_diagnosis:
    input:
        transfer=rules.diagnosis.output.transfer,
        spectra=rules.diagnosis_spectra.output.spectra,
        frequencies=rules.diagnosis.output.frequencies,
        sources=sources_of("fig_diagnosis.py"),
    output:
        figure=report_figure("diagnosis", "Dynamics", "Frequency diagnosis"),
        vector=vector_figures("diagnosis"),
    log:
        "logs/diagnosis/fig_diagnosis.log",
    benchmark:
        "benchmarks/out/diagnosis/fig_diagnosis.tsv"
    threads: 1
    script:
        "../scripts/fig_diagnosis.py"


# The DAF's own wavelengths: the share of the dynamic stress variance each octave of the profile carries at
# every speed of the grid (vtdaf.model.daf_wavelengths, Eq. W2), from the model's transfer up to 1.5 kHz, and
# its figure.  The job takes 9.7 s on the paper's track (300 frequencies, AMD EPYC).
rule daf_wavelengths:
    input:
        sources=sources_of("daf_wavelengths.py"),
    output:
        table=tables.DAF_WAVELENGTH_WEIGHTS.under(),
    params:
        config_hash=CONFIG_HASH,
        speeds=SPEEDS,
    log:
        "logs/diagnosis/daf_wavelengths.log",
    benchmark:
        "benchmarks/out/diagnosis/daf_wavelengths.tsv"
    threads: 1
    script:
        "../scripts/daf_wavelengths.py"


rule fig_daf_wavelengths:
    input:
        table=rules.daf_wavelengths.output.table,
        sources=sources_of("fig_daf_wavelengths.py"),
    output:
        figure=report_figure("daf_wavelengths", "Dynamics", "The DAF's wavelengths"),
        vector=vector_figures("daf_wavelengths"),
    log:
        "logs/diagnosis/fig_daf_wavelengths.log",
    threads: 1
    script:
        "../scripts/fig_daf_wavelengths.py"
