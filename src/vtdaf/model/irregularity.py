"""Random vertical track irregularity: mean PSD, λ scaling and IFTM samples.

The vertical profile of a China HSR slab track is described by the piecewise
power-law mean spectrum of paper Table 3 (paper Eq. 8). A spectrum at
track-spectrum cumulative probability λ is the mean spectrum scaled by the
χ²₂ quantile factor of paper Eq. 7, and samples of the profile are drawn with
the inverse Fourier transform method (IFTM) so that their periodogram
(paper Eq. 4) scatters about the target as χ²₂/2 (paper Eq. 6).

Conventions used throughout
---------------------------
* ``f`` is spatial frequency [1/m] (the paper's ω); wavelength is ``1/f`` [m].
* Every PSD returned by this module is ONE-SIDED: its integral over
  ``f >= 0`` is the variance of the profile.
* Profiles are in metres; Table 3 is read in mm² per (1/m) unless told
  otherwise.
"""

from __future__ import annotations

import math
import numbers

import numpy as np

from vtdaf.model.spectra import get_spectrum, table3

__all__ = [
    "TABLE3_SEGMENTS",
    "STATISTICS",
    "COEFFICIENTS",
    "shortest_wavelength",
    "spectrum_options",
    "config_mean_psd",
    "target_psd",
    "TABLE3_BREAKPOINTS",
    "mean_psd",
    "lambda_scale",
    "psd",
    "band_variance",
    "generate_profile",
    "config_profile",
    "periodogram",
]

# The default spectrum: paper Table 3, vertical profile, as (A, alpha) with S̄(f) = A / f**alpha
# (paper Eq. 8; vtdaf.model.spectra).  TB/T 3352-2014 states S in mm² per (1/m) as a ONE-SIDED density;
# hence the defaults psd_unit="mm2", sided="one".  Segment i+1 starts at TABLE3_BREAKPOINTS[i] [1/m].
TABLE3_SEGMENTS: tuple[tuple[float, float], ...] = table3().segments
TABLE3_BREAKPOINTS: tuple[float, ...] = table3().breakpoints_per_m

_UNIT_TO_M2 = {"mm2": 1e-6, "m2": 1.0}
# A two-sided table value S2 describes the same variance as a one-sided
# density of 2*S2 folded onto f >= 0.
_SIDED_TO_ONE = {"one": 1.0, "two": 2.0}
#: Which statistic of the measured periodograms Table 3 is, and the factor that turns it into the mean
#: S̄ of Eq. 7.  The paper calls Table 3 the mean spectrum ("mean").  Liu, Li and Wang (2014, Civil-Comp
#: Proc. 104, paper 97) describe the Beijing-Shanghai spectrum by its median; as every ordinate scatters
#: as S̄ χ²₂/2 (Eq. 6), an exponential law, the median is S̄ ln 2, so a median table means S̄ = table / ln 2.
STATISTICS = {"mean": 1.0, "median": 1.0 / math.log(2.0)}
#: How the generator draws the Fourier coefficient of an ordinate: complex Gaussian (the periodogram
#: scatters as χ²₂/2, Eq. 6, as for a measured Gaussian track) or the ordinate's own amplitude with a
#: uniform random phase (every ordinate carries exactly its target energy, the classic IFTM).
COEFFICIENTS = ("gaussian", "random_phase")
#: Shortest wavelength a sampled profile carries when the band is open (``wavelength_min_m = 0``), in
#: samples: the generator's own limit of 4 samples per wavelength.
OPEN_BAND_SAMPLES = 4


def shortest_wavelength(wavelength_min_m: float, dx_m: float) -> float:
    """The band's short-wave end [m]: ``wavelength_min_m``, or with 0 (Table 3's last segment open, paper
    Table 3 gives it no upper frequency) the shortest wavelength a profile sampled every ``dx_m`` [m]
    carries, ``OPEN_BAND_SAMPLES * dx_m``."""
    return float(wavelength_min_m) if wavelength_min_m > 0 else OPEN_BAND_SAMPLES * float(dx_m)


