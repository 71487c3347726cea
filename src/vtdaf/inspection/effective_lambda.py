"""λ for the DAF at a speed: a record's scales weighted as the dynamic stress weighs the wavelengths.

The family of paper Eq. 7 is a pure scale, ``S = s S̄`` with ``s = -ln(1 - λ)``.  A measured record need not
have S̄'s shape: its scale ``s(n)`` varies with the wavenumber n [1/m].  To first order the DAF sees the
dynamic stress variance (:mod:`vtdaf.model.daf_wavelengths`, Eq. W1), which a uniform scale

    s_eff(v) = ∫ w_v(n) s(n) dn,        λ_eff(v) = 1 - exp(-s_eff(v))                                  (E1)

reproduces, ``w_v`` the share density of Eq. W2 over the spectrum's whole band (0.1-200 m by default).  On
a record of periodogram ordinates ``I_k`` at ``f_k`` (spacing Δf), through a filter of power gain ``G_k²``
(:func:`vtdaf.inspection.records.band_limit_gain` squared), ``x_k = I_k / S̄(f_k)`` estimates ``G_k² s(f_k)``,
and (E1) becomes the sum

    ŝ_eff = Σ_k w_k x_k + W_u s_u + W_L s_L,                                                         (E2)

* ``w_k = W_v([f_k - Δf/2, f_k + Δf/2])``, the share of ordinate k's bin;
* ``W_u = Σ_{f_k ≥ f_c} w_k (1 - G_k²) + W_v(f > f_K + Δf/2)``, the share of the short waves the record lacks:
  what its filter took away on the short side of the band's centre ``f_c`` (geometric) and everything
  beyond its last ordinate (a recording car's 1.5 m cut, its sampling).  They take the level ``s_u``: the
  scale of the record's shortest octave (default: the spectrum continues at the band's edge), the whole
  band's, or a given λ; (E2) is then the variance-equivalent scale of the record completed at that level;
* ``W_L``, the same on the long side (the filter's long cut, waves longer than the record's first
  ordinate), at the whole band's scale ``s_L``.  Such waves are never completed; their share is stated.

(E2) is linear in the ordinates, ``ŝ_eff = Σ c_k y_k + const`` with ``y_k = x_k / G_k²`` independent and
exponential of mean ``s_k`` (:mod:`vtdaf.inspection.lambda_fit`), so ``Var ŝ_eff = c Σ c_k² s_k²`` (``c`` the
taper's variance inflation) and the interval is Satterthwaite's: ``ŝ_eff`` is taken as ``E χ²_ν / ν`` with
``ν = 2 E² / Var`` (F. E. Satterthwaite 1946, *Biometrics Bulletin* 2, 110-114), ``s_k`` estimated by the
scale of k's octave.  With every ``c_k`` equal it is the exact χ² interval of the whole-band fit.  The
interval is conditional on the level assumed for the waves the record lacks.

**Misfit.**  When the shape test rejects S̄'s shape (p below 1 - confidence), the octaves' scales scatter more
than their sampling allows and an interval from the ordinates alone is far too narrow (two surveys of one
line a month apart give disjoint ones).  The octaves are then taken as random effects, ``ln s_b = ln s +
ε_b`` with ``ε_b`` of variance τ², τ² estimated by the unweighted method of moments of L. V. Hedges (1983,
*Psychological Bulletin* 93, 388-395): the sample variance of the octaves' log-scales less the mean of their
sampling variances ``c / n_b``; the variance of an estimate ``Σ_b A_b ŝ_b`` gains ``τ² Σ_b (A_b s_b)²``, and
the interval is ``ŝ exp(± t_{B-1} √Var / ŝ)``, Student's t on the octaves' B - 1 degrees of freedom.  The
weighted moment estimator of DerSimonian and Laird (1986) lets the short octaves, which hold most
ordinates, decide τ² almost alone: on the records of tests/test_effective_lambda.py it covered a common λ
in 179 of 200, Hedges' in 184.  This is done for λ and λ_eff alike (:func:`widened_whole_band`, :func:`effective_lambda`).  A quasi-likelihood
dispersion (the shape statistic over its degrees of freedom, McCullagh and Nelder 1989, Sec. 9.2) would
scale the sampling variance, which shrinks with the number of ordinates, while an octave's departure from
the shape does not.

Matching the variance is right to first order only: the peak factor depends on where the energy sits, and
the Hertz contact and loss of contact break the equivalence at high λ: λ_eff is a design reading to be
checked by runs over the record (``vtdaf scenario --profile``), not a substitute for them.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass

import numpy as np

from vtdaf.inspection import lambda_fit as lf

__all__ = ["LEVELS", "EffectiveLambda", "unmeasured_level", "effective_lambda", "widened_whole_band",
           "octave_heterogeneity", "record_effective_lambdas", "window_effective_lambdas"]

#: How the waves a record lacks are filled: its shortest octave's scale, the whole band's, or a λ given.
LEVELS = ("octave", "whole")


@dataclass(frozen=True)
class EffectiveLambda:
    """λ_eff at ``v_kmh`` [km/h] (E1-E2) with its interval ``lam_low``-``lam_high`` at ``confidence`` and
    the scale ``scale`` [-]; the variance shares ``weight_measured`` (what the record carries, Σ w_k G_k²),
    ``weight_unmeasured_short`` (``W_u``, at level ``level_lam``, set by ``level``) and
    ``weight_unmeasured_long`` (``W_L``) [-], which add up to 1; the octaves' heterogeneity ``tau2`` [-]
    (:func:`octave_heterogeneity`) and the interval's ``method``."""

    v_kmh: float
    lam: float
    lam_low: float
    lam_high: float
    scale: float
    weight_measured: float
    weight_unmeasured_short: float
    weight_unmeasured_long: float
    level: str
    level_lam: float
    tau2: float
    method: str
    confidence: float

    def as_dict(self) -> dict:
        return asdict(self)


