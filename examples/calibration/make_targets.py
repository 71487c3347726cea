"""Making the synthetic calibration targets
========================================

Write the SYNTHETIC targets the `calibration` target's example fits: targets.csv.

These are not measurements.  vtdaf made them itself, on the paper's track (vtdaf's built-in defaults, the
values of config.yaml) with two keys moved to known values,

    subgrade.stiffness_N_m2 = 1.7e8 x 1.15 = 1.955e8 N/m^2   (default 1.7e8)
    fastener.stiffness_N_m  = 3.75e7 x 0.9 = 3.375e7 N/m     (default 3.75e7)

so that `snakemake -j2 calibration` (which frees exactly these two keys, config.yaml: calibration) shows a
calibration moving away from the defaults towards them.  Six targets: the concrete base's largest
displacement (base_disp_peak_mm) and acceleration (base_acc_peak_m_s2) and the foundation-surface stress
(stress_peak_kPa) at the fastener nearest 150 m along the model's track, at 250 and 350 km/h, the car running
over the shipped measured-looking record examples/site/example_record.csv from 500 m (its λ = 0.6 half; the
model's track then lies on 500-806 m of the record; vtdaf.calibration.predictions.predict), plus Gaussian
noise of 3 % of the model's value, which is the stated ``sd``.  Values are rounded to 5 significant digits, sd
to 3.  The same seed gives the same bytes.

Why a record and not generated profiles of a λ: a peak at one fastener differs from one generated profile
to the next by more than the 3 % noise (per passage at 250-350 km/h, coefficients of variation of 4-7 % for the
displacement and the stress, 18-26 % for the acceleration), and the acceleration alone sees the fastener
stiffness.  Targets measured on other generated profiles (seeds 100-102) than the calibration's (0-2) pulled
the fit off: the fastener stiffness went to its upper bound, 6e7 N/m, with chi2 = 28 on 4 degrees of freedom.
A site's passages all run over its one measured profile, and so do these targets; the calibration's seeds
then do not matter (a record is one passage whatever the seed).

vtdaf ships no overlay fitted to the paper's printed results; this example is synthetic.

Run from anywhere (it writes beside itself unless given a path)::

    python examples/calibration/make_targets.py                 # examples/calibration/targets.csv
    python examples/calibration/make_targets.py /tmp/other.csv

About 5 s (two passages of the paper's track).
"""

import argparse
from pathlib import Path

import numpy as np

from vtdaf.calibration.fit import nested
from vtdaf.calibration.predictions import predict
from vtdaf.calibration.targets import Target
from vtdaf.io import atomic_write
from vtdaf.model.params import from_dict

#: The known values the targets are made at (module docstring).
TRUTH = {"subgrade.stiffness_N_m2": 1.7e8 * 1.15, "fastener.stiffness_N_m": 3.75e7 * 0.9}
SPEEDS_KMH = (250.0, 350.0)
RECORD = "../site/example_record.csv"  # the passages' profile, relative to the targets file
FROM_M = 500.0  # where on the record the model's track starts [m]
QUANTITIES = ("base_disp_peak_mm", "base_acc_peak_m_s2", "stress_peak_kPa")
POSITION_M = 150.0  # the fastener nearest to it, along the model's track [m]
NOISE = 0.03  # relative sd of the measurement noise [-]
NOISE_SEED = 14  # seed of the noise

HERE = Path(__file__).resolve().parent
OUT = HERE / "targets.csv"
COLUMNS = ("speed_kmh", "profile", "from_m", "quantity", "position_m", "value", "sd")


def make_targets() -> list[dict]:
    """The targets' rows (module docstring)."""
    record = str((HERE / RECORD).resolve())
    template = [Target(0, v, float("nan"), record, FROM_M, q, POSITION_M, 0.0, 1.0)
                for v in SPEEDS_KMH for q in QUANTITIES]
    clean = predict(from_dict(nested(TRUTH)), template, [0]).mean  # a record is one passage, whatever the seed
    rng = np.random.default_rng(NOISE_SEED)
    noisy = clean * (1.0 + NOISE * rng.standard_normal(clean.size))
    return [{"speed_kmh": t.speed_kmh, "profile": RECORD, "from_m": FROM_M, "quantity": t.quantity,
             "position_m": t.position_m, "value": float(y), "sd": float(NOISE * abs(m))}
            for t, y, m in zip(template, noisy, clean)]


def write_csv(path: Path, rows: list[dict]) -> Path:
    lines = [",".join(COLUMNS)]
    lines += [f"{r['speed_kmh']:g},{r['profile']},{r['from_m']:g},{r['quantity']},{r['position_m']:g},"
              f"{r['value']:.5g},{r['sd']:.3g}" for r in rows]
    text = "\n".join(lines) + "\n"
    return atomic_write(path, lambda tmp: Path(tmp).write_text(text))


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("path", nargs="?", type=Path, default=OUT, help=f"CSV file to write (default {OUT.name} here)")
    args = ap.parse_args()
    print(f"wrote {write_csv(args.path, make_targets())}")


if __name__ == "__main__":
    main()
