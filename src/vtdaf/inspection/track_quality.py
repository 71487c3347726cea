"""Track-inspection measures of a vertical profile: the management values of paper Table 7.

A railway line's vertical track geometry is judged by four kinds of number (paper §4.1, Table 7):
the mid-chord offset on a 10 m chord (MCO, static inspection), the multipoint chord reference
checks "5 m/30 m" and "150 m/300 m" of ballastless track (MCR, static inspection), and the
band-pass filtered profile in the bands 1.5-42 m and 1.5-120 m that track inspection cars
report. Each is computed from a uniformly sampled profile, with its transfer function ``|H(n)|`` so
that its variance follows from a PSD, ``σ² = ∫ S(n) |H(n)|² dn`` (one-sided ``S``, see
:mod:`vtdaf.model.irregularity`): the chord measures in :mod:`vtdaf.inspection.chord_measures`, the
band-pass in :mod:`vtdaf.inspection.bandpass`, and here one dispatch by name (:data:`MEASURES`, :func:`measure`, :func:`peak`, :func:`transfer`,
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

import numpy as np

from vtdaf.inspection.bandpass import bandpass, bandpass_transfer
from vtdaf.inspection.chord_measures import mco, mco_transfer, mcr, mcr_transfer, mcr_worst
from vtdaf.inspection.profile_checks import check_positive

__all__ = [
    "MEASURES",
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
        _, worst = mcr_worst(profile, dx, spec["chord_m"], spec["spacing_m"], pairs=spec["pairs"])
        return float(np.max(worst))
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
    n_min = check_positive("n_min", n_min, "1/m")
    n_max = check_positive("n_max", n_max, "1/m")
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