def spectrum_options(ir, dx_m: float | None = None) -> dict:
    """Keyword arguments of :func:`generate_profile` (and, less ``coefficients``, of :func:`band_variance`)
    for a config's ``irregularity`` section ``ir``: the one place where a config's reading of the spectrum
    (the spectrum by name, :mod:`vtdaf.model.spectra`, and how its table is stated) becomes generator arguments (the generated length, ``ir.generation_length_m``, is the caller's: the
    Table 7 samples are periods of their own).

    The band is the dynamic runs' (``ir.dx_m``).  A profile sampled more coarsely, every ``dx_m`` [m] (the
    Table 7 samples, ``inspection.dx_m``), carries it down to ``OPEN_BAND_SAMPLES * dx_m`` at the most: with
    the default open band and 0.25 m, 1 m.  What lies below moves no Table 7 measure (the 0.1-1 m waves
    carry 0.01 % of the variance)."""
    dx = ir.dx_m if dx_m is None else dx_m
    short = max(shortest_wavelength(ir.wavelength_min_m, ir.dx_m), OPEN_BAND_SAMPLES * float(dx))
    spectrum = get_spectrum(ir.spectrum)
    return {"segments": spectrum.segments, "breakpoints": spectrum.breakpoints_per_m, "wavelength_min_m": short,
            "wavelength_max_m": float(ir.wavelength_max_m), "sided": ir.psd_sided, "psd_unit": ir.psd_unit,
            "statistic": ir.spectrum_statistic, "coefficients": ir.coefficients}


def target_psd(f, lam, opts: dict, unit="m2"):
    """S(f, λ) of paper Eq. 7 for the reading ``opts`` (:func:`spectrum_options`) [``unit`` per (1/m)]."""
    return psd(f, lam, opts["segments"], opts["breakpoints"], unit, sided=opts["sided"],
               psd_unit=opts["psd_unit"], statistic=opts["statistic"])


def _check_spectrum(segments, breakpoints):
    """Validate a piecewise power-law spectrum; return float arrays (A, alpha, bp)."""
    try:
        seg = np.asarray(segments, dtype=float)
    except (TypeError, ValueError) as err:
        raise ValueError(
            f"segments must be a sequence of (A, alpha) pairs: got {segments!r}"
        ) from err
    if seg.ndim != 2 or seg.shape[1] != 2 or seg.shape[0] < 1:
        raise ValueError(
            f"segments must be a non-empty sequence of (A, alpha) pairs: got {segments!r}"
        )
    amp, alpha = seg[:, 0], seg[:, 1]
    for i, (a_i, al_i) in enumerate(seg):
        if not (np.isfinite(a_i) and a_i > 0):
            raise ValueError(f"segments[{i}] A must be finite and > 0: got {a_i!r}")
        if not np.isfinite(al_i):
            raise ValueError(f"segments[{i}] alpha must be finite: got {al_i!r}")
    try:
        bp = np.atleast_1d(np.asarray(breakpoints, dtype=float))
    except (TypeError, ValueError) as err:
        raise ValueError(
            f"breakpoints must be a sequence of frequencies [1/m]: got {breakpoints!r}"
        ) from err
    if bp.ndim != 1:
        raise ValueError(f"breakpoints must be one-dimensional: got {breakpoints!r}")
    if len(seg) != len(bp) + 1:
        raise ValueError(
            f"need one more segment than breakpoints: got {len(seg)} segments and "
            f"{len(bp)} breakpoints"
        )
    for i, b in enumerate(bp):
        if not (np.isfinite(b) and b > 0):
            raise ValueError(f"breakpoints[{i}] must be finite and > 0 [1/m]: got {b!r}")
        if i > 0 and not b > bp[i - 1]:
            raise ValueError(
                f"breakpoints must be strictly increasing: breakpoints[{i}] = {b!r} "
                f"<= breakpoints[{i - 1}] = {bp[i - 1]!r}"
            )
    return amp, alpha, bp


