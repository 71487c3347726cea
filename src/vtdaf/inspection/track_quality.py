"""Track-inspection measures of a vertical profile: the management values of paper Table 7.

A railway line's vertical track geometry is judged by four kinds of number (paper §4.1, Table 7):
the mid-chord offset on a 10 m chord (MCO, static inspection), the multipoint chord reference
checks "5 m/30 m" and "150 m/300 m" of ballastless track (MCR, static inspection), and the
band-pass filtered profile in the bands 1.5-42 m and 1.5-120 m that track inspection cars
report. This module computes each of them from a uniformly sampled profile, gives each one's
transfer function ``|H(n)|`` so that its variance follows from a PSD,
``σ² = ∫ S(n) |H(n)|² dn`` (one-sided ``S``, see :mod:`vtdaf.model.irregularity`), and offers one
dispatch by name (:data:`MEASURES`, :func:`measure`, :func:`peak`,
:func:`measure_std_from_psd`).

Conventions
-----------
* ``n`` is spatial frequency [1/m]; wavelength is ``Λ = 1/n`` [m].
* Every measure is linear in the profile, so it comes out in the unit the profile goes in. The
  project's profiles are in metres (:func:`vtdaf.model.irregularity.generate_profile`), so every
  measure here is in metres too; Table 7's management values are in mm (multiply by 1e3).
* Positions are measured from the profile's first sample, ``x_i = i * dx``.
* Chord lengths and point spacings must be whole multiples of ``dx`` so that chord ends and
  measuring points fall on samples; nothing is interpolated.
"""

from __future__ import annotations

import math
import numbers

import numpy as np
from scipy import signal

# The profile generator's own checks of a real number and of a wavelength band, with the same messages.
from vtdaf.model.irregularity import check_band, is_real

__all__ = [
    "MEASURES",
    "MCR_PAIRS",
    "BANDPASS_METHODS",
    "mco",
    "mco_transfer",
    "mcr",
    "mcr_offsets",
    "mcr_transfer",
    "bandpass",
    "bandpass_transfer",
    "transfer",
    "measure",
    "peak",
    "measure_std_from_psd",
]

#: The management-value measures of paper Table 7, by name. Every one maps a profile in metres
#: to a measure in metres (the unit in is the unit out; see the module docstring).
MEASURES: dict[str, dict] = {
    "mco10": {"kind": "mco", "chord_m": 10.0,
              "description": "mid-chord offset, 10 m chord"},
    "mcr5_30": {"kind": "mcr", "chord_m": 30.0, "spacing_m": 5.0, "pairs": "all",
                "description": "versine difference of points 5 m apart on a 30 m chord"},
    "mcr150_300": {"kind": "mcr", "chord_m": 300.0, "spacing_m": 150.0, "pairs": "all",
                   "description": "versine difference of points 150 m apart on a 300 m chord"},
    "bp1.5_42": {"kind": "bandpass", "wavelength_min_m": 1.5, "wavelength_max_m": 42.0,
                 "method": "ideal", "description": "band-pass 1.5-42 m, ideal zero-phase"},
    "bp1.5_120": {"kind": "bandpass", "wavelength_min_m": 1.5, "wavelength_max_m": 120.0,
                  "method": "ideal", "description": "band-pass 1.5-120 m, ideal zero-phase"},
}

MCR_PAIRS = ("all", "grid", "centre")
BANDPASS_METHODS = ("ideal", "butterworth")

# Tolerance when asking whether a length is a whole number of samples.
_STEP_RTOL = 1e-9


# --- input checks ----------------------------------------------------------------------------


def _check_positive(name, value, unit="m"):
    if not (is_real(value) and math.isfinite(value) and value > 0):
        raise ValueError(f"{name} must be finite and > 0 [{unit}]: got {value!r}")
    return float(value)


def _check_profile(profile):
    y = np.asarray(profile, dtype=float)
    if y.ndim != 1 or y.size < 2:
        raise ValueError(f"profile must be one-dimensional with >= 2 samples: got shape {y.shape}")
    if not np.all(np.isfinite(y)):
        raise ValueError("profile must be finite: it holds NaN or inf")
    return y


