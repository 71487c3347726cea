# The calibration (snakemake -j2 calibration; not part of `all`): the free keys of config `calibration.free`
# fitted to the measured statistics of `calibration.targets` by weighted least squares on the fixed seeds
# 0 ... calibration.seeds - 1 (vtdaf.calibration), one long job that logs a line per model evaluation:
#   results/calibration/overlay.yaml (the fitted values; --configfile it over config.yaml),
#   residuals.parquet (and .csv), estimates.parquet, targets.png
# and, on request, the default workflow's grid run again under that overlay in its own working directory
# (snakemake -j2 calibrated_grid: results/calibration/grid/results/; results/ is not touched).


# One job: every evaluation builds the model at the free keys' values and runs every target's passages on every
# seed (the predictions of vtdaf.calibration.predictions).  Its threads are worker processes for the passages of
# each batch of evaluations (vtdaf.calibration.parallel; the same bytes with any number): as many as the largest
# batch can keep busy, which Snakemake caps at -j, so `snakemake -jN calibration` gives it up to N cores.  Each
# worker keeps the models of the last two configs it ran; the memory grows with the workers.
rule calibrate:
    input:
        targets=CAL_TARGETS,
        records=CAL_RECORDS,
        sources=sources_of("calibration.py"),
    output:
        overlay=f"{vc.CALIBRATION_DIR}/overlay.yaml",
        residuals=f"{vc.CALIBRATION_DIR}/residuals.parquet",
        residuals_csv=f"{vc.CALIBRATION_DIR}/residuals.csv",
        estimates=f"{vc.CALIBRATION_DIR}/estimates.parquet",
    params:
        config_hash=CONFIG_HASH,
        calibration=CAL,
    log:
        "logs/calibration/calibrate.log",
    benchmark:
        "benchmarks/out/calibration/calibrate.tsv"
    threads: CAL_WORKERS
    resources:
        mem_mb=lambda wildcards, threads: vc.calibration_mem_mb(threads),
    script:
        "../scripts/calibration.py"


# Every target's measured value with its sd against the calibrated and the uncalibrated model, per target
# divided by the measured value.
rule fig_calibration:
    input:
        residuals=rules.calibrate.output.residuals,
        estimates=rules.calibrate.output.estimates,
        sources=sources_of("fig_calibration.py"),
    output:
        figure=f"{CAL_FIGURE}.png",
        vector=[f"{CAL_FIGURE}.{ext}" for ext in FIG["formats"] if ext != "png"],
    log:
        "logs/calibration/figure.log",
    threads: 1
    script:
        "../scripts/fig_calibration.py"


rule calibration:
    input:
        calibration_outputs(),


# The paper's grid (this workflow's default target) under the calibrated overlay: the workflow run again by a
# nested Snakemake in the working directory results/calibration/grid, with the config as it stands
# (results/calibration/grid/grid_config.yaml, its file paths made absolute) and the overlay over it.  No output
# of its own: the nested run decides what is up to date, so this rule runs whenever it is asked for.  It takes
# every core it is given (-j; Snakemake caps a rule's threads at it) and runs on the host Snakemake runs on.
rule calibrated_grid:
    input:
        overlay=rules.calibrate.output.overlay,
    params:
        config=lambda wildcards: vc.calibrated_grid_config(config, workflow.basedir),
        snakefile=workflow.main_snakefile,
        directory=vc.CALIBRATED_GRID_DIR,
    log:
        "logs/calibration/grid.log",
    threads: 1024
    localrule: True
    script:
        "../scripts/calibrated_grid.py"
