"""The waves a measured record lacks: completing a record below its band.

A track-recording car measures the longitudinal level in a band, typically 1.5-42 m or 1.5-120 m, sampled
every 0.25 m.  The dynamic foundation stress is made at 37-67 Hz (docs/model-form.md), i.e. by waves of
0.8-1.5 m at 200 km/h: most of what makes the DAF at 200-250 km/h is not in the record
(:mod:`vtdaf.model.daf_wavelengths` gives the share at each speed).  Completing a record adds it back.

**The complement.**  vtdaf band-limits a record (:func:`vtdaf.inspection.records.band_limit`, zero phase,
amplitude gain ``G(n) = |B(n)|²``, times the recording car's own filter where it is declared,
:func:`vtdaf.inspection.records.recording_gain`), so what the record holds at wavenumber n [1/m] has the power
``G² s S̄``.  The part added is a random profile of the power complement

    S_add(n) = (1 - G(n)²) s_u S̄(n)      for n ≥ n_c = 1 / sqrt(ℓ_short ℓ_long),  else 0,              (C1)

``S̄`` the config's mean spectrum (paper Eq. 7 at scale 1), ``s_u = -ln(1 - λ_u)`` the level of the waves the
record lacks, ``n_c`` the geometric centre of the band's wavelengths ℓ_short-ℓ_long [m]: the transition band is neither left empty nor counted
twice, and the long side (waves longer than the band, 42 m) is never completed.  Above the record's Nyquist
wavenumber ``G = 0``.  An unfiltered record (``filter: false``) is taken as measured exactly inside its band
(``G = 1`` there, 0 outside).  (C1) is drawn by the model's own generator
(:func:`vtdaf.model.irregularity.generate_profile` with ``energy_factor = 1 - G²``) on the model's grid
(``irregularity.dx_m``, 0.025 m), from the band's centre down to the spectrum's short end: drawn at the
record's 0.25 m it would lose everything below 0.5 m.  The completed profile is the record on the model's
grid plus the added part; the record itself passes unchanged.

**The level** ``λ_u`` is, by default, the λ of the record's shortest measured octave around the stretch (the
spectrum continues at the band's edge, :func:`vtdaf.inspection.effective_lambda.unmeasured_level`), else the
whole band's λ or a value.  The same level fills the unmeasured share of λ_eff
(:mod:`vtdaf.inspection.effective_lambda`, Eq. E2), so that λ_eff is the variance-equivalent λ of the
completed record.

**A measured short-wave record** (a rail-roughness trolley or a corrugation analyser, 0.01-1.5 m) can take
the random part's place: it measures the same waves as the record, so it is filtered by the amplitude
complement ``1 - G`` inside its own band (zero phase, by FFT; record plus part is then the track itself
wherever the short record reaches; a band that stops at the record's short edge leaves the transition band
half filled) and brought to the model's grid (band-limited,
:func:`vtdaf.inspection.records.band_limited_resample`, as the record itself is).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

__all__ = ["ShortWaves", "AddedPart", "complement_factor", "complement_band_m", "check_completable",
           "realisation_seed", "short_wave_part", "measured_short_part", "stretch_level", "stretch_centre_m",
           "added_part"]


@dataclass(frozen=True)
class ShortWaves:
    """How a record is completed: ``level`` of the waves it lacks (``"octave"``, ``"whole"`` or a λ in
    [0, 1)), ``realisations`` random parts per stretch (K ≥ 1), their ``seed`` (≥ 0) and an optional
    measured short-wave record ``record`` (a path, the band it measured ``record_band_m`` [m], its columns and
    unit as :func:`vtdaf.inspection.records.read_record` reads them) used instead of the random part."""

    level: object = "octave"
    realisations: int = 1
    seed: int = 0
    record: str | None = None
    record_band_m: tuple[float, float] | None = None
    z_column: str = "profile_mm"
    x_column: str = "position_m"
    unit: str = "mm"

    def __post_init__(self):
        from vtdaf.inspection.effective_lambda import unmeasured_level

        if isinstance(self.realisations, bool) or not isinstance(self.realisations, int) or self.realisations < 1:
            raise ValueError(f"short_waves.realisations must be an integer >= 1, got {self.realisations!r}")
        if isinstance(self.seed, bool) or not isinstance(self.seed, int) or self.seed < 0:
            raise ValueError(f"short_waves.seed must be an integer >= 0, got {self.seed!r}")
        if self.record is not None and self.realisations != 1:
            raise ValueError(f"short_waves.realisations must be 1 with a measured short-wave record (it is the "
                             f"one realisation), got {self.realisations}")
        if self.record_band_m is not None and not 0 < self.record_band_m[0] < self.record_band_m[1]:
            raise ValueError(f"short_waves.record_band_m must be [LOW, HIGH] with 0 < LOW < HIGH [m], got "
                             f"{list(self.record_band_m)}")
        if not (isinstance(self.level, str) and self.level in ("octave", "whole")):
            unmeasured_level(self.level, None, [])  # raises with the allowed values

    @classmethod
    def from_config(cls, entry: dict | None) -> "ShortWaves | None":
        """From config ``site.short_waves`` (None or ``{enabled: false}``: no completion); a record's measured
        short waves (``site.records.NAME.short_record``) are the site's to add."""
        if not entry or not entry.get("enabled", True):
            return None
        return cls(level=entry.get("level", "octave"), realisations=entry.get("realisations", 1),
                   seed=entry.get("seed", 0))


