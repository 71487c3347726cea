"""The paper's grid from a fresh copy of the repository, and where its time goes.

Copies the committed tree (``git archive HEAD``) into a temporary directory, runs ``snakemake -j2`` there with
an empty numba cache (``NUMBA_CACHE_DIR``), then ``snakemake --report``, and prints:

* the wall time of the grid and of the report;
* per rule: jobs, summed job wall time, median job wall time, and the CPU time and peak RSS where the rule
  keeps a Snakemake benchmark file;
* the start-up of a job: a fresh interpreter that makes a dynamics script's imports and ends, and, with the
  warm job server (``vtdaf.job_server``, on unless ``VTDAF_JOB_SERVER=off``), the interpreter that
  forwards a job to it;
* with the job server: how many jobs ran in its forks, and their own CPU time per script from its log
  (Snakemake's benchmark files then hold the CPU time and RSS of the waiting process, not of the job);
* the CPU of Snakemake's main process itself (its scheduler, not the jobs);
* idle: core-seconds the two cores spent waiting (2 × grid wall − summed job wall).

Run:  python benchmarks/bench_grid.py [--cores 2] [--keep DIR] [--config-override KEY=VALUE ...]
"""

from __future__ import annotations

import argparse
import csv
import datetime as dt
import os
import re
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from collections import defaultdict
from pathlib import Path

from machine import machine_line  # benchmarks/machine.py

ROOT = Path(__file__).resolve().parents[1]
SNAKEMAKE = str(Path(sys.executable).with_name("snakemake"))
STAMP = re.compile(r"^\[(\w{3} \w{3} +\d+ \d\d:\d\d:\d\d \d{4})\]$")


def _parse_log(text: str) -> dict[int, dict]:
    """Job id -> {rule, start, end} [datetime] from a Snakemake log (start: the stamp before 'rule X:')."""
    jobs: dict[int, dict] = {}
    stamp = None
    pending = None
    for line in text.splitlines():
        m = STAMP.match(line.strip())
        if m:
            stamp = dt.datetime.strptime(m.group(1), "%a %b %d %H:%M:%S %Y")
            continue
        m = re.match(r"^(?:local)?rule (\w+):$", line.strip())
        if m:
            pending = {"rule": m.group(1), "start": stamp}
            continue
        m = re.match(r"^jobid: (\d+)$", line.strip())
        if m and pending is not None:
            jobs[int(m.group(1))] = pending
            pending = None
            continue
        m = re.match(r"^Finished jobid: (\d+) \(Rule: (\w+)\)$", line.strip())
        if m and int(m.group(1)) in jobs:
            jobs[int(m.group(1))]["end"] = stamp
    return {k: j for k, j in jobs.items() if "end" in j and j["rule"] != "all"}


def _benchmark_files(workdir: Path) -> dict[str, list[dict]]:
    out = defaultdict(list)
    for tsv in (workdir / "benchmarks" / "out").rglob("*.tsv"):
        with open(tsv) as fh:
            for row in csv.DictReader(fh, delimiter="\t"):
                out[tsv.parent.name].append(row)
    return out


#: What a dynamics job's own interpreter imports (workflow/scripts/dynamics.py: the prepared model's run, no
#: model build), its objects frozen at the end as the script's are.
DYNAMICS_IMPORTS = ("from vtdaf import workflow_support, io, tables; from vtdaf.model import prepared, naming; "
                    "from vtdaf.process_exit import freeze_objects_at_exit; freeze_objects_at_exit()")
#: What the interpreter of a job forwarded to the job server imports itself: Snakemake's script preamble and
#: the script's first line.
FORWARDING_IMPORTS = ("import pickle; from snakemake.logging import logger; "
                      "from snakemake.iocontainers import Snakemake; import snakemake.script; "
                      "from vtdaf import workflow_support")


def _interpreter_seconds(code: str, env: dict, repeat: int = 3) -> float:
    """Median wall time of a fresh interpreter that runs ``code`` and ends [s]."""
    runs = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        subprocess.run([sys.executable, "-c", code], env=env, check=True, capture_output=True)
        runs.append(time.perf_counter() - t0)
    return statistics.median(runs)


SERVED = re.compile(r"tmp\w+\.(?P<script>\w+)\.py: pid \d+, status (?P<status>\d+), (?P<wall>[\d.]+) s wall, "
                    r"(?P<cpu>[\d.]+) s CPU, max RSS (?P<rss>\d+) MB")


def _served_jobs(workdir: Path) -> dict[str, list[float]]:
    """CPU time [s] of every job the job server ran, per script, from ``logs/job_server.log``."""
    out = defaultdict(list)
    log = workdir / "logs" / "job_server.log"
    for m in SERVED.finditer(log.read_text() if log.exists() else ""):
        out[m["script"]].append(float(m["cpu"]))
    return out