def _steps(name, length_m, dx):
    """Number of samples ``length_m / dx``; ValueError unless it is a positive whole number."""
    k = length_m / dx
    k_int = round(k)
    if k_int < 1 or abs(k - k_int) > _STEP_RTOL * max(1.0, k):
        raise ValueError(
            f"{name} must be a positive whole multiple of dx = {dx!r} m: got {length_m!r} m "
            f"({k!r} samples)"
        )
    return k_int


def _check_fits(name, length_m, steps, y, dx):
    if steps > y.size - 1:
        raise ValueError(
            f"{name} = {length_m!r} m is longer than the profile ({(y.size - 1) * dx!r} m = "
            f"{y.size} samples at dx = {dx!r} m)"
        )


def _check_n(n):
    n = np.asarray(n, dtype=float)
    if not np.all(np.isfinite(n) & (n >= 0)):
        raise ValueError("n must be finite and >= 0 [1/m]")
    return n


# --- mid-chord offset ------------------------------------------------------------------------


def mco(profile, dx, chord_m=10.0):
    """Mid-chord offset (MCO, versine) of a vertical profile on a chord of length L.

    ``m(x) = y(x) - [y(x - L/2) + y(x + L/2)] / 2``: the height of the rail at the middle of a
    chord of length ``L`` above the chord (paper §4.1, Table 7, "MCO method (10 m)").

    Only positions where the whole chord lies on the profile are returned, so the first and last
    ``L/2`` of the profile give no value.

    Parameters
    ----------
    profile : array_like
        Vertical profile ``y`` at ``x_i = i * dx`` [m, or any length unit], >= 2 samples.
    dx : float
        Sample spacing [m], > 0.
    chord_m : float
        Chord length ``L`` [m], > 0; ``L/2`` must be a whole multiple of ``dx`` and ``L`` no
        longer than the profile.

    Returns
    -------
    x_m : numpy.ndarray
        Chord midpoints ``x`` [m], from ``L/2`` to ``(N - 1) dx - L/2``.
    offset : numpy.ndarray
        ``m(x)`` in the unit of ``profile``.

    Notes
    -----
    For ``y = A sin(2πx/Λ)`` the result is ``A (1 - cos(πL/Λ)) sin(2πx/Λ)``, in phase with
    the profile; see :func:`mco_transfer`.

    Raises
    ------
    ValueError
        If ``dx <= 0``, ``chord_m/2`` is not a multiple of ``dx``, or the chord is longer than
        the profile; the message names the argument.
    """
    dx = _check_positive("dx", dx)
    y = _check_profile(profile)
    chord_m = _check_positive("chord_m", chord_m)
    half = _steps("chord_m/2", chord_m / 2.0, dx)
    _check_fits("chord_m", chord_m, 2 * half, y, dx)
    mid = y[half:y.size - half]
    offset = mid - 0.5 * (y[:y.size - 2 * half] + y[2 * half:])
    x_m = dx * np.arange(half, y.size - half)
    return x_m, offset


def mco_transfer(n, chord_m=10.0):
    """Transfer function of the mid-chord offset: ``|H(n)| = 1 - cos(π n L)``.

    From ``m(x) = y(x) - [y(x - L/2) + y(x + L/2)]/2`` with ``y = exp(2πi n x)``: ``H(n) =
    1 - cos(π n L)``, real and >= 0, so a sine of wavelength ``Λ = 1/n`` and amplitude ``A``
    gives an MCO of amplitude ``A (1 - cos(πL/Λ))``: zero at ``Λ = L/(2k)``, 2 (twice the
    amplitude) at ``Λ = L/(2k+1)``, ``≈ (π L n)²/2`` for long waves.

    Parameters
    ----------
    n : array_like
        Spatial frequency [1/m], >= 0.
    chord_m : float
        Chord length ``L`` [m], > 0.

    Returns
    -------
    numpy.ndarray
        ``|H(n)|`` [-], shape of ``n``.
    """
    chord_m = _check_positive("chord_m", chord_m)
    n = _check_n(n)
    return 1.0 - np.cos(np.pi * n * chord_m)


# --- multipoint chord reference --------------------------------------------------------------


