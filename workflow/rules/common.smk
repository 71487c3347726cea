# Helpers and input functions of the workflow (the only place for them).
import sys
from pathlib import Path

from vtdaf import tables
from vtdaf import workflow_support as ws
from vtdaf import config as vc
from vtdaf.model.params import ConfigError
from vtdaf.workflow_imports import script_sources

# Validate before anything else is defined. An unknown key, a value out of range, a duplicate speed or λ
# stops here with one line naming the key.
try:
    MODEL = vc.validate_config(config, Path(workflow.basedir) / "workflow/schemas/config.schema.yaml",
                               basedir=workflow.basedir)
except ConfigError as exc:
    sys.exit(f"vtdaf config error: {exc}")

CONFIG_HASH = MODEL.config_hash()
SCENARIOS = ws.scenarios(config)
FIG = config["figures"]
# The samples whose runs keep their monitored histories (output.histories = needed; workflow/rules/dynamics.smk):
# the figure sample and the diagnosis sample.
# the diagnosis sample, from vtdaf.model.naming (light: the diagnosis itself loads numba, scipy and pandas)
from vtdaf.model import naming

HISTORY_SAMPLES = ws.history_samples(config, also=[(naming.DIAGNOSIS_LAM, naming.DIAGNOSIS_SEED)])
# Speeds run over each irregularity sample: the grid's, and the reference speed when sigma_0 is a run.
RUN_SPEEDS = ws.run_speeds(config, MODEL)
SPEEDS = [float(v) for v in config["grid"]["speeds_kmh"]]


# A script job reruns when its script changes, not when the vtdaf code it imports does; so every rule declares
# as input the package sources its script can run, read from the sources' import graph (vtdaf.workflow_imports):
# editing a module reruns the rules whose scripts reach it and no other.
def sources_of(script):
    """The vtdaf sources that ``workflow/scripts/<script>`` can run, for a rule's input ``sources``."""
    return script_sources(Path(workflow.basedir) / "workflow" / "scripts" / script)


def batch_files(table, speeds=None):
    """The per-scenario files of one table (vtdaf.tables) for every speed of one (λ, seed) batch: a daf or fit
    job takes all speeds of one irregularity sample (seconds of work a job, so that the imports are paid once a
    sample)."""
    return [table.under(v=naming.number_name(v)) for v in (speeds or RUN_SPEEDS)]


def scenario_file(table, v, lam, seed):
    """The file of one scenario's ``table`` (vtdaf.tables) in the grid's results."""
    return table.under(v=naming.number_name(v), lam=naming.number_name(lam), seed=int(seed))


def scenario_files(table):
    """The files of ``table`` (vtdaf.tables) for every scenario of the grid."""
    return [scenario_file(table, s["v"], s["lam"], s["seed"]) for s in SCENARIOS]


def reference_input(wildcards):
    """σ0 of Eq. 11: the one quasi-static table, or the reference-speed run of the same λ and seed (the
    grid's own run when that speed is on the grid)."""
    if MODEL.daf.reference == "quasi_static":
        return tables.REFERENCE.under()
    return scenario_file(tables.PEAKS, MODEL.daf.reference_speed_kmh, float(wildcards.lam), int(wildcards.seed))


def fig_run(table, v, lam=None):
    """A run's table (vtdaf.tables) of the figure seed, e.g. fig_run(tables.HISTORY, 400)."""
    lam = FIG["history_lam"] if lam is None else lam
    return scenario_file(table, v, lam, FIG["seed"])


def report_figure(stem, category, label, caption=None):
    """A figure under results/figures/ wrapped for the report, its caption in workflow/report/."""
    return report(f"results/figures/{stem}.png", caption=f"../report/{caption or stem}.rst", category=category,
                  labels={"figure": label})


