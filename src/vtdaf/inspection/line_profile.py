"""What a measured record says about a line: its spectrum against the config's family
of Eq. 7 spectra, its λ over the whole band, per octave and along the line, the Table 7 measures on the record
itself and the management classes it meets, and the stretch of it a dynamic run takes.

The band.  A record's usable band is what the recording car measured (``band_m``, ``--band LOW HIGH``; often
1.5-42 m or 1.5-120 m) intersected with the config's spectrum band (``irregularity.wavelength_max_m`` down to
``irregularity.wavelength_min_m``, or, with Table 3's last segment open, four samples of the record).  The
record is detrended and band-limited to that band by :func:`vtdaf.inspection.records.band_limit` unless
``filtered=False``; λ is fitted on the ordinates inside it, against the mean spectrum times the filter's power
gain (the square of :func:`~vtdaf.inspection.records.band_limit_gain`: the filter runs forward and
backward), so the filter's roll-off inside the band biases nothing.

The Table 7 measures are taken on the record as read (each measure is its own filter), resampled to the
inspection step ``inspection.dx_m`` where the record's step differs (chords must fall on samples), and their
largest ``|value|`` is reported per ``inspection.sample_length_m`` of line (1 km: the unit Table 7's statistic
is calibrated on, :mod:`vtdaf.inspection.management`).  A kilometre meets a row of Table 7 when its largest
``|value|`` is at most the row's management value.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from vtdaf import paper, tables
from vtdaf.inspection import lambda_fit as lf
from vtdaf.inspection import track_quality as tq
from vtdaf.inspection.chord_measures import mcr_worst
from vtdaf.inspection.records import Record, band_limit, band_limit_gain
from vtdaf.model.irregularity import lambda_scale, shortest_wavelength

__all__ = ["RecordSpectrum", "ProfileReport", "record_band_m", "record_spectrum", "load_record", "profile_report",
           "stretch_for_model", "stretch_lambda", "centred_window", "report_tables", "measure_along", "maxima_per_length",
           "management_classes", "welch_psd", "FAMILY_LAMS", "WINDOW_M", "LAM_FITTED_MAX"]

#: λ of the spectra drawn beside a record's PSD (the family of Eq. 7) [-].
FAMILY_LAMS = (0.1, 0.5, 1.0 - math.exp(-1.0), 0.9, 0.99)
#: Default length of the sliding windows of λ along the line [m].
WINDOW_M = 1000.0
#: The largest λ of the paper's grid, on which the predictor is fitted: λ beyond it is extrapolation [-].
LAM_FITTED_MAX = max(paper.GRID_LAMS)


def _mean_psd_of(cfg):
    """The config's mean spectrum S̄(f) [m² per (1/m)] as a function of f [1/m]."""
    from vtdaf.model.irregularity import config_mean_psd

    return config_mean_psd(cfg.irregularity)


def record_band_m(cfg, dx_m: float, band_m: tuple[float, float] | None = None) -> tuple[float, float]:
    """The band λ is fitted in [m]: the record's declared ``band_m`` (None: no limit of its own) within the
    config's spectrum band at the record's step ``dx_m``; ValueError when they do not overlap."""
    ir = cfg.irregularity
    short = shortest_wavelength(ir.wavelength_min_m, dx_m)
    long_ = float(ir.wavelength_max_m)
    if band_m is not None:
        _check_band_m(band_m)
        short, long_ = max(short, float(band_m[0])), min(long_, float(band_m[1]))
    if not short < long_:
        raise ValueError(f"the record's band {band_m} does not overlap the spectrum's band "
                         f"{shortest_wavelength(ir.wavelength_min_m, dx_m):g}-{ir.wavelength_max_m:g} m")
    if short < 2.0 * dx_m * 1.0000001:
        raise ValueError(f"the band's short end {short:g} m needs more than two samples of the record "
                         f"({dx_m:g} m apart)")
    return short, long_


