"""The workflow on a real Slurm: one sample of the small grid (tests/workflow_small.yaml) through every group of
`snakemake --profile profiles/slurm` on a one-node cluster that the fixture starts on localhost
(tests/slurm/cluster.py, tests/slurm/slurm.conf), against the session's local run of the small grid
(conftest.small_grid): the same bytes in every file.

Needs Debian's slurmctld, slurmd, slurm-client and munge, and root (munged is started as the munge user,
the Slurm daemons as root).  Without them the test is skipped with the reason, unless VTDAF_REQUIRE_SLURM=1
(as .ci/run sets it), when it fails instead.  It records the Slurm job ids it ran and the local and cluster
wall times as the property ``timing``, which the run's summary prints ("where the time goes", conftest.py),
so that they show in the CI log.
"""

import os
import re
import subprocess
import sys
import time
from pathlib import Path

import pytest
import yaml

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "tests" / "slurm"))
import cluster
from conftest import shared_small_grid
from workflow_helpers import SMALL, SNAKEMAKE, snakemake, time_limit

REQUIRE = os.environ.get("VTDAF_REQUIRE_SLURM") == "1"
pytestmark = [pytest.mark.slurm, pytest.mark.workflow]

# What goes through the cluster: the figures and tables that need one irregularity sample only (the figure
# sample, λ = 0.632), which makes one cluster job of each kind the profile has: the prep group (the
# prepared model and the reference σ0), one sim group (the sample's irregularity, its six runs, DAF and
# fits) and one study group (Figs. 4-7 and Table 7), three dependency levels.  The whole small grid adds
# only more jobs of the same groups (4 cluster jobs, 40 workflow jobs: 3-4 min on the Intel machine, more than
# the 5 min it was allowed on the AMD one).
TARGETS = [*(f"results/figures/{stem}.png" for stem in ("fig04_histories", "fig05_longitudinal", "fig06_daf_map",
                                                         "fig07_histogram")),
           "results/tables/table7_management.parquet"]
CLUSTER_GROUPS = {"prep", "sim", "study"}
# Time limits (workflow_helpers.time_limit): the cluster run may take K_SLURM times the session's local
# run of the whole small grid (conftest.small_grid), at least FLOOR_SLURM_S.  Measured on the AMD EPYC machine
# (docs/benchmarks.md, "Slurm"), cluster run / local run: 133.5 / 74.9 s (1.8) with the grid run first, alone;
# 166.9 / 144.5 s (1.2) in the whole suite, the two runs at the same time on the two workers; 208.4 / 204.8 s
# (1.0) with both pinned to one core.  k = 4 is twice the worst ratio; the floor, 300 s, is twice the cluster
# run alone (133.5 s, rounded up), for a fast machine whose local run is short (about 50 s of the cluster run
# are status polls whatever the machine).  A hung cluster run fails after max(300, 4 x the local run) s, at
# most 4 x SMALL_GRID_HANG_S.
K_SLURM = 4.0
FLOOR_SLURM_S = 300.0
# The first status poll after 1 s instead of the profile's 40 s: the test's jobs last seconds, a site's
# minutes.  The plugin waits 10 s longer after each poll that finds no job ended (1, 11, 21 s, ...), so each
# of the three dependency levels still loses 10-30 s to polls.  3 x 1 s stays below slurm.conf's MinJobAge,
# so the plugin keeps squeue (see profiles/slurm/config.yaml).
TEST_OVERRIDES = ["--slurm-init-seconds-before-status-checks", "1", "--slurm-keep-successful-logs"]


def slurm_command(workdir, configfile=None, targets=()):
    """The guide's cluster command (docs/guide/cluster.md) run in ``workdir`` on the small grid (or on
    ``configfile``; False: config.yaml's own grid) for ``targets`` (none: the default target): the profile as a user gets it, plus
    the test's faster status polls."""
    extra = ["--configfile", str(configfile or SMALL)] if configfile is not False else []
    return [SNAKEMAKE, "-s", str(ROOT / "Snakefile"), "--profile", str(ROOT / "profiles" / "slurm"),
            "--directory", str(workdir), *extra, *TEST_OVERRIDES, *targets]


def _unavailable():
    """Why this machine cannot run the cluster, or None."""
    missing = cluster.slurm_installed()
    if missing:
        return f"Slurm is not installed (missing {', '.join(missing)}; apt-get install {cluster.PACKAGES})"
    if os.geteuid() != 0:
        return "the test cluster needs root (it starts munged, slurmctld and slurmd)"
    try:
        import snakemake_executor_plugin_slurm  # noqa: F401
    except ImportError:
        return "snakemake-executor-plugin-slurm is not installed (pip install -r environment.txt)"
    return None


@pytest.fixture(scope="module")
def slurm(tmp_path_factory):
    why = _unavailable()
    if why:
        if REQUIRE:
            pytest.fail(f"VTDAF_REQUIRE_SLURM=1 but {why}", pytrace=False)
        pytest.skip(why)
    c = cluster.Cluster(tmp_path_factory.mktemp("slurm_cluster"))
    try:
        c.start()
        yield c
    finally:
        # whatever happened, including a failed start: end the daemons this fixture started, by pid file
        print(f"stopped {', '.join(c.stop()) or 'nothing'}")


