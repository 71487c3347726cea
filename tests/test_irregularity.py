"""Tests of vtdaf.model.irregularity against hand values, scipy and sampling theory."""

import math

import numpy as np
import pytest
from scipy import integrate, stats

from vtdaf.model import irregularity as irr

LAM_MEAN = 0.632
# Table 3 written out again here so the tests do not trust the module's copy.
A = [1.0544e-5, 3.5588e-3, 1.9784e-2, 3.9488e-4]
ALPHA = [3.3891, 1.9271, 1.3643, 3.4516]
BP = [0.0187, 0.0474, 0.1533]

# (L / dx) + 1 a power of two: the returned profile is then the whole periodic
# generation record, so periodogram ordinates coincide with generation
# ordinates and Eq. 6 holds exactly, with no window leakage.
L_ALIGNED, DX_ALIGNED = 8191.75, 0.25  # n = N = 32768, Δf = 1/8192 1/m


def _full_period(seed, lam=LAM_MEAN, length=L_ALIGNED, dx=DX_ALIGNED):
    x, eta = irr.generate_profile(length, dx, lam, seed)
    assert eta.size & (eta.size - 1) == 0, "test expects the full periodic record"
    return irr.periodogram(eta, dx)


# --- mean PSD (paper Eq. 8, Table 3) -------------------------------------------------


@pytest.mark.parametrize(
    "f, seg",
    [(0.005, 0), (0.01, 0), (0.0187, 1), (0.03, 1), (0.0474, 2), (0.1, 2),
     (0.1533, 3), (0.3, 3), (0.5, 3)],
)
def test_mean_psd_hand_values(f, seg):
    # A / f**alpha in mm²/(1/m), times 1e-6 for m².
    expected = A[seg] / f ** ALPHA[seg] * 1e-6
    assert irr.mean_psd(f) == pytest.approx(expected, rel=1e-13)


def test_mean_psd_known_magnitudes():
    # Hand arithmetic: 1.0544e-5 / 0.01**3.3891 = 1.0544e-5 * 10**6.7782 = 63.31 mm²·m.
    assert irr.mean_psd(0.01, unit="mm2") == pytest.approx(63.31, rel=1e-3)
    # 3.9488e-4 / 0.5**3.4516 = 3.9488e-4 * 10.94 = 4.320e-3 mm²·m.
    assert irr.mean_psd(0.5, unit="mm2") == pytest.approx(4.320e-3, rel=1e-3)


@pytest.mark.parametrize("b", BP)
def test_mean_psd_continuous_at_breakpoints(b):
    below = irr.mean_psd(b * (1 - 1e-12))
    at = irr.mean_psd(b)
    assert abs(at / below - 1) < 0.01
    # And the two sides really are different segments evaluated at b.
    i = BP.index(b)
    assert below == pytest.approx(A[i] / b ** ALPHA[i] * 1e-6, rel=1e-9)
    assert at == pytest.approx(A[i + 1] / b ** ALPHA[i + 1] * 1e-6, rel=1e-13)


def test_mean_psd_units_and_sidedness():
    f = np.array([0.006, 0.02, 0.08, 0.4])
    base = irr.mean_psd(f)
    np.testing.assert_allclose(irr.mean_psd(f, unit="mm2"), 1e6 * base, rtol=1e-14)
    np.testing.assert_allclose(irr.mean_psd(f, sided="two"), 2 * base, rtol=1e-14)
    np.testing.assert_allclose(irr.mean_psd(f, psd_unit="m2"), 1e6 * base, rtol=1e-14)
    assert irr.mean_psd(f).shape == f.shape


def test_mean_psd_user_spectrum():
    # A single power law with no breakpoints, and a two-segment spectrum.
    f = np.array([0.01, 0.1, 1.0])
    np.testing.assert_allclose(
        irr.mean_psd(f, [(2.0, 2.0)], [], unit="mm2"), 2.0 / f**2, rtol=1e-14
    )
    got = irr.mean_psd(f, [(1.0, 1.0), (0.1, 2.0)], [0.1], unit="mm2")
    np.testing.assert_allclose(got, [100.0, 10.0, 0.1], rtol=1e-14)