def mcr_offsets(chord_m, spacing_m, pairs="all", dx=None):
    """Positions of the first point of each measured pair on the chord, from the chord start [m].

    Parameters
    ----------
    chord_m : float
        Chord length ``Lc`` [m].
    spacing_m : float
        Distance ``s`` between the two points of a pair [m], ``0 < s < Lc``.
    pairs : {"all", "grid", "centre"} or array_like
        Which pairs of points ``s`` apart on the chord are taken (see :func:`mcr`):
        ``"all"``: every sampled offset ``p = 0, dx, 2 dx, ..., Lc - s`` (needs ``dx``);
        ``"grid"``: ``p = 0, s, 2s, ..., Lc - s``, points every ``s`` from one chord end to the
        other (``Lc/s`` must be whole);
        ``"centre"``: the one pair placed symmetrically, ``p = (Lc - s)/2``;
        or explicit offsets [m] in ``[0, Lc - s]``.
    dx : float or None
        Sample spacing [m]; required for ``"all"``.

    Returns
    -------
    numpy.ndarray
        Offsets ``p`` [m], increasing.
    """
    chord_m = _check_positive("chord_m", chord_m)
    spacing_m = _check_positive("spacing_m", spacing_m)
    if not spacing_m < chord_m:
        raise ValueError(f"spacing_m must be < chord_m: got {spacing_m!r} >= {chord_m!r} [m]")
    span = chord_m - spacing_m
    if isinstance(pairs, str):
        if pairs == "all":
            if dx is None:
                raise ValueError('dx is required with pairs="all" (offsets step by dx)')
            dx = _check_positive("dx", dx)
            k = _steps("chord_m - spacing_m", span, dx)
            return dx * np.arange(k + 1)
        if pairs == "grid":
            m = chord_m / spacing_m
            if abs(m - round(m)) > _STEP_RTOL * m:
                raise ValueError(
                    f'pairs="grid" needs chord_m / spacing_m whole: got {chord_m!r} / '
                    f"{spacing_m!r} = {m!r}"
                )
            return spacing_m * np.arange(round(m))
        if pairs == "centre":
            return np.array([0.5 * span])
        raise ValueError(f"pairs must be one of {MCR_PAIRS} or an array of offsets [m]: got {pairs!r}")
    try:
        p = np.atleast_1d(np.asarray(pairs, dtype=float))
    except (TypeError, ValueError) as err:
        raise ValueError(f"pairs must be one of {MCR_PAIRS} or an array of offsets [m]: got {pairs!r}") from err
    if p.ndim != 1 or p.size == 0:
        raise ValueError(f"pairs offsets must be a non-empty 1-D array [m]: got {pairs!r}")
    tol = _STEP_RTOL * chord_m
    if not np.all(np.isfinite(p) & (p >= -tol) & (p <= span + tol)):
        raise ValueError(
            f"pairs offsets must lie in [0, chord_m - spacing_m] = [0, {span!r}] m: got {pairs!r}"
        )
    return np.sort(p)


def _mcr_parts(profile, dx, chord_m, spacing_m, pairs):
    """Validated pieces of the MCR: (y, sample offsets k_p, s steps, Lc steps, x_start, p_m)."""
    dx = _check_positive("dx", dx)
    y = _check_profile(profile)
    chord_m = _check_positive("chord_m", chord_m)
    spacing_m = _check_positive("spacing_m", spacing_m)
    p_m = mcr_offsets(chord_m, spacing_m, pairs, dx)
    n_c = _steps("chord_m", chord_m, dx)
    n_s = _steps("spacing_m", spacing_m, dx)
    k_p = np.array([_steps("pairs offset", p, dx) if p > 0.5 * dx else 0 for p in p_m])
    if not np.allclose(k_p * dx, p_m, rtol=0, atol=_STEP_RTOL * chord_m):
        raise ValueError(f"pairs offsets must be whole multiples of dx = {dx!r} m: got {p_m!r}")
    _check_fits("chord_m", chord_m, n_c, y, dx)
    x_start = dx * np.arange(y.size - n_c)
    return y, k_p, n_s, n_c, x_start, p_m


