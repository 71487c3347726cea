"""Design DAFs for a line: the predictor of paper Eqs. 25–27 with its coefficients, checks and warnings.

This is what ``vtdaf predict`` computes.  It takes

* a speed or several [km/h];
* a track quality: a point λ (Eq. 25), an interval [a, b) of λ (Eq. 27; [0, 1) is the total probability
  of Eq. 26), or a management value of Table 7 that :mod:`vtdaf.inspection.management` turns into λ;
* a non-exceedance probability p;
* predictor coefficients: the paper's printed ones, or a fit written by the workflow (its
  ``predictor_coefficients`` table, or any file of that form, or its JSON).

and returns one record per speed.  Speeds outside the range the coefficients were fitted on, or close to the
track's critical speed (:mod:`vtdaf.model.critical_speed`), come back with warnings for the caller to show.
"""

from __future__ import annotations

import json
import warnings
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from vtdaf import tables
from vtdaf.stats import predictor_curves as pc
from vtdaf.stats import predictor_distributions as pdist
from vtdaf.model.critical_speed import WARNING_FRACTION, TrackCriticalSpeed

@dataclass(frozen=True)
class Coefficients:
    """Predictor coefficients and where they came from (shown with every answer)."""

    values: pc.PredictorCoefficients
    source: str


def load_coefficients(choice: str | None, fitted: str | Path | None = None) -> Coefficients:
    """``"paper"``, a file (Parquet table of the workflow or JSON of ``PredictorCoefficients.to_dict``), or
    ``None`` for the workflow's own fit, the file ``fitted`` (the caller knows where its workflow wrote it).

    Raises
    ------
    ValueError
        If the file is missing (for the default, the message says how to make it or what to use instead) or
        is not a coefficients table.
    """
    if choice == "paper":
        return Coefficients(pc.PredictorCoefficients.paper(), "paper (Eqs. 17-24 as printed)")
    if choice is None and fitted is None:
        raise ValueError("no coefficients chosen: give 'paper', a .parquet or a .json file")
    path = Path(fitted) if choice is None else Path(choice)
    if not path.exists():
        if choice is None:
            raise ValueError(f"no fitted coefficients at {path}: run `snakemake -j2` to fit them, "
                             f"or use --coefficients paper for the paper's")
        raise ValueError(f"--coefficients: no such file: {path} (give 'paper', a .parquet or a .json file)")
    if path.suffix == ".json":
        try:
            values = pc.PredictorCoefficients.from_dict(json.loads(path.read_text()))
        except (json.JSONDecodeError, TypeError) as exc:
            raise ValueError(f"--coefficients: {path} is not a JSON object of coefficients: {exc}") from None
    else:
        from vtdaf.io import TableError, read_table

        try:
            values = pc.PredictorCoefficients.from_table(read_table(path, tables.PREDICTOR_COEFFICIENTS))
        except (TableError, KeyError, OSError) as exc:
            raise ValueError(f"--coefficients: {path} is not a predictor coefficients table: {exc}") from None
    label = "fitted by this workflow" if choice is None else "from file"
    return Coefficients(values, f"{path} ({label})")


def check_speeds(speeds) -> list[float]:
    v = [float(s) for s in speeds]
    if not v:
        raise ValueError("--speed: give at least one speed [km/h]")
    for s in v:
        if not (np.isfinite(s) and s >= 0):
            raise ValueError(f"--speed must be a finite speed >= 0 km/h, got {s:g}")
    return v


def check_lam(lam: float) -> float:
    lam = float(lam)
    if not 0 <= lam < 1:
        raise ValueError(f"--lam must lie in [0, 1) (track-spectrum cumulative probability), got {lam:g}")
    return lam


def check_lam_range(a: float, b: float) -> tuple[float, float]:
    a, b = float(a), float(b)
    if not (0 <= a < b <= 1):
        raise ValueError(f"--lam-range A B needs 0 <= A < B <= 1 (the interval [A, B) of lambda), got {a:g} {b:g}")
    return a, b


def check_p(p: float) -> float:
    p = float(p)
    if not 0 < p < 1:
        raise ValueError(f"--p must lie in the open interval (0, 1) (non-exceedance probability), got {p:g}")
    return p


@dataclass
class DesignAnswer:
    """Records (one per speed) and the warnings that go with them."""

    records: list[dict]
    warnings: list[str] = field(default_factory=list)