@pytest.mark.parametrize(
    "kwargs, word",
    [
        (dict(segments=A, breakpoints=BP), "segments"),
        (dict(segments=list(zip(A, ALPHA)), breakpoints=[0.0187, 0.0474]), "segments"),
        (dict(segments=list(zip(A, ALPHA)), breakpoints=[0.0187, 0.0474, 0.04]), "0.04"),
        (dict(segments=list(zip(A, ALPHA)), breakpoints=[0.0187, 0.0187, 0.1533]), "breakpoints"),
        (dict(segments=[(-1.0, 2.0), (1.0, 2.0)], breakpoints=[0.1]), "-1.0"),
        (dict(unit="cm2"), "unit"),
        (dict(sided="both"), "sided"),
        (dict(psd_unit="in2"), "psd_unit"),
    ],
)
def test_mean_psd_rejects_bad_spectrum(kwargs, word):
    with pytest.raises(ValueError, match=word):
        irr.mean_psd(0.01, **kwargs)


@pytest.mark.parametrize("f", [0.0, -0.01, np.nan])
def test_mean_psd_rejects_bad_frequency(f):
    with pytest.raises(ValueError, match="f must be"):
        irr.mean_psd([0.01, f])


# --- λ scaling (paper Eq. 7) ---------------------------------------------------------


def test_lambda_scale_matches_chi2_quantile():
    for lam in np.linspace(0.0, 0.999, 200):
        assert irr.lambda_scale(lam) == pytest.approx(
            stats.chi2.ppf(lam, 2) / 2, rel=1e-12, abs=1e-15
        )
    for lam in (1e-9, 0.1, 0.5, 0.9, 0.99, 0.9999, 0.999996):
        assert irr.lambda_scale(lam) == pytest.approx(stats.chi2.ppf(lam, 2) / 2, rel=1e-12)


def test_lambda_scale_landmarks():
    assert irr.lambda_scale(0.0) == 0.0
    assert abs(irr.lambda_scale(1 - math.exp(-1)) - 1.0) < 1e-12
    # The paper's rounded 0.632 is 0.03 % below the mean spectrum.
    assert irr.lambda_scale(0.632) == pytest.approx(0.99967, abs=1e-5)
    assert irr.lambda_scale(0.99) == pytest.approx(math.log(100), rel=1e-12)
    assert irr.lambda_scale(np.float64(0.5)) == pytest.approx(math.log(2), rel=1e-12)


@pytest.mark.parametrize("lam", [-0.1, 1.0, 1.5, float("nan"), "0.5", None, True])
def test_lambda_scale_rejects(lam):
    with pytest.raises(ValueError, match="lam"):
        irr.lambda_scale(lam)


def test_lambda_scale_message_for_one():
    with pytest.raises(ValueError) as info:
        irr.lambda_scale(1.0)
    assert str(info.value) == "lam must be in [0, 1): got 1.0 (lam -> 1 is an infinitely rough track)"


def test_psd_is_scaled_mean():
    f = np.geomspace(0.005, 0.5, 17)
    for lam in (0.0, 0.25, 0.632, 0.99):
        np.testing.assert_allclose(
            irr.psd(f, lam), -math.log(1 - lam) * irr.mean_psd(f), rtol=1e-13, atol=0
        )


# --- band variance ---------------------------------------------------------------------


def test_band_variance_against_quad():
    edges = [1 / 200, *BP, 1 / 2]
    by_quad = sum(
        integrate.quad(lambda f, i=i: A[i] / f ** ALPHA[i], edges[i], edges[i + 1],
                       epsrel=1e-12)[0]
        for i in range(4)
    ) * 1e-6
    assert irr.band_variance(1 - math.exp(-1)) == pytest.approx(by_quad, rel=1e-10)
    assert irr.band_variance(0.99) == pytest.approx(math.log(100) * by_quad, rel=1e-10)
    # About 1.49 mm², i.e. s.d. 1.22 mm, for the 2-200 m band of the mean spectrum.
    assert math.sqrt(by_quad) * 1e3 == pytest.approx(1.220, abs=2e-3)


def test_band_variance_sub_band_and_user_spectrum():
    # A flat spectrum of 1 mm²/(1/m) over 0.01-0.1 1/m has variance 0.09 mm².
    v = irr.band_variance(1 - math.exp(-1), wavelength_min_m=10.0, wavelength_max_m=100.0,
                          segments=[(1.0, 0.0)], breakpoints=[])
    assert v == pytest.approx(0.09e-6, rel=1e-12)
    # alpha = 1 integrates to a logarithm.
    v = irr.band_variance(1 - math.exp(-1), wavelength_min_m=10.0, wavelength_max_m=100.0,
                          segments=[(1.0, 1.0)], breakpoints=[])
    assert v == pytest.approx(math.log(10) * 1e-6, rel=1e-12)
    assert irr.band_variance(0.0) == 0.0


