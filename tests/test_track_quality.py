"""Tests of the Table 7 measures (vtdaf.inspection.chord_measures, bandpass and track_quality) against closed forms,
a slow obvious reference and sampling."""

import math

import numpy as np
import pytest
from scipy import integrate

from vtdaf.model import irregularity as irr
from vtdaf.inspection import bandpass as bp
from vtdaf.inspection import chord_measures as cm
from vtdaf.inspection import track_quality as tq

LAM_MEAN = 0.632


def _sine(n_samples, dx, wavelength, amp=1.0, phase=0.3):
    x = dx * np.arange(n_samples)
    return x, amp * np.sin(2 * np.pi * x / wavelength + phase)


def _mcr_naive(y, dx, chord_m, spacing_m, offsets_m):
    """Δ from its definition: lay the chord, take offsets h from it, difference the pair."""
    n_c, n_s = round(chord_m / dx), round(spacing_m / dx)
    k_p = [round(p / dx) for p in offsets_m]
    out = np.empty((y.size - n_c, len(k_p)))
    for i0 in range(y.size - n_c):
        t = np.arange(n_c + 1) / n_c
        chord = y[i0] + t * (y[i0 + n_c] - y[i0])
        h = y[i0:i0 + n_c + 1] - chord
        for j, k in enumerate(k_p):
            out[i0, j] = h[k] - h[k + n_s]
    return out


# --- mid-chord offset ---------------------------------------------------------------------


@pytest.mark.parametrize("wavelength, gain", [(10.0, 2.0), (5.0, 0.0), (20.0, 1.0),
                                               (30.0, 0.5), (7.0, 1 - math.cos(math.pi * 10 / 7))])
def test_mco_of_sine_is_scaled_sine(wavelength, gain):
    dx, amp = 0.25, 1.7e-3
    _, y = _sine(801, dx, wavelength, amp)
    xm, m = cm.mco(y, dx, 10.0)
    expected = gain * amp * np.sin(2 * np.pi * xm / wavelength + 0.3)
    np.testing.assert_allclose(m, expected, rtol=0, atol=1e-15)
    assert cm.mco_transfer(1 / wavelength, 10.0) == pytest.approx(gain, abs=1e-14)


def test_mco_positions_only_where_chord_fits():
    dx = 0.5
    y = np.random.default_rng(1).standard_normal(101)  # 50 m of profile
    xm, m = cm.mco(y, dx, 10.0)
    assert xm[0] == 5.0 and xm[-1] == 45.0 and xm.size == m.size == 81
    # Value at x = 20 m by hand: index 40 against indices 30 and 50.
    assert m[xm.tolist().index(20.0)] == pytest.approx(y[40] - 0.5 * (y[30] + y[50]), abs=1e-15)


def test_mco_of_parabola_is_constant():
    # y = x²/(2R): y(x) - [y(x-L/2) + y(x+L/2)]/2 = -(L/2)²/(2R) = -L²/(8R) exactly.
    dx, radius = 0.25, 25000.0
    x = dx * np.arange(400)
    _, m = cm.mco(x ** 2 / (2 * radius), dx, 10.0)
    np.testing.assert_allclose(m, -100.0 / (8 * radius), rtol=1e-9)


def test_mco_transfer_long_wave_limit():
    n = 1e-4
    assert cm.mco_transfer(n, 10.0) == pytest.approx((math.pi * 10 * n) ** 2 / 2, rel=1e-6)


@pytest.mark.parametrize("kwargs, word", [
    ({"dx": 0.0}, "dx"), ({"dx": -0.5}, "dx"), ({"chord_m": 60.0}, "longer than the profile"),
    ({"chord_m": 10.3}, "chord_m/2"), ({"chord_m": 0.0}, "chord_m"),
])
def test_mco_errors(kwargs, word):
    args = {"profile": np.zeros(101), "dx": 0.5, "chord_m": 10.0} | kwargs
    with pytest.raises(ValueError, match=word):
        cm.mco(**args)


# --- multipoint chord reference -----------------------------------------------------------


