"""Making the example record
=========================

Write the small measured-looking record the `site` target's example runs over: example_record.csv.

A 3 km vertical profile sampled every 0.25 m (the step of a track-recording car), of λ = 0.6 on its first
half and λ = 0.95 on its second, joined smoothly.  It is one Gaussian sample of vtdaf's generator
(``vtdaf.model.irregularity.generate_profile``, the inverse Fourier transform of paper Eqs. 5-7) at λ = 1 - 1/e
(spectrum scale 1), with the reading of the spectrum of vtdaf's defaults (the same as config.yaml's: Table 3,
open band, here down to 4 samples, 1 m, up to 200 m), its amplitude then multiplied by sqrt(s(x)): the scale
s = -ln(1 - λ) of Eq. 7 goes from s(0.6) to s(0.95) along a raised cosine over the 100 m about x = 1500 m.  So
the profile's local spectrum is exactly Eq. 7's at λ = 0.6 before 1450 m and at λ = 0.95 after 1550 m, with
no step at the join.  Columns: ``position_m`` [m] from 0, ``profile_mm`` [mm] rounded to 4 decimals.  The
same seed gives the same bytes.

Run from anywhere (it writes beside itself unless given a path)::

    python examples/site/make_record.py                 # examples/site/example_record.csv
    python examples/site/make_record.py /tmp/other.csv

Under a second.
"""

import argparse
import math
from pathlib import Path

import numpy as np

from vtdaf.io import atomic_write
from vtdaf.model.irregularity import generate_profile, lambda_scale, spectrum_options
from vtdaf.model.params import from_dict

LENGTH_M = 3000.0  # record length [m]
DX_M = 0.25  # sampling step [m]
LAM_FIRST, LAM_SECOND = 0.6, 0.95  # λ of the two halves [-]
JOIN_M = 1500.0  # centre of the join [m]
JOIN_WIDTH_M = 100.0  # length of the raised-cosine join [m]
SEED = 13  # the generator's seed

OUT = Path(__file__).resolve().with_name("example_record.csv")


def make_record(seed: int = SEED) -> tuple[np.ndarray, np.ndarray]:
    """Positions [m] and the profile [m] of the record (module docstring)."""
    ir = from_dict().irregularity
    x, eta = generate_profile(LENGTH_M, DX_M, 1.0 - math.exp(-1.0), seed, **spectrum_options(ir, dx_m=DX_M))
    s1, s2 = lambda_scale(LAM_FIRST), lambda_scale(LAM_SECOND)
    t = np.clip((x - (JOIN_M - 0.5 * JOIN_WIDTH_M)) / JOIN_WIDTH_M, 0.0, 1.0)
    scale = s1 + (s2 - s1) * 0.5 * (1.0 - np.cos(np.pi * t))
    return x, eta * np.sqrt(scale)


def write_csv(path: Path, x: np.ndarray, z_m: np.ndarray) -> Path:
    z_mm = np.round(z_m * 1e3, 4) + 0.0  # (+ 0.0: no "-0.0000")
    text = "\n".join(["position_m,profile_mm"] + [f"{a:.2f},{b:.4f}" for a, b in zip(x, z_mm)]) + "\n"
    return atomic_write(path, lambda tmp: Path(tmp).write_text(text))


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("path", nargs="?", type=Path, default=OUT, help=f"CSV file to write (default {OUT.name} here)")
    args = ap.parse_args()
    x, z = make_record()
    write_csv(args.path, x, z)
    print(f"wrote {args.path}: {x.size} samples over {x[-1] - x[0]:g} m every {DX_M:g} m, "
          f"λ = {LAM_FIRST:g} before {JOIN_M - 0.5 * JOIN_WIDTH_M:g} m and {LAM_SECOND:g} after "
          f"{JOIN_M + 0.5 * JOIN_WIDTH_M:g} m, rms {np.std(z) * 1e3:.3f} mm")


if __name__ == "__main__":
    main()
