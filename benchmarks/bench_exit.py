"""What a process's end costs, with and without its objects frozen first (vtdaf.process_exit).

Runs ``vtdaf scenario --speed 400 --lam 0.632 --json`` (the prepared model from the cache, which the first,
untimed, run fills) as a child process, alternately as the command runs it (the objects frozen at exit) and
with the freeze switched off, and prints for each the median and range of the command's wall time and of its
end: from the moment ``main`` returned (the child prints the clock) to the child's exit as the parent sees it.

Run:  python benchmarks/bench_exit.py [--repeat 9]
"""

from __future__ import annotations

import argparse
import statistics
import subprocess
import sys
import time

from machine import machine_line  # benchmarks/machine.py

ARGS = ["scenario", "--speed", "400", "--lam", "0.632", "--json"]
CHILD = """
import sys, time
import vtdaf.process_exit as pe
if {off}:
    pe.freeze_objects_at_exit = lambda: None
from vtdaf.cli import main
rc = main({args!r})
sys.stdout.flush()
print("returned", time.time(), file=sys.stderr, flush=True)
sys.exit(rc)
"""


def run(off: bool) -> tuple[float, float]:
    """(wall [s], end [s]) of one child."""
    t0 = time.time()
    r = subprocess.run([sys.executable, "-c", CHILD.format(off=off, args=ARGS)], capture_output=True, text=True)
    t1 = time.time()
    if r.returncode != 0:
        raise SystemExit(r.stderr)
    returned = float(next(line for line in r.stderr.splitlines() if line.startswith("returned")).split()[1])
    return t1 - t0, t1 - returned


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--repeat", type=int, default=9)
    a = ap.parse_args()
    print(machine_line())
    run(False)  # fills the model cache and numba's
    got = {False: [], True: []}
    for _ in range(a.repeat):
        for off in (False, True):  # alternated, so that the machine's drift falls on both alike
            got[off].append(run(off))
    for off, label in ((True, "teardown as Python does it"), (False, "objects frozen at exit (the command)")):
        walls, ends = zip(*got[off])
        print(f"vtdaf {' '.join(ARGS)}, {label}: wall median {statistics.median(walls):.2f} s "
              f"({min(walls):.2f}-{max(walls):.2f}), end median {statistics.median(ends):.3f} s "
              f"({min(ends):.3f}-{max(ends):.3f}); {a.repeat} runs")


if __name__ == "__main__":
    main()
