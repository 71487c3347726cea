# vtdaf: the study of the paper (Stochastic analysis of dynamic stress amplification factors for slab track
# foundations) as a workflow (irregularity -> dynamics -> DAF -> fits -> predictor -> figures).
# Run:   snakemake -j2                 (profiles/default is picked up by itself)
# Report: snakemake --report results/report.html
from pathlib import Path

from snakemake.utils import min_version

from vtdaf import job_server, workflow_scheduler

min_version("9.0")


# The paper's case; --configfile FILE overrides it key by key (sections merge, lists are replaced).
configfile: str(Path(workflow.basedir) / "config.yaml")


report: "workflow/report/workflow.rst"


include: "workflow/rules/common.smk"


# File names take the canonical spelling of scenario_id only, so v400 and v400.0 never name two files.
wildcard_constraints:
    v=naming.WILDCARD_PATTERNS["v"],
    lam=naming.WILDCARD_PATTERNS["lam"],
    seed=naming.WILDCARD_PATTERNS["seed"],


include: "workflow/rules/irregularity.smk"
include: "workflow/rules/dynamics.smk"
include: "workflow/rules/daf.smk"
include: "workflow/rules/study.smk"
include: "workflow/rules/figures.smk"
include: "workflow/rules/sensitivity.smk"
include: "workflow/rules/diagnosis.smk"
include: "workflow/rules/site.smk"
include: "workflow/rules/calibration.smk"
include: "workflow/rules/validation.smk"


rule all:
    input:
        all_outputs(),
    default_target: True


# Snakemake's default job rate limit re-runs the scheduler on timers that multiply with the jobs finished
# (vtdaf.workflow_scheduler.drop_default_rate_limiter); a local run does without it.
# A local run's jobs start in forks of one warm interpreter (vtdaf.job_server; VTDAF_JOB_SERVER=off: each in
# a fresh one).
onstart:
    workflow_scheduler.drop_default_rate_limiter(workflow)
    job_server.start(workflow)


# The git revision, the date and the versions of a successful run go into one manifest, not into the
# tables, so that the same config and seed give the same table bytes whichever commit or day made them.
onsuccess:
    job_server.stop()
    ws.write_run_manifest(config, "results/run_manifest.json", workflow.basedir)


onerror:
    job_server.stop()
