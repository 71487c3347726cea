"""Band-pass filtered vertical profiles (paper §4.1, Table 7): what a track inspection car reports in the bands
1.5-42 m and 1.5-120 m, and the filter's transfer function ``|H(n)|``.

Conventions as in :mod:`vtdaf.inspection.track_quality`: ``n`` is spatial frequency [1/m], the filtered
profile is in the unit of the profile, positions are ``x_i = i * dx`` from its first sample.
"""

from __future__ import annotations

import numbers

import numpy as np
from scipy import signal

from vtdaf.inspection.profile_checks import check_positive, check_profile, check_spatial_frequency
# The profile generator's own check of a wavelength band, with the same messages.
from vtdaf.model.irregularity import check_band

__all__ = ["BANDPASS_METHODS", "bandpass", "bandpass_transfer"]

BANDPASS_METHODS = ("ideal", "butterworth")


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
    dx = check_positive("dx", dx)
    y = check_profile(profile)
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
    n = check_spatial_frequency(n)
    if method == "ideal":
        inside = (n >= (1.0 / hi) * (1 - 1e-12)) & (n <= (1.0 / lo) * (1 + 1e-12))
        return inside.astype(float)
    if method == "butterworth":
        if dx is None:
            raise ValueError('dx is required with method="butterworth"')
        dx = check_positive("dx", dx)
        _check_nyquist(lo, dx)
        sos = _butter_sos(lo, hi, order, dx)
        _, h = signal.sosfreqz(sos, worN=np.ravel(n), fs=1.0 / dx)
        return (np.abs(h) ** 2).reshape(n.shape)
    raise ValueError(f"method must be one of {BANDPASS_METHODS}: got {method!r}")
