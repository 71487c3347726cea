"""How the DAF's Gumbel parameters and the absolute peaks change with the train's length: 1, 2, 3 and 8 cars of a
vehicle preset on tracks that hold them (vtdaf.model.params.train_track), over seeds, at λ = 0.632.

Per train length and speed it prints the mean over the seeds of: μ and β (the mean of the cars' own fits,
vtdaf.stats.scenario_fit.train_fit), the spread of μ over the cars, the passage statistic's μ and β (the largest
dynamic stress of the whole train over its largest quasi-static one, per fastener), and the stretch's median and
largest foundation stress, base acceleration and the largest wheel force; and the wall time of a run.
Run:  python benchmarks/train_convergence.py [--vehicle crh380a_m2] [--seeds 5] [--speeds 250 300 350]
"""

import argparse
import time

import numpy as np

from vtdaf.model.daf import passage_frame
from vtdaf.model.params import from_dict, train_track
from vtdaf.model.simulate import build_model
from vtdaf.model.scenario import reference
from vtdaf.stats import extremes
from vtdaf.stats.scenario_fit import run_scenario

from machine import cpu_model  # benchmarks/machine.py


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--vehicle", default="crh380a_m2")
    ap.add_argument("--cars", type=int, nargs="+", default=[1, 2, 3, 8])
    ap.add_argument("--speeds", type=float, nargs="+", default=[250.0, 300.0, 350.0])
    ap.add_argument("--seeds", type=int, default=5)
    ap.add_argument("--lam", type=float, default=0.632)
    args = ap.parse_args()
    print(f"# train length study: {args.vehicle}, lambda = {args.lam}, seeds 0-{args.seeds - 1}; "
          f"{cpu_model()}")
    print("| cars | v [km/h] | μ | β | μ over cars (min–max) | passage μ | passage β | σ median [kPa] | σ max [kPa] "
          "| a median [m/s²] | P max [kN] | s per run |")
    print("| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |")
    for cars in args.cars:
        n_slabs, start = train_track({"vehicle": {"preset": args.vehicle}}, cars)
        cfg = from_dict({"vehicle": {"preset": args.vehicle}, "train": {"cars": cars}, "track": {"n_slabs": n_slabs},
                         "solver": {"start_offset_m": start}})
        model = build_model(cfg)
        ref = reference(model)
        for v in args.speeds:
            rows = []
            for seed in range(args.seeds):
                t0 = time.perf_counter()
                res = run_scenario(model, v, args.lam, seed, ref=ref)
                wall = time.perf_counter() - t0
                idx = model.daf_fasteners()
                run = res.run
                sig = run.bogie_peaks_Pa[:, idx].max(axis=0) / 1e3
                # one car's scenario carries no passage table: the same statistic over its two bogies
                passage = res.passage if res.passage is not None else passage_frame(
                    idx, model.track.fastener_x, run.bogie_peaks_Pa, ref.bogie_peaks_Pa, v, args.lam, seed)
                pf = extremes.fit_gumbel_lsq(passage["passage_daf"].to_numpy())
                mus = [f.mu for f in res.car_fits] if res.car_fits is not None else [res.fit.mu]
                rows.append([res.fit.mu, res.fit.beta, min(mus), max(mus), pf.mu, pf.beta, np.median(sig), sig.max(),
                             np.median(run.base_acc_max_m_s2[idx]), run.wheel_force_max_N / 1e3, wall])
            m = np.mean(rows, axis=0)
            print(f"| {cars} | {v:g} | {m[0]:.4f} | {m[1]:.4f} | {m[2]:.4f}–{m[3]:.4f} | {m[4]:.4f} | {m[5]:.4f} | "
                  f"{m[6]:.2f} | {m[7]:.2f} | {m[8]:.2f} | {m[9]:.1f} | {m[10]:.1f} |", flush=True)


if __name__ == "__main__":
    main()
