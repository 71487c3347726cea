# The frequency diagnosis: which frequencies make the foundation stress at each speed.  The model's own
# moving-roughness transfer from irregularity to subgrade stress and wheel force (vtdaf.model.diagnosis), the
# spectra of the grid's monitored histories at λ = 0.632, seed 0, and the natural and passing frequencies
# with the band the irregularity excites.  Speeds: vtdaf.model.diagnosis.DIAGNOSIS_SPEEDS_KMH on the grid.
DIAGNOSIS_SPEEDS = diag.diagnosis_speeds(SPEEDS) or list(diag.DIAGNOSIS_SPEEDS_KMH)
DIAGNOSIS_HISTORIES = [
    f"results/histories/{name(v, diag.DIAGNOSIS_LAM, diag.DIAGNOSIS_SEED)}.parquet"
    for v in diag.diagnosis_speeds(SPEEDS)
    if ws.number_name(diag.DIAGNOSIS_LAM) in {ws.number_name(lam) for lam in config["grid"]["lams"]}
]


rule diagnosis:
    input:
        histories=DIAGNOSIS_HISTORIES,
        sources=[*FIGURE_SOURCES, str(_PKG / "model" / "diagnosis.py")],
    output:
        transfer="results/tables/diagnosis_transfer.parquet",
        spectra="results/tables/diagnosis_spectra.parquet",
        frequencies="results/tables/diagnosis_frequencies.parquet",
        figure=report_figure("diagnosis", "Dynamics", "Frequency diagnosis"),
        vector=vector_figures("diagnosis"),
    params:
        config_hash=CONFIG_HASH,
        speeds=DIAGNOSIS_SPEEDS,
    log:
        "logs/diagnosis/diagnosis.log",
    benchmark:
        "benchmarks/out/diagnosis/diagnosis.tsv"
    threads: 1
    resources:
        mem_mb=1000,
    script:
        "../scripts/diagnosis_frequencies.py"
