"""The argument checks the measures of a sampled vertical profile share (:mod:`vtdaf.inspection.chord_measures`,
:mod:`vtdaf.inspection.bandpass`, :mod:`vtdaf.inspection.track_quality`): a positive number, a profile and
spatial frequencies, each a ValueError that names the argument when it fails.
"""

from __future__ import annotations

import math

import numpy as np

# The profile generator's own check of a real number, with the same messages.
from vtdaf.model.irregularity import is_real

__all__ = ["check_positive", "check_profile", "check_spatial_frequency"]


def check_positive(name, value, unit="m"):
    """``value`` as a float; ValueError naming ``name`` unless it is a real number, finite and > 0 [``unit``]."""
    if not (is_real(value) and math.isfinite(value) and value > 0):
        raise ValueError(f"{name} must be finite and > 0 [{unit}]: got {value!r}")
    return float(value)


def check_profile(profile):
    """``profile`` as a float array; ValueError unless it is one-dimensional with >= 2 samples, all finite."""
    y = np.asarray(profile, dtype=float)
    if y.ndim != 1 or y.size < 2:
        raise ValueError(f"profile must be one-dimensional with >= 2 samples: got shape {y.shape}")
    if not np.all(np.isfinite(y)):
        raise ValueError("profile must be finite: it holds NaN or inf")
    return y


def check_spatial_frequency(n):
    """``n`` [1/m] as a float array; ValueError unless every value is finite and >= 0."""
    n = np.asarray(n, dtype=float)
    if not np.all(np.isfinite(n) & (n >= 0)):
        raise ValueError("n must be finite and >= 0 [1/m]")
    return n