# --- IFTM profiles -----------------------------------------------------------------------


def test_profile_grid():
    x, eta = irr.generate_profile(100.3, 0.25, LAM_MEAN, 0)
    n = math.ceil(100.3 / 0.25) + 1
    assert x.shape == eta.shape == (n,)
    np.testing.assert_array_equal(x, 0.25 * np.arange(n))
    assert x[-1] >= 100.3


def test_octave_averages_follow_target():
    seeds = range(32)
    pgrams = [_full_period(s) for s in seeds]
    f = pgrams[0][0]
    mean_pgram = np.mean([p[1] for p in pgrams], axis=0)
    target = irr.psd(f[1:], LAM_MEAN)
    target = np.concatenate(([0.0], target))
    edges = 0.005 * 2.0 ** np.arange(8)
    edges[-1] = 0.5
    errors = []
    for lo, hi in zip(edges[:-1], edges[1:]):
        m = (f >= lo) & (f < hi)
        assert m.sum() >= 40
        errors.append(mean_pgram[m].mean() / target[m].mean() - 1)
    # Measured: -5.0, -1.1, +0.5, +0.9, 0.0, +0.05, +0.2 %; the lowest octave's
    # first ordinate carries only the part of its bin inside the band.
    assert np.max(np.abs(errors)) < 0.10, errors


def test_no_energy_outside_band():
    f, s = _full_period(5)
    out = (f < 1 / 200) | (f > 1 / 2)
    inside = ~out
    assert s[out].max() < 1e-20 * s[inside].max()
    assert (s[inside] > 0).all()


def test_normalised_ordinates_are_chi2_over_2():
    ratios = []
    for seed in (101, 102, 103, 104):
        f, s = _full_period(seed)
        k = np.flatnonzero((f >= 1 / 200) & (f <= 1 / 2))
        # Drop the two edge ordinates, whose bins are cut by the band limits.
        k = k[1:-1]
        ratios.append(s[k] / irr.psd(f[k], LAM_MEAN))
    ratios = np.concatenate(ratios)
    # χ²₂/2 is the unit exponential (paper Eq. 6).
    p = stats.kstest(ratios, "expon").pvalue
    assert p > 0.01, p
    assert ratios.mean() == pytest.approx(1.0, abs=0.03)
    # Random phases with fixed amplitudes would give ratios of exactly 1.
    assert ratios.std() == pytest.approx(1.0, abs=0.05)


def test_sample_variance_matches_band_variance():
    # Long records, because the variance sits in the longest wavelengths: the
    # estimator's relative s.d. is 0.15 per 65.5 km record, 0.9 % over 32.
    length, dx = 65535.5, 0.5
    var = np.mean([np.mean(irr.generate_profile(length, dx, LAM_MEAN, s)[1] ** 2)
                   for s in range(32)])
    expected = irr.band_variance(LAM_MEAN)
    assert var == pytest.approx(expected, rel=0.03)
    # Typical s.d. of a λ = 0.632 profile: sqrt(1.489 mm²) = 1.22 mm
    # (2.62 mm at λ = 0.99).
    assert 1.15 < math.sqrt(var) * 1e3 < 1.30


def test_short_profile_keeps_band_variance():
    # A 255.75 m profile has a 256 m generation period: its lowest in-band
    # ordinate is 2/256 1/m, whose half bin stops at 1.5/256 1/m, short of the
    # band limit 1/200 1/m. That ordinate's bin is stretched to the limit, so
    # the ensemble variance is still the band integral; without the stretch
    # it is 30 % low. 2000 records give a 1.7 % standard error.
    var = np.mean([np.mean(irr.generate_profile(255.75, 0.25, LAM_MEAN, s)[1] ** 2)
                   for s in range(2000)])
    assert var == pytest.approx(irr.band_variance(LAM_MEAN), rel=0.06)


def test_exact_lambda_scaling():
    _, eta1 = irr.generate_profile(500.0, 0.25, 0.632, 3)
    _, eta2 = irr.generate_profile(500.0, 0.25, 0.99, 3)
    ratio = math.sqrt(irr.lambda_scale(0.99) / irr.lambda_scale(0.632))
    np.testing.assert_allclose(eta2, ratio * eta1, rtol=1e-12, atol=0)
    assert ratio == pytest.approx(2.1463, abs=1e-4)


