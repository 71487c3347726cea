# The sensitivity study (snakemake -j2 sensitivity; not part of `all`): the paper's characteristic μ and
# β under each reading of the paper in config `sensitivity.variants`.  One job per (variant, λ, seed) runs
# the speeds of that sample with the model built once and its reference σ0 computed once (0.3 s for the
# quasi-static solve, so no separate rule); then one tidy table, a summary against the paper, a figure.
rule sensitivity_run:
    input:
        sources=sources_of("sensitivity_run.py"),
    output:
        table=tables.SENSITIVITY_RUN.under(),
    params:
        config_hash=sensitivity_config_hash,
        speeds=sensitivity_speeds,
        description=sensitivity_description,
    wildcard_constraints:
        variant="|".join(re.escape(n) for n in SENS_MODELS),
    log:
        "logs/sensitivity/{variant}/lam{lam}_s{seed}.log",
    benchmark:
        "benchmarks/out/sensitivity/{variant}/lam{lam}_s{seed}.tsv"
    threads: 1
    resources:
        mem_mb=1000,
    script:
        "../scripts/sensitivity_run.py"


rule sensitivity_combine:
    input:
        tables=SENS_FILES,
        sources=sources_of("sensitivity_combine.py"),
    output:
        table=tables.SENSITIVITY.under(),
        summary=tables.SENSITIVITY_SUMMARY.under(),
    params:
        config_hash=CONFIG_HASH,
    log:
        "logs/sensitivity/combine.log",
    threads: 1
    script:
        "../scripts/sensitivity_combine.py"


rule sensitivity_figure:
    input:
        summary=rules.sensitivity_combine.output.summary,
        sources=sources_of("sensitivity_figure.py"),
    output:
        figure=report("results/figures/sensitivity.png", category="Sensitivity",
                      labels={"figure": "sensitivity"}),
        vector=vector_figures("sensitivity"),
    log:
        "logs/sensitivity/figure.log",
    threads: 1
    script:
        "../scripts/sensitivity_figure.py"


rule sensitivity:
    input:
        rules.sensitivity_combine.output.summary,
        rules.sensitivity_figure.output.figure,
        rules.sensitivity_figure.output.vector,
