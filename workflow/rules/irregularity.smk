# Stage 1: one irregularity sample per (λ, seed): the profile on the track grid, target and sample PSD.


rule irregularity:
    input:
        sources=sources_of("irregularity.py"),
    output:
        profile=tables.IRREGULARITY_PROFILE.under(),
        psd=tables.IRREGULARITY_PSD.under(),
    params:
        config_hash=CONFIG_HASH,
    log:
        "logs/irregularity/lam{lam}_s{seed}.log",
    threads: 1
    script:
        "../scripts/irregularity.py"
