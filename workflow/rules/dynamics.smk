# Stages 2-3: the dynamic run of every scenario, and the quasi-static reference σ0 (computed once; it does
# not depend on λ).  With daf.reference = run_5kmh the reference is the dynamics rule at that speed.
# One job runs every speed over one irregularity sample and writes one file per scenario; asking for one
# scenario's file (snakemake results/runs/v400_lam0.632_s0.parquet) reruns the speeds of its sample.
#
# Monitored time histories (results/histories/) are written where something reads them: with
# output.histories = needed (the default) by the runs of the samples in HISTORY_SAMPLES (rule
# dynamics_monitored: the figure sample's λ and the diagnosis sample), with output.histories = all by every run.


rule dynamics:
    input:
        profile=rules.irregularity.output.profile,
        sources=MODEL_SOURCES,
    output:
        peaks=batch_files("runs"),
        **({"history": batch_files("histories")} if config["output"]["histories"] == "all" else {}),
    params:
        config_hash=CONFIG_HASH,
        speeds=RUN_SPEEDS,
    log:
        "logs/dynamics/lam{lam}_s{seed}.log",
    benchmark:
        "benchmarks/out/dynamics/lam{lam}_s{seed}.tsv"
    threads: 1
    resources:
        mem_mb=1000,
    script:
        "../scripts/dynamics.py"


if config["output"]["histories"] == "needed":

    # The same runs, with their histories, for the samples whose histories are read.
    use rule dynamics as dynamics_monitored with:
        output:
            peaks=batch_files("runs"),
            history=batch_files("histories"),
        wildcard_constraints:
            lam=HISTORY_SAMPLES["lam"],
            seed=HISTORY_SAMPLES["seed"],

    ruleorder: dynamics_monitored > dynamics


# Every DAF job waits for σ0: scheduled first (a few seconds), so that DAF and fit jobs overlap the runs.
rule reference:
    input:
        sources=MODEL_SOURCES,
    output:
        table="results/reference/quasi_static.parquet",
    params:
        config_hash=CONFIG_HASH,
    priority: 50
    log:
        "logs/reference/quasi_static.log",
    benchmark:
        "benchmarks/out/reference/quasi_static.tsv"
    threads: 1
    resources:
        mem_mb=1000,
    script:
        "../scripts/reference.py"