def vector_figures(stem):
    """The copies of figure ``stem`` in the other formats of config figures.formats (pdf, svg), beside its PNG;
    a figure rule lists them as output ``vector`` and its script writes [figure, *vector]."""
    return [f"results/figures/{stem}.{ext}" for ext in FIG["formats"] if ext != "png"]


def figure_files(stem):
    """Every file of figure ``stem``: one per format of config figures.formats."""
    return [f"results/figures/{stem}.{ext}" for ext in FIG["formats"]]


def all_outputs():
    return [
        *FIGURES,
        tables.PAPER_COMPARISON.under(),
        "results/tables/paper_comparison.csv",
        tables.TABLE8_RESIDUALS.under(),
        tables.TABLE9_PREDICTIONS.under(),
        tables.FIG13_CONDITIONAL.under(),
        tables.TABLE7_MANAGEMENT.under(),
        tables.DIAGNOSIS_TRANSFER.under(),
        tables.DIAGNOSIS_SPECTRA.under(),
        tables.DIAGNOSIS_FREQUENCIES.under(),
        *figure_files("diagnosis"),
        tables.DAF_WAVELENGTH_WEIGHTS.under(),
        *figure_files("daf_wavelengths"),
    ]


# --- the sensitivity study (workflow/rules/sensitivity.smk) ---
import re

from vtdaf.stats import sensitivity as sens

SENS = config["sensitivity"]
try:
    SENS_MODELS = vc.validate_sensitivity(MODEL, SENS)
except ConfigError as exc:
    sys.exit(f"vtdaf config error: {exc}")
SENS_JOBS = {name: sens.design_jobs(sens.variant_design(SENS, name)) for name in SENS_MODELS}
SENS_FILES = [tables.SENSITIVITY_RUN.under(variant=name, lam=naming.number_name(lam), seed=int(seed))
              for name, jobs in SENS_JOBS.items() for lam, seed, _ in jobs]


def sensitivity_config_hash(wildcards):
    return SENS_MODELS[wildcards.variant].config_hash()


def sensitivity_speeds(wildcards):
    """Speeds [km/h] of one sensitivity job: the variant's design speeds for that (λ, seed)."""
    return sens.job_speeds(sens.variant_design(SENS, wildcards.variant), float(wildcards.lam), int(wildcards.seed))


def sensitivity_description(wildcards):
    return SENS["variants"][wildcards.variant]["description"]


# --- your own line: measured records (workflow/rules/site.smk; snakemake -j2 site, not part of `all`) ---
SITE = config["site"]
SITE_RECORDS = vc.site_records(config)
SITE_SPEEDS = [float(v) for v in SITE["speeds_kmh"]]
SITE_SHORT_WAVES = SITE["short_waves"]
SITE_FIGURE = "results/site/{record}/design_daf"


def site_record_file(wildcards):
    """The record file of ``wildcards.record`` (validated to exist: in the working directory, else in the
    workflow's)."""
    return vc.site_path(SITE["records"][wildcards.record]["path"], workflow.basedir)


def site_record_entry(wildcards):
    """The config entry of a record (its columns, unit, band and filter), for the rules' params."""
    return SITE["records"][wildcards.record]


def site_profile_names(record):
    """The profile runs of a record (``stretch007``, or ``stretch007_r02`` when completed), read from its
    checkpoint's runs table once it has run."""
    from vtdaf.inspection.site import profile_name
    from vtdaf import tables
    from vtdaf.io import read_columns

    table = checkpoints.site_stretches.get(record=record).output.realisations
    ks, rs = read_columns(table, ["stretch", "realisation"], tables.SITE_REALISATIONS)
    return [profile_name(k, r, SITE_SHORT_WAVES["enabled"]) for k, r in zip(ks, rs)]