def _table_factor(unit, sided, psd_unit, statistic="mean"):
    """Factor from a table value to a one-sided mean PSD in ``unit``."""
    if statistic not in STATISTICS:
        raise ValueError(f"statistic must be one of {sorted(STATISTICS)}: got {statistic!r}")
    if unit not in _UNIT_TO_M2:
        raise ValueError(f"unit must be one of {sorted(_UNIT_TO_M2)}: got {unit!r}")
    if psd_unit not in _UNIT_TO_M2:
        raise ValueError(f"psd_unit must be one of {sorted(_UNIT_TO_M2)}: got {psd_unit!r}")
    if sided not in _SIDED_TO_ONE:
        raise ValueError(f"sided must be one of {sorted(_SIDED_TO_ONE)}: got {sided!r}")
    return STATISTICS[statistic] * _SIDED_TO_ONE[sided] * _UNIT_TO_M2[psd_unit] / _UNIT_TO_M2[unit]


def config_mean_psd(ir):
    """The mean spectrum S̄(f) [m² per (1/m)] of a config's ``irregularity`` section ``ir`` (its spectrum by name
    and how its table is read), as a function of f [1/m]."""
    opts = spectrum_options(ir)
    return lambda f: mean_psd(f, opts["segments"], opts["breakpoints"], "m2", sided=opts["sided"],
                              psd_unit=opts["psd_unit"], statistic=opts["statistic"])


def mean_psd(
    f,
    segments=TABLE3_SEGMENTS,
    breakpoints=TABLE3_BREAKPOINTS,
    unit="m2",
    *,
    sided="one",
    psd_unit="mm2",
    statistic="mean",
):
    """Mean one-sided PSD of the vertical profile, paper Eq. 8 with Table 3.

    Parameters
    ----------
    f : array_like
        Spatial frequency [1/m], every value finite and > 0.
    segments : sequence of (float, float)
        Power-law segments ``(A, alpha)``, ``S̄(f) = A / f**alpha``; ``A`` in
        ``psd_unit`` per (1/m) with ``f`` in [1/m]. Default paper Table 3.
    breakpoints : sequence of float
        Strictly increasing segment boundaries [1/m], one fewer than
        ``segments``. Segment ``i`` covers ``breakpoints[i-1] <= f <
        breakpoints[i]``; the first segment extends to ``f -> 0`` and the last
        to ``f -> inf``.
    unit : {"m2", "mm2"}
        Unit of the returned PSD: m² per (1/m) or mm² per (1/m).
    sided : {"one", "two"}
        How the table is to be read. ``"two"`` means the table is a two-sided
        density, so the returned one-sided density is twice the table value.
    psd_unit : {"mm2", "m2"}
        Unit in which the table coefficients ``A`` are given.
    statistic : {"mean", "median"}
        Which statistic of the periodograms the table is (:data:`STATISTICS`); the result is the mean.

    Returns
    -------
    numpy.ndarray
        One-sided mean PSD at ``f`` [``unit`` per (1/m)], same shape as ``f``.

    Raises
    ------
    ValueError
        If the spectrum is malformed, an option is unknown or any ``f <= 0``.
    """
    amp, alpha, bp = _check_spectrum(segments, breakpoints)
    factor = _table_factor(unit, sided, psd_unit, statistic)
    f = np.asarray(f, dtype=float)
    if not np.all(np.isfinite(f) & (f > 0)):
        bad = f[~(np.isfinite(f) & (f > 0))].ravel()[0]
        raise ValueError(f"f must be finite and > 0 [1/m]: got {bad!r}")
    # side="right" puts f equal to a breakpoint in the segment that starts there.
    idx = np.searchsorted(bp, f, side="right")
    return factor * amp[idx] / f ** alpha[idx]


def lambda_scale(lam):
    """χ²₂ quantile factor of paper Eq. 7: ``F⁻¹(λ | χ²₂) / 2 = -ln(1 - λ)``.

    Parameters
    ----------
    lam : float
        Track-spectrum cumulative probability λ [-], ``0 <= lam < 1``.

    Returns
    -------
    float
        Factor on the mean spectrum [-]: 0 at λ = 0 (smooth rail), 1 at
        λ = 1 - 1/e ≈ 0.632 (the mean spectrum), ln 100 ≈ 4.605 at λ = 0.99.

    Raises
    ------
    ValueError
        If ``lam`` is not a real number in [0, 1).
    """
    if isinstance(lam, (bool, np.bool_)) or not isinstance(lam, numbers.Real):
        raise ValueError(f"lam must be a real number in [0, 1): got {lam!r}")
    lam = float(lam)
    if not 0.0 <= lam < 1.0:  # also rejects NaN
        hint = " (lam -> 1 is an infinitely rough track)" if lam >= 1.0 else ""
        raise ValueError(f"lam must be in [0, 1): got {lam!r}{hint}")
    # χ²₂ is Exp(mean 2), so its quantile has this closed form; log1p keeps
    # accuracy for small λ.
    return -math.log1p(-lam)


