"""Wall time of a two-parameter calibration on six targets with three seeds on the paper's track (the target:
at most 10 min on 2 cores).

Synthetic targets are made first, by vtdaf itself at known values (``subgrade.stiffness_N_m2`` 15 % above the
default, ``fastener.stiffness_N_m`` 10 % below): the foundation stress, the base's displacement and its
acceleration at the fastener nearest 150 m, at 250 and 350 km/h, λ = 0.632, each the mean of the passages on
seeds 100-102 with 3 % Gaussian noise; the sd stated is that noise with the passage-to-passage scatter of the
three measured passages' mean and of the model's three (a peak at one fastener scatters by 4-26 % from one
passage to the next, far more than the instrument).  ``vtdaf calibrate`` then fits both keys from the
defaults, seeds 0-2, as a child process, once for each ``--jobs`` value (worker processes; 1: the passages one
after another in the process); each run's wall time, evaluations, passages and peak RSS are printed, with the
estimates against the known values, and each run's speed-up over the first with whether its results are the
first's bit for bit.

Run:  python benchmarks/bench_calibration.py [--seeds 3] [--jobs 1 2]
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from machine import machine_line  # noqa: E402

TRUTH = {"subgrade.stiffness_N_m2": 1.7e8 * 1.15, "fastener.stiffness_N_m": 3.75e7 * 0.9}
FREE = ["subgrade.stiffness_N_m2=1e8:3e8", "fastener.stiffness_N_m=2e7:6e7"]
SPECS = [(v, q) for v in (250.0, 350.0) for q in ("stress_peak_kPa", "base_disp_peak_mm", "base_acc_peak_m_s2")]


def make_targets(path: Path) -> None:
    import numpy as np
    import pandas as pd

    from vtdaf.model.params import nested
    from vtdaf.calibration.predictions import predict
    from vtdaf.calibration.targets import Target
    from vtdaf.config import load_config

    template = [Target(i + 2, v, 0.632, None, None, q, 150.0, 0.0, 1.0) for i, (v, q) in enumerate(SPECS)]
    truth = predict(load_config(None, overrides=nested(TRUTH)), template, range(100, 103))
    clean = truth.mean
    rng = np.random.default_rng(2026)
    # a peak at one fastener scatters from passage to passage (another stretch of random profile under the
    # car: 4-26 % here); the sd of a target is what makes it differ from the model's mean over its own three
    # passages: the 3 % instrument noise, the scatter of the mean of the three measured passages and that of
    # the model's three
    passage_var = np.var(truth.per_seed, axis=0, ddof=1)
    sd = np.sqrt((0.03 * clean) ** 2 + 2.0 * passage_var / 3.0)
    value = clean + sd * rng.standard_normal(clean.size)
    pd.DataFrame({"speed_kmh": [t.speed_kmh for t in template], "lam": 0.632, "quantity": [t.quantity for t in template],
                  "position_m": 150.0, "value": value, "sd": sd}).to_csv(path, index=False)


def run_calibrate(targets: Path, seeds: int, jobs: int, cwd: str) -> tuple[dict, float]:
    """``vtdaf calibrate`` on ``targets`` as a child process: its JSON and wall time [s]."""
    cmd = [sys.executable, "-m", "vtdaf", "calibrate", str(targets), "--seeds", str(seeds), "--json",
           "--jobs", str(jobs)]
    for f in FREE:
        cmd += ["--free", f]
    t0 = time.perf_counter()
    proc = subprocess.run(cmd, capture_output=True, cwd=cwd, text=True)
    wall = time.perf_counter() - t0
    if proc.returncode != 0:
        raise SystemExit(f"vtdaf calibrate --jobs {jobs} failed:\n{proc.stderr}")
    return json.loads(proc.stdout), wall


def main() -> None:
    import resource

    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--seeds", type=int, default=3)
    ap.add_argument("--jobs", type=int, nargs="+", default=[1],
                    help="worker processes of each run, e.g. 1 2 (default 1)")
    a = ap.parse_args()
    print(machine_line())
    runs = []
    with tempfile.TemporaryDirectory() as tmp:
        targets = Path(tmp) / "targets.csv"
        t0 = time.perf_counter()
        make_targets(targets)
        print(f"targets made in {time.perf_counter() - t0:.0f} s (6 targets, seeds 100-102)")
        for jobs in a.jobs:
            d, wall = run_calibrate(targets, a.seeds, jobs, tmp)
            # the peak of the largest child so far (a worker's, or the parent's when it runs the passages)
            rss = resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss / 1024.0
            runs.append((jobs, d, wall))
            print(f"vtdaf calibrate --jobs {jobs}, 2 keys, 6 targets, {a.seeds} seeds, paper track: wall {wall:.0f} s "
                  f"({d['evaluations']} evaluations, {d['runs']} passages); largest process so far {rss:.0f} MB "
                  f"(target 600 s)")
            for k, true in TRUTH.items():
                est, se = d["estimates"][k], d["se_total"][k]
                print(f"  {k}: {est:.6g} ± {se:.2g} (truth {true:.4g}: {(est - true) / se:+.2f} se)")
            print(f"  chi2 = {d['chi2']:.3g} on {d['dof']} dof; warnings: {d['warnings'] or 'none'}")
    jobs0, d0, wall0 = runs[0]
    same = ("estimates", "se", "se_total", "chi2", "residuals", "evaluations", "runs")
    for jobs, d, wall in runs[1:]:
        equal = all(d[k] == d0[k] for k in same)
        print(f"--jobs {jobs} against --jobs {jobs0}: {wall0 / wall:.2f}x faster ({wall0:.1f} s -> {wall:.1f} s); "
              f"results {'the same bit for bit' if equal else 'DIFFERENT'} ({', '.join(same)})"
              + ("   (target with --jobs 2: 1.7x)" if jobs == 2 and jobs0 == 1 else ""))


if __name__ == "__main__":
    main()
