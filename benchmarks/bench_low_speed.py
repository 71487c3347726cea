"""Cheaper 5 km/h runs against the explicit runs of the paper grid.

For every lambda of the grid (seed 0) the 5 km/h scenario is run as the workflow runs it
(``workflow_support.scenario_run`` over the stored irregularity table) by one of the low-speed options:

* ``--method quasi_static_track``: the car on a quasi-static track (``solver.low_speed_method``,
  :mod:`vtdaf.model.low_speed`), time step ``solver.low_speed_dt_s`` (or ``--dt``);
* ``--method explicit --dt 1.7e-4 --mass-scaling 0``: the explicit kernel at a longer step
  (``solver.low_speed_explicit_dt_s``);
* ``--method explicit --dt 2.3e-4 --mass-scaling 600``: the same on the mass-scaled track
  (``solver.low_speed_mass_scaling_Hz``, :mod:`vtdaf.model.mass_scaling`).

Its DAF sample is formed as ``workflow/scripts/daf.py`` forms it (``daf_from_tables`` against the stored
quasi-static reference) and compared with the stored explicit run's: the worst |DAF_new - DAF_explicit| over
the fasteners and both bogies, and mu - 1 and beta of the Gumbel fit (paper Eq. 12, ``fit_gumbel_lsq``).  The
acceptance is |dDAF| <= 1e-5 and mu - 1, beta within 5 %.  With ``--against-reference`` the comparison is with
the explicit run at ``solver.dt_s`` without mass scaling (the reference), rerun here for every lambda, instead of
the stored run (which is made at the config's low-speed step).

The stored explicit runs' wall times are read from the workflow's logs (``logs/dynamics/lam*_s0.log``, where
the stage ran two jobs on two cores); ``--rerun-explicit LAM`` reruns one of them here at solver.dt_s, alone.

Run (a finished workflow's results, e.g. a copy of the paper grid):

    python benchmarks/bench_low_speed.py --results results [--method quasi_static_track] [--order 2]
    python benchmarks/bench_low_speed.py --results results --method explicit --dt 1.7e-4 --mass-scaling 0 \
        [--rerun-explicit 0.99]
    python benchmarks/bench_low_speed.py --results results --method explicit --dt 2.3e-4 --mass-scaling 600 \
        --against-reference
    python benchmarks/bench_low_speed.py --dt-study      # the quasi-static track's time step, on a short track
"""

from __future__ import annotations

import argparse
import re
import time
from pathlib import Path

import numpy as np
import pandas as pd

from vtdaf import io, tables
from vtdaf import workflow_support as ws
from vtdaf.config import load_config
from vtdaf.model.scenario import peaks_table
from vtdaf.model.simulate import build_model, run_dynamic, run_quasi_static_track
from vtdaf.stats.extremes import fit_gumbel_lsq
from vtdaf.model import naming

LAMS = (0.0, 0.1, 0.25, 0.5, 0.6, 0.632, 0.7, 0.75, 0.8, 0.9, 0.95, 0.99)
V_KMH = 5.0


def explicit_wall_from_log(results: Path, lam: float) -> float | None:
    """The 5 km/h run's wall time [s] in the workflow's dynamics log of this lambda, if it is there."""
    log = results.parent / "logs" / "dynamics" / f"lam{naming.number_name(lam)}_s0.log"
    if not log.exists():
        return None
    m = re.search(rf"{re.escape(naming.scenario_id(V_KMH, lam, 0))}: ([0-9.]+) s", log.read_text())
    return float(m.group(1)) if m else None


