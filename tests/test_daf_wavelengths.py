"""The DAF's variance weights (vtdaf.model.daf_wavelengths) against time runs: removing one octave of
wavelengths from a profile lowers the variance of the dynamic foundation stress by about that octave's weight.

The weights W_v (Eq. W2) come from the frequency-domain transfer of a standing car with the irregularity moving
under it; the check here uses nothing of that model.  On the short test track (tests/workflow_small.yaml) the
car runs (``run_on_profile``, the explicit kernel) over a generated profile (``generate_profile`` with the
config's ``spectrum_options``, λ = 0.632, i.e. scale 1: the mean spectrum the weights are made with), over the
same profile with the FFT ordinates of one octave set to zero (written here: the profile is generated as one
whole period, so that zeroing ordinates removes exactly those waves), and over the smooth rail (eta = 0).

**What is measured.**  ``H(n; v)`` of Eq. D5 is the subgrade stress under the fastener below the front bogie
centre.  Its time-run counterpart is the stress history of each monitored fastener read at the instant the
front bogie centre stands over it, minus the smooth run's value at the same instant (the dynamic part
σ_d, linear in the profile to first order).  Its variance is the mean square over the fasteners whose instant
lies ``SETTLE_M`` after the start (the start transient has decayed, :data:`vtdaf.model.sine_response.SETTLE_M`) and
1 m before the end of the run; on this short track that is 41 fasteners from 36.2 m to 61.4 m (the DAF
stretch proper, 22.4-43.8 m, has its front-bogie instants in the first 23 m of the run, within the start
transient).  The measured drop of a seed is ``1 - MS(cut) / MS(full)``; over ``SEEDS`` its mean and standard
error are compared with the octave's weight from :func:`vtdaf.model.daf_wavelengths.config_weights` at that
speed, for the two octaves that carry the most weight at 250 and 350 km/h (0.8-1.6 m and 1.6-3.2 m: 0.51 and
0.47 at 250 km/h, 0.92 and 0.05 at 350 km/h on this track).

**The tolerance**, on ``|measured - W|``, is the model's part plus three standard errors of the seeds:

* The model's part.  Against the moving car of the time runs the standing car's ``|H|`` errs by 17-27 % at
  the foundation resonance (about 40 Hz) at 300-400 km/h (:mod:`vtdaf.model.sine_response`,
  tests/test_diagnosis.py), i.e. the stress variance by a factor down to q = (1 - 0.27)² = 0.53.  The
  largest change of one octave's share W that such an error can make is when it falls on that octave alone
  (or on all the others alone): W becomes ``W q / (W q + 1 - W)`` (or ``W / (W + (1 - W) q)``), so the model's
  part is ``max(W - W q / (W q + 1 - W), W / (W + (1 - W) q) - W)``: 0.15 at W = 0.5, 0.06 at W = 0.92, 0.02 at
  W = 0.05 (:func:`model_tolerance`).  The 27 % of the resonance is taken at both speeds (the error is smaller
  away from it, about 12 % at 400 km/h).
* The seeds' part.  One run samples the stress at 41 fasteners, correlated over about a wavelength of the
  1-3 m waves that make it, so a seed's drop scatters by a standard deviation of 0.05-0.18 (the cross term
  between the octave removed and the rest does not vanish over 26 m of track, and each seed's octave carries
  its own χ² share of the spectrum).  The standard error over the 32 seeds (0.009-0.031) estimates it; three
  of them make the check fail by chance at about 0.3 % per comparison if the model's part were zero.  (The
  runs are linear in the profile to 0.1 % of σ_d here, so nothing else enters.)

The check can fail: with uniform weights over the 11 octaves of the band (1/11 = 0.09 each, with their own
tolerance) the two octaves of more than 20 % weight are far outside (the test asserts it), and the seeds'
part is asserted small enough (3 SE < 0.12) that the comparison keeps its power.  What the runs give (32
seeds, the AMD EPYC machine): 250 km/h 0.570 ± 0.031 and 0.417 ± 0.029 against 0.513 and 0.471 (tolerance
0.25 and 0.24); 350 km/h 0.835 ± 0.014 and 0.062 ± 0.009 against 0.922 and 0.050 (tolerance 0.10 and 0.07).
The octave of the foundation resonance, 1.6-3.2 m (40 Hz at 69-97 m/s), is below its weight at both
speeds, as the moving car's lower resonant response says; at 350 km/h by 0.087 of the 0.100 allowed, a
deficit of the moving car's |H|² in that octave of 0.43 (35 % in |H|) if it fell there alone, a little
beyond the 27 % (the paper's track: 0.860 ± 0.004, within 0.071).  The paper's track, all octaves of more
than 2 % weight at 200-350 km/h: benchmarks/daf_weights_check.py, docs/benchmarks.md.
"""

