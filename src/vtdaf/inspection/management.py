"""λ of a track's management values: paper Sec. 4.1 and Table 7.

A line's inspection limits are peaks of a measure of the vertical profile (a 10 m mid-chord offset of 4 mm,
a band-pass amplitude class; :mod:`vtdaf.inspection.track_quality`).  Their λ is the track-spectrum cumulative
probability at which samples of the irregularity generated at λ (:func:`vtdaf.model.irregularity.generate_profile`)
reach the management value; the paper finds it by bisection over λ, and so does :func:`management_lambda`.

The paper does not say which statistic of a sample is set equal to the management value.  vtdaf takes, for
every measure and every row alike, and calibrated on none of them,

    the mean over ``inspection.samples`` samples of the largest ``|measure|`` along one sample of
    ``inspection.sample_length_m`` of track (``inspection.statistic = mean_peak``; ``median_peak`` takes the
    median instead),

because a management value is a limit that no point of the inspected length may exceed, and a kilometre is
the length over which Chinese track inspection counts exceedances.  Each sample is one period of the
generator (its length rounded up to 2^k samples), and chords are laid across the period's end, so every
measure sees the same track and the band-pass filter has no end effects.

Because one seed at two λ gives profiles in the exact ratio √(ln(1−λ₁)/ln(1−λ₂)) (Eq. 7), the statistic is
s(λ) = s(λ_mid)·√(−ln(1−λ)), λ_mid = 1 − 1/e, and the bisection agrees with the closed form

    λ = 1 − exp(−(V / s(λ_mid))²)                                                   (Eq. 7 inverted)

which is why the paper's λ behave as V ∝ √(−ln(1−λ)).  :func:`lambda_from_reference` is that closed form,
used for a quick answer when s(λ_mid) is known (``vtdaf predict --management``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from vtdaf import paper, tables
from vtdaf.inspection import track_quality as tq
from vtdaf.model.irregularity import generate_profile, spectrum_options
from vtdaf.model.params import ModelConfig

#: λ = 1 − 1/e, where the spectrum equals the mean spectrum (lambda_scale = 1) [-].
LAM_MID = 1.0 - math.exp(-1.0)

# The largest float below 1: the top of the bisection bracket (−ln(1−λ) = 36.0 there).
_LAM_TOP = float(np.nextafter(1.0, 0.0))

_STATISTICS = {"mean_peak": np.mean, "median_peak": np.median}


def _check_measure(name: str) -> dict:
    if name not in tq.MEASURES:
        raise ValueError(f"unknown measure {name!r}: one of {', '.join(tq.MEASURES)}")
    return tq.MEASURES[name]


def _reach_m(spec: dict) -> float:
    """How far a measure looks beyond its own position: the chord [m] (0 for a band-pass filter)."""
    return float(spec.get("chord_m", 0.0))


def sample_peak_m(eta_m: np.ndarray, dx_m: float, name: str) -> float:
    """Largest ``|measure|`` along one period of a periodic profile [m] (chords wrap across the period's end)."""
    spec = _check_measure(name)
    if spec["kind"] == "bandpass":
        return tq.peak(eta_m, dx_m, name)  # the FFT filter treats the record as one period: exact here
    k = math.ceil(_reach_m(spec) / dx_m - 1e-9)
    if k >= eta_m.size:
        raise ValueError(f"the {name} chord ({_reach_m(spec):g} m) is longer than the sample "
                         f"({eta_m.size * dx_m:g} m): raise inspection.sample_length_m")
    # One chord length of the period added at each end: every chord that fits on the extended record is a
    # chord of the periodic profile, and every chord of the period fits, so the peak is the period's.
    return tq.peak(np.concatenate([eta_m[-k:], eta_m, eta_m[:k]]), dx_m, name)


def sample_profiles(cfg: ModelConfig, lam: float):
    """The inspection samples at λ: ``inspection.samples`` periodic profiles [m] of the configured spectrum.

    Seeds 0, 1, ...; each profile is one whole period of the generator.
    """
    ins, irr = cfg.inspection, cfg.irregularity
    dx = ins.dx_m
    length = (_period_samples(cfg) - 1) * dx  # generate_profile then returns the whole period
    for seed in range(ins.samples):
        _, eta = generate_profile(length, dx, lam, seed, **spectrum_options(irr, dx))
        yield eta


def _period_samples(cfg: ModelConfig) -> int:
    """Samples in one period of the generator for sample_length_m (a power of two, as generate_profile's)."""
    n = math.ceil(cfg.inspection.sample_length_m / cfg.inspection.dx_m) + 1
    return 1 << (n - 1).bit_length()


def sample_period_m(cfg: ModelConfig) -> float:
    """Length of one inspection sample [m]: sample_length_m rounded up to 2^k samples of dx."""
    return _period_samples(cfg) * cfg.inspection.dx_m


def statistic_mm(cfg: ModelConfig, name: str, lam: float) -> float:
    """The statistic of the module docstring for measure ``name`` at λ [mm]."""
    _check_measure(name)
    peaks = [sample_peak_m(eta, cfg.inspection.dx_m, name) for eta in sample_profiles(cfg, lam)]
    return float(_STATISTICS[cfg.inspection.statistic](peaks)) * 1e3


class _Unreachable(ValueError):
    """A management value that no λ below 1 (in double precision) reaches."""


def management_lambda(cfg: ModelConfig, name: str, value_mm: float, *, xtol: float = 1e-9,
                      max_iter: int = 200) -> float:
    """λ at which the statistic of measure ``name`` equals ``value_mm``, by bisection over λ [-].

    Every step generates the samples afresh at its λ (the paper's method); nothing here assumes the
    √(−ln(1−λ)) scaling, so the result checks it.

    Raises
    ------
    ValueError
        For an unknown measure, a value ≤ 0, or a value beyond what λ < 1 − 1e-12 reaches.
    """
    _check_measure(name)
    if not (math.isfinite(value_mm) and value_mm > 0):
        raise ValueError(f"management value must be > 0 mm, got {value_mm!r}")
    lo, hi = 0.0, _LAM_TOP
    if statistic_mm(cfg, name, hi) < value_mm:
        raise _Unreachable(f"{name} = {value_mm:g} mm is not reached for any lambda < 1 (value too large)")
    for _ in range(max_iter):
        mid = 0.5 * (lo + hi)
        if mid in (lo, hi):  # the interval is one float wide
            break
        if statistic_mm(cfg, name, mid) < value_mm:
            lo = mid
        else:
            hi = mid
        # Relative to 1 − λ, so that λ = 0.999996 is resolved as well as λ = 0.5.
        if hi - lo <= xtol * (1.0 - lo):
            break
    return 0.5 * (lo + hi)


def lambda_from_reference(value_mm: float, reference_mm: float) -> float:
    """Closed form λ = 1 − exp(−(V / s(λ_mid))²) [-] (see the module docstring).

    Raises
    ------
    ValueError
        If the value or reference is not > 0, or λ rounds to 1 (the value is far beyond the spectrum).
    """
    if not (math.isfinite(value_mm) and value_mm > 0):
        raise ValueError(f"management value must be > 0 mm, got {value_mm!r}")
    if not (math.isfinite(reference_mm) and reference_mm > 0):
        raise ValueError(f"reference statistic must be > 0 mm, got {reference_mm!r}")
    lam = -math.expm1(-((value_mm / reference_mm) ** 2))
    if not lam < 1.0:
        raise ValueError(f"a management value of {value_mm:g} mm lies beyond lambda < 1 "
                         f"({value_mm / reference_mm:.1f} times the statistic at lambda = {LAM_MID:.3f})")
    return lam


@dataclass(frozen=True)
class ManagementLambda:
    """A management value and its λ, with where the number came from."""

    measure: str
    value_mm: float
    lam: float
    reference_mm: float
    source: str

    def as_dict(self) -> dict:
        return {"measure": self.measure, "value_mm": self.value_mm, "lam": self.lam,
                "statistic_at_lam_mid_mm": self.reference_mm, "source": self.source}

    def describe(self) -> str:
        return (f"management value {self.measure} = {self.value_mm:g} mm -> lambda = {self.lam:.6g} "
                f"(statistic at lambda = {LAM_MID:.3f}: {self.reference_mm:.4g} mm; {self.source})")


def lambda_of_management_value(name: str, value_mm: float, cfg: ModelConfig,
                               table7_path: str | Path | None = None) -> ManagementLambda:
    """λ of a management value for ``vtdaf predict``: from the Table 7 stage's table at ``table7_path`` when
    it exists and was made with this configuration, else s(λ_mid) computed here (a second or so)."""
    _check_measure(name)
    path = Path(table7_path) if table7_path is not None else None
    reference = None
    source = "computed now"
    if path is not None and path.exists():
        from vtdaf.io import read_metadata, read_table

        if read_metadata(path).get("config_hash") == cfg.config_hash():
            df = read_table(path, tables.TABLE7_MANAGEMENT)
            rows = df[df["measure"] == name]
            if len(rows):
                reference = float(rows["statistic_at_lam_mid_mm"].iloc[0])
                source = f"from {path}"
        else:
            source = f"computed now ({path} was made with another configuration)"
    if reference is None:
        reference = statistic_mm(cfg, name, LAM_MID)
    return ManagementLambda(name, float(value_mm), lambda_from_reference(value_mm, reference), reference, source)


def table7(cfg: ModelConfig, rows=paper.TABLE7, progress=None):
    """Paper Table 7 recomputed: for every row, λ by bisection and the statistic at the paper's λ.

    Columns (units in :data:`vtdaf.tables.TABLE7_MANAGEMENT`): measure, method, level, value_mm, lam_paper, lam (ours; 1.0
    with ``reached`` False when the value lies beyond the last float below λ = 1), lam_difference (ours − paper), statistic_at_lam_mid_mm (s(λ_mid), what ``vtdaf predict`` uses),
    statistic_at_lam_paper_mm (the value our statistic takes at the paper's λ), statistic,
    sample_length_m (the period actually used), samples.
    """
    import pandas as pd

    out = []
    reference: dict[str, float] = {}  # s(λ_mid) per measure; several rows share a measure
    for i, (name, method, level, value, lam_paper) in enumerate(rows):
        if name not in reference:
            reference[name] = statistic_mm(cfg, name, LAM_MID)
        try:
            lam, reached = management_lambda(cfg, name, value), True
        except _Unreachable:
            # Beyond −ln(1−λ) = 36, the last float below 1: λ is 1 to double precision.
            lam, reached = 1.0, False
        out.append({
            "measure": name, "method": method, "level": level, "value_mm": value, "lam_paper": lam_paper,
            "lam": lam, "reached": reached, "lam_difference": lam - lam_paper,
            "statistic_at_lam_mid_mm": reference[name],
            "statistic_at_lam_paper_mm": statistic_mm(cfg, name, lam_paper),
            "statistic": cfg.inspection.statistic, "sample_length_m": sample_period_m(cfg),
            "samples": cfg.inspection.samples,
        })
        if progress is not None:
            progress(f"Table 7 row {i + 1}/{len(rows)}: {name} = {value:g} mm -> lambda = {lam:.6f} "
                     f"(paper {lam_paper})")
    df = pd.DataFrame(out)
    df["samples"] = df["samples"].astype("int64")
    return df, tables.TABLE7_MANAGEMENT.units