def test_mcr_matches_naive_definition():
    dx = 0.5
    y = np.random.default_rng(7).standard_normal(160)
    for pairs in ("all", "grid", "centre", [0.0, 2.5, 12.0]):
        x0, p, d = cm.mcr(y, dx, 30.0, 5.0, pairs=pairs)
        np.testing.assert_allclose(d, _mcr_naive(y, dx, 30.0, 5.0, p), rtol=0, atol=1e-13)
        assert x0[0] == 0.0 and x0[-1] == (y.size - 1) * dx - 30.0
    assert p.tolist() == [0.0, 2.5, 12.0]
    assert cm.mcr_offsets(30.0, 5.0, "grid").tolist() == [0.0, 5.0, 10.0, 15.0, 20.0, 25.0]
    assert cm.mcr_offsets(30.0, 5.0, "centre").tolist() == [12.5]
    assert cm.mcr_offsets(30.0, 5.0, "all", 0.5).size == 51


@pytest.mark.parametrize("wavelength", [4.0, 9.0, 30.0, 61.0])
def test_mcr_of_sine_matches_complex_transfer(wavelength):
    dx, chord, s, amp, phase = 0.25, 30.0, 5.0, 2e-3, 0.3
    _, y = _sine(1200, dx, wavelength, amp, phase)
    offsets = [0.0, 3.0, 12.5, 25.0]
    x0, _, d = cm.mcr(y, dx, chord, s, pairs=offsets)
    w = 2 * np.pi / wavelength
    for j, p in enumerate(offsets):
        h_p = np.exp(1j * w * p) * (1 - np.exp(1j * w * s)) + s / chord * (np.exp(1j * w * chord) - 1)
        expected = amp * np.imag(h_p * np.exp(1j * (w * x0 + phase)))
        np.testing.assert_allclose(d[:, j], expected, rtol=0, atol=1e-15)
        # The RMS transfer of a single placement is that placement's |H_p|.
        assert cm.mcr_transfer(1 / wavelength, chord, s, pairs=[p]) == pytest.approx(abs(h_p), rel=1e-12)


def test_mcr_centre_transfer_closed_form():
    # Symmetric pair: |H| = 2 |sin(πs/Λ) - (s/Lc) sin(πLc/Λ)|; Λ = 20 m: 2|sin(π/4) - sin(1.5π)/6|.
    assert cm.mcr_transfer(1 / 20, 30.0, 5.0, pairs="centre") == pytest.approx(
        2 * (math.sqrt(0.5) + 1 / 6), rel=1e-13)
    # Amplitude of the check on a sine: sqrt(2 × mean square) over 49 whole periods.
    dx, amp = 0.25, 1e-3
    _, y = _sine(4040, dx, 20.0, amp)
    _, _, d = cm.mcr(y, dx, 30.0, 5.0, pairs="centre")
    assert d.shape == (49 * 80, 1)
    assert math.sqrt(2 * np.mean(d ** 2)) == pytest.approx(amp * 2 * (math.sqrt(0.5) + 1 / 6), rel=1e-12)
    # Long waves: |H| ≈ π³ s (Lc² - s²) n³ / 3, a third-difference filter.
    n = 1e-4
    assert cm.mcr_transfer(n, 30.0, 5.0, pairs="centre") == pytest.approx(
        math.pi ** 3 * 5 * (900 - 25) * n ** 3 / 3, rel=1e-5)


def test_mcr_of_grade_and_vertical_curve():
    dx, chord, s, radius = 0.5, 30.0, 5.0, 20000.0
    x = dx * np.arange(200)
    _, _, d_line = cm.mcr(3e-3 * x + 0.1, dx, chord, s)
    np.testing.assert_allclose(d_line, 0.0, atol=1e-15)
    # y = x²/(2R): h(x) = (x - x0)(x - x0 - Lc)/(2R), so Δ(p) = s (Lc - s - 2p)/(2R):
    # zero only for the symmetric pair, which is why the design term is needed on curves.
    _, p, d = cm.mcr(x ** 2 / (2 * radius), dx, chord, s, pairs="grid")
    np.testing.assert_allclose(d, np.broadcast_to(s * (chord - s - 2 * p) / (2 * radius), d.shape),
                               rtol=1e-9, atol=1e-15)


def test_mcr_grid_150_300_is_mco_300():
    dx = 1.0
    y = np.random.default_rng(3).standard_normal(700)
    x0, _, d = cm.mcr(y, dx, 300.0, 150.0, pairs="grid")
    xm, m = cm.mco(y, dx, 300.0)
    np.testing.assert_allclose(xm, x0 + 150.0)
    np.testing.assert_allclose(d[:, 0], -m, atol=1e-13)
    np.testing.assert_allclose(d[:, 1], m, atol=1e-13)


