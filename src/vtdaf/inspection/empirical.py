"""Empirical speed factors designers use today, to set vtdaf's design DAFs beside them.

Only formulas whose source could be checked are here; the others the paper names are left out rather than
guessed (see the list at the end of this docstring).

Eisenmann's dynamic factor [Eisenmann1972; Esveld2001]
    DAF = 1 + t·δ·η, the mean wheel (and track) load times a normally distributed scatter:
    t, the multiple of the standard deviation: 1 (68.3 % of values), 2 (95.5 %), 3 (99.7 %);
    δ, the track condition: 0.1 very good, 0.2 good, 0.3 poor;
    η, the speed factor: 1 for v < 60 km/h, 1 + (v − 60)/140 for 60 ≤ v ≤ 200 km/h.
    The formula is stated for speeds up to 200 km/h; :func:`eisenmann_daf` refuses higher speeds rather
    than extrapolate.  The t and δ values are those tabulated by [Balmaseda2018, p. 304].

Design values of the Chinese code (the paper's ref. [6]), as the paper quotes them in Sec. 4.3: a subgrade
DAF of 1.9 and of 1.3 for 300 km/h lines.  The paper sets them beside φ(300, 0.99, 0.95) and
φ(300, 0.632, 0.75); :data:`vtdaf.paper.SEC43_CHINESE_DESIGN_VALUES` records that pairing.

Left out, for want of a primary text that could be checked here: the Japanese formula (the paper's
ref. [12]), the German one (ref. [13]) and the speed term of the Chinese code's subgrade dynamic-stress
formula.  A formula found only in secondary summaries is not implemented.

[Eisenmann1972] J. Eisenmann, Germans gain a better understanding of track structure, Railway Gazette
    International 128 (8) (1972).

[Esveld2001] C. Esveld, Modern Railway Track, 2nd ed., MRT-Productions, Zaltbommel 2001.

[Balmaseda2018] L. Balmaseda et al., Importance of vertical rail track stiffness on dynamic overloading:
    limitations of the Eisenmann formulation, Int. Congress on High-speed Rail, Ciudad Real 2018, 301–311.
"""

from __future__ import annotations

import numpy as np

#: Eisenmann's track-condition factor δ [-] by condition.
EISENMANN_DELTA = {"very good": 0.1, "good": 0.2, "poor": 0.3}
#: Eisenmann's multiple t of the standard deviation [-] and the share of values it covers [-].
EISENMANN_T = {1: 0.683, 2: 0.955, 3: 0.997}
#: Highest speed Eisenmann's speed factor is stated for [km/h].
EISENMANN_V_MAX_KMH = 200.0

def eisenmann_speed_factor(v_kmh):
    """η(v) = 1 for v < 60 km/h, 1 + (v − 60)/140 for 60 ≤ v ≤ 200 km/h [-] [Eisenmann1972].

    Raises
    ------
    ValueError
        For a speed below 0 or above 200 km/h (beyond the formula's range).
    """
    v = np.asarray(v_kmh, dtype=float)
    if np.any(~np.isfinite(v)) or np.any(v < 0) or np.any(v > EISENMANN_V_MAX_KMH):
        raise ValueError(f"Eisenmann's speed factor is stated for 0 <= v <= {EISENMANN_V_MAX_KMH:g} km/h, "
                         f"got {np.min(v):g} .. {np.max(v):g}")
    out = np.where(v < 60.0, 1.0, 1.0 + (v - 60.0) / 140.0)
    return out[()] if out.ndim == 0 else out


def eisenmann_daf(v_kmh, t: float, delta: float):
    """Eisenmann's dynamic factor 1 + t·δ·η(v) [-].

    Parameters
    ----------
    v_kmh : array_like
        Speed, 0 ... 200 km/h.
    t : float
        Multiple of the standard deviation (1, 2, 3 for 68.3, 95.5, 99.7 % of values), > 0.
    delta : float
        Track-condition factor (0.1 very good, 0.2 good, 0.3 poor), > 0.
    """
    if not t > 0:
        raise ValueError(f"t must be > 0, got {t!r}")
    if not delta > 0:
        raise ValueError(f"delta must be > 0, got {delta!r}")
    return 1.0 + t * delta * eisenmann_speed_factor(v_kmh)