# A record's runs: the peaks and DAF of every (profile run, speed) and the reference-speed run's peaks (tables
# PEAKS and DAF of vtdaf.tables, in the record's folder; {record}, {profile}, {v} the rules' wildcards).
SITE_RUN_PEAKS = "results/site/{record}/runs/{profile}_v{v}.parquet"
SITE_RUN_DAF = "results/site/{record}/daf/{profile}_v{v}.parquet"
SITE_REFERENCE_PEAKS = "results/site/{record}/reference/{profile}.parquet"


def site_daf_files(wildcards):
    """The DAF samples of every (profile run, speed) of a record, run by run."""
    return [SITE_RUN_DAF.format(record=wildcards.record, profile=name, v=naming.number_name(v))
            for name in site_profile_names(wildcards.record) for v in SITE_SPEEDS]


def site_reference_input(wildcards):
    """σ0 of a profile run: the grid's one quasi-static table, or the reference-speed run over the same profile."""
    if MODEL.daf.reference == "quasi_static":
        return tables.REFERENCE.under()
    return SITE_REFERENCE_PEAKS.format(record=wildcards.record, profile=wildcards.profile)


def site_short_record_file(wildcards):
    """A record's measured short-wave record, where completion is on and the record has one."""
    short = SITE["records"][wildcards.record].get("short_record")
    if not SITE_SHORT_WAVES["enabled"] or not short:
        return []
    return [vc.site_path(short["path"], workflow.basedir)]


def site_coefficients_input(wildcards):
    """The predictor coefficients' file (none for the paper's)."""
    coef = SITE["coefficients"]
    if coef == "paper":
        return []
    return [tables.PREDICTOR_COEFFICIENTS.under() if coef == "fitted" else vc.site_path(coef, workflow.basedir)]


def site_vector_figures():
    """The design-DAF figure of a record in the other formats of figures.formats ({record} a wildcard)."""
    return [f"{SITE_FIGURE}.{ext}" for ext in FIG["formats"] if ext != "png"]


def site_outputs():
    """What the site target makes for every record of site.run (or of site.records)."""
    return [f for record in SITE_RECORDS
            for f in (tables.SITE_SUMMARY.under(record=record), f"results/site/{record}/summary.csv",
                      *(f"{SITE_FIGURE.format(record=record)}.{ext}" for ext in FIG["formats"]))]


# --- calibration (workflow/rules/calibration.smk; snakemake -j2 calibration, not part of `all`) ---
CAL = config["calibration"]
CAL_TARGETS = vc.site_path(CAL["targets"], workflow.basedir)  # validated to exist
# the measured records the targets' passages run over, if any (inputs of the calibration: a changed record reruns it)
CAL_RECORDS = vc.calibration_records(CAL_TARGETS)
CAL_FIGURE = f"{vc.CALIBRATION_DIR}/targets"
# the most worker processes the calibration can keep busy (the rule's threads; Snakemake caps them at -j)
CAL_WORKERS = vc.calibration_workers(CAL, CAL_TARGETS)


def calibration_outputs():
    """What the calibration target makes: the overlay, the residual and estimate tables, the figure (every
    format of figures.formats)."""
    return [f"{vc.CALIBRATION_DIR}/{name}" for name in ("overlay.yaml", "residuals.parquet", "residuals.csv",
                                                        "estimates.parquet")] + \
        [f"{CAL_FIGURE}.{ext}" for ext in FIG["formats"]]


# The validation (workflow/rules/validation.smk): every vehicle x train length x speed of config `validation`.
VAL = config["validation"]
VAL_CASES = [(veh, int(c), float(v)) for veh in VAL["vehicles"] for c in VAL["cars"] for v in VAL["speeds_kmh"]]
VALIDATION_FIGURE = "results/validation/validation"


def validation_case_files(suffix=""):
    """The case tables of the validation (``suffix`` "_peaks": their per-fastener sources)."""
    table = tables.VALIDATION_PEAKS if suffix == "_peaks" else tables.VALIDATION_CASE
    return [table.under(vehicle=veh, cars=c, v=naming.number_name(v)) for veh, c, v in VAL_CASES]