def _mcr_columns(y, k_p, n_s, n_c):
    """Yield Δ for each pair offset in turn, one 1-D array over chord starts."""
    n_pos = y.size - n_c
    # The chord enters Δ only through its slope times s: Δ = D_s(x0 + p) + (s/Lc) C(x0).
    chord_term = (n_s / n_c) * (y[n_c:n_c + n_pos] - y[:n_pos])
    d_s = y[:y.size - n_s] - y[n_s:]
    for k in k_p:
        yield d_s[k:k + n_pos] + chord_term


def mcr(profile, dx, chord_m=30.0, spacing_m=5.0, *, pairs="all"):
    """Multipoint chord reference (MCR) check: versine differences of points ``s`` apart on a chord.

    The static-geometry acceptance of ballastless track in China (TB 10754-2010, Table of static
    track geometry tolerances; likewise TB 10601-2009 and Q/CR 9211) and Germany (DB AG,
    "Anforderungskatalog zum Bau der Festen Fahrbahn") limits, besides the 10 m MCO, the
    difference between the *measured* and the *design* versine difference of two points ``s``
    apart on a chord ``Lc``: short wave 2 mm for ``s = 8a``, ``Lc = 48a`` and long wave 10 mm
    for ``s = 240a``, ``Lc = 480a``, ``a`` the fastener spacing (≈ 0.625 m: 5 m/30 m and
    150 m/300 m; paper Table 7, "MCR method"). With a chord from ``x0`` to ``x0 + Lc`` and the
    offset of the rail from it

        ``h(x; x0) = y(x) - y(x0) - (x - x0) [y(x0 + Lc) - y(x0)] / Lc``,

    the measure for the pair at ``x0 + p`` and ``x0 + p + s`` is

        ``Δ(x0, p) = h(x0 + p) - h(x0 + p + s) - [h_design(x0 + p) - h_design(x0 + p + s)]``
        ``         = y(x0 + p) - y(x0 + p + s) + (s/Lc) [y(x0 + Lc) - y(x0)]``,

    the second line for a profile ``y`` measured from a straight (constant-grade) design line,
    whose design versines are zero. ``y`` here is the irregularity, so that is the case.

    Which chords and pairs: this is a *reading* of the standards, whose text was not at hand to
    quote (checked from memory of TB 10754-2010, not from the document); the standards say only
    "points spaced ``s`` on a chord ``Lc``". The chord is laid at every sample, ``x0 = 0, dx,
    2dx, ...``, with both ends on the profile, and by default (``pairs="all"``) every pair of
    sampled points ``s`` apart on it is taken, ``p = 0, dx, ..., Lc - s`` ("any two points 5 m
    apart on any 30 m chord"; with ``dx = a`` these are the fastener points as a track trolley
    sees them). ``pairs="grid"`` takes only points every ``s`` from one chord end,
    ``p = 0, s, ..., Lc - s`` (for 150 m/300 m this is ``∓`` the 300 m mid-chord offset);
    ``pairs="centre"`` only the symmetric pair ``p = (Lc - s)/2``, which is also the only
    placement whose design value is zero on a constant vertical curve.

    Parameters
    ----------
    profile : array_like
        Vertical irregularity ``y`` at ``x_i = i * dx`` [m, or any length unit].
    dx : float
        Sample spacing [m], > 0.
    chord_m : float
        Chord length ``Lc`` [m], a whole multiple of ``dx``, no longer than the profile.
    spacing_m : float
        Point spacing ``s`` [m], a whole multiple of ``dx``, ``0 < s < Lc``.
    pairs : {"all", "grid", "centre"} or array_like
        Pair placements on the chord, see above and :func:`mcr_offsets`; explicit offsets [m]
        must be multiples of ``dx``.

    Returns
    -------
    x_start_m : numpy.ndarray
        Chord start positions ``x0`` [m], ``0 .. (N - 1) dx - Lc``.
    offsets_m : numpy.ndarray
        Pair offsets ``p`` [m] from the chord start.
    delta : numpy.ndarray
        ``Δ(x0, p)``, shape ``(len(x_start_m), len(offsets_m))``, unit of ``profile``. For
        ``pairs="all"`` this holds ``N (Lc - s)/dx`` values; :func:`peak` avoids building it.

    Notes
    -----
    The transfer function for one placement is derived in :func:`mcr_transfer`.

    Raises
    ------
    ValueError
        On a bad ``dx``, lengths that are not multiples of ``dx``, ``s >= Lc``, a chord longer
        than the profile or an unknown ``pairs``; the message names the argument.
    """
    y, k_p, n_s, n_c, x_start, p_m = _mcr_parts(profile, dx, chord_m, spacing_m, pairs)
    delta = np.empty((x_start.size, k_p.size))
    for j, col in enumerate(_mcr_columns(y, k_p, n_s, n_c)):
        delta[:, j] = col
    return x_start, p_m, delta