def test_mcr_transfer_rms_over_placements():
    n = np.array([0.003, 0.02, 0.11, 0.37])
    dx, chord, s = 0.5, 30.0, 5.0
    offs = cm.mcr_offsets(chord, s, "all", dx)
    each = np.array([cm.mcr_transfer(n, chord, s, pairs=[p]) for p in offs])
    np.testing.assert_allclose(cm.mcr_transfer(n, chord, s, pairs="all", dx=dx),
                               np.sqrt(np.mean(each ** 2, axis=0)), rtol=1e-12)
    # dx=None is the limit of every offset: 0.05 m sampling is within 0.5 %, 0.5 m within 3 %
    # (the end placements weigh 1/(K+1) each, an O(dx) difference).
    for step, rtol in ((0.05, 5e-3), (0.5, 3e-2)):
        np.testing.assert_allclose(cm.mcr_transfer(n, chord, s),
                                   cm.mcr_transfer(n, chord, s, dx=step), rtol=rtol)


@pytest.mark.parametrize("kwargs, word", [
    ({"spacing_m": 30.0}, "spacing_m must be < chord_m"),
    ({"chord_m": 100.0}, "longer than the profile"),
    ({"pairs": "middle"}, "pairs must be one of"),
    ({"pairs": [26.0]}, r"\[0, chord_m - spacing_m\]"),
    ({"pairs": [1.2]}, "multiple"),
    ({"spacing_m": 5.2}, "spacing_m"),
    ({"dx": 0.0}, "dx"),
    ({"chord_m": 30.0, "spacing_m": 7.0, "pairs": "grid"}, "whole"),
])
def test_mcr_errors(kwargs, word):
    args = {"profile": np.zeros(101), "dx": 0.5, "chord_m": 30.0, "spacing_m": 5.0} | kwargs
    with pytest.raises(ValueError, match=word):
        cm.mcr(**args)


# --- band-pass ----------------------------------------------------------------------------


@pytest.mark.parametrize("lmax", [42.0, 120.0])
def test_ideal_bandpass_passes_in_band_and_removes_outside(lmax):
    dx, n_samples = 0.25, 8192  # record 2048 m
    record = n_samples * dx
    inside = record / 64  # 32 m, a whole number of periods
    outside_long = record / 8  # 256 m
    outside_short = record / 1600  # 1.28 m
    _, y_in = _sine(n_samples, dx, inside, 2e-3)
    _, y_long = _sine(n_samples, dx, outside_long, 5e-3)
    _, y_short = _sine(n_samples, dx, outside_short, 1e-3)
    _, f = bp.bandpass(y_in + y_long + y_short + 0.01, dx, 1.5, lmax)
    np.testing.assert_allclose(f, y_in, rtol=0, atol=1e-6 * 2e-3)
    # Amplitude from the mean square over the whole number of periods.
    assert math.sqrt(2 * np.mean(f ** 2)) == pytest.approx(2e-3, rel=1e-6)


@pytest.mark.parametrize("wavelength", [42.0, 1.5])
def test_ideal_bandpass_keeps_its_edges(wavelength):
    # Both edges are inside the band: 16 periods of 42 m, 448 of 1.5 m in a 672 m record.
    dx = 0.25
    _, y = _sine(2688, dx, wavelength, 1e-3)
    _, f = bp.bandpass(y, dx, 1.5, 42.0)
    np.testing.assert_allclose(f, y, rtol=0, atol=1e-12)


def test_ideal_bandpass_parseval():
    dx = 0.25
    y = np.random.default_rng(11).standard_normal(4096)
    _, f = bp.bandpass(y, dx, 1.5, 42.0)
    freq, s = irr.periodogram(y, dx)
    in_band = (freq >= 1 / 42) & (freq <= 1 / 1.5)
    df = 1 / (y.size * dx)
    assert np.mean(f ** 2) == pytest.approx(np.sum(s[in_band]) * df, rel=1e-10)
    # A projection: what is removed is orthogonal to what is kept.
    assert abs(np.mean(f * (y - f))) < 1e-12 * np.mean(y ** 2)
    # Band fraction of a white signal's power ≈ band width / Nyquist band.
    assert np.mean(f ** 2) / np.mean(y ** 2) == pytest.approx((1 / 1.5 - 1 / 42) / 2.0, rel=0.1)


