"""The waves a measured record lacks (vtdaf.inspection.short_waves): band-limited interpolation
(vtdaf.inspection.records.band_limited_resample), the power
complement of a record's band, and completed records judged by their DAFs.

Checked against things this code did not make: sines (the interpolation's closed form), scipy's own
Butterworth design (the complement's gain), the independent Gaussian generator of tests/test_lambda_fit.py (the
full-band profiles and a two-level record) and a recording car written here (scipy's zero-phase Butterworth
band-pass and decimation to 0.25 m, not vtdaf's filter).  The runs are on the short test track of
tests/workflow_small.yaml with few seeds; the full studies are benchmarks/completion_study.py (docs/benchmarks.md).
"""

import math

import numpy as np
import pytest
from scipy.signal import butter, sosfiltfilt, sosfreqz

from vtdaf.cli import main
from vtdaf.inspection import short_waves as sw
from vtdaf.inspection.line_profile import record_spectrum, stretch_for_model
from vtdaf.inspection.records import Record, band_limited_resample
from vtdaf import config as vc
from vtdaf.model.irregularity import lambda_scale, mean_psd
from vtdaf.model.simulate import build_model
from vtdaf.stats.extremes import gumbel_ppf
from vtdaf.stats.scenario_fit import run_on_profile

from test_lambda_fit import gaussian_record

#: The short test track of tests/workflow_small.yaml.
SMALL = {"track": {"n_slabs": 12}, "solver": {"run_length_m": 42.0, "start_offset_m": 22.0, "rail_modes": 108}}
#: A recording car's declared band [m] and its sampling step [m].
CAR_BAND = (1.5, 42.0)
CAR_DX = 0.25
FINE_DX = 0.025


@pytest.fixture(scope="module")
def cfg():
    return vc.load_config(overrides=SMALL)


def car_record(z_fine, dx_fine, band_m, order):
    """What a recording car gives of a profile sampled every ``dx_fine``: scipy's zero-phase Butterworth
    band-pass of ``order`` between ``band_m`` (which also anti-aliases), every tenth sample (0.25 m)."""
    sos = butter(order, [1.0 / band_m[1], 1.0 / band_m[0]], btype="bandpass", fs=1.0 / dx_fine, output="sos")
    step = int(round(CAR_DX / dx_fine))
    return sosfiltfilt(sos, z_fine)[::step]


# --- band-limited interpolation ----------------------------------------------------------------------------

def test_interpolation_keeps_the_samples_and_the_sines():
    """On the record's samples: the samples, bit for bit; in between, sines of 0.6-42 m (0.6 m: 2.4 samples a
    wave) within 1e-4 of their amplitude, where linear interpolation is off by 0.13 (1.5 m) to 0.74 (0.6 m)."""
    x = np.arange(0.0, 400.0, CAR_DX)
    xq = 100.0 + FINE_DX * np.arange(4000)
    for wave, linear_err in ((0.6, 0.7), (1.5, 0.12), (3.0, 0.03), (42.0, 1.5e-4)):
        z = np.sin(2 * np.pi * x / wave + 0.3)
        got = band_limited_resample(z, 0.0, CAR_DX, xq)
        exact = np.sin(2 * np.pi * xq / wave + 0.3)
        assert np.max(np.abs(got - exact)) < 1e-4, wave
        assert np.max(np.abs(np.interp(xq, x, z) - exact)) > linear_err, wave
        assert np.array_equal(got[::10], z[400:800])
    with pytest.raises(ValueError, match="leave the record"):
        band_limited_resample(z, 0.0, CAR_DX, [400.0])