def speed_warnings(speeds, coef: pc.PredictorCoefficients, critical: TrackCriticalSpeed | None) -> list[str]:
    """Warnings for speeds outside the fitted range or at/above ``WARNING_FRACTION`` of the critical speed."""
    out = []
    for v in speeds:
        if v > coef.v_max or v < coef.v_min:
            out.append(f"speed {v:g} km/h is outside the range the coefficients were fitted on "
                       f"[{coef.v_min:g}, {coef.v_max:g}] km/h: the speed indices are extrapolated")
        if critical is not None and v >= WARNING_FRACTION * critical.kmh:
            out.append(f"speed {v:g} km/h is {v / critical.kmh:.2f} of the track's critical speed "
                       f"{critical.kmh:.0f} km/h ({critical.governing} level); the predictor does not hold near it")
    return out


def design_daf(speeds, p: float, coef: Coefficients, *, lam: float | None = None,
               lam_range: tuple[float, float] | None = None,
               critical: TrackCriticalSpeed | None = None) -> DesignAnswer:
    """φ(v, λ, p) of Eq. 25 for a point λ, or the p-quantile of Eq. 27 for λ in ``lam_range``.

    Exactly one of ``lam`` and ``lam_range`` is given.  Records hold ``speed`` [km/h], ``lam`` or
    ``lam_range`` [-], ``p`` [-], ``phi`` [-] (and ``mu``, ``beta`` [-] for a point λ), ``coefficients``
    and, when ``critical`` is given, ``critical_speed_kmh``.
    """
    if (lam is None) == (lam_range is None):
        raise ValueError("give exactly one of lam and lam_range")
    speeds = check_speeds(speeds)
    p = check_p(p)
    if lam is not None:
        lam = check_lam(lam)
    else:
        a, b = check_lam_range(*lam_range)
    c = coef.values
    records = []
    with warnings.catch_warnings():
        # The predictor's own extrapolation warning is replaced by speed_warnings (one line per speed).
        warnings.simplefilter("ignore")
        for v in speeds:
            rec: dict = {"speed": v}
            if lam is not None:
                rec["lam"] = lam
                rec["p"] = p
                rec["phi"] = float(pdist.phi(v, lam, p, c))
                rec["mu"] = float(pc.predict_mu(v, lam, c))
                rec["beta"] = float(pc.predict_beta(v, lam, c))
            else:
                rec["lam_range"] = [a, b]
                rec["p"] = p
                rec["phi"] = float(pdist.conditional_quantile(p, v, a, b, c))
            rec["coefficients"] = coef.source
            if critical is not None:
                rec["critical_speed_kmh"] = round(critical.kmh, 1)
            records.append(rec)
    return DesignAnswer(records, speed_warnings(speeds, c, critical))


# --- the design answer at a record's λ --------------------------------------------------------------------

#: The largest λ the predictor is evaluated at: an estimate or an interval's end at 1 (the round-off of a
#: huge scale) is taken just below it, and flagged as beyond the grid the predictor is fitted on.
LAM_BELOW_ONE = float(np.nextafter(1.0, 0.0))


@dataclass
class RecordDesign:
    """φ(v, λ, p) of Eq. 25 at a record's λ and at both ends of its interval, at one speed ``v_kmh`` [km/h]:
    ``phi``, ``phi_low``, ``phi_high`` [-]; ``record`` the :func:`design_daf` record at λ (``mu``, ``beta``,
    ...); ``beyond_fitted_lam`` when λ or its interval reaches beyond the paper's grid (on which the predictor
    is fitted), ``speed_outside_fit`` when the speed lies outside the coefficients' fitted range; the
    ``warnings`` of both."""

    v_kmh: float
    p: float
    lam: float
    lam_low: float
    lam_high: float
    phi: float
    phi_low: float
    phi_high: float
    record: dict
    beyond_fitted_lam: bool
    speed_outside_fit: bool
    warnings: list[str] = field(default_factory=list)


