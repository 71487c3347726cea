"""Snakemake's scheduling rounds on a local run: one per finished job once the workflow's ``onstart`` drops the
default job rate limiter (vtdaf.workflow_scheduler.drop_default_rate_limiter), against Snakemake's own count with
the limiter kept, on a workflow of eight independent jobs written here (not the project's)."""

import re
import subprocess
import sys
import types
from pathlib import Path

import pytest

from vtdaf import workflow_scheduler

SNAKEMAKE = str(Path(sys.executable).with_name("snakemake"))
N_JOBS = 8

SNAKEFILE = f"""
from pathlib import Path

from vtdaf import workflow_scheduler

rule all:
    input: expand("out/{{i}}.txt", i=range({N_JOBS}))

rule one:
    output: "out/{{i}}.txt"
    shell: "sleep 0.4 && echo {{wildcards.i}} > {{output}}"

onstart:
    dropped = workflow_scheduler.drop_default_rate_limiter(workflow) if config["drop"] else False
    Path("dropped.txt").write_text(str(dropped))
"""


def _rounds(tmp_path, name, *extra):
    work = tmp_path / name
    work.mkdir()
    (work / "Snakefile").write_text(SNAKEFILE)
    res = subprocess.run([SNAKEMAKE, "-j1", "--verbose", "--scheduler", "greedy", *extra], cwd=work,
                         capture_output=True, text=True, timeout=120)
    assert res.returncode == 0, res.stderr[-3000:]
    assert len(list((work / "out").glob("*.txt"))) == N_JOBS
    # Snakemake logs the number of ready jobs once in every round that has any
    rounds = len(re.findall(r"^Ready jobs: \d+$", res.stderr + res.stdout, flags=re.M))
    return rounds, (work / "dropped.txt").read_text()


@pytest.mark.workflow
def test_a_local_run_schedules_once_per_finished_job_without_the_default_limiter(tmp_path):
    rounds_kept, dropped_kept = _rounds(tmp_path, "kept", "--config", "drop=0")
    rounds_dropped, dropped = _rounds(tmp_path, "dropped", "--config", "drop=1")
    rounds_chosen, dropped_chosen = _rounds(tmp_path, "chosen", "--config", "drop=1",
                                            "--max-jobs-per-timespan", "50/1s")
    assert (dropped_kept, dropped, dropped_chosen) == ("False", "True", "False")
    # one round per job started, the eight and `all` (the round after the last has no ready job, logs nothing)
    assert rounds_dropped == N_JOBS + 1, rounds_dropped
    # with the limiter, the timers' rounds come on top and grow with the jobs finished (measured: 17 and 17
    # against 9, on the AMD EPYC)
    assert rounds_kept >= N_JOBS + 5, rounds_kept
    assert rounds_chosen >= N_JOBS + 5, rounds_chosen


def _workflow(local, max_jobs=100, timespan=1):
    limiter = types.SimpleNamespace(max_jobs=max_jobs, timespan=timespan)
    return types.SimpleNamespace(local_exec=local, scheduler=types.SimpleNamespace(job_rate_limiter=limiter))


@pytest.mark.parametrize("local, max_jobs, timespan, dropped", [
    (True, 100, 1, True),    # Snakemake's default on one machine
    (False, 100, 1, False),  # a cluster run keeps it
    (True, 100, 60, False),  # a limit the user chose
    (True, 20, 1, False),
])
def test_only_the_default_limiter_of_a_local_run_is_dropped(local, max_jobs, timespan, dropped):
    wf = _workflow(local, max_jobs, timespan)
    assert workflow_scheduler.drop_default_rate_limiter(wf) is dropped
    assert (wf.scheduler.job_rate_limiter is None) is dropped


def test_no_scheduler_or_no_limiter_is_left_alone():
    assert workflow_scheduler.drop_default_rate_limiter(types.SimpleNamespace(local_exec=True)) is False
    wf = types.SimpleNamespace(local_exec=True, scheduler=types.SimpleNamespace(job_rate_limiter=None))
    assert workflow_scheduler.drop_default_rate_limiter(wf) is False