def test_smooth_rail_and_reproducibility():
    _, eta0 = irr.generate_profile(300.0, 0.25, 0.0, 7)
    assert np.all(eta0 == 0.0)
    _, a = irr.generate_profile(300.0, 0.25, 0.8, 7)
    _, b = irr.generate_profile(300.0, 0.25, 0.8, 7)
    _, c = irr.generate_profile(300.0, 0.25, 0.8, 8)
    assert np.array_equal(a, b)
    assert not np.allclose(a, c)
    assert np.std(a) > 1e-4  # a rough λ = 0.8 track is millimetres, not zero


@pytest.mark.parametrize(
    "kwargs, word",
    [
        (dict(length_m=0.0), "length_m"),
        (dict(length_m=-5.0), "length_m"),
        (dict(length_m=float("inf")), "length_m"),
        (dict(dx_m=0.0), "dx_m"),
        (dict(dx_m=0.6), "dx_m"),  # 2 m / 0.6 m < 4 samples per wavelength
        (dict(lam=1.0), "lam"),
        (dict(lam=-0.2), "lam"),
        (dict(seed=-1), "seed"),
        (dict(seed=1.5), "seed"),
        (dict(seed="3"), "seed"),
        (dict(wavelength_min_m=200.0), "wavelength_min_m"),
        (dict(wavelength_max_m=-1.0), "wavelength_max_m"),
        (dict(sided="three"), "sided"),
        (dict(segments=[(1e-5, 3.0)]), "segments"),
        # n = 2 samples, N = 2: the only nonzero grid frequency is 1 1/m.
        (dict(length_m=0.5, dx_m=0.5), "band"),
    ],
)
def test_generate_profile_rejects(kwargs, word):
    args = dict(length_m=100.0, dx_m=0.25, lam=LAM_MEAN, seed=0)
    args.update(kwargs)
    with pytest.raises(ValueError, match=word):
        irr.generate_profile(**args)


def test_dx_message_states_range():
    with pytest.raises(ValueError, match=r"\(0, 0\.5\]"):
        irr.generate_profile(100.0, 1.0, LAM_MEAN, 0)


# --- periodogram (paper Eq. 4) ------------------------------------------------------------


def test_periodogram_of_a_sinusoid():
    # a cos(2π f0 x) has variance a²/2, all in the ordinate at f0.
    n, dx, a = 1024, 0.5, 3e-3
    f0 = 37 / (n * dx)
    x = dx * np.arange(n)
    f, s = irr.periodogram(a * np.cos(2 * np.pi * f0 * x), dx)
    df = 1 / (n * dx)
    k = int(np.argmax(s))
    assert f[k] == pytest.approx(f0)
    assert s[k] * df == pytest.approx(a**2 / 2, rel=1e-12)
    assert np.delete(s, k).max() < 1e-20


def test_periodogram_parseval_and_eq4():
    rng = np.random.default_rng(0)
    for n in (256, 257):
        eta = rng.standard_normal(n)
        f, s = irr.periodogram(eta, 0.25)
        assert f.size == n // 2 + 1
        assert np.sum(s) / (n * 0.25) == pytest.approx(np.mean(eta**2), rel=1e-12)
        # Interior ordinates are twice the paper's |X[k]|²/N times dx.
        x_k = np.sum(eta * np.exp(-2j * np.pi * 5 * np.arange(n) / n))
        assert s[5] == pytest.approx(2 * abs(x_k) ** 2 / n * 0.25, rel=1e-10)


# --- readings of the spectrum (docs/model-form.md): open band, median table, random phases, length ----


def test_open_band_is_four_samples_per_wavelength():
    assert irr.shortest_wavelength(0.0, 0.025) == pytest.approx(0.1)
    assert irr.shortest_wavelength(2.0, 0.025) == 2.0
    from vtdaf.model.params import from_dict

    opts = irr.spectrum_options(from_dict().irregularity)
    assert opts["wavelength_min_m"] == pytest.approx(0.1) and opts["wavelength_max_m"] == 200.0
    assert irr.spectrum_options(from_dict().irregularity, dx_m=0.25)["wavelength_min_m"] == pytest.approx(1.0)