def test_the_interpolated_records_spectrum_has_no_images():
    """A record of the independent generator, 1.5-42 m at 0.25 m, brought to 0.025 m: the power it gains above
    the record's Nyquist wavenumber (2 1/m, where linear interpolation's images of the band sit, 4 ± n) is
    below 1e-9 of its own with the band-limited interpolation (8e-11 measured) and above 1e-6 with the linear
    one (1.1e-5); in the band, both keep the record's power within 1 %."""
    rng = np.random.default_rng(3)
    z = gaussian_record(lambda f: mean_psd(f), 2048.0, CAR_DX, CAR_BAND, rng)
    x = CAR_DX * np.arange(z.size)
    xq = 100.0 + FINE_DX * np.arange(int(1024 / FINE_DX))
    out = {}
    for name, zq in (("band-limited", band_limited_resample(z, 0.0, CAR_DX, xq)), ("linear", np.interp(xq, x, z))):
        p = np.abs(np.fft.rfft(zq * np.hanning(zq.size))) ** 2
        n = np.fft.rfftfreq(zq.size, FINE_DX)
        out[name] = (p[n > 2.0].sum() / p.sum(), p[(n > 1 / 42) & (n < 1 / 1.5)].sum())
    assert out["band-limited"][0] < 1e-9 < 1e-6 < out["linear"][0], out
    assert out["linear"][1] == pytest.approx(out["band-limited"][1], rel=0.01)


# --- the power complement ----------------------------------------------------------------------------------

def test_the_complement_fills_what_the_filter_took_below_the_band(cfg):
    """(C1): the factor is 1 - G² with G scipy's own zero-phase Butterworth gain (|B|², designed here), 0 on
    the long side of the band's centre, 1 above the record's Nyquist; the added part's periodogram, averaged
    over 60 full periods of the generator, matches (1 - G²) s S̄ within 4 % per octave (60 periods of ~600
    ordinates: the sampling's 0.5 % and the bins' discretisation), and it carries nothing longer than the
    band's centre."""
    rec = Record("r", CAR_DX * np.arange(8000), np.zeros(8000), CAR_DX)
    spec = record_spectrum(rec, cfg, CAR_BAND)
    n = np.geomspace(1e-3, 30.0, 400)
    sos = butter(4, [1 / 42.0, 1 / 1.5], btype="bandpass", fs=1 / CAR_DX, output="sos")
    g = np.abs(sosfreqz(sos, worN=n[n < 2.0], fs=1 / CAR_DX)[1]) ** 2
    expect = np.where(n < 1 / math.sqrt(1.5 * 42.0), 0.0, 1.0)
    expect[n < 2.0] *= 1.0 - g ** 2
    assert np.allclose(sw.complement_factor(n, spec), expect, rtol=0, atol=1e-12)
    # the generated part, one full period (N = 2^13 samples: no leakage), at λ = 0.8
    big_n = 1 << 13
    length = (big_n - 1) * cfg.irregularity.dx_m
    s = lambda_scale(0.8)
    acc = 0.0
    for seed in range(60):
        z = sw.short_wave_part(cfg, spec, s, length, seed)
        assert z.size == big_n
        acc = acc + 2.0 * np.abs(np.fft.rfft(z)) ** 2 * cfg.irregularity.dx_m / big_n
    acc /= 60
    f = np.fft.rfftfreq(big_n, cfg.irregularity.dx_m)
    target = s * sw.complement_factor(f[1:], spec) * mean_psd(f[1:])
    centre = 1 / math.sqrt(1.5 * 42.0)
    assert np.all(acc[1:][f[1:] < centre * 0.999] < 1e-20 * acc.max())
    for lo, hi in ((1 / 3.0, 1 / 1.5), (1 / 1.5, 1.0), (1.0, 2.0), (2.0, 4.0), (4.0, 10.0)):
        m = (f[1:] >= lo) & (f[1:] < hi)
        assert acc[1:][m].sum() == pytest.approx(target[m].sum(), rel=0.04), (lo, hi)


