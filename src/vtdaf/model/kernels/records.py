"""What both kernels record at every step: the wheels' extremes, the fasteners in the window, the peak rule.

One rule for :func:`vtdaf.model.kernels.explicit.run_kernel` and
:func:`vtdaf.model.kernels.quasi_static_track.run_low_speed_kernel` (the explicit kernel writes
:func:`_record_peak` out in its hot loop; ``tests/test_low_speed.py`` holds the two to the same peaks).
"""

from __future__ import annotations

import numpy as np

from vtdaf.model.kernels.cache import cached_njit
from vtdaf.model.kernels.layout import FASTMATH


@cached_njit(fastmath=FASTMATH)
def _record_wheels(p, wr, extremes):
    """Wheel-force maximum and minimum [N] and the rail's largest displacement under a wheel [m] so far
    (``extremes[0:3]``), from this step's wheel forces ``p`` and rail displacements ``wr``."""
    for j in range(p.shape[0]):
        if p[j] > extremes[0]:
            extremes[0] = p[j]
        if p[j] < extremes[1]:
            extremes[1] = p[j]
        if wr[j] > extremes[2]:
            extremes[2] = wr[j]


@cached_njit(fastmath=FASTMATH)
def _window_fasteners(x_c, tail, window_m, spacing, n):
    """First and last fastener (of ``n``) within ``window_m`` [m] of a car centre, the lead car's at ``x_c``
    [m] and the last car's at ``x_c + tail`` (0 for one car); fastener i stands at (i + 0.5) ``spacing``."""
    i_lo = int(np.ceil(((x_c - window_m) if tail == 0.0 else (x_c + tail - window_m)) / spacing - 0.5))
    i_hi = int(np.floor((x_c + window_m) / spacing - 0.5))
    if i_lo < 0:
        i_lo = 0
    if i_hi > n - 1:
        i_hi = n - 1
    return i_lo, i_hi


@cached_njit(fastmath=FASTMATH)
def _record_peak(i, sig, wb, x_c, spacing, peak_front, peak_rear, max_disp):
    """The DAF's peak rule (paper Eq. 11; run_kernel writes it out in its hot loop): the subgrade stress
    ``sig`` [Pa] under fastener i counts for the front bogie while the car centre has not passed the
    fastener, for the rear bogie after; and the base's largest displacement ``wb`` [m] there."""
    if (i + 0.5) * spacing >= x_c:
        if sig > peak_front[i]:
            peak_front[i] = sig
    else:
        if sig > peak_rear[i]:
            peak_rear[i] = sig
    if abs(wb) > max_disp[i]:
        max_disp[i] = abs(wb)