def psd(
    f,
    lam,
    segments=TABLE3_SEGMENTS,
    breakpoints=TABLE3_BREAKPOINTS,
    unit="m2",
    *,
    sided="one",
    psd_unit="mm2",
    statistic="mean",
):
    """One-sided PSD at cumulative probability λ, paper Eq. 7.

    ``S(f, λ) = lambda_scale(λ) * S̄(f)``.

    Parameters
    ----------
    f : array_like
        Spatial frequency [1/m], > 0.
    lam : float
        Track-spectrum cumulative probability λ [-], ``0 <= lam < 1``.
    segments, breakpoints, unit, sided, psd_unit, statistic
        As in :func:`mean_psd`.

    Returns
    -------
    numpy.ndarray
        One-sided PSD [``unit`` per (1/m)].
    """
    return lambda_scale(lam) * mean_psd(
        f, segments, breakpoints, unit, sided=sided, psd_unit=psd_unit, statistic=statistic
    )


def check_band(wavelength_min_m, wavelength_max_m):
    """A wavelength band [m], both ends finite and > 0, min < max; returned as floats (ValueError naming the
    end otherwise; also the band-pass measures' check of their band)."""
    for name, value in (("wavelength_min_m", wavelength_min_m),
                        ("wavelength_max_m", wavelength_max_m)):
        if not (is_real(value) and math.isfinite(value) and value > 0):
            raise ValueError(f"{name} must be finite and > 0 [m]: got {value!r}")
    if not wavelength_min_m < wavelength_max_m:
        raise ValueError(
            f"wavelength_min_m must be < wavelength_max_m: got {wavelength_min_m!r} >= "
            f"{wavelength_max_m!r} [m]"
        )
    return float(wavelength_min_m), float(wavelength_max_m)


def is_real(value):
    """Whether ``value`` is a real number and not a bool (``True`` is a ``numbers.Real`` too)."""
    return isinstance(value, numbers.Real) and not isinstance(value, (bool, np.bool_))


def _interval_integrals(lo, hi, amp, alpha, bp):
    """∫ A f**-alpha df over each interval [lo[j], hi[j]] (0 < lo <= hi), in table units.

    Closed form per power-law segment, so that band variances and the
    generator's bin energies come from the same arithmetic.
    """
    edges = np.concatenate(([0.0], bp, [np.inf]))
    total = np.zeros(np.shape(lo))
    for a_i, al_i, e0, e1 in zip(amp, alpha, edges[:-1], edges[1:]):
        a = np.clip(lo, e0, e1)
        b = np.clip(hi, e0, e1)
        if abs(al_i - 1.0) < 1e-12:
            total += a_i * np.log(b / a)
        else:
            total += a_i * (b ** (1.0 - al_i) - a ** (1.0 - al_i)) / (1.0 - al_i)
    return total


def band_variance(
    lam,
    *,
    wavelength_min_m=2.0,
    wavelength_max_m=200.0,
    segments=TABLE3_SEGMENTS,
    breakpoints=TABLE3_BREAKPOINTS,
    sided="one",
    psd_unit="mm2",
    statistic="mean",
):
    """Variance of the band-limited profile: ∫ S(f, λ) df over the band.

    The integral of the one-sided PSD (paper Eqs. 7-8) from
    ``1/wavelength_max_m`` to ``1/wavelength_min_m``, evaluated in closed form
    segment by segment.

    Parameters
    ----------
    lam : float
        Track-spectrum cumulative probability λ [-], ``0 <= lam < 1``.
    wavelength_min_m, wavelength_max_m : float
        Shortest and longest wavelength of the band [m].
    segments, breakpoints, sided, psd_unit, statistic
        As in :func:`mean_psd`.

    Returns
    -------
    float
        Variance of the profile [m²]; its square root is the standard deviation.
    """
    scale = lambda_scale(lam)
    check_band(wavelength_min_m, wavelength_max_m)
    amp, alpha, bp = _check_spectrum(segments, breakpoints)
    factor = _table_factor("m2", sided, psd_unit, statistic)
    lo, hi = np.array([1.0 / wavelength_max_m]), np.array([1.0 / wavelength_min_m])
    return scale * factor * float(_interval_integrals(lo, hi, amp, alpha, bp)[0])