def compare(results: Path, method: str, order: int, dt_s: float | None, mass_scaling_hz: float | None = None,
            against_reference: bool = False) -> None:
    if method == "quasi_static_track":
        solver = {"low_speed_method": method, **({"low_speed_dt_s": dt_s} if dt_s else {})}
    else:
        solver = {"low_speed_method": method, **({"low_speed_explicit_dt_s": dt_s} if dt_s else {})}
    if mass_scaling_hz is not None:
        solver["low_speed_mass_scaling_Hz"] = mass_scaling_hz
    cfg = load_config(overrides={"solver": solver})
    ref_model = None
    if against_reference:  # the explicit run at solver.dt_s on the track as it is
        ref_model = build_model(load_config(overrides={"solver": {
            "low_speed_method": "explicit", "low_speed_explicit_dt_s": 0.0, "low_speed_mass_scaling_Hz": 0.0}}))
    t0 = time.perf_counter()
    model = build_model(cfg)
    t_build = time.perf_counter() - t0
    reference = io.read_table(results / "reference" / "quasi_static.parquet")
    what = (f"quasi-static track, order {order}, dt = {cfg.solver.low_speed_dt_s:g} s" if method == "quasi_static_track"
            else f"explicit, dt = {cfg.solver.low_speed_explicit_dt_s:g} s, mass scaling above "
                 f"{cfg.solver.low_speed_mass_scaling_Hz:g} Hz (0: none)")
    print(f"model build {t_build:.1f} s; {what}; against "
          + ("the explicit run at solver.dt_s, rerun here" if against_reference else f"the stored runs of {results}"))
    print(f"{'lambda':>7} {'max|dDAF|':>10} {'mean dDAF':>10} {'mu-1 expl':>10} {'mu-1 new':>10} {'d(mu-1)':>8} "
          f"{'beta expl':>10} {'beta new':>10} {'dbeta':>7} {'wall new':>8} {'wall expl':>9}")
    worst = {"daf": 0.0, "mu": 0.0, "beta": 0.0}
    walls = []
    for lam in LAMS:
        name = naming.scenario_id(V_KMH, lam, 0)
        profile = io.read_table(results / "irregularity" / f"lam{naming.number_name(lam)}_s0.parquet",
                                tables.IRREGULARITY_PROFILE)
        w_exp = explicit_wall_from_log(results, lam)
        if ref_model is None:
            ref_daf = io.read_table(results / "daf" / f"{name}.parquet", tables.DAF)
        else:
            t0 = time.perf_counter()
            ref_peaks, _, _ = ws.scenario_run(V_KMH, lam, 0, profile["x_m"].to_numpy(), profile["eta_m"].to_numpy(),
                                              ref_model.cfg, model=ref_model)
            w_exp = time.perf_counter() - t0
            ref_daf = ws.daf_from_tables(pd.DataFrame(ref_peaks), reference, V_KMH, lam, 0, sigma0=cfg.daf.sigma0)
        t0 = time.perf_counter()
        if method == "explicit" and lam == LAMS[0]:
            run_dynamic(model, V_KMH, profile["eta_m"].to_numpy(), cfg.irregularity.dx_m, run_length_m=1.0)  # JIT
        if order == 2 or method == "explicit":
            # the workflow's own path (its dynamics job), on the model built here
            peaks, _, _ = ws.scenario_run(V_KMH, lam, 0, profile["x_m"].to_numpy(), profile["eta_m"].to_numpy(),
                                          model.cfg, model=model)
            peaks = pd.DataFrame(peaks)
        else:
            run = run_quasi_static_track(model, V_KMH, profile["eta_m"].to_numpy(), cfg.irregularity.dx_m,
                                         order=order)
            peaks = peaks_table(model, run, V_KMH, lam, 0)
        wall = time.perf_counter() - t0
        walls.append(wall)
        daf = ws.daf_from_tables(peaks, reference, V_KMH, lam, 0, sigma0=cfg.daf.sigma0)
        same = np.array_equal(daf["fastener"], ref_daf["fastener"]) and np.array_equal(daf["bogie"], ref_daf["bogie"])
        if not same:
            raise SystemExit(f"{name}: the DAF samples cover different fasteners")
        d_new, d_ref = daf["daf"].to_numpy(), ref_daf["daf"].to_numpy()
        f_new, f_ref = fit_gumbel_lsq(d_new), fit_gumbel_lsq(d_ref)
        dd = np.max(np.abs(d_new - d_ref))
        dmu = 100 * ((f_new.mu - 1) - (f_ref.mu - 1)) / (f_ref.mu - 1)
        dbeta = 100 * (f_new.beta - f_ref.beta) / f_ref.beta
        worst["daf"] = max(worst["daf"], dd)
        worst["mu"] = max(worst["mu"], abs(dmu))
        worst["beta"] = max(worst["beta"], abs(dbeta))
        print(f"{lam:7.3f} {dd:10.2e} {np.mean(d_new - d_ref):10.2e} {f_ref.mu - 1:10.3e} {f_new.mu - 1:10.3e} "
              f"{dmu:7.1f}% {f_ref.beta:10.3e} {f_new.beta:10.3e} {dbeta:6.1f}% {wall:7.2f}s "
              + (f"{w_exp:8.1f}s" if w_exp is not None else "       -"))
    ok = worst["daf"] <= 1e-5 and worst["mu"] <= 5 and worst["beta"] <= 5
    print(f"worst: |dDAF| {worst['daf']:.2e} (target 1e-5), |d(mu-1)| {worst['mu']:.1f} %, |dbeta| "
          f"{worst['beta']:.1f} % (targets 5 %): {'PASS' if ok else 'FAIL'}")
    print(f"wall per 5 km/h run: median {np.median(walls):.2f} s"
          + (" (the first includes the model's speed-independent coefficients)" if method != "explicit" else ""))