import time

import numpy as np
import pytest

from vtdaf import config as vc
from vtdaf.model.daf_wavelengths import config_weights
from vtdaf.model.irregularity import generate_profile, spectrum_options
from vtdaf.model.simulate import build_model
from vtdaf.model.prepared import KMH, history_columns
from vtdaf.model.spectra import octave_bands_m
from vtdaf.stats.scenario_fit import run_on_profile

#: The short test track of tests/workflow_small.yaml (as tests/test_effective_lambda.py).
SMALL = {"track": {"n_slabs": 12}, "solver": {"run_length_m": 42.0, "start_offset_m": 22.0, "rail_modes": 108}}
SPEEDS_KMH = (250.0, 350.0)
SEEDS = range(32)
#: λ of the profiles: lambda_scale(0.632) = 1.00, the mean spectrum of the weights.
LAM = 0.632
#: Distance into the run from which the front-bogie instants are used [m] (vtdaf.model.sine_response.SETTLE_M).
SETTLE_M = 15.0
#: The standing car's error in |H| against the moving car at the foundation resonance, 300-400 km/h (top of 17-27 %).
H_ERROR = 0.27
#: Standard errors of the seeds allowed.
K_SE = 3.0
#: Octaves compared at each speed: those of the largest weights.
N_OCTAVES = 2


def remove_octave(eta, dx_m, short_m, long_m):
    """``eta`` [m], one whole period sampled every ``dx_m`` [m], with its Fourier ordinates of wavenumber in
    [1/long_m, 1/short_m) set to zero."""
    spec = np.fft.rfft(eta)
    n = np.arange(spec.size) / (eta.size * dx_m)
    spec[(n >= 1.0 / long_m) & (n < 1.0 / short_m)] = 0.0
    return np.fft.irfft(spec, n=eta.size)


def stress_at_front_bogie(model, run, fasteners):
    """Subgrade stress [Pa] of each fastener of ``fasteners`` (monitored in ``run``) at the instant the front
    bogie centre stands over it, the history interpolated linearly in time."""
    names = [c for c, _ in history_columns(run.monitored)]
    h = run.history[~np.isnan(run.history[:, 0])]
    t = (model.track.fastener_x[fasteners] - model.car.front_bogie_offset_m - model.x_centre0()) / (run.v_kmh * KMH)
    return np.array([np.interp(ti, h[:, 0], h[:, names.index(f"f{i}_subgrade_stress_Pa")])
                     for ti, i in zip(t, fasteners)])


def model_tolerance(w, q=(1.0 - H_ERROR) ** 2):
    """The largest change of a share ``w`` when the variance of its octave alone, or of all the others alone,
    is off by the factor ``q``."""
    return max(w - w * q / (w * q + 1.0 - w), w / (w + (1.0 - w) * q) - w)


def tolerance(w, se):
    return model_tolerance(w) + K_SE * se