# --- the power complement of a record's band ---------------------------------------------------------------


def complement_factor(n_per_m, spec, *, amplitude: bool = False) -> np.ndarray:
    """The factor ``1 - G(n)²`` of (C1) for the prepared record ``spec``
    (:class:`vtdaf.inspection.line_profile.RecordSpectrum`: ``G²`` its ``power_gain``, vtdaf's band-limiting
    filter times the recording car's own) at wavenumbers ``n_per_m`` [1/m]: 0 below the band's geometric
    centre (the long side is never completed), 1 above the record's Nyquist wavenumber ``1/(2 dx)``; for an
    unfiltered record also 1 beyond the band's short end.  With ``amplitude``: ``1 - G``, the amplitude
    complement that a measured record of the same waves needs (the record holds ``G Z`` of the track's ``Z``,
    coherently, so that ``G Z + (1 - G) Z = Z``), where an independent random part needs the power's."""
    n = np.atleast_1d(np.asarray(n_per_m, dtype=float))
    short, long_ = spec.band_m
    centre = 1.0 / math.sqrt(short * long_)
    nyquist = 0.5 / spec.record.dx_m
    out = np.zeros_like(n)
    side = n >= centre
    below = side & (n < nyquist)
    if np.any(below):
        g2 = np.clip(np.asarray(spec.power_gain(n[below]), dtype=float) * np.ones(np.count_nonzero(below)), 0.0, 1.0)
        out[below] = 1.0 - (np.sqrt(g2) if amplitude else g2)
    out[side & (n >= nyquist)] = 1.0
    if not spec.filtered:
        out[side & (n > 1.0 / short)] = 1.0
    return np.clip(out, 0.0, 1.0)


def complement_band_m(cfg, band_m: tuple[float, float]) -> tuple[float, float]:
    """Wavelengths [m] the added part spans: the spectrum's short end on the model's grid up to the band's
    geometric centre."""
    from vtdaf.model.irregularity import shortest_wavelength

    ir = cfg.irregularity
    return shortest_wavelength(ir.wavelength_min_m, ir.dx_m), math.sqrt(band_m[0] * band_m[1])


