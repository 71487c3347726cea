"""Chord measures of a vertical profile (paper §4.1, Table 7): the mid-chord offset on a chord (MCO) and the
multipoint chord reference check of ballastless track (MCR), each with its transfer function ``|H(n)|``.

Conventions as in :mod:`vtdaf.inspection.track_quality`: ``n`` is spatial frequency [1/m], every measure is
in the unit of the profile, positions are measured from the profile's first sample, ``x_i = i * dx``, and
chord lengths and point spacings must be whole multiples of ``dx`` so that chord ends and measuring points
fall on samples; nothing is interpolated.
"""

from __future__ import annotations

import numpy as np

from vtdaf.inspection.profile_checks import check_positive, check_profile, check_spatial_frequency

__all__ = [
    "MCR_PAIRS",
    "mco",
    "mco_transfer",
    "mcr",
    "mcr_offsets",
    "mcr_transfer",
    "mcr_worst",
]

MCR_PAIRS = ("all", "grid", "centre")

# Tolerance when asking whether a length is a whole number of samples.
_STEP_RTOL = 1e-9


# --- whole numbers of samples ----------------------------------------------------------------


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
    dx = check_positive("dx", dx)
    y = check_profile(profile)
    chord_m = check_positive("chord_m", chord_m)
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
    chord_m = check_positive("chord_m", chord_m)
    n = check_spatial_frequency(n)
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
    chord_m = check_positive("chord_m", chord_m)
    spacing_m = check_positive("spacing_m", spacing_m)
    if not spacing_m < chord_m:
        raise ValueError(f"spacing_m must be < chord_m: got {spacing_m!r} >= {chord_m!r} [m]")
    span = chord_m - spacing_m
    if isinstance(pairs, str):
        if pairs == "all":
            if dx is None:
                raise ValueError('dx is required with pairs="all" (offsets step by dx)')
            dx = check_positive("dx", dx)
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
    dx = check_positive("dx", dx)
    y = check_profile(profile)
    chord_m = check_positive("chord_m", chord_m)
    spacing_m = check_positive("spacing_m", spacing_m)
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


def mcr_worst(profile, dx, chord_m=30.0, spacing_m=5.0, *, pairs="all"):
    """The largest ``|Δ|`` over the pair placements of each chord of the MCR check (:func:`mcr`), computed one
    placement at a time so that the 2-D array of :func:`mcr` is never built.

    Parameters
    ----------
    profile, dx, chord_m, spacing_m, pairs
        As in :func:`mcr`.

    Returns
    -------
    x_start_m : numpy.ndarray
        Chord start positions ``x0`` [m], ``0 .. (N - 1) dx - Lc``.
    worst : numpy.ndarray
        ``max_p |Δ(x0, p)|`` at each chord start, unit of ``profile``.
    """
    y, k_p, n_s, n_c, x_start, _ = _mcr_parts(profile, dx, chord_m, spacing_m, pairs)
    worst = np.zeros(x_start.size)
    for col in _mcr_columns(y, k_p, n_s, n_c):
        np.maximum(worst, np.abs(col), out=worst)
    return x_start, worst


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
    chord_m = check_positive("chord_m", chord_m)
    spacing_m = check_positive("spacing_m", spacing_m)
    n = check_spatial_frequency(n)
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
