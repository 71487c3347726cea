"""The stretch of a measured record that one dynamic run takes: where it lies, the profile under the model's
track, its λ and, when asked, the short waves the record lacks added to it.

``vtdaf scenario --profile`` runs a car over this profile (:func:`vtdaf.stats.scenario_fit.run_on_profile`);
the site workflow chooses its stretches for a whole line in :mod:`vtdaf.inspection.site`.  This module holds
what a single run needs and what its tables record, so that the command line only parses and prints.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from vtdaf.inspection import lambda_fit as lf
from vtdaf.inspection.line_profile import WINDOW_M, RecordSpectrum, stretch_for_model, stretch_lambda
from vtdaf.model.naming import record_scenario_id

__all__ = ["RecordStretch", "record_stretch"]


@dataclass(frozen=True)
class RecordStretch:
    """One run's stretch of a record: from ``from_m`` [m], ``length_m`` [m] long (the model's track); the
    profile ``eta_m`` [m] the car runs over on the model's grid, of which ``record_eta_m`` [m] is the record's
    part and ``completion`` (a :class:`vtdaf.inspection.short_waves.AddedPart`, or None) what was added; the λ
    ``estimate`` of the record about the stretch and the ``warnings``."""

    spec: RecordSpectrum
    from_m: float
    length_m: float
    eta_m: np.ndarray
    record_eta_m: np.ndarray
    estimate: lf.LambdaEstimate
    completion: object | None
    warnings: tuple[str, ...]

    def label(self, v_kmh: float) -> str:
        """The run's file stem, e.g. ``v350_line7_x1500`` (``_completed`` appended when short waves were
        added)."""
        sid = record_scenario_id(v_kmh, Path(self.spec.record.path).stem, self.from_m)
        return f"{sid}_completed" if self.completion is not None else sid

    def scenario(self, v_kmh: float) -> dict:
        """The ``scenario`` entry of the run's tables' metadata."""
        est = self.estimate
        out = {"v_kmh": v_kmh, "record": self.spec.record.path, "from_m": self.from_m, "lam": est.lam,
               "lam_ci": [est.lam_low, est.lam_high], "filtered": self.spec.filtered, "band_m": list(self.spec.band_m)}
        c = self.completion
        if c is not None:
            out["completion"] = {"level": c.level, "level_lam": c.level_lam, "seed": c.seed, "source": c.source,
                                 "added_rms_mm": float(np.sqrt(np.mean(c.added_m ** 2))) * 1e3}
        return out

    def profile_columns(self, dx_m: float) -> dict[str, np.ndarray]:
        """The profile the car ran over as the columns of a :data:`vtdaf.tables.SITE_PROFILES` table (one
        stretch, one realisation): positions on the track ``x_m`` and on the record ``record_x_m`` [m], the
        record's part, the added part and their sum [m]."""
        n = self.eta_m.size
        x = dx_m * np.arange(n)
        added = np.zeros_like(self.eta_m) if self.completion is None else self.completion.added_m
        return {"stretch": np.zeros(n, dtype=np.int64), "realisation": np.zeros(n, dtype=np.int64), "x_m": x,
                "record_x_m": self.from_m + x, "record_eta_m": self.record_eta_m, "added_m": added,
                "eta_m": self.eta_m}


def record_stretch(spec: RecordSpectrum, cfg, length_m: float, from_m: float | None = None, *, short_waves=None,
                   short_record=None, window_m: float = WINDOW_M) -> RecordStretch:
    """The stretch of the prepared record ``spec`` under a track of ``length_m`` [m] from ``from_m`` [m] (default:
    the record's start).

    Its λ is the record's in the window of ``window_m`` [m] centred on the stretch
    (:func:`vtdaf.inspection.line_profile.stretch_lambda`).  With ``short_waves``
    (:class:`vtdaf.inspection.short_waves.ShortWaves`) the waves below the record's band are added
    (:func:`vtdaf.inspection.short_waves.added_part`; ``short_record``, a read
    :class:`vtdaf.inspection.records.Record`, when they were measured) and the label ends in ``_completed``.
    A stretch within the band's longest wavelength of a filtered record's end gets a warning: the
    band-limiting filter's end transients remain there.  ValueError when the stretch leaves the record.
    """
    rec = spec.record
    from_m = float(rec.x_m[0]) if from_m is None else float(from_m)
    record_eta = stretch_for_model(spec.z_m, rec.x_m, rec.dx_m, from_m, length_m, cfg.irregularity.dx_m)
    warnings = []
    reach = spec.band_m[1]
    if spec.filtered and (from_m - rec.x_m[0] < reach or rec.x_m[-1] - (from_m + length_m) < reach):
        warnings.append(f"the stretch {from_m:g}-{from_m + length_m:g} m lies within {reach:g} m (the band's longest "
                        f"wavelength) of the record's end, where the band-limiting filter's end transients remain; "
                        f"start it at least {reach:g} m inside the record (--from-m), or use --no-filter")
    est = stretch_lambda(spec, from_m + 0.5 * length_m, window_m)
    completion, eta = None, record_eta
    if short_waves is not None:
        from vtdaf.inspection.short_waves import added_part

        completion = added_part(spec, cfg, short_waves, from_m=from_m, length_m=length_m, stretch=0, realisation=0,
                                window_m=window_m, short_record=short_record)
        eta = record_eta + completion.added_m
    return RecordStretch(spec, from_m, float(length_m), eta, record_eta, est, completion, tuple(warnings))