def test_the_measured_record_passes_unchanged(cfg):
    """The completed stretch is the record on the model's grid plus the added part: the record's part is
    stretch_for_model's bit for bit, and the sum is exact; two realisations differ, one seed repeats."""
    rng = np.random.default_rng(5)
    z = gaussian_record(lambda f: mean_psd(f), 2048.0, CAR_DX, CAR_BAND, rng)
    rec = Record("r", CAR_DX * np.arange(z.size), z, CAR_DX)
    spec = record_spectrum(rec, cfg, CAR_BAND)
    from vtdaf.inspection.site import stretch_profiles

    length = build_model(cfg).track.length_m
    waves = sw.ShortWaves(realisations=2, seed=4)
    prof, runs = stretch_profiles(spec, [500.0, 1000.0], length_m=length, dx_m=FINE_DX, cfg=cfg, short_waves=waves,
                                  window_m=1000.0)
    for k, start in enumerate((500.0, 1000.0)):
        bare = stretch_for_model(spec.z_m, rec.x_m, CAR_DX, start, length, FINE_DX)
        for r in range(2):
            sel = (prof["stretch"] == k) & (prof["realisation"] == r)
            assert np.array_equal(prof["record_eta_m"][sel], bare)
            assert np.array_equal(prof["eta_m"][sel], bare + prof["added_m"][sel])
        a, b = (prof["added_m"][(prof["stretch"] == k) & (prof["realisation"] == r)] for r in (0, 1))
        assert not np.array_equal(a, b)
    again = sw.added_part(spec, cfg, waves, from_m=500.0, length_m=length, stretch=0, realisation=1, window_m=1000.0)
    assert np.array_equal(again.added_m, prof["added_m"][(prof["stretch"] == 0) & (prof["realisation"] == 1)])
    assert runs["profile"].tolist() == ["stretch000_r00", "stretch000_r01", "stretch001_r00", "stretch001_r01"]
    assert (runs["level"] == "octave").all() and np.all((runs["level_lam"] > 0.5) & (runs["level_lam"] < 0.75))


# --- bad input ---------------------------------------------------------------------------------------------

def _write(path, x, z_mm):
    path.write_text("position_m,profile_mm\n" + "".join(f"{a:.4f},{b:.6f}\n" for a, b in zip(x, z_mm)))
    return str(path)


@pytest.mark.parametrize("case, words", [
    ("full_band", "already reaches the spectrum's short end"),
    ("no_overlap", "overlaps none of the waves the record lacks"),
    ("no_profile", "--complete needs --profile"),
    ("short_without", "--short-record and --short-band need --complete"),
    ("level", "--level"),
])
def test_bad_completion_exits_2_with_one_message_and_writes_nothing(tmp_path, capsys, case, words):
    rng = np.random.default_rng(1)
    fine = _write(tmp_path / "fine.csv", FINE_DX * np.arange(4000), 1e3 * rng.normal(0, 1e-4, 4000))
    coarse = _write(tmp_path / "coarse.csv", CAR_DX * np.arange(2000), 1e3 * rng.normal(0, 1e-4, 2000))
    out = tmp_path / "out"
    common = ["--speed", "250", "--out", str(out), "--set", "track.n_slabs=12", "--set", "solver.run_length_m=42",
              "--set", "solver.start_offset_m=22"]
    args = {"full_band": ["scenario", "--profile", fine, "--complete", *common],
            "no_overlap": ["scenario", "--profile", coarse, "--band", "1.5", "42", "--complete", "--short-record",
                           coarse, "--short-band", "2", "10", "--from-m", "50", *common],
            "no_profile": ["scenario", "--lam", "0.6", "--complete", *common],
            "short_without": ["scenario", "--profile", coarse, "--short-record", coarse, *common],
            "level": ["scenario", "--profile", coarse, "--complete", "--level", "1.5", *common]}[case]
    assert main(args) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert sum(line.startswith("vtdaf: error:") for line in err) == 1 and words in err[-1], err
    assert not out.exists()


def test_realisations_below_one_are_refused():
    with pytest.raises(ValueError, match="realisations must be an integer >= 1"):
        sw.ShortWaves(realisations=0)
    with pytest.raises(ValueError, match="seed must be an integer >= 0"):
        sw.ShortWaves(seed=-1)


# --- completed records judged by their DAFs ----------------------------------------------------------------

SPEEDS = (200.0, 250.0, 350.0)
SEEDS = 16
LAM = 1.0 - math.exp(-1.0)  # 0.632


