"""Closed-form solutions the model is checked against and drawn beside.

* :func:`laminated_beam_stress`: paper Eqs. 9-10, the foundation stress under a slab track taken as one
  beam on a Winkler foundation (after the paper's ref. [41]).

Pure functions of numbers: nothing here knows a configuration (the configured track's k, EI and b of
Eq. 9 are :func:`vtdaf.model.track.laminated_track_properties`).
"""

from __future__ import annotations

import numpy as np


def winkler_xi(k_N_m2: float, ei_N_m2: float) -> float:
    """Paper Eq. 10: xi = (k / (4 EI))^(1/4) [1/m]."""
    return (k_N_m2 / (4.0 * ei_N_m2)) ** 0.25


def laminated_beam_stress(x_m, loads_N, load_x_m, k_N_m2: float, ei_N_m2: float, width_m: float) -> np.ndarray:
    """Paper Eq. 9 superposed over point loads: sigma(x) = sum W xi / (2 b) e^{-xi r} (cos xi r + sin xi r),
    ``r = |x - x_load|`` [Pa].

    Parameters
    ----------
    x_m : array_like
        Positions along the track [m].
    loads_N, load_x_m : array_like
        Point loads on the track [N] and their positions [m] (axle loads for the whole track).
    k_N_m2 : float
        Foundation stiffness per metre of track [N/m^2].
    ei_N_m2 : float
        Bending stiffness of the laminated slab track [N m^2].
    width_m : float
        Width over which the foundation reaction spreads, b [m].
    """
    x = np.asarray(x_m, dtype=float)
    xi = winkler_xi(k_N_m2, ei_N_m2)
    out = np.zeros_like(x)
    for w, x0 in zip(np.atleast_1d(loads_N), np.atleast_1d(load_x_m)):
        r = xi * np.abs(x - x0)
        out += w * xi / (2.0 * width_m) * np.exp(-r) * (np.cos(r) + np.sin(r))
    return out