def planned_outputs(workdir, targets):
    """{output file: rule} of every job a dry run of ``targets`` plans in the empty ``workdir`` (the files
    the cluster run must write)."""
    r = snakemake("--directory", str(workdir), "--configfile", str(SMALL), "-n", *targets, timeout=300)
    assert r.returncode == 0, r.stderr[-3000:]
    out, rule = {}, None
    for line in (r.stdout + r.stderr).splitlines():
        m = re.match(r"^(?:local)?rule (\w+):$", line)
        if m:
            rule = m.group(1)
        elif line.startswith("    output: ") and rule:
            out.update((f, rule) for f in line.split(": ", 1)[1].split(", "))
    return out


def test_one_sample_through_every_cluster_group_equals_the_local_run(slurm, tmp_path_factory, worker_id, tmp_path,
                                                                    record_property):
    """The figure sample's runs, DAF and fits and the figures and table of that sample alone, through Slurm:
    one cluster job of each group, every job completed on the cluster, and every file the dry run plans
    byte-identical to the session's local run of the small grid.  The cluster run starts first and the
    local run is awaited (or made) while it goes on: the cluster's jobs wait on status polls most of the time."""
    remote = tmp_path / "slurm"
    planned = planned_outputs(remote, TARGETS)
    # the dry run plans every stage of one sample: the prep, sim and study groups of profiles/slurm
    assert {"model", "reference", "irregularity", "dynamics_monitored", "daf", "fit", "table7",
            "fig07_histogram"} <= set(planned.values()), planned
    speeds = yaml.safe_load(SMALL.read_text())["grid"]["speeds_kmh"]
    runs = sorted(f for f in planned if f.startswith("results/runs/"))
    assert runs == sorted(f"results/runs/v{v:g}_lam0.632_s0.parquet" for v in speeds), runs

    cmd = slurm_command(remote, targets=TARGETS)
    log = tmp_path / "snakemake_slurm.log"  # a file, not a pipe: nothing blocks while the test waits
    t0 = time.monotonic()
    with open(log, "w") as sink:
        proc = subprocess.Popen(cmd, stdout=sink, stderr=subprocess.STDOUT, cwd=ROOT, env=slurm.env)
    try:
        grid = shared_small_grid(tmp_path_factory, worker_id)
        limit = time_limit(grid.wall_s, K_SLURM, FLOOR_SLURM_S)
        try:
            proc.wait(timeout=max(limit - (time.monotonic() - t0), 1.0))
        except subprocess.TimeoutExpired:
            proc.kill()
            pytest.fail(f"`snakemake --profile profiles/slurm …` did not finish within {limit:.0f} s "
                        f"(max({FLOOR_SLURM_S:.0f}, {K_SLURM:g} x the local run's {grid.wall_s:.1f} s)); "
                        f"its last output:\n{log.read_text()[-4000:]}")
    finally:
        if proc.poll() is None:
            proc.kill()
    slurm_s = time.monotonic() - t0
    out = log.read_text()
    jobs = cluster.submitted_job_ids(out)
    squeue = subprocess.run(["squeue", "--states=all", "-h", "-o", "%i %T %j %k"], capture_output=True,
                            text=True, env=slurm.env, timeout=30).stdout
    record_property("timing", f"Slurm test: local small grid (-j2) {grid.wall_s:.1f} s, cluster run of "
                              f"{len(planned)} files in {len(jobs)} cluster jobs {slurm_s:.1f} s "
                              f"(limit {limit:.0f} s = max({FLOOR_SLURM_S:.0f}, {K_SLURM:g} x local)); "
                              f"jobs: {', '.join(f'{j} {w[:40]}' for j, w in sorted(jobs.items()))}")
    assert proc.returncode == 0, f"snakemake on Slurm failed:\n{out[-4000:]}\nsqueue:\n{squeue}\n" \
                                 f"slurmctld.log:\n{cluster._tail(slurm.run_dir / 'slurmctld.log')}"
    assert jobs, f"no 'submitted with SLURM jobid' line in snakemake's output:\n{out[-3000:]}"
    # every job snakemake submitted went through this cluster and completed there
    states = dict(ln.split()[:2] for ln in squeue.splitlines() if ln.strip())
    assert {states.get(str(j)) for j in jobs} == {"COMPLETED"}, squeue
    # the profile's groups bundled the workflow's jobs: one cluster job per group, and nothing else
    groups = sorted(what.split("_")[1] for what in jobs.values() if what.startswith("group_"))
    assert groups == sorted(CLUSTER_GROUPS) and len(jobs) == len(CLUSTER_GROUPS), jobs

    written = {str(p.relative_to(remote)) for p in (remote / "results").rglob("*") if p.is_file()}
    assert set(planned) <= written, sorted(set(planned) - written)
    assert {f for f in written if f.endswith(".parquet")} == {f for f in planned if f.endswith(".parquet")}
    assert sum(f.endswith(".parquet") for f in planned) >= 20
    local = grid.dir
    differ = [f for f in sorted(planned) if (remote / f).read_bytes() != (local / f).read_bytes()]
    if differ:
        import pyarrow.parquet as pq
        same_table = [f for f in differ if f.endswith(".parquet")
                      and pq.read_table(local / f).equals(pq.read_table(remote / f))]
        pytest.fail(f"{len(differ)} of {len(planned)} files differ between the local and the Slurm run, "
                    f"{len(same_table)} of them Parquet that differs only in bytes: {differ[:10]}")