def octave_heterogeneity(bands: list[lf.LambdaEstimate], inflation: float) -> float:
    """τ² [-]: the variance of the octaves' log-scales beyond their sampling (Hedges' moment estimator, module
    docstring; 0 when they scatter no more than sampling allows).  Bands with fewer than
    :data:`vtdaf.inspection.lambda_fit.MIN_BAND_ORDINATES` ordinates are left out, as in the shape test."""
    used = [b for b in bands if b.n_ordinates >= lf.MIN_BAND_ORDINATES]
    if len(used) < 2:
        return 0.0
    v = inflation / np.array([b.n_ordinates for b in used], dtype=float)  # Var(ln ŝ_b), sampling alone
    theta = np.log([b.scale for b in used])
    return max(0.0, float(np.var(theta, ddof=1) - np.mean(v)))


def _rejected(shape: lf.ShapeTest, confidence: float) -> bool:
    return shape.dof >= 1 and np.isfinite(shape.p_value) and shape.p_value < 1.0 - confidence


def unmeasured_level(level, whole: lf.LambdaEstimate, bands: list[lf.LambdaEstimate]) -> tuple[str, float]:
    """(name, scale) of the level ``level`` for the waves a record lacks: ``"octave"`` (the scale of the
    shortest octave of ``bands``), ``"whole"`` (``whole``'s) or a λ in [0, 1) [-]."""
    if isinstance(level, str):
        if level == "octave":
            return "octave", bands[0].scale
        if level == "whole":
            return "whole", whole.scale
        try:
            level = float(level)
        except ValueError:
            raise ValueError(f"the level of the waves a record lacks is one of {', '.join(LEVELS)} or a "
                             f"lambda in [0, 1), got {level!r}") from None
    lam = float(level)
    if not 0.0 <= lam < 1.0:
        raise ValueError(f"the level of the waves a record lacks must be a lambda in [0, 1), got {lam!r}")
    return f"lambda {lam:g}", -math.log1p(-lam)


def _t_interval(value: float, rel_sd: float, dof: int, confidence: float) -> tuple[float, float]:
    from scipy.stats import t

    q = float(t.ppf(0.5 + confidence / 2.0, dof)) * rel_sd
    return value * math.exp(-q), value * math.exp(q)


def _satterthwaite(mean: float, var: float, confidence: float) -> tuple[float, float]:
    from scipy.stats import chi2

    if not var > 0.0:
        return mean, mean
    nu = 2.0 * mean ** 2 / var
    a = 1.0 - confidence
    return nu * mean / float(chi2.ppf(1.0 - a / 2.0, nu)), nu * mean / float(chi2.ppf(a / 2.0, nu))


