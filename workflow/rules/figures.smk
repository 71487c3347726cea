# Stage 8: the paper's Figs. 2-13 under results/figures/, each in the report with its caption.


rule fig02_psd:
    input:
        psd=[tables.IRREGULARITY_PSD.under(lam=naming.number_name(lam), seed=int(FIG["seed"]))
             for lam in config["grid"]["lams"]],
        sources=sources_of("fig02_psd.py"),
    output:
        figure=report_figure("fig02_psd", "Irregularity", "Fig. 2"),
        vector=vector_figures("fig02_psd"),
    params:
        sample_lam=FIG["sample_lam"],
    log:
        "logs/figures/fig02_psd.log",
    threads: 1
    script:
        "../scripts/fig02_psd.py"


rule fig03_profiles:
    input:
        profiles=[tables.IRREGULARITY_PROFILE.under(lam=naming.number_name(lam), seed=int(FIG["seed"]))
                  for lam in FIG["profile_lams"]],
        sources=sources_of("fig03_profiles.py"),
    output:
        figure=report_figure("fig03_profiles", "Irregularity", "Fig. 3"),
        vector=vector_figures("fig03_profiles"),
    log:
        "logs/figures/fig03_profiles.log",
    threads: 1
    script:
        "../scripts/fig03_profiles.py"


rule fig04_histories:
    input:
        histories=[fig_run(tables.HISTORY, v) for v in FIG["history_speeds_kmh"]],
        peaks=fig_run(tables.PEAKS, FIG["history_speeds_kmh"][0]),
        sources=sources_of("fig04_histories.py"),
    output:
        figure=report_figure("fig04_histories", "Dynamics", "Fig. 4"),
        vector=vector_figures("fig04_histories"),
    log:
        "logs/figures/fig04_histories.log",
    threads: 1
    script:
        "../scripts/fig04_histories.py"


rule fig05_longitudinal:
    input:
        history=fig_run(tables.HISTORY, FIG["longitudinal_speed_kmh"]),
        peaks=fig_run(tables.PEAKS, FIG["longitudinal_speed_kmh"]),
        sources=sources_of("fig05_longitudinal.py"),
    output:
        figure=report_figure("fig05_longitudinal", "Dynamics", "Fig. 5"),
        vector=vector_figures("fig05_longitudinal"),
    params:
        config_hash=CONFIG_HASH,
    log:
        "logs/figures/fig05_longitudinal.log",
    threads: 1
    script:
        "../scripts/fig05_longitudinal.py"


rule fig06_daf_map:
    input:
        daf=fig_run(tables.DAF, FIG["daf_map_speed_kmh"], FIG["daf_map_lam"]),
        sources=sources_of("fig06_daf_map.py"),
    output:
        figure=report_figure("fig06_daf_map", "DAF", "Fig. 6"),
        vector=vector_figures("fig06_daf_map"),
    log:
        "logs/figures/fig06_daf_map.log",
    threads: 1
    script:
        "../scripts/fig06_daf_map.py"


rule fig07_histogram:
    input:
        daf=fig_run(tables.DAF, FIG["daf_map_speed_kmh"], FIG["daf_map_lam"]),
        fit=fig_run(tables.FIT, FIG["daf_map_speed_kmh"], FIG["daf_map_lam"]),
        sources=sources_of("fig07_histogram.py"),
    output:
        figure=report_figure("fig07_histogram", "DAF", "Fig. 7"),
        vector=vector_figures("fig07_histogram"),
    log:
        "logs/figures/fig07_histogram.log",
    threads: 1
    script:
        "../scripts/fig07_histogram.py"


rule fig08_09_contours:
    input:
        fits=rules.combine_fits.output.table,
        regression=rules.normalisation.output.regression,
        sources=sources_of("fig08_09_contours.py"),
    output:
        figure=report_figure("fig{n}_{which}_contours", "Parameter grid", "Fig. {n}", "fig08_09_contours"),
        vector=vector_figures("fig{n}_{which}_contours"),
    wildcard_constraints:
        n="08|09",
        which="mu|beta",
    log:
        "logs/figures/fig{n}_{which}_contours.log",
    threads: 1
    script:
        "../scripts/fig08_09_contours.py"


