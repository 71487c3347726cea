"""The DAF's own wavelengths: how much of the dynamic stress each wavelength of the profile makes, per speed.

To first order the dynamic stress under a fastener is the profile filtered by the transfer ``H(n; v)`` of
the linearised car on its track (:mod:`vtdaf.model.frequency_response`, Eq. D5: the receptances of the standing
car, the wheels' phases ``e^(i 2 pi n a_j)``).  Under a profile of one-sided PSD ``S(n) = s(n) S̄(n)`` (paper
Eq. 7 with a scale ``s`` that may vary with the wavenumber n [1/m]) the dynamic stress variance is::

    Var sigma_d(v) = ∫ |H(n; v)|² s(n) S̄(n) dn                                                       (W1)

over the profile band ``[1/wavelength_max, 1/wavelength_min]``, so the share of that variance the
wavenumbers ``[n_a, n_b]`` carry at a uniform ``s`` is::

    W_v([n_a, n_b]) = ∫_{n_a}^{n_b} |H(n; v)|² S̄(n) dn  /  ∫_band |H(n; v)|² S̄(n) dn                (W2)

(:class:`VarianceWeights`), and a profile whose scale varies with n has the variance of a uniform scale
``s_eff(v) = ∫ w_v(n) s(n) dn`` with ``w_v = dW_v/dn`` (:mod:`vtdaf.inspection.effective_lambda`).  At speed v
the wavenumber n excites ``f = n v``: the waves 0.1-0.4 m are 200-1400 Hz at 300-500 km/h, so the transfer
is evaluated up to :data:`F_MAX_HZ` (the diagnosis's own grid stops at 300 Hz).

What (W1) leaves out is what the standing car leaves out (:mod:`vtdaf.model.sine_response`): at the foundation
resonance at 300-400 km/h the moving car's response is 17-27 % below ``|H|``, so the weights of the octaves
about 40 Hz are an upper bound there; and the peak factor of the DAF, the contact's nonlinearity and loss of
contact are outside any variance.  tests/test_effective_lambda.py checks the interpolated transfer against
direct solves and the shares against an adaptive quadrature; a check against time runs is still to come.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from vtdaf import tables
from vtdaf.model.frequency_response import F_MIN_HZ, Receptances, frequency_grid, receptances
from vtdaf.model.prepared import KMH

__all__ = ["F_MAX_HZ", "N_FREQUENCIES", "N_WAVENUMBERS", "VarianceWeights", "stress_receptances",
           "stress_transfer", "top_frequency_hz", "variance_weights", "config_weights", "octave_weights",
           "weight_table"]

#: Top of the transfer's frequency grid [Hz]: 500 km/h over the 0.1 m short end of the default band is 1389 Hz.
F_MAX_HZ = 1500.0
#: Frequencies of the grid, log-spaced from :data:`vtdaf.model.frequency_response.F_MIN_HZ`: steps of 3.0 %.  Against a
#: grid of 600 (1.5 %) the octave shares of (W2) move by at most 1.6e-3 at 200-500 km/h on the short test track
#: (150: 7.5e-3).  On the paper's track the grid takes about 9 s with one BLAS thread (the workflow's job:
#: 9.7 s with the model build) and 23 s with OpenBLAS's two threads (the command line).
N_FREQUENCIES = 300
#: Wavenumbers of the quadrature of (W2), log-spaced over the band.
N_WAVENUMBERS = 20000


def stress_receptances(model, f_max_hz: float = F_MAX_HZ, n: int = N_FREQUENCIES) -> Receptances:
    """:func:`vtdaf.model.frequency_response.receptances` of the model on the log grid ``F_MIN_HZ``-``f_max_hz`` [Hz]
    (``n`` frequencies): the per-wheel stress receptances every speed's weights are made from."""
    return receptances(model, frequency_grid(F_MIN_HZ, f_max_hz, n))