def check_completable(cfg, band_m: tuple[float, float], dx_record_m: float) -> None:
    """ValueError when a record of band ``band_m`` [m] sampled every ``dx_record_m`` [m] lacks no short waves:
    its band reaches the spectrum's short end on the model's grid."""
    short_end, _ = complement_band_m(cfg, band_m)
    if band_m[0] <= short_end * (1.0 + 1e-9):
        raise ValueError(f"--complete / site.short_waves: the record's band {band_m[0]:g}-{band_m[1]:g} m already "
                         f"reaches the spectrum's short end ({short_end:g} m on the model's {cfg.irregularity.dx_m:g} m "
                         f"grid): it lacks no short waves to complete")


def realisation_seed(seed: int, stretch: int, realisation: int) -> int:
    """The generator's seed of the added part of realisation ``realisation`` of stretch ``stretch`` [-]: a
    function of the three alone (numpy's SeedSequence), so a stretch's parts do not depend on how many
    stretches or realisations are run."""
    return int(np.random.SeedSequence([int(seed), int(stretch), int(realisation)]).generate_state(1)[0])


def short_wave_part(cfg, spec, scale: float, length_m: float, seed: int) -> np.ndarray:
    """The added part (C1) [m] of the prepared record ``spec`` on the model's grid (``ceil(length_m / dx) + 1``
    samples of ``irregularity.dx_m``) at the level ``scale`` = s_u [-], drawn with ``seed``."""
    from vtdaf.model.irregularity import generate_profile, spectrum_options

    ir = cfg.irregularity
    opts = spectrum_options(ir)
    short, centre = complement_band_m(cfg, spec.band_m)
    opts.update(wavelength_min_m=short, wavelength_max_m=centre)
    lam = -math.expm1(-float(scale))
    _, added = generate_profile(length_m, ir.dx_m, lam, seed, **opts,
                                energy_factor=lambda f: complement_factor(f, spec))
    return added


def measured_short_part(z_m: np.ndarray, x_m: np.ndarray, dx_m: float, short_band_m: tuple[float, float], spec,
                        from_m: float, length_m: float, dx_model_m: float) -> np.ndarray:
    """A measured short-wave record (``z_m`` [m] at ``x_m`` [m] every ``dx_m`` [m], measured in
    ``short_band_m`` [m]) as the added part [m] of a stretch from ``from_m`` [m], ``length_m`` [m] on the
    model's grid: detrended, filtered by the amplitude complement ``1 - G`` of the record's band inside its
    own band (zero phase, by FFT; it measures the same waves as the record, coherently, so the power's
    ``sqrt(1 - G²)`` would count the transition band up to 1.41 times; :func:`complement_factor`), and brought to the model's grid (:func:`vtdaf.inspection.records.band_limited_resample`).  ValueError when its
    band overlaps none of the waves the main record lacks, or the stretch leaves it."""
    from scipy.signal import detrend

    from vtdaf.model.profile_run import track_samples

    lo, hi = short_band_m
    band_m = spec.band_m
    # the complement's wavelengths: the band's centre down; the short record must reach below the band's short end
    if not lo < band_m[0]:
        raise ValueError(f"the short-wave record's band {lo:g}-{hi:g} m overlaps none of the waves the record lacks "
                         f"(shorter than {band_m[0]:g} m)")
    z = detrend(np.asarray(z_m, dtype=float), type="linear")
    coeffs = np.fft.rfft(z)
    n = np.fft.rfftfreq(z.size, d=dx_m)
    amp = complement_factor(n, spec, amplitude=True)
    amp[(n < 1.0 / hi) | (n > 1.0 / lo)] = 0.0
    filtered_z = np.fft.irfft(coeffs * amp, n=z.size)
    xq = from_m + dx_model_m * np.arange(track_samples(length_m, dx_model_m))
    if xq[0] < x_m[0] - 1e-9 or xq[-1] > x_m[-1] + 1e-9:
        raise ValueError(f"the short-wave record covers {x_m[0]:g}-{x_m[-1]:g} m; the stretch needs "
                         f"{xq[0]:g}-{xq[-1]:g} m")
    from vtdaf.inspection.records import band_limited_resample

    return band_limited_resample(filtered_z, float(x_m[0]), dx_m, xq)


