"""Peak RSS and wall time of single workflow jobs on a finished result tree, this tree against a git revision,
their outputs compared byte for byte (the target: every job <= 300 MB).

For each of the two trees (this work tree and ``--against REV``, the latter from ``git archive``), the inputs
of the targets are copied from ``--results`` (a finished run of the same config: its histories and run peaks)
into a scratch directory, and Snakemake makes the targets there with only the figure and diagnosis rules
allowed (``--allowed-rules``: nothing upstream reruns), keeping the scripts it ran.  Each kept script is then
run again ``--repeat`` times under ``/usr/bin/time`` (the two trees alternately), which gives its peak RSS
(``ru_maxrss``: the Python process, the Snakemake preamble included) and wall time.  Every output of the
targets is compared byte for byte between the trees and with ``--results``.

``OPENBLAS_NUM_THREADS`` is set to ``--blas-threads`` for every run: the model's matrices (and so the last bits
of the quasi-static stress) depend on how many threads OpenBLAS splits a product into, so the two trees are
compared under the same setting.

Run:  python benchmarks/bench_job_rss.py --results /path/to/results --against main [--repeat 3] [--keep DIR]
"""

from __future__ import annotations

import argparse
import os
import re
import shutil
import statistics
import subprocess
import sys
import tempfile
from pathlib import Path

from vtdaf import tables

ROOT = Path(__file__).resolve().parents[1]
SNAKEMAKE = str(Path(sys.executable).with_name("snakemake"))
#: Fig. 5 and the frequency diagnosis: the two jobs that peaked above 300 MB on the paper's grid.
TARGETS = ["results/figures/fig05_longitudinal.png", "results/figures/diagnosis.png",
           *(t.under() for t in (tables.DIAGNOSIS_TRANSFER, tables.DIAGNOSIS_SPECTRA, tables.DIAGNOSIS_FREQUENCIES))]
#: The rules that may make them in either tree (the diagnosis was one job before it was three).
RULES = ["fig05_longitudinal", "diagnosis", "diagnosis_spectra", "fig_diagnosis"]
#: What the targets read from the finished tree.
INPUT_DIRS = ["histories", "runs"]


def _tree(against: str, work: Path) -> Path:
    """The committed tree of revision ``against`` unpacked under ``work``."""
    out = work / "tree_ref"
    out.mkdir(parents=True)
    archive = subprocess.run(["git", "-C", str(ROOT), "archive", against], capture_output=True, check=True).stdout
    subprocess.run(["tar", "-x", "-C", str(out)], input=archive, check=True)
    return out


def _make(tree: Path, results: Path, workdir: Path, env: dict) -> list[Path]:
    """Copy the inputs, make the targets with ``tree``'s workflow in ``workdir``; return the kept scripts."""
    for d in INPUT_DIRS:
        shutil.copytree(results / d, workdir / "results" / d)  # mtimes kept: older than the new outputs
    env = dict(env, PYTHONPATH=str(tree / "src"))
    cmd = [SNAKEMAKE, "-s", str(tree / "Snakefile"), "-d", str(workdir), "-j1", "--rerun-triggers", "mtime",
           "--skip-script-cleanup", "--allowed-rules", *RULES, "--", *TARGETS]
    r = subprocess.run(cmd, cwd=workdir, env=env, capture_output=True, text=True)
    if r.returncode != 0:
        raise SystemExit(f"snakemake failed in {workdir}:\n{r.stderr[-3000:]}")
    return sorted((workdir / ".snakemake" / "scripts").glob("*.py"))


def _time(script: Path, workdir: Path, tree: Path, env: dict) -> tuple[int, float]:
    """(peak RSS [kB], wall [s]) of one run of a kept Snakemake script."""
    r = subprocess.run(["/usr/bin/time", "-f", "@@ %M %e", sys.executable, str(script)], cwd=workdir,
                       env=dict(env, PYTHONPATH=str(tree / "src")), capture_output=True, text=True)
    if r.returncode != 0:
        raise SystemExit(f"{script.name} failed:\n{r.stderr[-3000:]}")
    m = re.search(r"^@@ (\d+) ([\d.]+)$", r.stderr, flags=re.M)
    return int(m.group(1)), float(m.group(2))


def _outputs(workdir: Path) -> dict[str, bytes]:
    return {t: (workdir / t).read_bytes() for t in TARGETS}


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--results", required=True, type=Path, help="a finished run's results/ (read only)")
    ap.add_argument("--against", default="main", help="git revision to compare with (default: main)")
    ap.add_argument("--repeat", type=int, default=3, help="timed runs of each script (default 3)")
    ap.add_argument("--blas-threads", default="1", help="OPENBLAS_NUM_THREADS of every run (default 1)")
    ap.add_argument("--keep", type=Path, help="work in this (new) directory and keep it")
    args = ap.parse_args()
    work = args.keep or Path(tempfile.mkdtemp(prefix="vtdaf-rss-"))
    work.mkdir(parents=True, exist_ok=True)
    env = dict(os.environ, OPENBLAS_NUM_THREADS=args.blas_threads)
    trees = {"ref": _tree(args.against, work), "new": ROOT}
    scripts, outputs = {}, {}
    for label, tree in trees.items():
        d = work / f"run_{label}"
        scripts[label] = _make(tree, args.results.resolve(), d, env)
        outputs[label] = _outputs(d)
    # kept scripts are named tmpXXXXXXXX.<script>.py
    timings = {(label, s.name.split(".", 1)[1]): [] for label in trees
               for s in sorted(scripts[label], key=lambda p: p.name.split(".", 1)[1])}
    for _ in range(args.repeat):
        for label, tree in trees.items():
            for s in scripts[label]:
                timings[label, s.name.split(".", 1)[1]].append(_time(s, work / f"run_{label}", tree, env))
    # the timed reruns rewrite the outputs: they must still be the bytes of the Snakemake run
    for label in trees:
        assert _outputs(work / f"run_{label}") == outputs[label], f"{label}: a rerun wrote other bytes"

    print(f"OPENBLAS_NUM_THREADS={args.blas_threads}; {args.repeat} timed runs of each script; ref = {args.against}, "
          f"new = {ROOT}; inputs from {args.results}")
    print(f"{'tree':<5}{'script':<28}{'peak RSS MB (min-max)':>24}{'wall s (median)':>17}")
    for (label, name), runs in timings.items():
        rss = [r / 1024 for r, _ in runs]
        print(f"{label:<5}{name:<28}{min(rss):>15.0f} - {max(rss):<6.0f}{statistics.median(w for _, w in runs):>17.2f}")
    stored = {t: args.results / t.removeprefix("results/") for t in TARGETS}
    ok = True
    for t in TARGETS:
        same = outputs["ref"][t] == outputs["new"][t]
        as_stored = stored[t].exists() and stored[t].read_bytes() == outputs["new"][t]
        ok &= same
        print(f"{t:<48} ref == new: {same}   new == {args.results.name}/: {as_stored}")
    if not args.keep:
        shutil.rmtree(work, ignore_errors=True)
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