def mcr_transfer(n, chord_m=30.0, spacing_m=5.0, *, pairs="all", dx=None):
    """RMS transfer function of the MCR check over its pair placements.

    For ``y = exp(2πi n x)`` the check of the pair at offset ``p`` (see :func:`mcr`) is
    ``Δ = H_p(n) exp(2πi n x0)`` with

        ``H_p = e^{iωp} (1 - e^{iωs}) + (s/Lc)(e^{iωLc} - 1)``,  ``ω = 2πn``,

    and, writing ``q = p - (Lc - s)/2`` for the pair's distance from the chord centre,

        ``|H_p|² = 4 [sin²(πns) + r² sin²(πnLc) - 2r sin(πns) sin(πnLc) cos(2πnq)]``,  ``r = s/Lc``.

    The symmetric pair (``q = 0``) gives ``|H| = 2 |sin(πns) - r sin(πnLc)|``, a sine of
    amplitude ``A`` and wavelength ``Λ`` a check of amplitude ``2A |sin(πs/Λ) - (s/Lc)
    sin(πLc/Λ)|``, ``≈ π³ s (Lc² - s²) n³ / 3`` for long waves; any other placement has
    ``|H_p| ≈ 4π² s |q| n²`` there. Returned is the root mean square over the
    placements, ``sqrt(mean_p |H_p|²)``, i.e. the cosine replaced by its mean over ``q``, so
    that ``∫ S |H|² dn`` is the mean square of all values that :func:`mcr` returns. For
    ``pairs="all"`` and ``dx=None`` the continuous limit ``mean cos = sinc(n (Lc - s))`` is
    used (``sinc(u) = sin(πu)/(πu)``).

    Parameters
    ----------
    n : array_like
        Spatial frequency [1/m], >= 0.
    chord_m, spacing_m : float
        Chord ``Lc`` and point spacing ``s`` [m].
    pairs : {"all", "grid", "centre"} or array_like
        As in :func:`mcr`.
    dx : float or None
        Sample spacing [m]; with ``"all"``, ``None`` means every offset (continuous limit).

    Returns
    -------
    numpy.ndarray
        RMS ``|H(n)|`` [-], shape of ``n``.
    """
    chord_m = _check_positive("chord_m", chord_m)
    spacing_m = _check_positive("spacing_m", spacing_m)
    n = _check_n(n)
    if isinstance(pairs, str) and pairs == "all" and dx is None:
        if not spacing_m < chord_m:
            raise ValueError(f"spacing_m must be < chord_m: got {spacing_m!r} >= {chord_m!r} [m]")
        mean_cos = np.sinc(n * (chord_m - spacing_m))
    else:
        q = mcr_offsets(chord_m, spacing_m, pairs, dx) - 0.5 * (chord_m - spacing_m)
        mean_cos = np.zeros_like(n)
        for q_j in q:
            mean_cos += np.cos(2.0 * np.pi * n * q_j)
        mean_cos /= q.size
    r = spacing_m / chord_m
    s_s = np.sin(np.pi * n * spacing_m)
    s_l = np.sin(np.pi * n * chord_m)
    h2 = 4.0 * (s_s ** 2 + r ** 2 * s_l ** 2 - 2.0 * r * s_s * s_l * mean_cos)
    # Rounding can leave -1e-17 where |H| -> 0 (n -> 0).
    return np.sqrt(np.maximum(h2, 0.0))


# --- band-pass -------------------------------------------------------------------------------