@dataclass
class RecordSpectrum:
    """A record made ready for the fit: ``z_m`` [m] (band-limited unless ``filtered`` is False) on the
    record's grid, the fit band ``band_m`` [m], ``power_gain(f)``: the power gain [-] of what filtered the
    record (vtdaf's band-limiting filter, squared, times the recording car's own, ``recording_filter``),
    ``model_psd(f)``: the scale-1 spectrum the ordinates are compared with [m² per (1/m)] (the mean spectrum
    times that gain)."""

    record: Record
    z_m: np.ndarray
    band_m: tuple[float, float]
    filtered: bool
    mean_psd: object
    model_psd: object
    power_gain: object = None
    recording_filter: str = "none"


def record_spectrum(record: Record, cfg, band_m: tuple[float, float] | None = None, *,
                    filtered: bool = True, recording_filter: str = "none") -> RecordSpectrum:
    """The record band-limited to :func:`record_band_m` (or as read with ``filtered=False``), with the
    spectrum its ordinates follow at scale 1.  ``recording_filter`` (:data:`vtdaf.inspection.records.RECORDING_FILTERS`)
    says what the recording car's own filter did inside the band; its power gain enters the spectrum the
    ordinates are compared with and the complement of :mod:`vtdaf.inspection.short_waves`."""
    from vtdaf.inspection.records import recording_gain

    band = record_band_m(cfg, record.dx_m, band_m)
    mean = _mean_psd_of(cfg)
    dx = record.dx_m
    car = recording_filter.strip().lower()
    if car == "none":
        def car_power(f):
            return 1.0
    else:
        def car_power(f):
            return recording_gain(f, dx, band, car) ** 2
    if not filtered:
        if car == "none":
            return RecordSpectrum(record, record.z_m, band, False, mean, mean, lambda f: np.ones_like(f), car)
        return RecordSpectrum(record, record.z_m, band, False, mean, lambda f: mean(f) * car_power(f), car_power,
                              car)
    z = band_limit(record.z_m, dx, *band)

    def power_gain(f):
        return band_limit_gain(f, dx, *band) ** 2 * car_power(f)

    return RecordSpectrum(record, z, band, True, mean, lambda f: mean(f) * power_gain(f), power_gain, car)


def load_record(path, cfg, band_m: tuple[float, float] | None = None, *, filtered: bool = True,
                fitted: bool = True, recording_filter: str = "none", **read_options) -> RecordSpectrum:
    """The record at ``path`` read and checked (:func:`vtdaf.inspection.records.read_record` with
    ``read_options``: columns, unit, rails, spacing tolerance, gaps) and made ready for the fit
    (:func:`record_spectrum` with ``band_m``, ``filtered`` and ``recording_filter``).  ``fitted``: λ is fitted
    over the band, so the record must be twice as long as the band's long end (the config's spectrum's, or
    ``band_m``'s when shorter); otherwise it is only run over, and no length is asked."""
    from vtdaf.inspection.records import parse_recording_filter, read_record

    _check_band_m(band_m)
    parse_recording_filter(recording_filter)
    longest = float(cfg.irregularity.wavelength_max_m)
    if band_m is not None:
        longest = min(longest, float(band_m[1]))
    rec = read_record(path, longest_wavelength_m=longest if fitted else None, **read_options)
    return record_spectrum(rec, cfg, band_m, filtered=filtered, recording_filter=recording_filter)


def _check_band_m(band_m) -> None:
    if band_m is not None and not 0 < band_m[0] < band_m[1]:
        raise ValueError(f"--band LOW HIGH must have 0 < LOW < HIGH [m], got {band_m[0]:g} {band_m[1]:g}")


# --- the Table 7 measures on the record -------------------------------------------------------------------


def _on_step(record: Record, dx_m: float) -> np.ndarray:
    """The record as read on a grid of ``dx_m`` [m] from its first position (linear; itself if on it)."""
    if math.isclose(record.dx_m, dx_m, rel_tol=1e-9):
        return record.z_m
    x = record.x_m[0] + dx_m * np.arange(int(record.length_m / dx_m * (1 + 1e-12)) + 1)
    return np.interp(x, record.x_m, record.z_m)