@pytest.fixture(scope="module")
def study():
    t0 = time.perf_counter()
    cfg0 = vc.load_config(overrides=SMALL)
    m0 = build_model(cfg0)
    x_c = m0.track.fastener_x - m0.car.front_bogie_offset_m - m0.x_centre0()
    used = np.flatnonzero((x_c >= SETTLE_M) & (x_c <= cfg0.solver.run_length_m - 1.0))
    cfg = vc.load_config(overrides={**SMALL, "solver": {**SMALL["solver"],
                                                            "monitored_fasteners": [int(i) for i in used]}})
    model = build_model(cfg)
    _, band, weights = config_weights(cfg, SPEEDS_KMH, model)
    octaves = octave_bands_m(band)
    ir = cfg.irregularity
    n = int(np.ceil(model.track.length_m / ir.dx_m)) + 1
    period = 1 << (n - 1).bit_length()  # the generator's own period: ask for all of it, so it is periodic
    profiles = {}
    for s in SEEDS:
        _, eta = generate_profile((period - 1.5) * ir.dx_m, ir.dx_m, LAM, s, **spectrum_options(ir))
        assert eta.size == period
        profiles[s] = eta
    rows = []
    for v, w in zip(SPEEDS_KMH, weights):
        share = np.array([w.share_of_wavelengths(*o) for o in octaves])
        chosen = [octaves[k] for k in np.argsort(share)[::-1][:N_OCTAVES]]
        smooth = run_on_profile(model, v, np.zeros(period), label=f"smooth {v:g}")
        s0 = stress_at_front_bogie(model, smooth.run, used)
        drops = {o: [] for o in chosen}
        for s, eta in profiles.items():
            full = run_on_profile(model, v, eta, label=f"full {v:g} {s}", ref=smooth.reference)
            ms_full = np.mean((stress_at_front_bogie(model, full.run, used) - s0) ** 2)
            for o in chosen:
                cut = run_on_profile(model, v, remove_octave(eta, ir.dx_m, *o), label=f"cut {v:g} {s}",
                                     ref=smooth.reference)
                drops[o].append(1.0 - np.mean((stress_at_front_bogie(model, cut.run, used) - s0) ** 2) / ms_full)
        for o in chosen:
            d = np.array(drops[o])
            rows.append({"v_kmh": v, "octave_m": o, "weight": w.share_of_wavelengths(*o), "drop": d.mean(),
                         "se": d.std(ddof=1) / np.sqrt(d.size), "uniform": 1.0 / len(octaves)})
    return {"rows": rows, "fasteners": used, "wall_s": time.perf_counter() - t0}


def test_the_fasteners_and_octaves_make_a_check(study):
    """41 fasteners past the start transient, and the two octaves compared at each speed carry more than 90 %
    of the weight between them (the others are 0.1 % - 2.4 % each)."""
    assert study["fasteners"].size >= 35
    for v in SPEEDS_KMH:
        assert sum(r["weight"] for r in study["rows"] if r["v_kmh"] == v) > 0.9


def test_removing_an_octave_drops_the_variance_by_its_weight(study, record_property):
    """The measured drop within the tolerance of the module docstring of the octave's weight; the uniform
    weights outside it where the weight is over 20 %; the seeds' part small enough to tell them apart."""
    lines = [f"{'v km/h':>6} {'octave m':>10} {'weight':>7} {'drop':>14} {'ratio':>6} {'tol':>6}"]
    for r in study["rows"]:
        w, m, se = r["weight"], r["drop"], r["se"]
        lines.append(f"{r['v_kmh']:6.0f} {r['octave_m'][0]:4.1f}-{r['octave_m'][1]:<5.1f} {w:7.3f} "
                     f"{m:6.3f} ± {se:5.3f} {m / w:6.2f} {tolerance(w, se):6.3f}")
    print("\n".join(lines))
    record_property("timing", f"test_daf_wavelengths: {study['wall_s']:.1f} s for the study")
    for r in study["rows"]:
        w, m, se = r["weight"], r["drop"], r["se"]
        assert K_SE * se < 0.12, r
        assert abs(m - w) <= tolerance(w, se), r
        if w > 0.2:
            u = r["uniform"]
            assert abs(m - u) > tolerance(u, se), r