def _run_watching_cpu(cmd, **kwargs):
    """``subprocess.run(cmd, capture_output=True, text=True)``, and the CPU (user, system) [s] the process used
    itself, without its children (the jobs), read every 0.5 s until it ends."""
    import psutil

    with tempfile.TemporaryFile("w+") as out, tempfile.TemporaryFile("w+") as err:
        p = subprocess.Popen(cmd, stdout=out, stderr=err, text=True, **kwargs)
        proc, cpu = psutil.Process(p.pid), (0.0, 0.0)
        while p.poll() is None:
            try:
                t = proc.cpu_times()
                cpu = (t.user, t.system)
            except psutil.Error:  # it ended between poll() and cpu_times()
                pass
            time.sleep(0.5)
        out.seek(0)
        err.seek(0)
        return subprocess.CompletedProcess(cmd, p.returncode, out.read(), err.read()), cpu


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--cores", type=int, default=2)
    ap.add_argument("--keep", help="run in this (new) directory and keep it")
    ap.add_argument("--config-override", action="append", default=[], metavar="KEY=VALUE",
                    help="passed to snakemake --config, e.g. realisations=10")
    args = ap.parse_args()
    work = Path(args.keep) if args.keep else Path(tempfile.mkdtemp(prefix="vtdaf-grid-"))
    work.mkdir(parents=True, exist_ok=True)
    archive = subprocess.run(["git", "-C", str(ROOT), "archive", "HEAD"], capture_output=True, check=True).stdout
    subprocess.run(["tar", "-x", "-C", str(work)], input=archive, check=True)
    env = dict(os.environ, NUMBA_CACHE_DIR=str(work / ".numba-cache"), PYTHONPATH=str(work / "src"))
    cmd = [SNAKEMAKE, f"-j{args.cores}"]
    if args.config_override:
        cmd += ["--config", *args.config_override]
    t0 = time.perf_counter()
    r, main_cpu = _run_watching_cpu(cmd, cwd=work, env=env)
    grid_s = time.perf_counter() - t0
    if r.returncode != 0:
        print(r.stderr[-3000:], file=sys.stderr)
        return 1
    t0 = time.perf_counter()
    rep = subprocess.run([SNAKEMAKE, "--report", "results/report.html"], cwd=work, env=env, capture_output=True,
                         text=True)
    report_s = time.perf_counter() - t0
    jobs = _parse_log(r.stderr + r.stdout)
    by_rule = defaultdict(list)
    for j in jobs.values():
        by_rule[j["rule"]].append((j["end"] - j["start"]).total_seconds())
    bench = _benchmark_files(work)
    imports = _interpreter_seconds(DYNAMICS_IMPORTS, env)

    print(f"{machine_line()}; tree {work}")
    print(f"grid: snakemake -j{args.cores} {' '.join(args.config_override)} from an empty results/ and numba "
          f"cache: {grid_s:.0f} s wall; snakemake --report: {report_s:.0f} s"
          f"{'' if rep.returncode == 0 else ' (failed)'}")
    print(f"{'rule':<24}{'jobs':>5}{'sum wall s':>12}{'median s':>10}{'sum CPU s':>11}{'max RSS MB':>12}")
    total = 0.0
    for rule, walls in sorted(by_rule.items(), key=lambda kv: -sum(kv[1])):
        total += sum(walls)
        rows = bench.get(rule, [])
        cpu = f"{sum(float(x['cpu_time']) for x in rows):.0f}" if rows else "-"
        rss = f"{max(float(x['max_rss']) for x in rows):.0f}" if rows else "-"
        print(f"{rule:<24}{len(walls):>5}{sum(walls):>12.0f}{statistics.median(walls):>10.1f}{cpu:>11}{rss:>12}")
    n_jobs = sum(len(w) for w in by_rule.values())
    print(f"{'all jobs':<24}{n_jobs:>5}{total:>12.0f}")
    print(f"start-up: a fresh interpreter with a dynamics job's imports takes {imports:.2f} s to start and end; "
          f"x {n_jobs} jobs = {imports * n_jobs:.0f} job-seconds "
          f"({100 * imports * n_jobs / max(total, 1e-9):.0f} % of the job time)")
    served = _served_jobs(work)
    if served:
        n_served = sum(len(v) for v in served.values())
        top = sorted(served.items(), key=lambda kv: -sum(kv[1]))[:4]
        print(f"job server: {n_served} of {n_jobs} jobs ran in its forks; a forwarding interpreter takes "
              f"{_interpreter_seconds(FORWARDING_IMPORTS, env):.2f} s to start and end; the jobs' own CPU: "
              + ", ".join(f"{k}.py {sum(v):.0f} s" for k, v in top)
              + f", all {sum(sum(v) for v in served.values()):.0f} s (the CPU and RSS columns above are then "
              "the waiting processes')")
    print(f"snakemake itself (its main process, not the jobs): {main_cpu[0]:.0f} s user + {main_cpu[1]:.0f} s "
          f"system CPU")
    idle = args.cores * grid_s - total
    print(f"idle: {idle:.0f} core-seconds of {args.cores * grid_s:.0f} ({100 * idle / (args.cores * grid_s):.0f} %; "
          f"job times are whole seconds from the log)")
    if not args.keep:
        shutil.rmtree(work, ignore_errors=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