def _butter_sos(wavelength_min_m, wavelength_max_m, order, dx):
    if isinstance(order, (bool, np.bool_)) or not isinstance(order, numbers.Integral) or order < 1:
        raise ValueError(f"order must be a positive int: got {order!r}")
    return signal.butter(int(order), [1.0 / wavelength_max_m, 1.0 / wavelength_min_m],
                         btype="bandpass", fs=1.0 / dx, output="sos")


def _check_nyquist(wavelength_min_m, dx):
    if not 2.0 * dx <= wavelength_min_m:
        raise ValueError(
            f"dx must be <= wavelength_min_m / 2 = {wavelength_min_m / 2.0!r} m so the band's "
            f"shortest wavelength is resolved: got {dx!r} m"
        )


def bandpass(profile, dx, wavelength_min_m, wavelength_max_m, *, method="ideal", order=4):
    """Zero-phase band-pass filtered profile, wavelengths ``λ_min`` to ``λ_max``.

    What a track inspection car reports (paper §4.1, Table 7, "Band-pass filtering method",
    1.5-42 m and 1.5-120 m).

    ``method="ideal"`` (default): ``Y_k`` the FFT of the whole record, keep the ordinates with
    ``1/λ_max <= n_k <= 1/λ_min``, zero the others (the mean included) and transform back. The
    gain is exactly 1 in the band and 0 outside, with no phase shift, which is the definition of
    the band the management values refer to and makes :func:`bandpass_transfer` exact; the price
    is that the record is treated as one period, so a profile whose ends do not meet leaks into
    the first and last ``~λ_max`` of the output.

    ``method="butterworth"``: a digital Butterworth band-pass (``scipy.signal.butter``, edges
    ``1/λ_max`` and ``1/λ_min``, ``order`` per edge, so ``2 order`` poles) run forwards and
    backwards (``scipy.signal.sosfiltfilt``): zero phase, gain ``|H_B(n)|²`` (-6 dB at the
    edges), closer to an inspection car's recursive filters, no wrap-around.

    Parameters
    ----------
    profile : array_like
        Vertical profile at ``x_i = i * dx`` [m, or any length unit], >= 2 samples.
    dx : float
        Sample spacing [m], ``0 < dx <= λ_min / 2``.
    wavelength_min_m, wavelength_max_m : float
        Band limits ``λ_min < λ_max`` [m].
    method : {"ideal", "butterworth"}
        Filter, see above.
    order : int
        Butterworth order per band edge (``method="butterworth"`` only), >= 1.

    Returns
    -------
    x_m : numpy.ndarray
        Positions ``i * dx`` [m], every sample of the profile.
    filtered : numpy.ndarray
        Band-passed profile, unit of ``profile``.

    Raises
    ------
    ValueError
        On ``dx <= 0`` or ``dx > λ_min/2``, ``λ_min >= λ_max``, an unknown ``method`` or a bad
        ``order``; the message names the argument.
    """
    dx = _check_positive("dx", dx)
    y = _check_profile(profile)
    lo, hi = check_band(wavelength_min_m, wavelength_max_m)
    _check_nyquist(lo, dx)
    x_m = dx * np.arange(y.size)
    if method == "ideal":
        spec = np.fft.rfft(y)
        f = np.fft.rfftfreq(y.size, d=dx)
        # Relative slack keeps an edge that falls on a grid frequency despite rounding of 1/λ.
        keep = (f >= (1.0 / hi) * (1 - 1e-12)) & (f <= (1.0 / lo) * (1 + 1e-12))
        return x_m, np.fft.irfft(np.where(keep, spec, 0.0), n=y.size)
    if method == "butterworth":
        sos = _butter_sos(lo, hi, order, dx)
        return x_m, signal.sosfiltfilt(sos, y)
    raise ValueError(f"method must be one of {BANDPASS_METHODS}: got {method!r}")


