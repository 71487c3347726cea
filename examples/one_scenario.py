"""One scenario from Python
========================

The car over one irregularity sample, and the DAF statistics of the result.

Shows: reading the config (``vtdaf.config.load_config``, with optional overrides), building the
vehicle-track model once (``vtdaf.model.simulate.build_model``) and running one scenario (v, λ, seed) with
``vtdaf.stats.scenario_fit.run_scenario``: irregularity sample, dynamic run, quasi-static reference σ₀, the
DAF sample of paper Eq. 11 and its Gumbel fit.  This is what ``vtdaf scenario`` does (add ``--out DIR``
there to write the Parquet tables).

Run from anywhere (the repository's config.yaml is used)::

    python examples/one_scenario.py                        # 400 km/h, λ = 0.632, seed 0
    python examples/one_scenario.py --speed 300 --lam 0.99 --set subgrade.stiffness_N_m2=2.0e8

About 10 s on 2 cores; the first run in a fresh checkout also compiles the numba kernels (20-30 s more).
"""

import argparse
from pathlib import Path

from vtdaf.config import load_config
from vtdaf.stats.scenario_fit import run_scenario
from vtdaf.model.simulate import build_model
from vtdaf.stats.extremes import gumbel_ppf

CONFIG = Path(__file__).resolve().parents[1] / "config.yaml"


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--speed", type=float, default=400.0, help="train speed [km/h] (default 400)")
    ap.add_argument("--lam", type=float, default=0.632, help="track quality λ in [0, 1) (default 0.632)")
    ap.add_argument("--seed", type=int, default=0, help="irregularity sample (default 0)")
    ap.add_argument("--set", action="append", default=[], metavar="SECTION.KEY=VALUE",
                    help="override one config value, e.g. subgrade.stiffness_N_m2=2.0e8")
    args = ap.parse_args()

    # Overrides are a nested dict {section: {key: value}}, as `vtdaf scenario --set` builds them.
    overrides: dict = {}
    for item in args.set:
        key, value = item.split("=", 1)
        section, name = key.split(".", 1)
        overrides.setdefault(section, {})[name] = float(value)
    cfg = load_config(CONFIG if CONFIG.exists() else None, overrides=overrides)

    model = build_model(cfg)  # the track's modes and the stability check: once, for any number of runs
    res = run_scenario(model, v_kmh=args.speed, lam=args.lam, seed=args.seed)

    s = res.summary()
    print(f"scenario  v = {s['v_kmh']:g} km/h, lam = {s['lam']:g}, seed {s['seed']} "
          f"({cfg.solver.run_length_m:g} m run, {s['steps']} steps of {s['dt_s']:g} s, reference {s['reference']})")
    print(f"DAF sample size     {s['n']}")
    print(f"DAF mean            {s['mean']:.10g}")
    print(f"DAF s.d.            {s['sd']:.10g}")
    print(f"DAF skewness        {s['skew']:.10g}")
    print(f"Gumbel mu           {s['mu']:.10g}")
    print(f"Gumbel beta         {s['beta']:.10g}")
    print(f"Gumbel R^2          {s['r2_gumbel']:.6f}")
    print(f"DAF 95 % quantile   {gumbel_ppf(0.95, res.fit.mu, res.fit.beta):.10g}  (of the Gumbel fit)")
    print(f"peak foundation stress {s['stress_max_kPa']:.2f} kPa, peak wheel force {s['wheel_force_max_kN']:.1f} kN")

    # The DAF sample itself is a DataFrame: one row per (fastener, bogie) of the DAF stretch.
    print(res.daf.groupby("bogie")["daf"].agg(["count", "mean", "max"]).to_string())


# %%
# The script's entry point.  This example is not run when the guide is built (one dynamic run takes about
# 10 s, and the numba kernels compile first in a fresh checkout): run it to see what it prints.

if __name__ == "__main__":
    main()