def _interval(estimate: float, mean: float, sampling_var: float, octave_terms: np.ndarray, tau2: float,
              dof: int, widen: bool, confidence: float) -> tuple[float, float, str]:
    """The interval of a random scale ``estimate`` whose expectation under the octaves' scales is ``mean``,
    sampling variance ``sampling_var`` and per-octave expectations ``octave_terms`` (``A_b s_b``): Satterthwaite,
    or with ``widen`` the random-effects interval (module docstring)."""
    if widen and tau2 > 0.0:
        var = sampling_var + tau2 * float(np.sum(octave_terms ** 2))
        lo, hi = _t_interval(estimate, math.sqrt(var) / mean, dof, confidence)
        return lo, hi, (f"random effects over the octaves (the shape test rejects the spectrum's shape): "
                        f"tau^2 {tau2:.3g}, t on {dof} dof")
    lo, hi = _satterthwaite(estimate, sampling_var * (estimate / mean) ** 2, confidence)
    return lo, hi, "Satterthwaite"


def widened_whole_band(inflation: float, whole: lf.LambdaEstimate, bands: list[lf.LambdaEstimate],
                       shape: lf.ShapeTest) -> tuple[float, float, float, str]:
    """The whole-band interval of λ (lam_low, lam_high) [-], τ² [-] and the method: the exact χ² interval of
    :func:`vtdaf.inspection.lambda_fit.estimate` unless the shape test rejects the shape, then the
    random-effects interval (module docstring), the octaves weighted by their ordinates.  ``inflation`` is the
    periodogram's taper inflation ``c`` [-]."""
    tau2 = octave_heterogeneity(bands, inflation)
    if not (_rejected(shape, whole.confidence) and tau2 > 0.0):
        return whole.lam_low, whole.lam_high, tau2, "exact chi-square"
    n = float(sum(b.n_ordinates for b in bands))
    terms = np.array([b.n_ordinates / n * b.scale for b in bands])
    var = inflation * float(sum(b.n_ordinates * b.scale ** 2 for b in bands)) / n ** 2
    lo, hi, method = _interval(whole.scale, whole.scale, var, terms, tau2, shape.dof, True, whole.confidence)
    return -math.expm1(-lo), -math.expm1(-hi), tau2, method