def measure_along(z_m: np.ndarray, dx_m: float, name: str) -> tuple[np.ndarray, np.ndarray]:
    """Positions [m from the profile's start] and ``|value|`` [m] of the Table 7 measure ``name`` along a
    profile: chord midpoints for MCO and MCR (largest over the pair placements of a chord), samples for the
    band-pass profiles."""
    spec = tq.MEASURES[name]
    if spec["kind"] == "mcr":
        x_start, worst = mcr_worst(z_m, dx_m, spec["chord_m"], spec["spacing_m"], pairs=spec["pairs"])
        return x_start + 0.5 * spec["chord_m"], worst
    x, values = tq.measure(z_m, dx_m, name)
    return x, np.abs(values)


def maxima_per_length(record: Record, cfg, measures=tuple(tq.MEASURES)) -> dict[str, np.ndarray]:
    """Largest ``|measure|`` [mm] per ``inspection.sample_length_m`` of the record (NaN where a measure has no
    value in a stretch: a chord longer than what is left).  Columns ``start_m``, ``end_m`` [m] (the record's
    own positions) and one ``<measure>_max_mm`` per measure."""
    dx = cfg.inspection.dx_m
    unit = cfg.inspection.sample_length_m
    z = _on_step(record, dx)
    n_seg = max(int(math.floor(record.length_m / unit + 1e-9)), 1)
    edges = record.x_m[0] + unit * np.arange(n_seg + 1)
    edges[-1] = max(edges[-1], record.x_m[-1])  # a last part shorter than the unit joins the one before
    out = {"start_m": edges[:-1].copy(), "end_m": edges[1:].copy()}
    for name in measures:
        col = np.full(n_seg, np.nan)
        reach = float(tq.MEASURES[name].get("chord_m", 0.0))
        if reach < (z.size - 1) * dx:
            x, v = measure_along(z, dx, name)
            seg = np.clip(np.searchsorted(edges, record.x_m[0] + x, side="right") - 1, 0, n_seg - 1)
            for j in range(n_seg):
                sel = v[seg == j]
                if sel.size:
                    col[j] = 1e3 * float(np.max(sel))
        out[f"{name}_max_mm"] = col
    return out


def management_classes(per_length: dict[str, np.ndarray], rows=paper.TABLE7) -> list[dict]:
    """For every row of Table 7: how many stretches of the line meet its value (largest ``|measure|`` at
    most the value), the worst stretch and whether the whole line meets it."""
    out = []
    for name, measure_label, level, value_mm, lam_paper in rows:
        col = per_length[f"{name}_max_mm"]
        valid = col[np.isfinite(col)]
        meeting = int(np.count_nonzero(valid <= value_mm))
        out.append({"measure": name, "method": measure_label, "level": level, "value_mm": float(value_mm),
                    "stretches": int(valid.size), "stretches_meeting": meeting,
                    "meets": bool(valid.size and meeting == valid.size),
                    "worst_mm": float(np.max(valid)) if valid.size else float("nan"),
                    "lam_paper": float(lam_paper)})
    return out


# --- the report ------------------------------------------------------------------------------------------


@dataclass
class ProfileReport:
    """Everything ``vtdaf profile`` prints and writes (module docstring); the JSON of :meth:`as_json`."""

    path: str
    length_m: float
    dx_m: float
    filtered: bool
    whole: lf.LambdaEstimate
    bands: list[lf.LambdaEstimate]
    shape: lf.ShapeTest
    windows: dict[str, np.ndarray]
    psd: dict[str, np.ndarray]
    per_length: dict[str, np.ndarray]
    classes: list[dict]
    notes: list[str] = field(default_factory=list)
    warnings: list[str] = field(default_factory=list)

    def as_json(self) -> dict:
        """The report as plain JSON values (NaN, where a measure or a test has no value, as None)."""
        def listed(cols):
            keys = list(cols)
            return [{k: _plain(cols[k][i]) for k in keys} for i in range(len(cols[keys[0]]))]

        return _clean({"record": self.path, "length_m": self.length_m, "dx_m": self.dx_m, "filtered": self.filtered,
                "band_m": [self.whole.wavelength_min_m, self.whole.wavelength_max_m],
                "lam": self.whole.lam, "lam_ci": [self.whole.lam_low, self.whole.lam_high],
                "confidence": self.whole.confidence, "n_ordinates": self.whole.n_ordinates,
                "shape_test": self.shape.as_dict(),
                "bands": [b.as_dict() for b in self.bands],
                "windows": listed(self.windows), "per_km": listed(self.per_length),
                "classes": self.classes, "notes": self.notes, "warnings": self.warnings})


