"""Speed and memory of one scenario on the paper's 306.18 m track.

Prints microseconds per step and wall seconds of the time stepping of one 400 km/h run (after JIT
warm-up), the wall time of the exact quasi-static reference, of model building, and the peak resident
memory of the process.  Run:  python benchmarks/bench_scenario.py [--repeat 5]
"""

import argparse
import resource
import time

import numpy as np

from vtdaf.config import load_config
from vtdaf.model.scenario import irregularity
from vtdaf.model.simulate import build_model, quasi_static_reference, run_dynamic

from machine import machine_line  # benchmarks/machine.py


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--repeat", type=int, default=5)
    ap.add_argument("--speed", type=float, default=400.0)
    args = ap.parse_args()
    cfg = load_config()
    t0 = time.perf_counter()
    model = build_model(cfg)
    t_build = time.perf_counter() - t0
    _, eta = irregularity(cfg, model.track.length_m, 0.632, 0)
    t0 = time.perf_counter()
    model.stability()
    t_stab = time.perf_counter() - t0
    run_dynamic(model, args.speed, eta, cfg.irregularity.dx_m, run_length_m=2.0)  # JIT warm-up / cache load
    # with the config's monitored histories (what vtdaf scenario and the workflow's monitored runs record) and
    # without any, alternated so that the machine's drift falls on both alike
    walls, bare = [], []
    for _ in range(args.repeat):
        r = run_dynamic(model, args.speed, eta, cfg.irregularity.dx_m)
        walls.append(r.wall_s)
        bare.append(run_dynamic(model, args.speed, eta, cfg.irregularity.dx_m, monitored=[]).wall_s)
    best = min(walls)
    qs_walls = []
    for _ in range(3):
        qs_walls.append(quasi_static_reference(model).wall_s)
    rss_mb = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0
    print(machine_line())
    print(f"track: {model.track.length_m:.2f} m, {model.track.n_dst} fasteners, {model.system.n_dof} track DOF, "
          f"dt = {r.dt_s:g} s (limit {model.stability().dt_max_s:.3g} s)")
    print(f"scenario {args.speed:g} km/h: {r.n_steps} steps, best {best:.3f} s, median {np.median(walls):.3f} s, "
          f"{best / r.n_steps * 1e6:.1f} us/step (best of {args.repeat}), recording the monitored histories "
          f"({r.history.shape[0]} rows x {r.history.shape[1]} columns)")
    print(f"  without histories: {min(bare) / r.n_steps * 1e6:.1f} us/step; the histories cost "
          f"{100 * (best / min(bare) - 1):+.1f} %")
    print(f"quasi-static reference: {min(qs_walls):.3f} s")
    print(f"model build: {t_build:.2f} s, stability check: {t_stab:.2f} s")
    print(f"peak RSS: {rss_mb:.0f} MB")


if __name__ == "__main__":
    main()