def top_frequency_hz(speeds_kmh, shortest_m: float) -> float:
    """The grid's top [Hz]: :data:`F_MAX_HZ`, or the fastest speed over the shortest wavelength (and 1 % more)
    where that is higher (a speed over 540 km/h, or a finer profile grid, with the default band)."""
    return max(F_MAX_HZ, 1.01 * max(float(v) for v in speeds_kmh) * KMH / float(shortest_m))


def stress_transfer(rec: Receptances, n_per_m, v_kmh: float) -> np.ndarray:
    """``H(n; v)`` of Eq. D5 [Pa/m] at wavenumbers ``n_per_m`` [1/m] and speed ``v_kmh`` [km/h]: each wheel's
    receptance interpolated in log f (real and imaginary parts, linearly) at ``f = n v``, then the wheels'
    phases applied exactly (they make the wheelbase notches).  Below the grid the receptances fall as f²
    (the statically determinate car keeps its static loads, :mod:`vtdaf.model.frequency_response`); ValueError when a
    frequency lies above it."""
    n = np.asarray(n_per_m, dtype=float)
    if not np.isfinite(v_kmh) or v_kmh <= 0:
        raise ValueError(f"speed must be > 0 km/h, got {v_kmh!r}")
    f = n * (v_kmh * KMH)
    lo, hi = rec.f_hz[0], rec.f_hz[-1]
    if np.any(f > hi * (1 + 1e-12)):
        raise ValueError(f"the transfer at {v_kmh:g} km/h needs up to {f.max():.4g} Hz; the receptances "
                         f"cover {lo:.4g}-{hi:.4g} Hz (stress_receptances(f_max_hz=...), top_frequency_hz)")
    lf, lg = np.log(np.clip(f, lo, hi)), np.log(rec.f_hz)
    below = np.where(f < lo, (f / lo) ** 2, 1.0)
    out = np.zeros(n.shape, dtype=complex)
    for j in range(rec.stress_Pa_m.shape[1]):
        g = np.interp(lf, lg, rec.stress_Pa_m[:, j].real) + 1j * np.interp(lf, lg, rec.stress_Pa_m[:, j].imag)
        out += below * g * np.exp(2j * np.pi * n * rec.wheel_offsets_m[j])
    return out


@dataclass(frozen=True)
class VarianceWeights:
    """The shares (W2) of the dynamic stress variance at one speed ``v_kmh`` [km/h] over the profile band
    ``band_m`` = (shortest, longest wavelength) [m], as the cumulative share ``cumulative`` [-] (0 at the
    band's long end, 1 at its short end) at the wavenumbers ``n_per_m`` [1/m]; ``variance_Pa2`` is the
    denominator of (W2), the dynamic stress variance at scale 1 [Pa²]."""

    v_kmh: float
    band_m: tuple[float, float]
    n_per_m: np.ndarray
    cumulative: np.ndarray
    variance_Pa2: float

    def share(self, n_low, n_high):
        """The share of the wavenumbers ``[n_low, n_high]`` [1/m] (arrays allowed), clipped to the band [-]."""
        lo, hi = np.asarray(n_low, dtype=float), np.asarray(n_high, dtype=float)
        c = lambda n: np.interp(n, self.n_per_m, self.cumulative, left=0.0, right=1.0)  # noqa: E731
        return np.maximum(c(hi) - c(lo), 0.0)

    def share_of_wavelengths(self, short_m: float, long_m: float) -> float:
        """The share of the wavelengths ``[short_m, long_m]`` [m] [-]."""
        return float(self.share(1.0 / long_m, 1.0 / short_m))