def stretch_level(spec, level, centre_m: float, window_m: float) -> tuple[str, float]:
    """(name, scale s_u) of the level of the waves a record lacks around a stretch centred on ``centre_m``
    [m]: from the window of ``window_m`` [m] that stretch's λ is fitted on
    (:func:`vtdaf.inspection.line_profile.centred_window`), its shortest octave (``"octave"``) or its whole
    band (``"whole"``), or a λ given."""
    from vtdaf.inspection import lambda_fit as lf
    from vtdaf.inspection.effective_lambda import unmeasured_level
    from vtdaf.inspection.line_profile import centred_window

    if not isinstance(level, str) or level not in ("octave", "whole"):
        return unmeasured_level(level, None, [])
    i0, n_win = centred_window(spec, centre_m, window_m)
    pg = lf.tapered_periodogram(spec.z_m[i0:i0 + n_win], spec.record.dx_m, lf.TAPER)
    band = lf.window_band_m(spec.band_m, n_win * spec.record.dx_m)
    whole = lf.estimate(pg, spec.model_psd, band)
    bands = lf.octave_estimates(pg, spec.model_psd, band) if level == "octave" else []
    return unmeasured_level(level, whole, bands)


@dataclass(frozen=True)
class AddedPart:
    """What completion added to one stretch: ``added_m`` [m] on the model's grid, the level's ``level`` name
    and ``level_lam`` [-], the generator's ``seed`` (-1 for a measured short-wave record) and ``source``
    (``"random"`` or the short-wave record's path)."""

    added_m: np.ndarray
    level: str
    level_lam: float
    seed: int
    source: str


def stretch_centre_m(from_m: float, length_m: float, dx_m: float) -> float:
    """The centre [m] of the stretch from ``from_m`` [m] under the model's track of ``length_m`` [m] on its
    grid of ``dx_m`` [m] (the track spans ``track_samples - 1`` steps), where its λ window is centred."""
    from vtdaf.model.profile_run import track_samples

    return from_m + 0.5 * (track_samples(length_m, dx_m) - 1) * dx_m


def added_part(spec, cfg, settings: ShortWaves, *, from_m: float, length_m: float, stretch: int, realisation: int,
               window_m: float, short_record=None, level: tuple[str, float] | None = None) -> AddedPart:
    """The part (C1) added to the stretch of the prepared record ``spec``
    (:class:`vtdaf.inspection.line_profile.RecordSpectrum`) from ``from_m`` [m], ``length_m`` [m] long: drawn at
    the level of :func:`stretch_level` (the window of ``window_m`` [m] about the stretch; ``level``, its
    (name, scale), when the caller has it already: the same for every realisation of a stretch) with
    :func:`realisation_seed` of (``settings.seed``, ``stretch``, ``realisation``), or taken from
    ``short_record`` (a :class:`vtdaf.inspection.records.Record` read from ``settings.record``)."""
    check_completable(cfg, spec.band_m, spec.record.dx_m)
    dx_model = cfg.irregularity.dx_m
    if short_record is not None:
        band = settings.record_band_m or (4.0 * short_record.dx_m, spec.band_m[0])  # four samples to the band
        z = measured_short_part(short_record.z_m, short_record.x_m, short_record.dx_m, band, spec, from_m, length_m,
                                dx_model)
        return AddedPart(z, "measured", float("nan"), -1, str(short_record.path))
    if level is None:
        level = stretch_level(spec, settings.level, stretch_centre_m(from_m, length_m, dx_model), window_m)
    name, scale = level
    seed = realisation_seed(settings.seed, stretch, realisation)
    z = short_wave_part(cfg, spec, scale, length_m, seed)
    return AddedPart(z, name, float(-math.expm1(-scale)), seed, "random")
