"""The DAF's variance weights (vtdaf.model.daf_wavelengths, Eq. W2) against time runs on the paper's track.

For each speed and each octave of wavelengths whose weight exceeds ``--min-weight`` (2 %), the car runs
(``run_on_profile``, the explicit kernel, default config) over profiles of ``--seeds`` seeds (``generate_profile``
with the config's ``spectrum_options``, λ = 0.632: scale 1, the mean spectrum of the weights), over the same
profiles with that octave's FFT ordinates set to zero (each profile is generated as one whole period, 409.6 m,
so zeroing ordinates removes exactly those waves) and over the smooth rail.  The dynamic stress σ_d is the
subgrade stress of each monitored fastener at the instant the front bogie centre stands over it, minus the
smooth run's (what ``H(n; v)`` of Eq. D5 describes); the fasteners are those of the DAF stretch whose instant
lies 15 m or more into the run (past the start transient): 296 of them.  A seed's measured drop is
``1 - MS(cut) / MS(full)`` (MS: mean square over the fasteners); the table gives its mean ± standard error over
the seeds, the ratio to the weight, and the same drop of the DAF sample itself (Eq. 11, both bogies, the run's
DAF minus the smooth run's, the peaks a DAF is made of).

Runs on two processes (one per core).  Run:  python benchmarks/daf_weights_check.py [--seeds 48]
"""

from __future__ import annotations

import argparse
import multiprocessing
import os
import time
from concurrent.futures import ProcessPoolExecutor

import numpy as np

from machine import machine_line  # benchmarks/machine.py

SPEEDS_KMH = (200.0, 250.0, 300.0, 350.0)
LAM = 0.632
SETTLE_M = 15.0

_W = {}  # the worker's model and what it reuses


def remove_octave(eta, dx_m, short_m, long_m):
    """``eta`` (one whole period, step ``dx_m`` [m]) without its Fourier ordinates in [1/long_m, 1/short_m)."""
    spec = np.fft.rfft(eta)
    n = np.arange(spec.size) / (eta.size * dx_m)
    spec[(n >= 1.0 / long_m) & (n < 1.0 / short_m)] = 0.0
    return np.fft.irfft(spec, n=eta.size)


def stress_at_front_bogie(model, run, fasteners):
    """Subgrade stress [Pa] of each of ``fasteners`` when the front bogie centre stands over it."""
    from vtdaf.model.prepared import KMH, history_columns

    names = [c for c, _ in history_columns(run.monitored)]
    h = run.history[~np.isnan(run.history[:, 0])]
    t = (model.track.fastener_x[fasteners] - model.car.front_bogie_offset_m - model.x_centre0()) / (run.v_kmh * KMH)
    return np.array([np.interp(ti, h[:, 0], h[:, names.index(f"f{i}_subgrade_stress_Pa")])
                     for ti, i in zip(t, fasteners)])


def setup():
    """The default config with the used fasteners monitored, its model and those fasteners."""
    from vtdaf import config as vc
    from vtdaf.model.simulate import build_model

    m0 = build_model(vc.load_config())
    daf = m0.daf_fasteners()
    x_c = m0.track.fastener_x[daf] - m0.car.front_bogie_offset_m - m0.x_centre0()
    used = daf[(x_c >= SETTLE_M) & (x_c <= m0.cfg.solver.run_length_m - 1.0)]
    # 5000 history rows: a sample every 0.6-0.8 ms (3.3-6 cm of travel), 4950 x 1786 columns
    cfg = vc.load_config(overrides={"solver": {"monitored_fasteners": [int(i) for i in used],
                                                   "max_history_samples": 5000}})
    return cfg, build_model(cfg), used


def _init():
    _W["cfg"], _W["model"], _W["used"] = setup()
    _W["smooth"] = {}


def _profile(seed):
    from vtdaf.model.irregularity import generate_profile, spectrum_options

    cfg, model = _W["cfg"], _W["model"]
    ir = cfg.irregularity
    n = int(np.ceil(model.track.length_m / ir.dx_m)) + 1
    period = 1 << (n - 1).bit_length()
    _, eta = generate_profile((period - 1.5) * ir.dx_m, ir.dx_m, LAM, seed, **spectrum_options(ir))
    assert eta.size == period
    return eta


