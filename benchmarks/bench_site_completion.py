"""Wall time of ``snakemake -j2 site`` with completion: the shipped 3 km example record (examples/site), its six
stretches of the paper's 306 m track each completed with 10 realisations of the short waves it lacks, two
speeds (250 and 350 km/h): 120 runs, with the prepared model and the quasi-static σ0 made first.  Target: at
most 5 minutes on the project's 2-core machine.

The run happens in a scratch directory (the workflow's own directory holds the config and the record); the
script prints the wall time, the sum of the jobs' benchmark times per rule, and the spread table (the design
DAF's mean, sd and range over the realisations beside φ at the whole-band λ and at λ for the DAF).

Run:  python benchmarks/bench_site_completion.py [--realisations 10] [--jobs 2]
"""

from __future__ import annotations

import argparse
import csv
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--realisations", type=int, default=10)
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--coefficients", default="paper", help="site.coefficients (default paper: no grid needed)")
    args = ap.parse_args()
    import yaml

    with tempfile.TemporaryDirectory(prefix="vtdaf-bench-site-") as tmp:
        d = Path(tmp)
        over = d / "site.yaml"
        over.write_text(yaml.safe_dump({"site": {
            "records": {"example_line": {"path": str(ROOT / "examples/site/example_record.csv")}},
            "speeds_kmh": [250, 350], "coefficients": args.coefficients,
            "short_waves": {"enabled": True, "realisations": args.realisations}}}))
        t0 = time.perf_counter()
        r = subprocess.run([sys.executable, "-m", "snakemake", "--snakefile", str(ROOT / "Snakefile"), "--directory",
                            str(d), "--configfile", str(over), "-j", str(args.jobs), "site", "--quiet"],
                           capture_output=True, text=True)
        wall = time.perf_counter() - t0
        if r.returncode != 0:
            print(r.stderr[-4000:], file=sys.stderr)
            return 1
        per_rule: dict[str, list[float]] = {}
        for tsv in (d / "benchmarks/out").rglob("*.tsv"):
            rule = "site_dynamics" if "/site/" in str(tsv) and "_v" in tsv.stem else tsv.stem
            with tsv.open() as fh:
                row = next(csv.DictReader(fh, delimiter="\t"))
            per_rule.setdefault(rule, []).append(float(row["s"]))
        import pandas as pd

        spread = pd.read_parquet(d / "results/site/example_line/spread.parquet")
    print(f"snakemake -j{args.jobs} site, {args.realisations} realisations x 6 stretches x 2 speeds: "
          f"{wall:.1f} s wall")
    for rule, times in sorted(per_rule.items()):
        print(f"  {rule:<20} {len(times):>4} jobs  {sum(times):8.1f} s in all  {max(times):6.2f} s the longest")
    cols = ["stretch", "v_kmh", "lam", "lam_eff", "daf_design_mean", "daf_design_sd", "daf_design_min",
            "daf_design_max", "phi", "phi_eff"]
    with pd.option_context("display.width", 200, "display.max_columns", 20):
        print(spread[cols].to_string(index=False, float_format=lambda x: f"{x:.4f}"))
    return 0


if __name__ == "__main__":
    sys.exit(main())
