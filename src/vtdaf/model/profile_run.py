"""One run of the car over a profile: the one place where vtdaf turns an irregularity on the track's grid into
a dynamic run, whoever asks (the grid's dynamics jobs, ``vtdaf scenario``, a measured line's stretches, the
calibration's passages).

A profile ``eta_m`` [m] sampled every ``irregularity.dx_m`` from the track's start, ``ceil(L / dx) + 1``
samples for the track's length L, is run on the prepared model (:class:`vtdaf.model.prepared.Prepared`, the
workflow's model stage: no scipy, no pandas) where the config runs this speed by the explicit method, else on
the built model (:func:`vtdaf.model.simulate.run_dynamic`); both make the same run bit for bit.  What is done
with the run (its peaks table, its DAF sample of paper Eq. 11 through :func:`vtdaf.model.daf.daf_frame`,
its fits) is the caller's.
"""

from __future__ import annotations

import math

import numpy as np

__all__ = ["track_samples", "run_profile"]


def track_samples(length_m: float, dx_m: float) -> int:
    """Samples of a profile of ``length_m`` [m] on a grid of ``dx_m`` [m], as a generated profile has them."""
    return math.ceil(length_m / dx_m) + 1


def run_profile(cfg, v_kmh: float, eta_m, *, prepared=None, model=None, label: str = "", exact: bool = False):
    """The run of the car at ``v_kmh`` [km/h] over ``eta_m`` [m] (module docstring) on ``prepared`` or
    ``model`` (built here when both are None, or when the config runs this speed by another method than the
    explicit one and ``model`` is None).  Returns (run, the DAF stretch's fasteners).  SimulationError, naming
    ``label``, when the profile does not cover the model's track on its grid (with ``exact``: is not exactly
    the track's samples, as a stretch cut for it is) or the prepared model is of another track."""
    from vtdaf.model import prepared as prep_mod

    dx = cfg.irregularity.dx_m
    eta = np.ascontiguousarray(eta_m, dtype=float)
    n = track_samples(cfg.track_length_m, dx)
    if eta.size < n or (exact and eta.size != n):
        raise prep_mod.SimulationError(f"{label or 'profile'}: the profile has {eta.size} samples; the model's "
                                       f"track needs {n} (every {dx:g} m over {cfg.track_length_m:g} m)")
    if prepared is not None:
        from vtdaf.model.kernels.layout import TP_LENGTH

        length = float(prepared.track_args.tp[TP_LENGTH])
        if not math.isclose(length, cfg.track_length_m, rel_tol=1e-12):
            raise prep_mod.SimulationError(f"{label}: the prepared model's track is {length:g} m, the config's "
                                           f"{cfg.track_length_m:g} m")
        if prep_mod.run_method(cfg, v_kmh) == "explicit":
            return prep_mod.run(prepared, v_kmh, eta, dx, label=label), prepared.daf_fasteners
    from vtdaf.model.simulate import build_model, run_dynamic

    model = model if model is not None else build_model(cfg)
    return run_dynamic(model, v_kmh, eta, dx, label=label), model.daf_fasteners()