def _smooth(v, size):
    from vtdaf.stats.scenario_fit import run_on_profile

    if v not in _W["smooth"]:
        r = run_on_profile(_W["model"], v, np.zeros(size), label=f"smooth {v:g}")
        _W["smooth"][v] = (r, stress_at_front_bogie(_W["model"], r.run, _W["used"]), r.daf["daf"].to_numpy())
    return _W["smooth"][v]


def task(args):
    """One seed at one speed: the full profile and each octave removed; the mean squares of σ_d and of the
    DAF's dynamic part."""
    from vtdaf.stats.scenario_fit import run_on_profile

    v, seed, octaves = args
    model, used, dx = _W["model"], _W["used"], _W["cfg"].irregularity.dx_m
    eta = _profile(seed)
    sm, s0, daf0 = _smooth(v, eta.size)
    t0 = time.perf_counter()

    def measure(profile, label):
        r = run_on_profile(model, v, profile, label=label, ref=sm.reference)
        return (np.mean((stress_at_front_bogie(model, r.run, used) - s0) ** 2),
                np.mean((r.daf["daf"].to_numpy() - daf0) ** 2))

    full = measure(eta, f"full {v:g} {seed}")
    cuts = [measure(remove_octave(eta, dx, *o), f"cut {o} {v:g} {seed}") for o in octaves]
    return v, seed, full, cuts, time.perf_counter() - t0


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--seeds", type=int, default=48)
    ap.add_argument("--min-weight", type=float, default=0.02)
    ap.add_argument("--workers", type=int, default=2)
    args = ap.parse_args()
    t_start = time.perf_counter()

    from vtdaf.model.daf_wavelengths import config_weights
    from vtdaf.model.spectra import octave_bands_m

    cfg, model, used = setup()
    t0 = time.perf_counter()
    _, band, weights = config_weights(cfg, SPEEDS_KMH, model)
    t_weights = time.perf_counter() - t0
    octaves = octave_bands_m(band)
    chosen = {w.v_kmh: [(o, w.share_of_wavelengths(*o)) for o in octaves
                        if w.share_of_wavelengths(*o) > args.min_weight] for w in weights}
    print(machine_line())
    print(f"track {model.track.length_m:.2f} m, {used.size} fasteners used ({model.track.fastener_x[used[0]]:.2f}-"
          f"{model.track.fastener_x[used[-1]]:.2f} m), band {band[0]:g}-{band[1]:g} m, {args.seeds} seeds, "
          f"weights in {t_weights:.1f} s")
    del model

    jobs = [(v, s, [o for o, _ in chosen[v]]) for s in range(args.seeds) for v in SPEEDS_KMH]
    results = {}
    run_s = 0.0
    # fresh interpreters with one BLAS thread each (the runs are numba's; the DAF tables' BLAS work is small)
    os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
    ctx = multiprocessing.get_context("spawn")
    with ProcessPoolExecutor(args.workers, mp_context=ctx, initializer=_init) as pool:
        for v, seed, full, cuts, wall in pool.map(task, jobs):
            results[(v, seed)] = (full, cuts)
            run_s += wall

    print()
    print("| speed [km/h] | octave [m] | predicted weight | measured drop of Var σ_d | ratio | drop of the DAF sample |")
    print("| --- | --- | --- | --- | --- | --- |")
    for v in SPEEDS_KMH:
        for k, (o, w) in enumerate(chosen[v]):
            d = np.array([1.0 - results[(v, s)][1][k][0] / results[(v, s)][0][0] for s in range(args.seeds)])
            p = np.array([1.0 - results[(v, s)][1][k][1] / results[(v, s)][0][1] for s in range(args.seeds)])
            m, se = d.mean(), d.std(ddof=1) / np.sqrt(d.size)
            print(f"| {v:.0f} | {o[0]:g}–{o[1]:g} | {w:.3f} | {m:.3f} ± {se:.3f} | {m / w:.2f} ± {se / w:.2f} | "
                  f"{p.mean():.3f} ± {p.std(ddof=1) / np.sqrt(p.size):.3f} |")
        rest = 1.0 - sum(w for _, w in chosen[v])
        print(f"| {v:.0f} | (the other octaves) | {rest:.3f} | | | |")
    print()
    print(f"runs: {len(jobs)} tasks (a seed at a speed), {run_s:.0f} s of run time in the workers; "
          f"wall {time.perf_counter() - t_start:.0f} s")


if __name__ == "__main__":
    main()