rule fig10_parameters_speed:
    input:
        fits=rules.combine_fits.output.table,
        scatter=rules.scatter.output.table,
        sources=sources_of("fig10_parameters_speed.py"),
    output:
        figure=report_figure("fig10_parameters_speed", "Normalisation", "Fig. 10"),
        vector=vector_figures("fig10_parameters_speed"),
    log:
        "logs/figures/fig10_parameters_speed.log",
    threads: 1
    script:
        "../scripts/fig10_parameters_speed.py"


rule fig11_indices_speed:
    input:
        indices=rules.normalisation.output.indices,
        coefficients=rules.normalisation.output.coefficients,
        sources=sources_of("fig11_indices_speed.py"),
    output:
        figure=report_figure("fig11_indices_speed", "Normalisation", "Fig. 11"),
        vector=vector_figures("fig11_indices_speed"),
    log:
        "logs/figures/fig11_indices_speed.log",
    threads: 1
    script:
        "../scripts/fig11_indices_speed.py"


rule fig12_lambda:
    input:
        fits=rules.combine_fits.output.table,
        indices=rules.normalisation.output.indices,
        coefficients=rules.normalisation.output.coefficients,
        scatter=rules.scatter.output.table,
        sources=sources_of("fig12_lambda.py"),
    output:
        figure=report_figure("fig12_lambda", "Normalisation", "Fig. 12"),
        vector=vector_figures("fig12_lambda"),
    log:
        "logs/figures/fig12_lambda.log",
    threads: 1
    script:
        "../scripts/fig12_lambda.py"


rule fig13_cdfs:
    input:
        coefficients=rules.normalisation.output.coefficients,
        sources=sources_of("fig13_cdfs.py"),
    output:
        figure=report_figure("fig13_cdfs", "Predictor", "Fig. 13"),
        vector=vector_figures("fig13_cdfs"),
    params:
        v_kmh=FIG["predictor_speed_kmh"],
    log:
        "logs/figures/fig13_cdfs.log",
    threads: 1
    script:
        "../scripts/fig13_cdfs.py"


rule design_vs_empirical:
    input:
        coefficients=rules.normalisation.output.coefficients,
        sources=sources_of("design_vs_empirical.py"),
    output:
        figure=report_figure("design_vs_empirical", "Predictor", "Design DAF vs empirical factors"),
        vector=vector_figures("design_vs_empirical"),
    log:
        "logs/figures/design_vs_empirical.log",
    threads: 1
    script:
        "../scripts/design_vs_empirical.py"


# Every figure of stage 8 in every format of config figures.formats (the PNG, and pdf/svg copies beside it).
FIGURE_STEMS = [
    "fig02_psd",
    "fig03_profiles",
    "fig04_histories",
    "fig05_longitudinal",
    "fig06_daf_map",
    "fig07_histogram",
    "fig08_mu_contours",
    "fig09_beta_contours",
    "fig10_parameters_speed",
    "fig11_indices_speed",
    "fig12_lambda",
    "fig13_cdfs",
    "design_vs_empirical",
    "surface_speed",
]
FIGURES = [f for stem in FIGURE_STEMS for f in figure_files(stem)]


rule fig_surface_speed:
    input:
        cells=rules.surface_fidelity.output.cells,
        sources=sources_of("fig_surface_speed.py"),
    output:
        figure=report_figure("surface_speed", "Paper comparison", "mu(v), beta(v) against Eqs. 23-24"),
        vector=vector_figures("surface_speed"),
    log:
        "logs/figures/surface_speed.log",
    threads: 1
    script:
        "../scripts/fig_surface_speed.py"