def bandpass_transfer(n, wavelength_min_m, wavelength_max_m, *, method="ideal", order=4, dx=None):
    """Transfer function of :func:`bandpass`.

    ``"ideal"``: ``|H(n)| = 1`` for ``1/λ_max <= n <= 1/λ_min``, else 0. ``"butterworth"``:
    ``|H(n)| = |H_B(e^{2πi n dx})|²``, the digital Butterworth response squared by the forward
    and backward pass (needs ``dx``).

    Parameters
    ----------
    n : array_like
        Spatial frequency [1/m], >= 0 (for Butterworth, <= ``1/(2 dx)``).
    wavelength_min_m, wavelength_max_m : float
        Band limits [m].
    method : {"ideal", "butterworth"}
    order : int
        Butterworth order per edge.
    dx : float or None
        Sample spacing [m]; required for ``"butterworth"``.

    Returns
    -------
    numpy.ndarray
        ``|H(n)|`` [-], shape of ``n``.
    """
    lo, hi = check_band(wavelength_min_m, wavelength_max_m)
    n = _check_n(n)
    if method == "ideal":
        inside = (n >= (1.0 / hi) * (1 - 1e-12)) & (n <= (1.0 / lo) * (1 + 1e-12))
        return inside.astype(float)
    if method == "butterworth":
        if dx is None:
            raise ValueError('dx is required with method="butterworth"')
        dx = _check_positive("dx", dx)
        _check_nyquist(lo, dx)
        sos = _butter_sos(lo, hi, order, dx)
        _, h = signal.sosfreqz(sos, worN=np.ravel(n), fs=1.0 / dx)
        return (np.abs(h) ** 2).reshape(n.shape)
    raise ValueError(f"method must be one of {BANDPASS_METHODS}: got {method!r}")


# --- dispatch by name ------------------------------------------------------------------------


def _spec(name):
    if name not in MEASURES:
        raise ValueError(f"name must be one of {sorted(MEASURES)}: got {name!r}")
    return MEASURES[name]


def measure(profile, dx, name):
    """The measure ``name`` of :data:`MEASURES` applied to a profile.

    Parameters
    ----------
    profile : array_like
        Vertical profile at ``x_i = i * dx`` [m]; the result is in the same unit (m).
    dx : float
        Sample spacing [m], > 0.
    name : str
        One of :data:`MEASURES`: ``"mco10"``, ``"mcr5_30"``, ``"mcr150_300"``, ``"bp1.5_42"``,
        ``"bp1.5_120"``.

    Returns
    -------
    x_m : numpy.ndarray
        Positions [m]: chord midpoints (MCO), chord starts (MCR), samples (band-pass).
    values : numpy.ndarray
        The measure [m]: 1-D for MCO and band-pass; for MCR 2-D, one column per pair offset
        (see :func:`mcr`).
    """
    spec = _spec(name)
    if spec["kind"] == "mco":
        return mco(profile, dx, spec["chord_m"])
    if spec["kind"] == "mcr":
        x, _, delta = mcr(profile, dx, spec["chord_m"], spec["spacing_m"], pairs=spec["pairs"])
        return x, delta
    return bandpass(profile, dx, spec["wavelength_min_m"], spec["wavelength_max_m"],
                    method=spec["method"])


def peak(profile, dx, name):
    """Largest absolute value of the measure ``name`` along the profile: ``max |measure|``.

    This is the number compared with a management value of paper Table 7 (after conversion
    from m to mm). For MCR it is the maximum over every chord position and pair placement,
    computed one placement at a time so that the 2-D array of :func:`mcr` is never built.

    Parameters
    ----------
    profile, dx, name
        As in :func:`measure`; profile in m.

    Returns
    -------
    float
        Peak [m].
    """
    spec = _spec(name)
    if spec["kind"] == "mcr":
        y, k_p, n_s, n_c, _, _ = _mcr_parts(profile, dx, spec["chord_m"], spec["spacing_m"],
                                            spec["pairs"])
        return float(max(np.max(np.abs(col)) for col in _mcr_columns(y, k_p, n_s, n_c)))
    _, values = measure(profile, dx, name)
    return float(np.max(np.abs(values)))


def transfer(name, n, dx=None):
    """Transfer function ``|H(n)|`` of the measure ``name`` (RMS over placements for MCR).

    Parameters
    ----------
    name : str
        One of :data:`MEASURES`.
    n : array_like
        Spatial frequency [1/m], >= 0.
    dx : float or None
        Sample spacing [m]; ``None`` is the continuous limit for MCR (every pair placement).

    Returns
    -------
    numpy.ndarray
        ``|H(n)|`` [-].
    """
    spec = _spec(name)
    if spec["kind"] == "mco":
        return mco_transfer(n, spec["chord_m"])
    if spec["kind"] == "mcr":
        return mcr_transfer(n, spec["chord_m"], spec["spacing_m"], pairs=spec["pairs"], dx=dx)
    return bandpass_transfer(n, spec["wavelength_min_m"], spec["wavelength_max_m"],
                             method=spec["method"], dx=dx)


