# The model beside the field columns of the paper's Table 4 (snakemake -j2 validation; not part of `all`): every
# vehicle of config `validation.vehicles` as each train length of `validation.cars`, at every speed, over the
# λ and seeds of the section, on a track that holds the train (vtdaf.stats.field_validation):
#   results/validation/cases/<vehicle>/c<cars>_v<v>_peaks.parquet (every run's largest values per fastener),
#   results/validation/cases/<vehicle>/c<cars>_v<v>.parquet (their statistics),
#   results/validation/validation.parquet (and .csv): every statistic of every run;
#   results/validation/field_lines.parquet (and .csv): each field line's range beside the model over its speeds;
#   results/validation/validation.png: the model's distribution against the field ranges, over speed.

wildcard_constraints:
    vehicle="|".join(re.escape(v) for v in VAL["vehicles"]) or "(?!)",
    cars=r"\d+",


# One vehicle, one train length, one speed: the model built once, its quasi-static passage once, then every
# (λ, seed) run with the histories of the sampled fasteners, which the instrument's filter reads.
rule validation_case:
    input:
        sources=sources_of("validation_case.py"),
    output:
        peaks=tables.VALIDATION_PEAKS.under(),
        stats=tables.VALIDATION_CASE.under(),
    params:
        config_hash=CONFIG_HASH,
        validation=VAL,
    log:
        "logs/validation/{vehicle}/c{cars}_v{v}.log",
    benchmark:
        "benchmarks/out/validation/{vehicle}/c{cars}_v{v}.tsv"
    threads: 1
    resources:
        mem_mb=2000,
    script:
        "../scripts/validation_case.py"


# Every case's statistics in one table, and each field line's range beside the model over that line's speeds.
rule validation_table:
    input:
        stats=validation_case_files(),
        sources=sources_of("validation_table.py"),
    output:
        table=tables.VALIDATION.under(),
        csv="results/validation/validation.csv",
        lines=tables.VALIDATION_LINES.under(),
        lines_csv="results/validation/field_lines.csv",
    params:
        config_hash=CONFIG_HASH,
    log:
        "logs/validation/table.log",
    threads: 1
    script:
        "../scripts/validation_table.py"


rule fig_validation:
    input:
        table=rules.validation_table.output.table,
        sources=sources_of("fig_validation.py"),
    output:
        figure=f"{VALIDATION_FIGURE}.png",
        vector=[f"{VALIDATION_FIGURE}.{ext}" for ext in FIG["formats"] if ext != "png"],
    log:
        "logs/validation/figure.log",
    threads: 1
    script:
        "../scripts/fig_validation.py"


rule validation:
    input:
        rules.validation_table.output,
        rules.fig_validation.output,
