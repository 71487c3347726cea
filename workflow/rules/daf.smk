# Stages 4-5: the DAF sample of every scenario (Eq. 11) and its fits (Gumbel, normal, K-S), one job per
# irregularity sample (all its speeds), one file per scenario.


rule daf:
    input:
        peaks=batch_files(tables.PEAKS, SPEEDS),
        reference=reference_input,
        sources=sources_of("daf.py"),
    output:
        tables=batch_files(tables.DAF, SPEEDS),
    params:
        config_hash=CONFIG_HASH,
        speeds=SPEEDS,
    log:
        "logs/daf/lam{lam}_s{seed}.log",
    threads: 1
    script:
        "../scripts/daf.py"


rule fit:
    input:
        dafs=rules.daf.output.tables,
        sources=sources_of("fit.py"),
    output:
        tables=batch_files(tables.FIT, SPEEDS),
    params:
        config_hash=CONFIG_HASH,
        speeds=SPEEDS,
    log:
        "logs/fit/lam{lam}_s{seed}.log",
    threads: 1
    script:
        "../scripts/fit.py"