def effective_lambda(pg: lf.TaperedPeriodogram, mean_psd, power_gain, weights, band_m: tuple[float, float], *,
                     level="octave", confidence: float = lf.CONFIDENCE) -> EffectiveLambda:
    """λ_eff (E1-E2) of the record whose periodogram is ``pg`` at the speed of ``weights``
    (:class:`vtdaf.model.daf_wavelengths.VarianceWeights` over the spectrum's whole band).

    ``mean_psd(f)`` is S̄ [m² per (1/m)], ``power_gain(f)`` the record's filter's power gain G² [-] (1 for a
    record used as read), ``band_m`` the fit band [m] (its octaves give the level of the waves the record
    lacks, the ordinates' variances and the shape test), ``level`` as :func:`unmeasured_level`."""
    confidence = lf._check_confidence(confidence)
    f = pg.f_per_m
    df = 1.0 / pg.length_m
    keep = weights.share(f - 0.5 * df, f + 0.5 * df) > 0.0
    if not np.any(keep):
        raise ValueError(f"no ordinate of the {pg.length_m:g} m record lies in the spectrum's band "
                         f"{weights.band_m[0]:g}-{weights.band_m[1]:g} m")
    fk = f[keep]
    w = weights.share(fk - 0.5 * df, fk + 0.5 * df)
    g2 = np.clip(np.asarray(power_gain(fk), dtype=float) * np.ones_like(fk), 0.0, 1.0)
    x = pg.psd_m2_m[keep] / mean_psd(fk)
    def model_psd(q):  # the ordinates' spectrum at scale 1, as lambda_fit fits it
        return mean_psd(q) * power_gain(q)

    whole = lf.estimate(pg, model_psd, band_m, confidence=confidence)
    bands = lf.octave_estimates(pg, model_psd, band_m, confidence=confidence)
    shape = lf.shape_test(bands, pg.inflation)
    level_name, s_u = unmeasured_level(level, whole, bands)

    f_c = 1.0 / math.sqrt(band_m[0] * band_m[1])
    short = fk >= f_c
    beyond_short = 1.0 - float(np.interp(fk[-1] + 0.5 * df, weights.n_per_m, weights.cumulative, 0.0, 1.0))
    beyond_long = float(np.interp(fk[0] - 0.5 * df, weights.n_per_m, weights.cumulative, 0.0, 1.0))
    w_meas = float(np.sum(w * g2))
    w_u = float(np.sum(w[short] * (1.0 - g2[short]))) + beyond_short
    w_l = float(np.sum(w[~short] * (1.0 - g2[~short]))) + beyond_long
    scale = float(np.sum(w * x)) + w_u * s_u + w_l * whole.scale

    # the variance: each ordinate's coefficient on y_k = x_k / G_k² (E2 with s_u and s_L written out as the
    # means of the ordinates they are taken from), and s_k by the scale of k's octave
    fit_sel = lf._in_band(f, *band_m)
    coef = np.zeros(f.size)
    coef[keep] = w * g2
    coef[fit_sel] += w_l / np.count_nonzero(fit_sel)
    constant = 0.0
    if level_name == "octave":
        o = lf._in_band(f, bands[0].wavelength_min_m, bands[0].wavelength_max_m)
        coef[o] += w_u / np.count_nonzero(o)
    elif level_name == "whole":
        coef[fit_sel] += w_u / np.count_nonzero(fit_sel)
    else:
        constant = w_u * s_u
    # s_k by the scale of k's octave (the ordinates beyond the fit band by the nearest octave's)
    octave = np.full(f.size, -1)
    for j, b in enumerate(bands):
        octave[lf._in_band(f, b.wavelength_min_m, b.wavelength_max_m, j == 0)] = j
    octave[f > 1.0 / band_m[0]] = 0
    octave[f < 1.0 / band_m[1]] = len(bands) - 1
    s_k = np.array([b.scale for b in bands])[octave]
    mean = float(np.sum(coef * s_k))
    sampling_var = pg.inflation * float(np.sum((coef * s_k) ** 2))
    terms = np.bincount(octave, weights=coef * s_k, minlength=len(bands))
    tau2 = octave_heterogeneity(bands, pg.inflation)
    random_part = scale - constant
    lo, hi, method = _interval(random_part, mean, sampling_var, terms, tau2, shape.dof,
                               _rejected(shape, confidence), confidence)
    lo, hi = lo + constant, hi + constant
    lam = lambda s: float(-math.expm1(-s))  # noqa: E731
    return EffectiveLambda(weights.v_kmh, lam(scale), lam(lo), lam(hi), scale, w_meas, w_u, w_l, level_name,
                           lam(s_u), tau2, method, confidence)


def record_effective_lambdas(spec, cfg, speeds_kmh, *, level="octave", confidence: float = lf.CONFIDENCE,
                             model=None) -> list[EffectiveLambda]:
    """λ_eff of a record made ready for the fit (:class:`vtdaf.inspection.line_profile.RecordSpectrum`) at each
    speed [km/h], under the config's model (built unless ``model`` is given; the receptances of
    :func:`vtdaf.model.daf_wavelengths.stress_receptances` take 9-23 s on the paper's track) and its
    spectrum's whole band."""
    from vtdaf.model.daf_wavelengths import config_weights

    _, _, weights = config_weights(cfg, speeds_kmh, model)  # over the runs' band, the config's mean spectrum
    pg = lf.tapered_periodogram(spec.z_m, spec.record.dx_m)
    return [effective_lambda(pg, spec.mean_psd, spec.power_gain, w, spec.band_m, level=level, confidence=confidence)
            for w in weights]


def window_effective_lambdas(spec, i0: int, n_win: int, weights, *, level="octave",
                             confidence: float = lf.CONFIDENCE) -> list[EffectiveLambda]:
    """λ_eff of the window of ``n_win`` samples from sample ``i0`` of a prepared record ``spec`` (the window a
    stretch's λ is fitted on, :func:`vtdaf.inspection.line_profile.centred_window`; its band's long end cut to
    half the window as there) under each of ``weights`` (:func:`vtdaf.model.daf_wavelengths.config_weights`)."""
    dx = spec.record.dx_m
    pg = lf.tapered_periodogram(spec.z_m[i0:i0 + n_win], dx, lf.TAPER)
    band = lf.window_band_m(spec.band_m, n_win * dx)
    return [effective_lambda(pg, spec.mean_psd, spec.power_gain, w, band, level=level, confidence=confidence)
            for w in weights]
