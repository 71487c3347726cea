# Stages 6-9: the study over the whole grid: combined fits, normalisation indices and their regressions
# (Eqs. 13-24), the predictor's Tables 8 and 9 and Fig. 13 values, the bogie influence length, and the
# comparison with every number the paper prints.


rule combine_fits:
    input:
        fits=scenario_files(tables.FIT),
        sources=sources_of("combine_fits.py"),
    output:
        table=tables.FITS.under(),
    log:
        "logs/study/combine_fits.log",
    threads: 1
    script:
        "../scripts/combine_fits.py"


# The spread of mu and beta over the realisations (seeds 0 ... N-1) of each (v, lambda), and a bootstrap
# interval (over seeds, or over fastener blocks when there is one seed); see vtdaf.stats.scatter.  The bootstrap
# settings are statistical, not physical, so they live here as params (a change reruns the rule).
rule scatter:
    input:
        dafs=scenario_files(tables.DAF),
        fits=rules.combine_fits.output.table,
        sources=sources_of("scatter.py"),
    output:
        table=tables.SCATTER.under(),
    params:
        n_boot=100,
        level=0.95,
        rng_seed=0,
        block_size=16,
    log:
        "logs/study/scatter.log",
    benchmark:
        "benchmarks/out/study/scatter.tsv"
    threads: 1
    resources:
        mem_mb=1000,
    script:
        "../scripts/scatter.py"


rule normalisation:
    input:
        fits=rules.combine_fits.output.table,
        sources=sources_of("normalisation.py"),
    output:
        indices=tables.NORMALISATION_INDICES.under(),
        regression=tables.REGRESSION.under(),
        coefficients=tables.PREDICTOR_COEFFICIENTS.under(),
    log:
        "logs/study/normalisation.log",
    threads: 1
    script:
        "../scripts/normalisation.py"


rule residuals:
    input:
        fits=rules.combine_fits.output.table,
        coefficients=rules.normalisation.output.coefficients,
        sources=sources_of("residuals.py"),
    output:
        table=tables.TABLE8_RESIDUALS.under(),
    log:
        "logs/study/residuals.log",
    threads: 1
    script:
        "../scripts/residuals.py"


rule predictions:
    input:
        fits=rules.combine_fits.output.table,
        coefficients=rules.normalisation.output.coefficients,
        dafs=scenario_files(tables.DAF),
        sources=sources_of("predictions.py"),
    output:
        table=tables.TABLE9_PREDICTIONS.under(),
    log:
        "logs/study/predictions.log",
    threads: 1
    script:
        "../scripts/predictions.py"


rule conditional:
    input:
        coefficients=rules.normalisation.output.coefficients,
        sources=sources_of("conditional.py"),
    output:
        table=tables.FIG13_CONDITIONAL.under(),
    params:
        v_kmh=FIG["predictor_speed_kmh"],
    log:
        "logs/study/conditional.log",
    threads: 1
    script:
        "../scripts/conditional.py"


rule influence_length:
    input:
        history=fig_run(tables.HISTORY, FIG["daf_map_speed_kmh"]),
        peaks=fig_run(tables.PEAKS, FIG["daf_map_speed_kmh"]),
        sources=sources_of("influence_length.py"),
    output:
        table=tables.INFLUENCE_LENGTH.under(),
    log:
        "logs/study/influence_length.log",
    threads: 1
    script:
        "../scripts/influence_length.py"


rule table7:
    input:
        sources=sources_of("table7.py"),
    params:
        config_hash=CONFIG_HASH,  # a reading of the spectrum (an overlay) changes the samples
    output:
        table=tables.TABLE7_MANAGEMENT.under(),
    log:
        "logs/study/table7.log",
    threads: 1
    script:
        "../scripts/table7.py"


# The reproduction judged on the whole (v, lambda) surface: every cell with v >= 150 km/h and lambda > 0
# (seed means) against the paper's printed Eqs. 23-24, and its summary (vtdaf.stats.fidelity).
rule surface_fidelity:
    input:
        fits=rules.combine_fits.output.table,
        sources=sources_of("surface_fidelity.py"),
    output:
        cells=tables.SURFACE_CELLS.under(),
        summary=tables.SURFACE_SUMMARY.under(),
    log:
        "logs/study/surface_fidelity.log",
    threads: 1
    script:
        "../scripts/surface_fidelity.py"


rule paper_comparison:
    input:
        table7=rules.table7.output.table,
        regression=rules.normalisation.output.regression,
        residuals=rules.residuals.output.table,
        predictions=rules.predictions.output.table,
        conditional=rules.conditional.output.table,
        fits=rules.combine_fits.output.table,
        influence=rules.influence_length.output.table,
        surface_cells=rules.surface_fidelity.output.cells,
        surface_summary=rules.surface_fidelity.output.summary,
        sources=sources_of("paper_comparison.py"),
    output:
        table=tables.PAPER_COMPARISON.under(),
        csv=report(
            "results/tables/paper_comparison.csv",
            caption="../report/paper_comparison.rst",
            category="Paper comparison",
        ),
    log:
        "logs/study/paper_comparison.log",
    threads: 1
    script:
        "../scripts/paper_comparison.py"
