"""A design DAF for a line
=======================

The predictor of paper Eqs. 25-27 with the paper's printed coefficients.

Shows: ``vtdaf.inspection.design.design_daf`` for a point track quality λ (Eq. 25), for a line whose λ is
only known to lie in an interval (Eq. 27; [0, 1) is the total probability of Eq. 26), and for a λ read
from a management value of Table 7 (``vtdaf.inspection.management.lambda_of_management_value``), each with
the track's critical speed (``vtdaf.model.critical_speed``) and the warnings for the speeds.  No dynamic
run is needed; this is what ``vtdaf predict ... --coefficients paper`` prints.

Run from anywhere (the repository's config.yaml gives the track)::

    python examples/design_daf.py

About 2 s (computing the λ of the management value takes one of them).
"""

from pathlib import Path

from vtdaf import tables
from vtdaf.inspection.design import design_daf, load_coefficients
from vtdaf.inspection.management import lambda_of_management_value
from vtdaf.model.critical_speed import track_critical_speed
from vtdaf.config import load_config

REPO = Path(__file__).resolve().parents[1]
CONFIG = REPO / "config.yaml"
SPEEDS_KMH = [300.0, 350.0, 400.0]
P = 0.95  # non-exceedance probability of the design value


def main() -> None:
    cfg = load_config(CONFIG if CONFIG.exists() else None)
    coef = load_coefficients("paper")  # or a file: the workflow's own fit, results/tables/predictor_coefficients.parquet
    critical = track_critical_speed(cfg)
    print(f"coefficients: {coef.source}")
    print(f"track critical speed: {critical.kmh:.0f} km/h ({critical.governing} level)")

    # A line maintained so that the mid-chord offset on a 10 m chord stays within 4 mm: its λ first.
    mgmt = lambda_of_management_value("mco10", 4.0, cfg, tables.TABLE7_MANAGEMENT.under(REPO / tables.RESULTS))
    print(f"management value: {mgmt.describe()}")

    cases = [
        ("lam = 0.99", dict(lam=0.99)),
        ("lam in [0.75, 1)", dict(lam_range=(0.75, 1.0))),
        ("lam in [0, 1) (Eq. 26)", dict(lam_range=(0.0, 1.0))),
        (f"lam = {mgmt.lam:.6f} (mco10 = 4 mm)", dict(lam=mgmt.lam)),
    ]
    print(f"{'speed_kmh':>9}  {'track quality':<30} {'p':>5}  {'phi':>6}")
    for label, quality in cases:
        answer = design_daf(SPEEDS_KMH, P, coef, critical=critical, **quality)
        for rec in answer.records:
            print(f"{rec['speed']:>9g}  {label:<30} {rec['p']:>5g}  {rec['phi']:.4f}")
        for w in dict.fromkeys(answer.warnings):  # each warning once
            print(f"  warning: {w}")


# %%
# The script's entry point; below it, what it printed when the guide was built.

if __name__ == "__main__":
    main()