def variance_weights(rec: Receptances, v_kmh: float, mean_psd, band_m: tuple[float, float], *,
                     n: int = N_WAVENUMBERS) -> VarianceWeights:
    """(W2) at ``v_kmh`` [km/h]: ``|H(n; v)|² S̄(n)`` (``mean_psd(n)`` [m² per (1/m)]) integrated by the
    trapezoid rule in ln n over ``n`` log-spaced wavenumbers of ``band_m`` [m] and normalised."""
    short, long_ = (float(b) for b in band_m)
    if not 0.0 < short < long_:
        raise ValueError(f"band must be 0 < shortest < longest wavelength, got {band_m!r}")
    k = np.geomspace(1.0 / long_, 1.0 / short, int(n))
    density = np.abs(stress_transfer(rec, k, v_kmh)) ** 2 * mean_psd(k)      # [Pa² per (1/m)]
    integrand = density * k                                                 # d n = n d ln n
    steps = 0.5 * (integrand[1:] + integrand[:-1]) * np.diff(np.log(k))
    cum = np.concatenate([[0.0], np.cumsum(steps)])
    total = float(cum[-1])
    if not total > 0.0:
        raise ValueError(f"the stress transfer at {v_kmh:g} km/h vanishes over the band {band_m!r}")
    return VarianceWeights(float(v_kmh), (short, long_), k, cum / total, total)


def octave_weights(weights: list[VarianceWeights], bands_m) -> dict[str, np.ndarray]:
    """Columns of the shares per band of wavelength ``bands_m`` = [(short, long), ...] [m], short ones first
    (the octaves of :func:`vtdaf.model.spectra.octave_bands_m`), one row per speed and band: the
    wavelengths [m], the frequencies they excite at the speed [Hz], the ``weight`` [-] and the share of that
    band and all shorter ones ``cumulative_from_short`` [-], and the scale-1 dynamic stress variance of the
    speed [kPa²] (:data:`vtdaf.tables.DAF_WAVELENGTH_WEIGHTS`)."""
    cols = {k: [] for k in tables.DAF_WAVELENGTH_WEIGHTS.columns}
    for w in weights:
        v = w.v_kmh * KMH
        cum = 0.0
        for lo, hi in bands_m:
            share = w.share_of_wavelengths(lo, hi)
            cum += share
            for key, val in (("v_kmh", w.v_kmh), ("wavelength_min_m", lo), ("wavelength_max_m", hi),
                             ("f_low_Hz", v / hi), ("f_high_Hz", v / lo), ("weight", share),
                             ("cumulative_from_short", cum), ("variance_kPa2", w.variance_Pa2 * 1e-6)):
                cols[key].append(val)
    return {k: np.asarray(v, dtype=float) for k, v in cols.items()}


def config_weights(cfg, speeds_kmh, model=None) -> tuple[Receptances, tuple[float, float], list[VarianceWeights]]:
    """(W2) at each speed [km/h] over the config's band (the runs' band, on their grid), under its mean spectrum,
    for the config's model (built unless given): the receptances, the band [m] and one
    :class:`VarianceWeights` per speed."""
    from vtdaf.model.irregularity import config_mean_psd, shortest_wavelength

    if model is None:
        from vtdaf.model.simulate import build_model

        model = build_model(cfg)
    ir = cfg.irregularity
    band = (shortest_wavelength(ir.wavelength_min_m, ir.dx_m), float(ir.wavelength_max_m))
    psd = config_mean_psd(ir)
    rec = stress_receptances(model, top_frequency_hz(speeds_kmh, band[0]))
    return rec, band, [variance_weights(rec, float(v), psd, band) for v in speeds_kmh]


def weight_table(cfg, speeds_kmh, model=None) -> tuple[dict[str, np.ndarray], dict]:
    """The octave shares of (W2) at each speed [km/h] (:func:`config_weights`): :func:`octave_weights`'
    columns and what they were computed from (for the table's metadata)."""
    from vtdaf.model.spectra import octave_bands_m

    rec, band, weights = config_weights(cfg, speeds_kmh, model)
    info = {"band_m": list(band), "f_max_Hz": float(rec.f_hz[-1]), "frequencies": int(rec.f_hz.size),
            "x_car_m": rec.x_car_m, "fastener": rec.fastener}
    return octave_weights(weights, octave_bands_m(band)), info