# Gauss-Legendre nodes per panel of the PSD quadrature.
_GL_X, _GL_W = np.polynomial.legendre.leggauss(8)


def measure_std_from_psd(name, psd_function, n_min, n_max, *, points=(), dx=None):
    """Standard deviation of the measure ``name`` for a profile of one-sided PSD ``S(n)``.

    ``σ² = ∫_{n_min}^{n_max} S(n) |H(n)|² dn``, ``H`` from :func:`transfer` (for MCR the mean
    square over all chord positions and pair placements). Quadrature: 8-point Gauss-Legendre
    on panels whose edges are 2000 log-spaced points, enough linear ones to give >= 16 panels
    per oscillation of ``|H|²`` (period ``1/L`` for the measure's longest length ``L``), the
    band edges of a band-pass, and ``points``; put the kinks of ``S`` (e.g.
    :data:`vtdaf.model.irregularity.TABLE3_BREAKPOINTS`) in ``points``.

    Parameters
    ----------
    name : str
        One of :data:`MEASURES`.
    psd_function : callable
        ``S(n)`` for an array ``n`` [1/m], one-sided, in [m² per (1/m)] for a result in m
        (e.g. ``lambda n: irregularity.psd(n, lam)``).
    n_min, n_max : float
        Integration limits [1/m], ``0 < n_min < n_max``; the band where the profile has power.
    points : sequence of float
        Extra panel edges [1/m]; those outside ``(n_min, n_max)`` are ignored.
    dx : float or None
        Sample spacing [m] passed to :func:`transfer`.

    Returns
    -------
    float
        ``σ`` [m, the square root of the unit of ``S`` times 1/m].

    Raises
    ------
    ValueError
        On an unknown ``name``, ``n_min`` not in ``(0, n_max)``, a ``psd_function`` that is
        not callable or returns negative or non-finite values.
    """
    spec = _spec(name)
    n_min = _check_positive("n_min", n_min, "1/m")
    n_max = _check_positive("n_max", n_max, "1/m")
    if not n_min < n_max:
        raise ValueError(f"n_min must be < n_max: got {n_min!r} >= {n_max!r} [1/m]")
    if not callable(psd_function):
        raise ValueError(f"psd_function must be callable S(n): got {psd_function!r}")
    extra = [float(p) for p in points]
    if spec["kind"] == "bandpass":
        lo_n, hi_n = 1.0 / spec["wavelength_max_m"], 1.0 / spec["wavelength_min_m"]
        if spec["method"] == "ideal":
            # Outside the band the integrand is zero: integrate only the overlap.
            n_min, n_max = max(n_min, lo_n), min(n_max, hi_n)
            if not n_min < n_max:
                return 0.0
        extra += [lo_n, hi_n]
        length = spec["wavelength_max_m"]
    else:
        length = spec["chord_m"]
    n_lin = math.ceil((n_max - n_min) * length * 16) + 1
    edges = np.concatenate((np.geomspace(n_min, n_max, 2000), np.linspace(n_min, n_max, n_lin),
                            [p for p in extra if n_min < p < n_max]))
    edges = np.unique(edges)
    half = 0.5 * np.diff(edges)
    mid = 0.5 * (edges[:-1] + edges[1:])
    nodes = (mid[:, None] + half[:, None] * _GL_X[None, :]).ravel()
    s = np.asarray(psd_function(nodes), dtype=float)
    if s.shape != nodes.shape or not np.all(np.isfinite(s) & (s >= 0)):
        raise ValueError("psd_function must return finite values >= 0, one per frequency")
    h = transfer(name, nodes, dx=dx)
    integrand = (s * h ** 2).reshape(mid.size, _GL_X.size)
    var = float(np.sum(half * (integrand @ _GL_W)))
    return math.sqrt(var)
