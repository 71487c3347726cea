"""Selective mass scaling of the track's modes in the explicit low-speed runs (``solver.low_speed_mass_scaling_Hz``).

Why.  Zhai's explicit method is stable up to a step set by the model's highest natural frequency (1.38 kHz on
the paper's track: the rail's short modes and the wheel on its Hertz spring against the rail's local mass),
whatever the speed.  At 5 km/h nothing the train excites comes near those frequencies, and the run takes
1.58 million steps of 1e-4 s.  Making the stiff modes heavier lowers their frequencies, and so raises the
stable step, while leaving the statics (K q = f does not involve the mass) and the low-frequency dynamics
alone.  This is selective mass scaling as explicit finite-element codes use it (L. Olovsson, K. Simonsson,
M. Unosson, "Selective mass scaling for explicit finite element analyses", Int. J. Numer. Meth. Engng 63
(2005) 1436-1445), here in the track's modal coordinates, where it is a diagonal.

The rule.  Mode i of the track (unit modal mass, the rows of :class:`vtdaf.model.system.TrackSystem`) has its
own frequency sqrt(K_ii) (its bending and the layers it bears on, the other modes held).  Where that exceeds
the cut-off f_c, its modal mass becomes m_i = K_ii / (2 pi f_c)^2, so that it alone would vibrate at f_c;
below, m_i = 1.  The kernel multiplies the mode's acceleration by 1 / m_i
(:class:`vtdaf.model.kernels.layout.Run`: ``inv_mass_*``); the stable step of the scaled system is found as
the unscaled one's (:func:`vtdaf.model.system.stable_time_step` with ``inv_mass``).  The wheels are not
scaled: their mass is the car's.

What it costs in accuracy is measured against the unscaled explicit run at ``solver.dt_s`` (the reference)
over the paper's 12 λ (docs/benchmarks.md, "The explicit run on a mass-scaled track"): with the defaults,
f_c = 600 Hz and a step of 2.3e-4 s (the stable step rises from 1.80e-4 s to 2.62e-4 s), the DAF moves by at
most 8.0e-6 at any fastener, μ - 1 and β by 0.1 %; the base's peak acceleration at 5 km/h, which the slowed
modes carry, by up to 3 %.
"""

from __future__ import annotations

import numpy as np

from vtdaf.model.prepared import Sizes, split_dofs
from vtdaf.model.system import TrackSystem


def inverse_modal_masses(system: TrackSystem, cutoff_hz: float) -> np.ndarray:
    """1 / m_i for every DOF of ``system`` (rail modes, then slab and base modes, as its matrices): 1 where
    the mode's own frequency sqrt(K_ii) / (2 pi) is at most ``cutoff_hz`` [Hz], (2 pi f_c)^2 / K_ii above."""
    if not cutoff_hz > 0:
        raise ValueError(f"the mass-scaling cut-off must be > 0 Hz, got {cutoff_hz!r}")
    k_ii = np.diag(system.k)
    return 1.0 / np.maximum(1.0, k_ii / (2.0 * np.pi * cutoff_hz) ** 2)


def kernel_arrays(inv_mass: np.ndarray, sizes: Sizes) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``inv_mass`` (one value per track DOF) as the kernel's arrays, split as a state is
    (:func:`vtdaf.model.prepared.split_dofs`): rail (n_dst,), slabs (n_s, n_sm), bases (n_b, n_bm); 1 for the
    rail modes past the active ones, which stay at rest."""
    rail, slab, base = split_dofs(inv_mass, sizes)
    rail[sizes.n_rail:] = 1.0
    return rail, slab, base