def _sample(model, v, eta):
    r = run_on_profile(model, v, eta, label="t")
    return r.fit.mu, r.fit.beta, float(gumbel_ppf(0.95, r.fit.mu, r.fit.beta))


@pytest.fixture(scope="module")
def completion_study(cfg):
    """Full-band profiles of the independent generator at λ = 0.632 (0.1-200 m, 0.025 m) and their recording-car
    records in three readings, every one run at 200, 250 and 350 km/h over the same 68 m stretch:
    ``full`` the profile itself; ``record`` the car (order-8 Butterworth, 1.0-60 m: flat over 1.5-42 m) as
    measured; ``completed`` the same completed at the default level; ``car4`` and ``car4_declared`` a car whose
    order-4 filter sits at the declared band's edges, completed without and with ``butterworth:4`` declared."""
    model = build_model(cfg)
    length = model.track.length_m
    s = lambda_scale(LAM)
    out = {}
    for seed in range(SEEDS):
        rng = np.random.default_rng(100 + seed)
        full = gaussian_record(lambda f: s * mean_psd(f), 1638.4, FINE_DX, (0.1, 200.0), rng)
        x = CAR_DX * np.arange(full.size // 10)
        i0 = int(round(800.0 / FINE_DX))
        n = math.ceil(length / FINE_DX) + 1
        etas = {"full": full[i0:i0 + n]}
        for name, band, order, declared in (("completed", (1.0, 60.0), 8, "none"), ("car4", CAR_BAND, 4, "none"),
                                            ("car4_declared", CAR_BAND, 4, "butterworth:4")):
            rec = Record("gen", x, car_record(full, FINE_DX, band, order), CAR_DX)
            spec = record_spectrum(rec, cfg, CAR_BAND, recording_filter=declared)
            bare = stretch_for_model(spec.z_m, x, CAR_DX, 800.0, length, FINE_DX)
            part = sw.added_part(spec, cfg, sw.ShortWaves(), from_m=800.0, length_m=length, stretch=seed,
                                 realisation=0, window_m=1000.0)
            if name == "completed":
                etas["record"] = bare
            etas[name] = bare + part.added_m
        for v in SPEEDS:
            for name in (("full", "record", "completed") if v != 250.0 else tuple(etas)):
                out.setdefault((v, name), []).append(_sample(model, v, etas[name]))
    return {k: np.array(v) for k, v in out.items()}


def _ratios(study, v, name):
    a, f = study[(v, name)], study[(v, "full")]
    return np.mean(a[:, 0] - 1) / np.mean(f[:, 0] - 1), np.mean(a[:, 2]) / np.mean(f[:, 2])


@pytest.mark.parametrize("v", SPEEDS)
def test_a_completed_record_has_the_full_bands_daf(completion_study, v, record_property):
    """Completed at the default level (its shortest octave's λ, not the known 0.632): the mean φ(0.95) over the
    seeds within 2 % of the full-band profiles', μ - 1 within 10 %; the record as measured falls short of it
    (at 200 and 250 km/h by more than 30 % of μ - 1).  The full-band profiles also hold the waves longer than
    the band's centre (6.5 m) that completion never adds: 0.3 % of the dynamic stress variance or less at these
    speeds (tests/test_effective_lambda.py's weights)."""
    mu_c, phi_c = _ratios(completion_study, v, "completed")
    mu_r, phi_r = _ratios(completion_study, v, "record")
    record_property("timing", f"completion at {v:g} km/h: mu-1 x{mu_c:.3f} (record x{mu_r:.3f}), "
                              f"phi(0.95) x{phi_c:.4f} (record x{phi_r:.4f})")
    assert abs(phi_c - 1) < 0.02 and abs(mu_c - 1) < 0.10, (mu_c, phi_c)
    if v < 300:
        assert mu_r < 0.7 and phi_r < phi_c - 0.02, (mu_r, phi_r)
    else:
        assert mu_r < mu_c


def test_a_cars_own_filter_is_declared_or_costs_the_transition_band(completion_study, record_property):
    """A car whose order-4 filter halves the amplitude at the declared 1.5 m edge: declared (butterworth:4) the
    completion fills what both filters took and meets the targets at 250 km/h; undeclared, the transition band
    is counted once and the level's octave is read low, so μ - 1 falls short by more."""
    mu_d, phi_d = _ratios(completion_study, 250.0, "car4_declared")
    mu_u, phi_u = _ratios(completion_study, 250.0, "car4")
    record_property("timing", f"order-4 car at 250 km/h: declared mu-1 x{mu_d:.3f} phi x{phi_d:.4f}; "
                              f"undeclared mu-1 x{mu_u:.3f} phi x{phi_u:.4f}")
    assert abs(phi_d - 1) < 0.02 and abs(mu_d - 1) < 0.10, (mu_d, phi_d)
    assert mu_u < mu_d - 0.05, (mu_u, mu_d)


def test_the_long_side_completion_never_adds_holds_little_of_the_variance(cfg):
    """What the full-band profiles above hold and a completed record cannot: the waves on the long side of
    the band's centre (6.5-200 m; the record has them only through its filter's gain, and nothing beyond 42
    m).  Their whole share of the dynamic stress variance at 200-350 km/h is 0.2-0.35 % (measured 0.18-0.34 %),
    so the comparison of completed and full-band DAFs is not blurred by them."""
    from vtdaf.model.daf_wavelengths import config_weights

    _, _, weights = config_weights(cfg, SPEEDS)
    shares = [w.share_of_wavelengths(math.sqrt(CAR_BAND[0] * CAR_BAND[1]), 200.0) for w in weights]
    assert all(0.001 < x < 0.0035 for x in shares), shares


TWO_LEVEL = {"short": 0.9, "long": 0.3, "edge_m": 3.0}  # λ of the waves shorter / longer than edge_m


def test_lambda_for_the_daf_predicts_a_two_level_records_design_daf(cfg, record_property):
    """A line rougher in its short waves (λ = 0.9 below 3 m, 0.3 above; the independent generator), measured by
    the flat car: at 250 and 350 km/h, the design DAF φ(0.95) of Table 3-shaped profiles at the record's λ for
    the DAF (the model standing in for the predictor: the mean over the same seeds of runs at that λ) lands
    within 5 % of the completed record's mean φ(0.95), and the one at the whole-band λ misses it by more.
    (Twelve seeds; the study at more seeds and on the paper's track is benchmarks/completion_study.py.)"""
    from vtdaf.inspection import lambda_fit as lf
    from vtdaf.inspection.effective_lambda import effective_lambda
    from vtdaf.model.daf_wavelengths import config_weights

    model = build_model(cfg)
    length = model.track.length_m
    s_short, s_long = (lambda_scale(TWO_LEVEL[k]) for k in ("short", "long"))

    def two_level(f):
        return np.where(f > 1.0 / TWO_LEVEL["edge_m"], s_short, s_long) * mean_psd(f)

    speeds = (250.0, 350.0)
    _, _, weights = config_weights(cfg, speeds, model)
    phis = {k: {v: [] for v in speeds} for k in ("completed", "eff", "whole")}
    lam_eff, lam_whole = {v: [] for v in speeds}, []
    i0, n = int(round(800.0 / FINE_DX)), math.ceil(length / FINE_DX) + 1
    for seed in range(12):
        line = gaussian_record(two_level, 1638.4, FINE_DX, (0.1, 200.0), np.random.default_rng(300 + seed))
        unit = gaussian_record(lambda f: mean_psd(f), 1638.4, FINE_DX, (0.1, 200.0), np.random.default_rng(300 + seed))
        x = CAR_DX * np.arange(line.size // 10)
        rec = Record("two-level", x, car_record(line, FINE_DX, (1.0, 60.0), 8), CAR_DX)
        spec = record_spectrum(rec, cfg, CAR_BAND)
        pg = lf.tapered_periodogram(spec.z_m, CAR_DX)
        effs = [effective_lambda(pg, spec.mean_psd, spec.power_gain, w, spec.band_m) for w in weights]
        whole = lf.estimate(pg, spec.model_psd, spec.band_m).lam
        lam_whole.append(whole)
        bare = stretch_for_model(spec.z_m, x, CAR_DX, 800.0, length, FINE_DX)
        part = sw.added_part(spec, cfg, sw.ShortWaves(), from_m=800.0, length_m=length, stretch=seed, realisation=0,
                             window_m=1638.0)
        for v, e in zip(speeds, effs):
            lam_eff[v].append(e.lam)
            phis["completed"][v].append(_sample(model, v, bare + part.added_m)[2])
            for key, lam in (("eff", e.lam), ("whole", whole)):
                phis[key][v].append(_sample(model, v, math.sqrt(lambda_scale(lam)) * unit[i0:i0 + n])[2])
    for v in speeds:
        done = np.mean(phis["completed"][v])
        miss_eff, miss_whole = np.mean(phis["eff"][v]) / done - 1, np.mean(phis["whole"][v]) / done - 1
        record_property("timing", f"two-level record at {v:g} km/h: lambda_eff {np.mean(lam_eff[v]):.3f}, whole "
                                  f"{np.mean(lam_whole):.3f}; phi at lambda_eff {miss_eff:+.4f}, at whole {miss_whole:+.4f}")
        assert abs(miss_eff) < 0.05 and abs(miss_whole) > abs(miss_eff) + 0.01, (v, miss_eff, miss_whole)


def test_a_measured_short_wave_record_restores_the_track(cfg):
    """A trolley record of the same track (here the full-band profile itself, 0.025 m, declared 0.1-10 m) as the
    added part: record + part is the track's own profile in the waves under 5 m to 1 % of its rms there
    (0.23 % measured: the filters' round-off and the stretch's edges), while with a random part of the same
    power it misses by more than 20 % (42 %: the random part is uncorrelated with the waves it stands for).  The
    part is the record's own amplitude complement, 1 - G: with √(1 - G²) the transition band would be counted
    up to 1.41 times."""
    length = build_model(cfg).track.length_m
    full = gaussian_record(lambda f: mean_psd(f), 1638.4, FINE_DX, (0.1, 200.0), np.random.default_rng(9))
    x_fine = FINE_DX * np.arange(full.size)
    x = CAR_DX * np.arange(full.size // 10)
    rec = Record("r", x, car_record(full, FINE_DX, (1.0, 60.0), 8), CAR_DX)
    spec = record_spectrum(rec, cfg, CAR_BAND)
    trolley = Record("trolley", x_fine, full, FINE_DX)
    bare = stretch_for_model(spec.z_m, x, CAR_DX, 800.0, length, FINE_DX)
    waves = sw.ShortWaves(record="trolley", record_band_m=(0.1, 10.0))
    part = sw.added_part(spec, cfg, waves, from_m=800.0, length_m=length, stretch=0, realisation=0, window_m=1000.0,
                         short_record=trolley)
    rand = sw.added_part(spec, cfg, sw.ShortWaves(), from_m=800.0, length_m=length, stretch=0, realisation=0,
                         window_m=1000.0)
    assert part.source == "trolley" and part.seed == -1
    i0 = int(round(800.0 / FINE_DX))
    truth = full[i0:i0 + bare.size]
    hp = butter(8, 1.0 / 5.0, btype="highpass", fs=1 / FINE_DX, output="sos")  # waves under 5 m
    inner = slice(400, -400)  # 10 m from the stretch's ends: the high-pass's own end effects

    def short(z):
        return sosfiltfilt(hp, z)[inner]

    rms = np.sqrt(np.mean(short(truth) ** 2))
    err_measured = np.sqrt(np.mean((short(bare + part.added_m) - short(truth)) ** 2)) / rms
    err_random = np.sqrt(np.mean((short(bare + rand.added_m) - short(truth)) ** 2)) / rms
    assert err_measured < 0.01 and err_random > 0.2, (err_measured, err_random)