def test_butterworth_bandpass_matches_its_transfer():
    dx, n_samples = 0.25, 16384
    n0 = 1 / 10.0
    _, y = _sine(n_samples, dx, 10.0, 1e-3)
    _, f = bp.bandpass(y, dx, 1.5, 42.0, method="butterworth", order=4)
    gain = bp.bandpass_transfer(n0, 1.5, 42.0, method="butterworth", dx=dx)
    mid = slice(n_samples // 4, 3 * n_samples // 4)  # away from the filter's start-up
    np.testing.assert_allclose(f[mid], gain * y[mid], rtol=0, atol=1e-3 * 1e-3)
    assert gain == pytest.approx(1.0, abs=1e-3)
    # Butterworth is -3 dB at its edges; forward-backward squares that to 1/2.
    for edge in (1 / 42.0, 1 / 1.5):
        assert bp.bandpass_transfer(edge, 1.5, 42.0, method="butterworth", dx=dx) == pytest.approx(
            0.5, rel=1e-6)
    assert bp.bandpass_transfer(1 / 400.0, 1.5, 42.0, method="butterworth", dx=dx) < 1e-6


def test_ideal_bandpass_transfer():
    np.testing.assert_array_equal(bp.bandpass_transfer([1 / 50, 1 / 42, 0.3, 1 / 1.5, 0.7], 1.5, 42.0),
                                  [0, 1, 1, 1, 0])


@pytest.mark.parametrize("kwargs, word", [
    ({"wavelength_min_m": 42.0}, "wavelength_min_m must be < wavelength_max_m"),
    ({"wavelength_min_m": 50.0}, "wavelength_min_m must be < wavelength_max_m"),
    ({"dx": 1.0}, "dx must be <= wavelength_min_m / 2"),
    ({"dx": -1.0}, "dx"),
    ({"method": "fir"}, "method must be one of"),
    ({"method": "butterworth", "order": 0}, "order"),
])
def test_bandpass_errors(kwargs, word):
    args = {"profile": np.zeros(64), "dx": 0.25, "wavelength_min_m": 1.5, "wavelength_max_m": 42.0}
    with pytest.raises(ValueError, match=word):
        bp.bandpass(**(args | kwargs))


# --- dispatch -----------------------------------------------------------------------------


def test_measure_dispatch_and_peak():
    dx = 0.5
    y = np.random.default_rng(5).standard_normal(1400) * 1e-3
    np.testing.assert_array_equal(tq.measure(y, dx, "mco10")[1], cm.mco(y, dx, 10.0)[1])
    np.testing.assert_array_equal(tq.measure(y, dx, "bp1.5_120")[1], bp.bandpass(y, dx, 1.5, 120.0)[1])
    x0, d = tq.measure(y, dx, "mcr150_300")
    assert d.shape == (1400 - 600, 301) and x0.size == 800
    for name in tq.MEASURES:
        assert tq.peak(y, dx, name) == pytest.approx(np.max(np.abs(tq.measure(y, dx, name)[1])), rel=1e-15)
    with pytest.raises(ValueError, match=r"name must be one of \['bp1.5_120', 'bp1.5_42'"):
        tq.measure(y, dx, "mco_10")
    with pytest.raises(ValueError, match="name must be one of"):
        tq.peak(y, dx, "tqi")


def _white(s0, n1, n2):
    return lambda n: np.where((n >= n1) & (n <= n2), s0, 0.0)


def test_std_from_psd_band_limited_white_closed_forms(monkeypatch):
    s0, n1, n2 = 2e-7, 0.01, 0.4
    psd = _white(s0, n1, n2)
    # Ideal band-pass: σ² = S0 × overlap of the bands.
    assert tq.measure_std_from_psd("bp1.5_42", psd, n1, n2) == pytest.approx(
        math.sqrt(s0 * (n2 - 1 / 42)), rel=1e-12)
    # MCO: ∫(1 - cos πnL)² dn = 3/2 Δn - 2/(πL) Δsin(πnL) + 1/(4πL) Δsin(2πnL).
    L = 10.0

    def prim(n):
        return 1.5 * n - 2 / (math.pi * L) * math.sin(math.pi * n * L) + math.sin(
            2 * math.pi * n * L) / (4 * math.pi * L)

    assert tq.measure_std_from_psd("mco10", psd, n1, n2) == pytest.approx(
        math.sqrt(s0 * (prim(n2) - prim(n1))), rel=1e-10)
    # MCR, symmetric pair: 4∫[sin²(πns) - 2r sin(πns) sin(πnLc) + r² sin²(πnLc)] dn.
    monkeypatch.setitem(tq.MEASURES, "mcr_centre", {"kind": "mcr", "chord_m": 30.0,
                                                    "spacing_m": 5.0, "pairs": "centre"})
    c, s, r = 30.0, 5.0, 5.0 / 30.0

    def sin2(a, n):
        return n / 2 - math.sin(2 * math.pi * a * n) / (4 * math.pi * a)

    def cross(n):
        return 0.5 * (math.sin(math.pi * n * (c - s)) / (math.pi * (c - s))
                      - math.sin(math.pi * n * (c + s)) / (math.pi * (c + s)))

    def prim_mcr(n):
        return 4 * (sin2(s, n) - 2 * r * cross(n) + r ** 2 * sin2(c, n))

    assert tq.measure_std_from_psd("mcr_centre", psd, n1, n2) == pytest.approx(
        math.sqrt(s0 * (prim_mcr(n2) - prim_mcr(n1))), rel=1e-10)


@pytest.mark.parametrize("name", ["mcr5_30", "mcr150_300", "bp1.5_120"])
def test_std_from_psd_matches_adaptive_quadrature(name):
    def psd(n):
        return irr.psd(n, LAM_MEAN)

    ref, _ = integrate.quad(lambda n: psd(n) * tq.transfer(name, n) ** 2, 1 / 200, 1 / 2,
                            points=irr.TABLE3_BREAKPOINTS + (1 / 120,), limit=2000, epsabs=0)
    got = tq.measure_std_from_psd(name, psd, 1 / 200, 1 / 2, points=irr.TABLE3_BREAKPOINTS)
    assert got == pytest.approx(math.sqrt(ref), rel=1e-6)


@pytest.fixture(scope="module")
def long_profiles():
    # Two 65.5 km profiles of the Table 3 spectrum in the paper's 2-200 m band.
    dx = 0.5
    return dx, [irr.generate_profile(2 ** 17 * dx - dx, dx, LAM_MEAN, seed)[1] for seed in (0, 1)]


@pytest.mark.parametrize("name, rtol, step", [
    ("mco10", 0.02, 1), ("mcr5_30", 0.02, 1), ("bp1.5_42", 0.02, 1),
    # Long waves: fewer independent cycles in 131 km, so a wider sampling tolerance; the
    # 300 m chord on every other sample (dx = 1 m) keeps the 2-D array small.
    ("bp1.5_120", 0.06, 1), ("mcr150_300", 0.06, 2),
])
def test_std_from_psd_matches_generated_profiles(long_profiles, name, rtol, step):
    dx, profiles = long_profiles
    d = dx * step
    mean_sq = np.mean([np.mean(tq.measure(eta[::step], d, name)[1] ** 2) for eta in profiles])
    expected = tq.measure_std_from_psd(name, lambda n: irr.psd(n, LAM_MEAN), 1 / 200, 1 / 2,
                                       points=irr.TABLE3_BREAKPOINTS,
                                       dx=d if name.startswith("mcr") else None)
    assert math.sqrt(mean_sq) == pytest.approx(expected, rel=rtol)


def test_std_from_psd_errors():
    psd = _white(1.0, 0.01, 0.1)
    with pytest.raises(ValueError, match="n_min must be < n_max"):
        tq.measure_std_from_psd("mco10", psd, 0.1, 0.01)
    with pytest.raises(ValueError, match="n_min"):
        tq.measure_std_from_psd("mco10", psd, 0.0, 0.1)
    with pytest.raises(ValueError, match="name must be one of"):
        tq.measure_std_from_psd("mco20", psd, 0.01, 0.1)
    with pytest.raises(ValueError, match="psd_function must return finite values >= 0"):
        tq.measure_std_from_psd("mco10", lambda n: -np.ones_like(n), 0.01, 0.1)
    with pytest.raises(ValueError, match="psd_function must be callable"):
        tq.measure_std_from_psd("mco10", 3.0, 0.01, 0.1)
