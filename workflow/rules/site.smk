# Your own line (snakemake -j2 site; not part of `all`): the measured records of config `site.records`, each cut
# into stretches as long as the model's track (vtdaf.inspection.site).  Per record: its stretches and their λ
# (a checkpoint: how many stretches a record holds is known once it is read), with site.short_waves the short
# waves each stretch lacks added K times (vtdaf.inspection.short_waves), one run of every speed over every
# profile on the model prepared once per config (its peaks and DAF sample), the fits of every sample, the
# comparison with the predictor at each stretch's λ and at λ for the DAF, and the design DAF along the line:
#   results/site/<record>/stretches.parquet, profiles.parquet, realisations.parquet, effective.parquet, runs/,
#   daf/, fits.parquet, summary.parquet and spread.parquet (and .csv), design_daf.png


wildcard_constraints:
    record="|".join(re.escape(r) for r in SITE["records"]) or "(?!)",
    profile=r"stretch\d\d\d+(_r\d\d+)?",


# The record read and checked, its stretches and the λ of each (with its interval) and λ for the DAF at every
# speed, and the profile under the model's track of every stretch (the record band-limited as config `filter`
# says, on the model's grid), completed K times with the short waves it lacks where site.short_waves says so.
checkpoint site_stretches:
    input:
        record=site_record_file,
        short_record=site_short_record_file,
        sources=sources_of("site_stretches.py"),
    output:
        stretches=tables.SITE_STRETCHES.under(),
        profiles=tables.SITE_PROFILES.under(),
        realisations=tables.SITE_REALISATIONS.under(),
        effective=tables.SITE_EFFECTIVE.under(),
    params:
        config_hash=CONFIG_HASH,
        entry=site_record_entry,
        spacing_m=SITE["stretch_spacing_m"],
        window_m=SITE["window_m"],
        short_waves=SITE_SHORT_WAVES,
        speeds_kmh=SITE_SPEEDS,
    log:
        "logs/site/{record}/stretches.log",
    benchmark:
        "benchmarks/out/site/{record}/stretches.tsv"
    threads: 1
    resources:
        mem_mb=1000,
    script:
        "../scripts/site_stretches.py"


# σ0 from a run at daf.reference_speed_kmh over the same stretch, where daf.reference is run_5kmh.
rule site_reference:
    input:
        profiles=rules.site_stretches.output.profiles,
        stretches=rules.site_stretches.output.stretches,
        model=rules.model.output.model,
        sources=sources_of("site_dynamics.py"),
    output:
        peaks=SITE_REFERENCE_PEAKS,
    params:
        config_hash=CONFIG_HASH,
        entry=site_record_entry,
    priority: 40
    log:
        "logs/site/{record}/reference/{profile}.log",
    benchmark:
        "benchmarks/out/site/{record}/reference/{profile}.tsv"
    threads: 1
    resources:
        mem_mb=500,
    script:
        "../scripts/site_dynamics.py"


# One speed over one stretch: the per-fastener peaks and the DAF sample of Eq. 11.
rule site_dynamics:
    input:
        profiles=rules.site_stretches.output.profiles,
        stretches=rules.site_stretches.output.stretches,
        model=rules.model.output.model,
        reference=site_reference_input,
        sources=sources_of("site_dynamics.py"),
    output:
        peaks=SITE_RUN_PEAKS,
        daf=SITE_RUN_DAF,
    params:
        config_hash=CONFIG_HASH,
        entry=site_record_entry,
    log:
        "logs/site/{record}/{profile}_v{v}.log",
    benchmark:
        "benchmarks/out/site/{record}/{profile}_v{v}.tsv"
    threads: 1
    resources:
        mem_mb=500,
    script:
        "../scripts/site_dynamics.py"


# The fits of every (stretch, speed) sample of a record (Gumbel least squares and ML, normal, K-S), one table.
rule site_fit:
    input:
        dafs=site_daf_files,
        sources=sources_of("site_fit.py"),
    output:
        table=tables.SITE_FITS.under(),
    log:
        "logs/site/{record}/fits.log",
    threads: 1
    script:
        "../scripts/site_fit.py"


# Each (stretch, realisation, speed): the sample's design DAF at p beside the predictor's φ(v, λ, p) at the
# stretch's whole-band λ and at λ for the DAF at the speed, each with the ends of its interval; and per
# (stretch, speed) the spread of the DAF statistics over the realisations of the completed short waves.
rule site_summary:
    input:
        stretches=rules.site_stretches.output.stretches,
        effective=rules.site_stretches.output.effective,
        fits=rules.site_fit.output.table,
        coefficients=site_coefficients_input,
        sources=sources_of("site_summary.py"),
    output:
        table=tables.SITE_SUMMARY.under(),
        csv="results/site/{record}/summary.csv",
        spread=tables.SITE_SPREAD.under(),
        spread_csv="results/site/{record}/spread.csv",
    params:
        p=SITE["p"],
        coefficients=SITE["coefficients"],
    log:
        "logs/site/{record}/summary.log",
    threads: 1
    script:
        "../scripts/site_summary.py"


rule fig_site:
    input:
        summary=rules.site_summary.output.table,
        stretches=rules.site_stretches.output.stretches,
        sources=sources_of("fig_site.py"),
    output:
        figure=f"{SITE_FIGURE}.png",
        vector=site_vector_figures(),
    log:
        "logs/site/{record}/figure.log",
    threads: 1
    script:
        "../scripts/fig_site.py"


rule site:
    input:
        site_outputs(),