def _clean(v):
    """``v`` with every non-finite float (at any depth) as None and numpy scalars as Python ones."""
    if isinstance(v, dict):
        return {k: _clean(x) for k, x in v.items()}
    if isinstance(v, (list, tuple)):
        return [_clean(x) for x in v]
    return _plain(v)


def _plain(v):
    if isinstance(v, (np.integer,)):
        return int(v)
    if isinstance(v, (np.floating, float)):
        return None if not np.isfinite(v) else float(v)
    return v


def welch_psd(z_m: np.ndarray, dx_m: float, long_m: float) -> tuple[np.ndarray, np.ndarray]:
    """One-sided Welch PSD of a profile [m² per (1/m)] at f [1/m]: Hann segments of the power of two of
    samples that holds four of the band's longest wavelength (at most the record), half overlapping."""
    from scipy.signal import welch

    n = int(2 ** math.ceil(math.log2(4.0 * long_m / dx_m)))
    f, p = welch(z_m, fs=1.0 / dx_m, window="hann", nperseg=min(n, z_m.size), detrend="linear")
    return f[1:], p[1:]


def profile_report(spec: RecordSpectrum, cfg, *, window_m: float = WINDOW_M, step_m: float | None = None,
                   confidence: float = lf.CONFIDENCE, taper: float = lf.TAPER) -> ProfileReport:
    """The whole ``vtdaf profile`` analysis of a prepared record (:func:`record_spectrum`)."""
    rec, z, band = spec.record, spec.z_m, spec.band_m
    pg = lf.tapered_periodogram(z, rec.dx_m, taper)
    whole = lf.estimate(pg, spec.model_psd, band, confidence=confidence)
    bands = lf.octave_estimates(pg, spec.model_psd, band, confidence=confidence)
    shape = lf.shape_test(bands, pg.inflation)
    window = min(window_m, (z.size - 1) * rec.dx_m)
    windows = lf.sliding_estimates(z, rec.dx_m, spec.model_psd, band, window_m=window, step_m=step_m,
                                   x0_m=float(rec.x_m[0]), taper=taper, confidence=confidence)
    f, p = welch_psd(z, rec.dx_m, band[1])
    inb = (f >= 1.0 / band[1]) & (f <= 1.0 / band[0])
    psd = {"f_per_m": f[inb], "wavelength_m": 1.0 / f[inb], "record_psd_m2_m": p[inb],
           "model_psd_m2_m": spec.model_psd(f[inb]), "mean_psd_m2_m": spec.mean_psd(f[inb]),
           "fitted_psd_m2_m": lambda_scale(whole.lam) * spec.model_psd(f[inb])}
    per_length = maxima_per_length(rec, cfg)
    warnings = []
    if whole.lam_high > LAM_FITTED_MAX:
        warnings.append(f"λ's interval reaches {whole.lam_high:.6g}, beyond the paper's grid (λ ≤ "
                        f"{LAM_FITTED_MAX:g}), on which the predictor is fitted")
    if math.isfinite(shape.p_value) and shape.p_value < 0.05:
        warnings.append(f"the record's spectrum does not have the shape of the config's mean spectrum "
                        f"(shape test p = {shape.p_value:.3g}): a single λ describes it poorly; see the octave "
                        f"bands")
    return ProfileReport(rec.path, rec.length_m, rec.dx_m, spec.filtered, whole, bands, shape, windows, psd,
                         per_length, management_classes(per_length), list(rec.notes), warnings)


# --- the stretch of a record a dynamic run takes --------------------------------------------------------