def design_at_lambda(v_kmh: float, p: float, coef: Coefficients, lam: float, lam_low: float, lam_high: float, *,
                     critical: TrackCriticalSpeed | None = None) -> RecordDesign:
    """The design answer at a record's λ (``lam`` with its interval ``lam_low``-``lam_high``, [-]) at
    ``v_kmh`` [km/h] and non-exceedance probability ``p``: the one rule that ``vtdaf predict --profile``, the
    site summary and the examples share.  λ at or above 1 is evaluated at :data:`LAM_BELOW_ONE`."""
    from vtdaf.inspection.line_profile import LAM_FITTED_MAX

    def at(value):
        return design_daf([v_kmh], p, coef, lam=min(float(value), LAM_BELOW_ONE), critical=critical)

    mid = at(lam)
    beyond = bool(max(lam, lam_high) > LAM_FITTED_MAX)
    notes = []
    if beyond:
        notes.append(f"at {v_kmh:g} km/h the record's lambda {lam:.6g} (interval {lam_low:.6g}-{lam_high:.6g}) "
                     f"reaches beyond the lambda range the predictor was fitted on (up to {LAM_FITTED_MAX:g}): "
                     f"extrapolated")
    notes += [w for w in mid.warnings if w not in notes]
    c = coef.values
    return RecordDesign(float(v_kmh), float(p), float(lam), float(lam_low), float(lam_high), mid.records[0]["phi"],
                        at(lam_low).records[0]["phi"], at(lam_high).records[0]["phi"], dict(mid.records[0]), beyond,
                        bool(v_kmh < c.v_min or v_kmh > c.v_max), notes)


@dataclass(frozen=True)
class LineDesign:
    """The design answer for a measured record at several speeds (``vtdaf predict --profile``): the record's
    whole-band λ ``whole`` (a :class:`vtdaf.inspection.lambda_fit.LambdaEstimate`) with its interval widened
    for the spectrum's shape (``widened``: low, high, how), one JSON-ready record per speed and the warnings
    of all of them."""

    whole: object
    widened: tuple[float, float, str]
    records: list[dict]
    warnings: list[str]


def design_on_record(spec, speeds, p: float, coef: Coefficients, *, effective=(),
                     critical: TrackCriticalSpeed | None = None) -> LineDesign:
    """φ at a measured record's λ and at both ends of its interval (:func:`design_at_lambda`), per speed.

    ``spec`` is the prepared record (:class:`vtdaf.inspection.line_profile.RecordSpectrum`).  With ``effective``
    (one :func:`vtdaf.inspection.effective_lambda.record_effective_lambdas` entry per speed) λ is the record's
    for the DAF at that speed; without, the whole band's with its exact interval.  Each record also carries
    φ at the whole band's λ and that λ's widened interval, so that both readings stand side by side.
    """
    from vtdaf.inspection.effective_lambda import widened_whole_band
    from vtdaf.inspection.lambda_fit import estimate, octave_estimates, shape_test, tapered_periodogram
    from vtdaf.inspection.line_profile import LAM_FITTED_MAX

    pg = tapered_periodogram(spec.z_m, spec.record.dx_m)
    est = estimate(pg, spec.model_psd, spec.band_m)
    bands = octave_estimates(pg, spec.model_psd, spec.band_m)
    whole_lo, whole_hi, _, whole_method = widened_whole_band(pg.inflation, est, bands,
                                                             shape_test(bands, pg.inflation))
    records, notes = [], []
    for i, v in enumerate(speeds):
        if effective:
            e = effective[i]
            lam, lo, hi = e.lam, e.lam_low, e.lam_high
        else:  # the whole band's λ with its exact interval (the widened one beside it)
            lam, lo, hi = est.lam, est.lam_low, est.lam_high
        answer = design_at_lambda(v, p, coef, lam, lo, hi, critical=critical)
        whole = design_at_lambda(v, p, coef, est.lam, est.lam_low, est.lam_high, critical=critical)
        notes += [w for w in answer.warnings if w not in notes]
        rec = dict(answer.record)
        rec.update(lam_ci=[lo, hi], phi_ci=[answer.phi_low, answer.phi_high],
                   lambda_reading="effective" if effective else "whole", lam_whole=est.lam,
                   lam_whole_ci=[est.lam_low, est.lam_high], lam_whole_ci_widened=[whole_lo, whole_hi],
                   lam_whole_ci_method=whole_method, phi_whole=whole.phi, record=spec.record.path,
                   band_m=list(spec.band_m), extrapolated=bool(hi > LAM_FITTED_MAX))
        if effective:
            rec["effective"] = effective[i].as_dict()
        records.append(rec)
    return LineDesign(est, (whole_lo, whole_hi, whole_method), records, notes)