def generate_profile(
    length_m,
    dx_m,
    lam,
    seed,
    *,
    wavelength_min_m=2.0,
    wavelength_max_m=200.0,
    segments=TABLE3_SEGMENTS,
    breakpoints=TABLE3_BREAKPOINTS,
    sided="one",
    psd_unit="mm2",
    statistic="mean",
    coefficients="gaussian",
    generation_length_m=0.0,
    energy_factor=None,
):
    """Sample a random vertical profile by the inverse Fourier transform method.

    The profile is generated as one period of length ``N * dx_m`` on the
    frequency grid ``f_k = k / (N dx_m)``, ``Δf = 1/(N dx_m)``. Each ordinate
    in the band ``[1/wavelength_max_m, 1/wavelength_min_m]`` gets a complex
    Gaussian coefficient whose real and imaginary parts are independent
    N(0, 1) draws times ``sqrt(E_k / 4)``, ``E_k = ∫_bin_k S(f, λ) df`` being
    the target energy (paper Eq. 7) of the ordinate's bin; every other
    ordinate, the mean included, is zero. Because both parts are Gaussian, the
    periodogram of the full period divided by ``E_k / Δf ≈ S(f_k, λ)`` is
    exactly χ²₂/2 distributed (paper Eqs. 5-6), as for a measured Gaussian
    track, rather than identically 1 as with random phases alone.  With
    ``coefficients="random_phase"`` each ordinate instead has the modulus
    ``sqrt(E_k / 2)`` and a uniform random phase (the phase of the same two
    draws), so that every ordinate carries exactly its target energy: the
    classic IFTM with "the same amplitude-frequency characteristics" (paper
    Sec. 2.2.2).

    Variance convention: the bins are bounded by the midpoints between
    ordinates and, at the ends, by the band limits, so for the generation
    length ``E[eta²] = ∫_band S(f, λ) df`` (one-sided PSD), which is
    :func:`band_variance`. Interior ordinates carry ``S(f_k) Δf`` to
    O(Δf²); the first and last carry whatever part of the band lies beyond
    the midpoint to their neighbour.

    Parameters
    ----------
    length_m : float
        Length of the returned profile [m], > 0.
    dx_m : float
        Sample spacing [m], in ``(0, wavelength_min_m / 4]`` so that the
        shortest wavelength has at least 4 samples.
    lam : float
        Track-spectrum cumulative probability λ [-], ``0 <= lam < 1``.
    seed : int
        Seed for ``numpy.random.default_rng``, >= 0.
    wavelength_min_m, wavelength_max_m : float
        Band limits [m].  The defaults are the 2-200 m the paper's text gives for
        the samples of its Fig. 3; a config's reading (by default Table 3 open down
        to 4 samples per wavelength) comes from :func:`spectrum_options`.
    segments, breakpoints, sided, psd_unit, statistic
        As in :func:`mean_psd`.
    coefficients : {"gaussian", "random_phase"}
        How each ordinate's Fourier coefficient is drawn (:data:`COEFFICIENTS`).
    generation_length_m : float
        Least length [m] of the profile generated as one period (rounded up,
        like ``length_m``, to a power of two of samples), of which the first
        ``length_m`` are returned; 0 (default) or anything shorter than
        ``length_m`` generates ``length_m``.  A longer period puts ordinates
        closer together and changes the draws.
    energy_factor : callable or None
        ``energy_factor(f)`` [-], an array of factors in [0, 1] at the in-band
        ordinates' frequencies ``f`` [1/m], multiplying each ordinate's energy:
        a profile of the spectrum ``energy_factor(f) S(f, λ)`` (the waves a
        measured record lacks, :mod:`vtdaf.inspection.short_waves`).  None: 1.
        The draws do not depend on it.

    Returns
    -------
    x_m : numpy.ndarray
        Positions ``dx_m * arange(n)`` [m], ``n = ceil(length_m / dx_m) + 1``.
    eta_m : numpy.ndarray
        Vertical irregularity at ``x_m`` [m].

    Notes
    -----
    ``N`` is the smallest power of two with ``N >= n``, so the periodic
    generation length ``N dx_m >= length_m + dx_m``, and the first ``n``
    samples of the period are returned. When ``N dx_m`` is shorter than
    ``wavelength_max_m`` the band's longest wavelengths have no ordinate of
    their own; their energy goes to the lowest in-band ordinate (see the
    variance convention), which keeps the variance but not the wavelength.
    The random draws depend on ``seed`` and ``N`` only, never on ``lam`` or
    the spectrum, so one seed at two λ values gives profiles in the exact
    ratio ``sqrt(lambda_scale(lam2) / lambda_scale(lam1))``.

    Raises
    ------
    ValueError
        If any argument is outside its range; the message names it.
    """
    if not (is_real(length_m) and math.isfinite(length_m) and length_m > 0):
        raise ValueError(f"length_m must be finite and > 0 [m]: got {length_m!r}")
    check_band(wavelength_min_m, wavelength_max_m)
    dx_max = wavelength_min_m / 4.0
    if not (is_real(dx_m) and 0 < dx_m <= dx_max):
        raise ValueError(
            f"dx_m must be in (0, wavelength_min_m/4] = (0, {dx_max!r}] [m] so the "
            f"shortest wavelength has >= 4 samples: got {dx_m!r}"
        )
    if isinstance(seed, (bool, np.bool_)) or not isinstance(seed, numbers.Integral) or seed < 0:
        raise ValueError(f"seed must be a non-negative int: got {seed!r}")
    if coefficients not in COEFFICIENTS:
        raise ValueError(f"coefficients must be one of {list(COEFFICIENTS)}: got {coefficients!r}")
    if not (is_real(generation_length_m) and math.isfinite(generation_length_m) and generation_length_m >= 0):
        raise ValueError(f"generation_length_m must be finite and >= 0 [m]: got {generation_length_m!r}")
    scale = lambda_scale(lam)

    n = math.ceil(length_m / dx_m) + 1
    n_gen = max(n, math.ceil(generation_length_m / dx_m) + 1)
    big_n = 1 << (n_gen - 1).bit_length()
    df = 1.0 / (big_n * dx_m)

    rng = np.random.default_rng(int(seed))
    # Drawn for every rfft ordinate, in a fixed order, before anything that
    # depends on λ or the band, so the draws are a function of (seed, N) only.
    gauss = rng.standard_normal((2, big_n // 2 + 1))

    f = np.arange(big_n // 2 + 1) * df
    # Relative slack so a band edge that falls on a grid frequency is kept
    # despite rounding in 1/wavelength.
    in_band = (f >= (1.0 / wavelength_max_m) * (1 - 1e-12)) & (
        f <= (1.0 / wavelength_min_m) * (1 + 1e-12)
    )
    k_band = np.flatnonzero(in_band)
    if k_band.size == 0:
        raise ValueError(
            f"no grid frequency k/(N dx_m) with N dx_m = {big_n * dx_m!r} m falls in the band "
            f"{wavelength_min_m!r}-{wavelength_max_m!r} m: widen the band or increase length_m"
        )
    amp_t, alpha_t, bp_t = _check_spectrum(segments, breakpoints)
    factor = _table_factor("m2", sided, psd_unit, statistic)
    # Each ordinate carries the mean-spectrum energy of its own bin: edges at
    # the midpoints between ordinates, the outer ones moved onto the band
    # limits. The bins then tile the band, so E[eta²] equals band_variance()
    # on any grid; a point sample S(f_k) Δf would be off by O(Δf S(f_lo)),
    # 2.5 % at N dx_m = 8192 m because the spectrum is steepest at f_lo.
    f_b = f[k_band]
    lo = np.maximum(f_b - 0.5 * df, 1.0 / wavelength_max_m)
    hi = np.minimum(f_b + 0.5 * df, 1.0 / wavelength_min_m)
    lo[0], hi[-1] = 1.0 / wavelength_max_m, 1.0 / wavelength_min_m
    energy = np.zeros_like(f)
    energy[k_band] = factor * _interval_integrals(lo, hi, amp_t, alpha_t, bp_t)
    if energy_factor is not None:
        weight = np.asarray(energy_factor(f_b), dtype=float)
        if weight.shape != f_b.shape or not np.all((weight >= 0.0) & (weight <= 1.0)):
            raise ValueError("energy_factor(f) must give a factor in [0, 1] at every in-band ordinate")
        energy[k_band] *= weight
    # irfft divides by N and doubles the interior ordinates; with
    # X_k = N sqrt(E_k / 4) (g1 + i g2) the k-th cosine has variance E_k.
    amp = big_n * np.sqrt(energy / 4.0)
    if coefficients == "gaussian":
        coeff = amp * (gauss[0] + 1j * gauss[1])
    else:
        # |X_k| = N sqrt(E_k / 2): the k-th cosine then has the variance E_k exactly, not on average
        coeff = amp * math.sqrt(2.0) * np.exp(1j * np.arctan2(gauss[1], gauss[0]))
    base = np.fft.irfft(coeff, n=big_n)[:n]
    # λ enters only here, as one scalar factor, which makes the profiles at
    # two λ values exactly proportional.
    eta_m = math.sqrt(scale) * base
    x_m = dx_m * np.arange(n)
    return x_m, eta_m


def config_profile(ir, length_m: float, lam: float, seed: int) -> tuple[np.ndarray, np.ndarray]:
    """The vertical profile (x [m], eta [m]) of ``length_m`` [m] that a config's ``irregularity`` section
    ``ir`` gives at λ and seed: :func:`generate_profile` on the config's reading (:func:`spectrum_options`)."""
    return generate_profile(length_m, ir.dx_m, lam, seed, generation_length_m=ir.generation_length_m,
                            **spectrum_options(ir))


def periodogram(eta_m, dx_m):
    """One-sided periodogram of a profile, paper Eq. 4 in physical units.

    With ``X_k = Σ_n eta_n exp(-2πi k n / N)`` (numpy's forward FFT, the
    paper's ``X[k]``), the estimate is ``S_k = 2 |X_k|² dx_m / N`` for
    ``0 < k < N/2`` and ``|X_k|² dx_m / N`` at ``k = 0`` and, for even ``N``,
    at ``k = N/2``. That is the paper's ``|X[k]|²/N`` converted from a
    two-sided density per unit of normalised frequency to a one-sided density
    per (1/m), so that ``Σ_k S_k Δf = mean(eta_m²)`` with ``Δf = 1/(N dx_m)``
    (Parseval). No window and no detrending are applied; for a Gaussian
    profile ``S_k / S(f_k)`` is χ²₂/2 distributed (paper Eq. 6), which is the
    scatter of a single sample about the mean spectrum (paper Fig. 2).

    Parameters
    ----------
    eta_m : array_like
        One-dimensional profile [m], at least 2 samples, evenly spaced.
    dx_m : float
        Sample spacing [m], > 0.

    Returns
    -------
    f : numpy.ndarray
        Spatial frequencies ``k / (N dx_m)``, ``k = 0 .. N//2`` [1/m].
    s_one_sided : numpy.ndarray
        One-sided PSD estimate [m² per (1/m)].
    """
    eta = np.asarray(eta_m, dtype=float)
    if eta.ndim != 1 or eta.size < 2:
        raise ValueError(f"eta_m must be one-dimensional with >= 2 samples: got shape {eta.shape}")
    if not (is_real(dx_m) and math.isfinite(dx_m) and dx_m > 0):
        raise ValueError(f"dx_m must be finite and > 0 [m]: got {dx_m!r}")
    n = eta.size
    spec = np.fft.rfft(eta)
    s = np.abs(spec) ** 2 * (dx_m / n)
    # Fold negative frequencies onto positive ones; DC and Nyquist have no twin.
    s[1:(n + 1) // 2] *= 2.0
    f = np.fft.rfftfreq(n, d=dx_m)
    return f, s
