"""Completed recording-car records against the full-band profiles they were measured from, on the paper's track.

For each λ of ``--lams`` (default 0.3, 0.632, 0.95) and each of ``--seeds`` seeds: a full-band profile (0.1-200 m
every 0.025 m, Table 3's shape; drawn here, not by vtdaf's generator: complex Gaussian ordinates of one period),
and what recording cars give of it (scipy's zero-phase Butterworth band-pass, every tenth sample, 0.25 m):

* ``flat``  an order-8 car of 1.0-60 m, flat over the declared 1.5-42 m band;
* ``car4``  an order-4 car at the declared 1.5-42 m edges, read without saying so (``recording_filter: none``);
* ``car4d`` the same car declared (``recording_filter: butterworth:4``).

Each record is band-limited by vtdaf to 1.5-42 m and laid under the model's track from 800 m, then run as
measured (``record``, flat car only) and completed at the default level (the record's shortest octave), and
the full-band profile over the same stretch (``full``); every one at ``--speeds`` (200, 250, 350 km/h).  The
script prints, per (λ, speed, reading), the mean over the seeds of μ - 1 and of φ(0.95) = the Gumbel
quantile, each as a ratio to the full band's, with the standard error of the per-seed ratio of φ.

Targets: completed φ(0.95) within 2 % of the full band's, μ - 1 within 10 %.

Run:  python benchmarks/completion_study.py [--seeds 8] [--lams 0.3 0.632 0.95] [--jobs 2]
"""

from __future__ import annotations

import argparse
import math
import sys
import time
from concurrent.futures import ProcessPoolExecutor

import numpy as np

CAR_DX, FINE_DX, BAND = 0.25, 0.025, (1.5, 42.0)
CARS = {"flat": ((1.0, 60.0), 8, "none"), "car4": (BAND, 4, "none"), "car4d": (BAND, 4, "butterworth:4")}


def full_band(s, seed, length_m=1638.4):
    """One period of a Gaussian profile of the spectrum s·S̄ (0.1-200 m) every 0.025 m."""
    from vtdaf.model.irregularity import mean_psd

    n = int(round(length_m / FINE_DX))
    k = np.arange(n // 2 + 1)
    f = k / (n * FINE_DX)
    sel = (k > 0) & (2 * k < n) & (f >= 1 / 200.0) & (f <= 1 / 0.1)
    rng = np.random.default_rng(1000 + seed)
    c = np.sqrt(s * mean_psd(f[sel]) / (n * FINE_DX)) * (rng.standard_normal(sel.sum()) + 1j * rng.standard_normal(sel.sum()))
    spec = np.zeros(k.size, dtype=complex)
    spec[sel] = 0.5 * n * c
    return np.fft.irfft(spec, n)


def one_seed(args):
    lam, seed, speeds = args
    from scipy.signal import butter, sosfiltfilt

    from vtdaf.inspection import short_waves as sw
    from vtdaf.inspection.line_profile import record_spectrum, stretch_for_model
    from vtdaf.inspection.records import Record
    from vtdaf.model.irregularity import lambda_scale
    from vtdaf.config import load_config
    from vtdaf.model.simulate import build_model
    from vtdaf.stats.extremes import gumbel_ppf
    from vtdaf.stats.scenario_fit import run_on_profile

    cfg = load_config()
    model = build_model(cfg)
    length = model.track.length_m
    z = full_band(lambda_scale(lam), seed)
    i0, n = int(round(800.0 / FINE_DX)), math.ceil(length / FINE_DX) + 1
    etas = {"full": z[i0:i0 + n]}
    x = CAR_DX * np.arange(z.size // 10)
    for car, (band, order, declared) in CARS.items():
        sos = butter(order, [1 / band[1], 1 / band[0]], btype="bandpass", fs=1 / FINE_DX, output="sos")
        rec = Record("gen", x, sosfiltfilt(sos, z)[::10], CAR_DX)
        spec = record_spectrum(rec, cfg, BAND, recording_filter=declared)
        bare = stretch_for_model(spec.z_m, x, CAR_DX, 800.0, length, FINE_DX)
        part = sw.added_part(spec, cfg, sw.ShortWaves(), from_m=800.0, length_m=length, stretch=seed, realisation=0,
                             window_m=1000.0)
        if car == "flat":
            etas["record"] = bare
        etas[f"completed {car}"] = bare + part.added_m
    out = {}
    for v in speeds:
        for name, eta in etas.items():
            r = run_on_profile(model, v, eta, label=name)
            out[(v, name)] = (r.fit.mu, float(gumbel_ppf(0.95, r.fit.mu, r.fit.beta)))
    return lam, seed, out


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seeds", type=int, default=8)
    ap.add_argument("--lams", type=float, nargs="+", default=[0.3, 1 - math.exp(-1), 0.95])
    ap.add_argument("--speeds", type=float, nargs="+", default=[200.0, 250.0, 350.0])
    ap.add_argument("--jobs", type=int, default=2)
    args = ap.parse_args()
    t0 = time.perf_counter()
    tasks = [(lam, s, tuple(args.speeds)) for lam in args.lams for s in range(args.seeds)]
    results: dict = {}
    with ProcessPoolExecutor(args.jobs) as pool:
        for lam, seed, out in pool.map(one_seed, tasks):
            for key, val in out.items():
                results.setdefault((lam, *key), []).append(val)
    print(f"{len(tasks)} profiles, {sum(len(v) for v in results.values())} runs, {time.perf_counter() - t0:.0f} s")
    print(f"{'lam':>6} {'v_kmh':>6} {'reading':<18} {'mu-1 ratio':>10} {'phi ratio':>10} {'se':>7}")
    for lam in args.lams:
        for v in args.speeds:
            full = np.array(results[(lam, v, "full")])
            for name in ("record", *(f"completed {c}" for c in CARS)):
                a = np.array(results[(lam, v, name)])
                ratio = a[:, 1] / full[:, 1]
                print(f"{lam:>6.3f} {v:>6g} {name:<18} {np.mean(a[:, 0] - 1) / np.mean(full[:, 0] - 1):>10.3f} "
                      f"{np.mean(a[:, 1]) / np.mean(full[:, 1]):>10.4f} {ratio.std(ddof=1) / math.sqrt(ratio.size):>7.4f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