def stretch_for_model(z_m: np.ndarray, x_m: np.ndarray, dx_record_m: float, from_m: float, length_m: float,
                      dx_m: float) -> np.ndarray:
    """The profile [m] under the model's track: ``length_m`` [m] of the record from its position ``from_m``
    [m], on the model's grid of ``dx_m`` [m] (``ceil(length_m / dx_m) + 1`` samples, like a generated
    profile).  The record's own samples where the grids coincide (same step, ``from_m`` on a sample),
    band-limited interpolation otherwise (:func:`vtdaf.inspection.records.band_limited_resample`: a
    linear one would put the images of every wave near multiples of the record's sampling wavenumber);
    ValueError when the stretch leaves the record."""
    from vtdaf.model.profile_run import track_samples

    n = track_samples(length_m, dx_m)
    end = from_m + (n - 1) * dx_m
    if from_m < x_m[0] - 1e-9 or end > x_m[-1] + 1e-9:
        raise ValueError(f"--from-m {from_m:g}: the model's track needs {length_m:g} m of record from there, to "
                         f"{end:g} m; the record covers {x_m[0]:g}-{x_m[-1]:g} m")
    i0 = (from_m - x_m[0]) / dx_record_m
    if math.isclose(dx_record_m, dx_m, rel_tol=1e-12) and abs(i0 - round(i0)) < 1e-9:
        i0 = int(round(i0))
        return np.array(z_m[i0:i0 + n], dtype=float)
    from vtdaf.inspection.records import band_limited_resample

    return band_limited_resample(z_m, float(x_m[0]), dx_record_m, from_m + dx_m * np.arange(n))


# --- the report as tables -------------------------------------------------------------------------------

def report_tables(report: ProfileReport) -> dict[str, tuple[dict[str, np.ndarray], dict[str, str]]]:
    """The report's tables by name, each ``(columns, units)``: ``windows`` (λ along the line), ``bands`` (the
    whole band first, then the octaves; ``band`` says which), ``psd`` (the record's Welch PSD beside the
    mean and fitted spectra), ``per_km`` (the largest Table 7 measures per stretch) and ``classes`` (the
    rows of Table 7 the line meets)."""
    ests = [report.whole] + list(report.bands)
    bands = {"band": np.array(["whole"] + ["octave"] * len(report.bands))}
    for k in list(tables.RECORD_BANDS.columns)[1:]:
        bands[k] = np.array([getattr(e, k) for e in ests])
    classes = {k: np.array([row[k] for row in report.classes]) for k in tables.RECORD_CLASSES.columns}
    out = {"windows": report.windows, "bands": bands, "psd": report.psd, "per_km": report.per_length,
           "classes": classes}
    return {name: (cols, tables.of_kind(f"record_{name}").units_for(cols)) for name, cols in out.items()}


def centred_window(spec: RecordSpectrum, centre_m: float, window_m: float) -> tuple[int, int]:
    """First sample and number of samples of the window of ``window_m`` [m] centred on ``centre_m`` [m], moved
    inside the record where it would leave it (the whole record when that is shorter; 8 samples at least)."""
    rec = spec.record
    n_win = min(max(int(round(window_m / rec.dx_m)), 8), spec.z_m.size)
    i0 = int(round((centre_m - rec.x_m[0]) / rec.dx_m - 0.5 * n_win))
    return min(max(i0, 0), spec.z_m.size - n_win), n_win


def stretch_lambda(spec: RecordSpectrum, centre_m: float, window_m: float = WINDOW_M, *,
                   confidence: float = lf.CONFIDENCE, taper: float = lf.TAPER) -> lf.LambdaEstimate:
    """λ of the record in the window of ``window_m`` [m] centred on ``centre_m`` [m] (:func:`centred_window`),
    the band's long end cut to half the window (:func:`vtdaf.inspection.lambda_fit.window_band_m`)."""
    rec = spec.record
    i0, n_win = centred_window(spec, centre_m, window_m)
    pg = lf.tapered_periodogram(spec.z_m[i0:i0 + n_win], rec.dx_m, taper)
    return lf.estimate(pg, spec.model_psd, lf.window_band_m(spec.band_m, n_win * rec.dx_m), confidence=confidence)