def rerun_explicit(results: Path, lam: float) -> None:
    cfg = load_config()
    model = build_model(cfg)
    profile = io.read_table(results / "irregularity" / f"lam{naming.number_name(lam)}_s0.parquet",
                            tables.IRREGULARITY_PROFILE)
    eta = profile["eta_m"].to_numpy()
    run_dynamic(model, V_KMH, eta, cfg.irregularity.dx_m, run_length_m=1.0, method="explicit")  # JIT / cache load
    t0 = time.perf_counter()
    run = run_dynamic(model, V_KMH, eta, cfg.irregularity.dx_m, method="explicit")
    wall = time.perf_counter() - t0
    stored = io.read_table(results / "runs" / f"{naming.scenario_id(V_KMH, lam, 0)}.parquet", tables.PEAKS)
    same = (np.array_equal(stored["peak_front_Pa"].to_numpy(), run.peak_front_Pa)
            and np.array_equal(stored["peak_rear_Pa"].to_numpy(), run.peak_rear_Pa))
    print(f"explicit rerun, lambda {lam:g}: {run.n_steps} steps, {wall:.1f} s ({run.wall_s / run.n_steps * 1e6:.1f} "
          f"us/step), peaks {'identical to' if same else 'DIFFERENT from'} the stored run")


def dt_study() -> None:
    """The quasi-static track's time step on a short track (9 slabs, 30 m run, 15 DAF fasteners): the DAF
    at each step against the finest, on the smooth rail and on the lambda = 0.99 profile, and against
    the explicit run (dt = 1e-4 s)."""
    from vtdaf.model.scenario import irregularity
    from vtdaf.model.simulate import quasi_static_reference

    cfg = load_config(overrides={"track": {"n_slabs": 9}, "solver": {
        "start_offset_m": 20.5, "run_length_m": 30.0, "low_speed_explicit_dt_s": 0.0, "low_speed_mass_scaling_Hz": 0.0}})
    model = build_model(cfg)
    qs = quasi_static_reference(model)
    idx = model.daf_fasteners()

    def daf(r):
        return np.concatenate([r.peak_front_Pa[idx] / qs.peak_front_Pa[idx],
                               r.peak_rear_Pa[idx] / qs.peak_rear_Pa[idx]])

    steps = (4e-3, 2e-3, 1e-3, 5e-4, 2.5e-4, 1.25e-4)
    for lam in (0.0, 0.99):
        _, eta = irregularity(cfg, model.track.length_m, lam, 0)
        ref = daf(run_dynamic(model, V_KMH, eta, cfg.irregularity.dx_m, method="explicit"))
        runs = {dt: daf(run_quasi_static_track(model, V_KMH, eta, cfg.irregularity.dx_m, dt_s=dt)) for dt in steps}
        for dt in steps:
            print(f"lambda {lam:g}, dt {dt:g} s: max|DAF - DAF(dt = {steps[-1]:g} s)| "
                  f"{np.max(np.abs(runs[dt] - runs[steps[-1]])):.2e}, max|DAF - DAF_explicit| "
                  f"{np.max(np.abs(runs[dt] - ref)):.2e}")


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--results", type=Path, default=Path("results"), help="a finished workflow's results directory")
    ap.add_argument("--method", default="quasi_static_track", choices=("quasi_static_track", "explicit"))
    ap.add_argument("--order", type=int, default=2, choices=(0, 1, 2),
                    help="order of the quasi-static track's expansion (LS1)")
    ap.add_argument("--dt", type=float, default=None,
                    help="time step [s] (default the config's solver.low_speed_dt_s, or solver.low_speed_explicit_dt_s "
                         "for --method explicit)")
    ap.add_argument("--mass-scaling", type=float, default=None, metavar="HZ",
                    help="solver.low_speed_mass_scaling_Hz of the new runs (default: the config's)")
    ap.add_argument("--against-reference", action="store_true",
                    help="compare with the explicit runs at solver.dt_s without mass scaling, rerun here")
    ap.add_argument("--rerun-explicit", type=float, default=None, metavar="LAM",
                    help="rerun the explicit 5 km/h run of this lambda and time it")
    ap.add_argument("--dt-study", action="store_true", help="the time-step study on a short track instead")
    args = ap.parse_args()
    if args.dt_study:
        dt_study()
        return
    compare(args.results, args.method, args.order, args.dt, args.mass_scaling, args.against_reference)
    if args.rerun_explicit is not None:
        rerun_explicit(args.results, args.rerun_explicit)


if __name__ == "__main__":
    main()