def test_open_band_adds_the_closed_form_short_wave_variance():
    # Segment 4 of Table 3 from 0.5 to 10 1/m: A/(alpha-1) (0.5^(1-alpha) - 10^(1-alpha)) mm², by hand
    extra = A[3] / (ALPHA[3] - 1) * (0.5 ** (1 - ALPHA[3]) - 10.0 ** (1 - ALPHA[3])) * 1e-6
    v2 = irr.band_variance(LAM_MEAN, wavelength_min_m=2.0)
    v_open = irr.band_variance(LAM_MEAN, wavelength_min_m=0.1)
    scale = -math.log1p(-LAM_MEAN)
    assert v_open - v2 == pytest.approx(scale * extra, rel=1e-12)
    # the short waves carry 0.06 % of the variance: they matter for forces (which grow as f²), not geometry
    assert 5e-4 < (v_open - v2) / v2 < 2e-3


def test_median_table_means_mean_is_table_over_ln2():
    f = np.array([0.01, 0.1, 0.4])
    assert irr.mean_psd(f, statistic="median") == pytest.approx(irr.mean_psd(f) / math.log(2), rel=1e-14)
    assert irr.band_variance(0.99, statistic="median") == pytest.approx(
        irr.band_variance(0.99) / math.log(2), rel=1e-14)
    _, a = irr.generate_profile(300.0, 0.025, 0.632, 4)
    _, b = irr.generate_profile(300.0, 0.025, 0.632, 4, statistic="median")
    assert b == pytest.approx(a / math.sqrt(math.log(2)), rel=1e-12, abs=1e-15)
    with pytest.raises(ValueError, match="statistic"):
        irr.mean_psd(f, statistic="mode")


def test_random_phase_ordinates_carry_their_target_exactly():
    # Full periodic record: the periodogram ordinate is E_k / Δf exactly, not χ²₂/2 scattered (Eq. 6)
    x, eta = irr.generate_profile(L_ALIGNED, DX_ALIGNED, LAM_MEAN, 11, coefficients="random_phase")
    f, s = irr.periodogram(eta, DX_ALIGNED)
    df = f[1]
    inner = (f > 1 / 200 + df) & (f < 0.5 - df)
    # interior bin k carries E_k = ∫ S over [f_k - Δf/2, f_k + Δf/2] (closed form per bin), so s_k = E_k / Δf
    for k in np.flatnonzero(inner)[::97]:
        e_k = irr.band_variance(LAM_MEAN, wavelength_min_m=1 / (f[k] + df / 2), wavelength_max_m=1 / (f[k] - df / 2))
        assert s[k] * df == pytest.approx(e_k, rel=1e-9)
    target = irr.psd(f[inner], LAM_MEAN)
    # the Gaussian generator's ordinates scatter (χ²₂/2 has a standard deviation of 1)
    _, g = _full_period(11)
    assert np.std(g[inner] / target) > 0.8
    # the phases come from the same draws: same seed, same zero crossings pattern on the whole
    assert np.corrcoef(eta, irr.generate_profile(L_ALIGNED, DX_ALIGNED, LAM_MEAN, 11)[1])[0, 1] > 0.5
    with pytest.raises(ValueError, match="coefficients"):
        irr.generate_profile(300.0, 0.025, 0.632, 0, coefficients="uniform")


def test_generation_length_keeps_length_and_variance():
    n_seeds, var = 600, []
    for seed in range(n_seeds):
        x, eta = irr.generate_profile(306.18, 0.1, LAM_MEAN, seed, generation_length_m=4096.0)
        var.append(np.mean(eta ** 2))
    assert x.size == math.ceil(306.18 / 0.1) + 1
    # a 306 m piece of a 4096 m (2^16 samples: 6553.6 m) period: the mean square over seeds is the band
    # variance (2-200 m, the generator's default band); 3 standard errors are 7 % of it here
    target = irr.band_variance(LAM_MEAN, wavelength_min_m=2.0)
    se = np.std(var) / np.sqrt(n_seeds)
    assert se / target < 0.03 and abs(np.mean(var) - target) < 3 * se
    # shorter than the profile: no effect, bit for bit
    a = irr.generate_profile(306.18, 0.1, LAM_MEAN, 3)[1]
    assert np.array_equal(a, irr.generate_profile(306.18, 0.1, LAM_MEAN, 3, generation_length_m=100.0)[1])
    with pytest.raises(ValueError, match="generation_length_m"):
        irr.generate_profile(306.18, 0.1, LAM_MEAN, 3, generation_length_m=-1.0)
