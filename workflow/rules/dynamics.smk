# Stages 1b-3: the model prepared once per config, the dynamic run of every scenario (one job each), and the
# quasi-static reference σ0 (computed once; it does not depend on λ).  With daf.reference = run_5kmh the
# reference is the dynamics rule at that speed.
#
# The model stage builds the track and checks its stable step once, and writes what every run needs
# (vtdaf.model.prepared, results/model/prepared.npz); a dynamics job loads it, runs its scenario and imports
# neither scipy nor pandas.  Rerunning one scenario's file reruns that scenario alone:
#   snakemake -j1 -f results/runs/v400_lam0.632_s0.parquet
#
# Monitored time histories (results/histories/) are written where something reads them: with
# output.histories = needed (the default) by the runs of the samples in HISTORY_SAMPLES (rule
# dynamics_monitored: the figure sample's λ and the diagnosis sample), with output.histories = all by every run.


# Every dynamics job waits for it, and every DAF job for the reference: both first (priority), a few seconds.
rule model:
    input:
        sources=sources_of("model.py"),
    output:
        model="results/model/prepared.npz",
        time_steps=tables.TIME_STEPS.under(),
    params:
        config_hash=CONFIG_HASH,
        speeds=RUN_SPEEDS,
    priority: 50
    log:
        "logs/model/prepared.log",
    benchmark:
        "benchmarks/out/model/prepared.tsv"
    threads: 1
    resources:
        mem_mb=1000,
    script:
        "../scripts/model.py"


rule dynamics:
    input:
        profile=rules.irregularity.output.profile,
        model=rules.model.output.model,
        sources=sources_of("dynamics.py"),
    output:
        peaks=tables.PEAKS.under(),
        **({"history": tables.HISTORY.under()}
           if config["output"]["histories"] == "all" else {}),
    params:
        config_hash=CONFIG_HASH,
    log:
        "logs/dynamics/v{v}_lam{lam}_s{seed}.log",
    benchmark:
        "benchmarks/out/dynamics/v{v}_lam{lam}_s{seed}.tsv"
    threads: 1
    resources:
        mem_mb=500,
    script:
        "../scripts/dynamics.py"


if config["output"]["histories"] == "needed":

    # The same run, with its histories, for the samples whose histories are read.
    use rule dynamics as dynamics_monitored with:
        output:
            peaks=tables.PEAKS.under(),
            history=tables.HISTORY.under(),
        wildcard_constraints:
            lam=HISTORY_SAMPLES["lam"],
            seed=HISTORY_SAMPLES["seed"],

    ruleorder: dynamics_monitored > dynamics


rule reference:
    input:
        sources=sources_of("reference.py"),
    output:
        table=tables.REFERENCE.under(),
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
