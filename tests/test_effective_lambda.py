"""λ for the DAF at a speed (vtdaf.inspection.effective_lambda) and the weights it uses
(vtdaf.model.daf_wavelengths), checked against things this code did not make: direct receptance solves,
scipy's adaptive quadrature, the closed form of Eq. E2 on scales known exactly (an analytic weight function),
and records of the independent Gaussian generator of tests/test_lambda_fit.py, of Table 3's shape and with
octave levels that scatter at random."""

import json
import math

import numpy as np
import pytest
from scipy import integrate

from vtdaf.inspection import effective_lambda as el
from vtdaf.inspection import lambda_fit as lf
from vtdaf.model import daf_wavelengths as dw
from vtdaf import config as vc
from vtdaf.model import frequency_response
from vtdaf.model.irregularity import mean_psd
from vtdaf.model.simulate import build_model

from test_lambda_fit import gaussian_record

#: The short test track of tests/workflow_small.yaml.
SMALL = {"track": {"n_slabs": 12}, "solver": {"run_length_m": 42.0, "start_offset_m": 22.0, "rail_modes": 108}}
#: A recording car's longitudinal-level band [m].
CAR_BAND = (1.5, 42.0)
#: The spectrum's whole band [m] (config.yaml).
FULL_BAND = (0.1, 200.0)


@pytest.fixture(scope="module")
def model():
    return build_model(vc.load_config(overrides=SMALL))


@pytest.fixture(scope="module")
def rec(model):
    return dw.stress_receptances(model)


def table3(f):
    return mean_psd(f)


# --- the weights ------------------------------------------------------------------------------------------

def test_the_interpolated_transfer_is_the_direct_solve(model, rec):
    """H(n; v) from the 300-frequency grid against receptances solved at 40 other frequencies, 1-1400 Hz:
    within 1 % of |H| (or of a hundredth of the largest |H| in a wheelbase notch)."""
    rng = np.random.default_rng(7)
    f = np.sort(np.exp(rng.uniform(np.log(1.0), np.log(1400.0), 40)))
    direct = frequency_response.receptances(model, f)
    for v in (200.0, 350.0, 500.0):
        h_direct, _ = frequency_response.profile_transfer(direct, v)
        h = dw.stress_transfer(rec, f / (v / 3.6), v)
        err = np.abs(h - h_direct)
        assert np.all(err <= 0.01 * np.abs(h_direct) + 0.01 * np.abs(h_direct).max()), (v, err.max())


def test_the_shares_are_the_adaptive_quadrature_of_the_same_transfer(rec):
    """The cumulative shares of Eq. W2 (trapezoid in ln n) against scipy.integrate.quad of |H|² S̄ per octave
    (told where the interpolated transfer has its nodes):
    within 1e-3 of each octave's share, and the shares add up to 1."""
    for v in (250.0,):
        w = dw.variance_weights(rec, v, table3, FULL_BAND)
        density = lambda n: float(np.abs(dw.stress_transfer(rec, np.array([n]), v))[0] ** 2 * table3(n))  # noqa: E731
        edges = lf.octave_edges_m(FULL_BAND)
        kinks = rec.f_hz / (v / 3.6)  # the interpolated transfer's nodes, where the integrand has kinks

        def octave(lo, hi):
            inside = kinks[(kinks > 1 / hi) & (kinks < 1 / lo)]
            return integrate.quad(density, 1 / hi, 1 / lo, points=inside, limit=400, epsrel=1e-6)[0]

        quad = np.array([octave(lo, hi) for lo, hi in edges])
        shares = np.array([w.share_of_wavelengths(lo, hi) for lo, hi in edges])
        assert np.allclose(shares, quad / quad.sum(), atol=1e-3), (v, shares, quad / quad.sum())
        assert w.variance_Pa2 == pytest.approx(quad.sum(), rel=2e-3)


def test_the_short_waves_weigh_most_at_low_speed(rec):
    """The project's diagnosis (docs/model-form.md): the stress is made at about 37-67 Hz, so at 200 km/h most
    of the variance lies in waves shorter than a recording car's 1.5 m, at 250 km/h a large part, and at
    400 km/h (1.7-3.0 m) almost none; the share falls with speed."""
    share = {v: dw.variance_weights(rec, v, table3, FULL_BAND).share_of_wavelengths(0.1, 1.5)
             for v in (200.0, 250.0, 400.0)}
    print("share of the variance in 0.1-1.5 m:", {v: round(s, 3) for v, s in share.items()})
    assert share[200.0] > 0.6 and share[250.0] > 0.3 and share[400.0] < 0.1
    assert share[400.0] < share[250.0] < share[200.0]


# --- the closed form of Eq. E2 ------------------------------------------------------------------------------

def analytic_weights(v_kmh=250.0, centre_m=1.2, width=1.0, n=200001):
    """A VarianceWeights whose cumulative is the closed form of a log-normal bump in n: the share of
    [n_a, n_b] is Φ((ln n_b - μ)/σ) - Φ((ln n_a - μ)/σ), renormalised to the band (not vtdaf's quadrature)."""
    from scipy.stats import norm

    k = np.geomspace(1 / FULL_BAND[1], 1 / FULL_BAND[0], n)
    mu = math.log(1 / centre_m)
    c = norm.cdf((np.log(k) - mu) / width)
    return dw.VarianceWeights(v_kmh, FULL_BAND, k, (c - c[0]) / (c[-1] - c[0]), 1.0), \
        lambda a, b: (norm.cdf((np.log(b) - mu) / width) - norm.cdf((np.log(a) - mu) / width)) / (c[-1] - c[0])


def exact_record(scales, length_m=2000.0, dx_m=0.25):
    """A periodogram whose every ordinate is exactly its octave's scale times S̄ (no scatter): the octaves
    of CAR_BAND from the short end up at ``scales``, zero outside the band."""
    n = int(round(length_m / dx_m))
    f = np.arange(1, (n + 1) // 2) / (n * dx_m)
    psd = np.zeros(f.size)
    for j, (lo, hi) in enumerate(lf.octave_edges_m(CAR_BAND)):
        psd[lf._in_band(f, lo, hi, j == 0)] = scales[j] * table3(f[lf._in_band(f, lo, hi, j == 0)])
    return lf.TaperedPeriodogram(f, psd, 1.0, length_m), f


@pytest.mark.parametrize("level", ["octave", "whole", 0.5])
def test_lambda_eff_is_its_closed_form(level):
    """Octave scales known exactly, an ideal band filter (power gain 1 in CAR_BAND, 0 outside), an analytic
    weight function: ŝ_eff = Σ_k w_k s_b(k) + W_u s_u + W_L s_L with every share from the closed form, to 1e-9."""
    scales = [1.6, 0.9, 0.7, 1.1, 0.5]
    assert len(lf.octave_edges_m(CAR_BAND)) == len(scales)
    pg, f = exact_record(scales)
    weights, share = analytic_weights()
    gain = lambda q: ((q >= 1 / CAR_BAND[1]) & (q <= 1 / CAR_BAND[0])).astype(float)  # noqa: E731
    got = el.effective_lambda(pg, table3, gain, weights, CAR_BAND, level=level)
    df = 1 / pg.length_m
    inb = lf._in_band(f, *CAR_BAND)
    n_b = [np.count_nonzero(lf._in_band(f, lo, hi, j == 0)) for j, (lo, hi) in enumerate(lf.octave_edges_m(CAR_BAND))]
    s_whole = sum(n * s for n, s in zip(n_b, scales)) / sum(n_b)
    s_u = {"octave": scales[0], "whole": s_whole}.get(level, -math.log1p(-0.5) if level == 0.5 else None)
    measured = sum(share(fk - df / 2, fk + df / 2) * pg.psd_m2_m[k] / table3(fk) for k, fk in enumerate(f) if inb[k])
    f_c = 1 / math.sqrt(CAR_BAND[0] * CAR_BAND[1])
    # the ordinates' bins on the short side that lie outside the band, and beyond the last ordinate
    w_u = sum(share(fk - df / 2, fk + df / 2) for k, fk in enumerate(f) if fk >= f_c and not inb[k]) + \
        share(f[-1] + df / 2, 1 / FULL_BAND[0])
    w_l = sum(share(fk - df / 2, fk + df / 2) for k, fk in enumerate(f) if fk < f_c and not inb[k]) + \
        share(1 / FULL_BAND[1], f[0] - df / 2)
    expected = measured + w_u * s_u + w_l * s_whole
    assert got.scale == pytest.approx(expected, rel=1e-9, abs=1e-12)
    assert got.lam == pytest.approx(-math.expm1(-expected), rel=1e-9)
    assert got.weight_unmeasured_short == pytest.approx(w_u, rel=1e-9, abs=1e-12)
    assert got.weight_unmeasured_long == pytest.approx(w_l, rel=1e-9, abs=1e-12)
    assert w_u > 0.3  # the bump centred on 1.2 m weighs the waves below 1.5 m: the level matters


def test_a_record_of_one_scale_has_that_lambda_whatever_the_weights():
    """Every octave at one scale: λ_eff is that scale's λ at any speed's weights, whatever fills the waves the
    record lacks (its shortest octave or the whole band, both the same scale)."""
    pg, _ = exact_record([0.8] * 5)
    weights, _ = analytic_weights(centre_m=4.0, width=2.0)
    for level in ("octave", "whole"):
        got = el.effective_lambda(pg, table3, ideal_gain, weights, CAR_BAND, level=level)
        assert got.scale == pytest.approx(0.8, rel=1e-12) and got.method == "Satterthwaite"


# --- coverage over seeds -----------------------------------------------------------------------------------

#: Records of each coverage study.
SEEDS_SHAPED = 200
#: A recording car's record: 2 km every 0.25 m, the band alone (an ideal filter).
LENGTH_M, DX_M = 2000.0, 0.25


def ideal_gain(q):
    return ((q >= 1 / CAR_BAND[1]) & (q <= 1 / CAR_BAND[0])).astype(float)


def octave_of(f):
    out = np.full(np.shape(f), -1)
    for j, (lo, hi) in enumerate(lf.octave_edges_m(CAR_BAND)):
        out[lf._in_band(f, lo, hi, j == 0)] = j
    return out


def one_record(octave_scales, seed):
    rng = np.random.default_rng(seed)
    psd = lambda f: np.asarray(octave_scales)[np.clip(octave_of(f), 0, None)] * table3(f)  # noqa: E731
    z = gaussian_record(psd, LENGTH_M, DX_M, CAR_BAND, rng)
    return lf.tapered_periodogram(z, DX_M)


def test_lambda_eff_covers_the_true_lambda_on_table3_shaped_records(rec):
    """Records of Table 3's shape at λ = 0.632 (scale 1), seeds 0-199: the 95 % interval of λ_eff at 250 km/h
    covers the true λ in 180-198 of them (90-99 %).  With the nominal 95 %, a binomial count falls outside
    that with probability under 1 %; a true coverage of 85 % would pass with probability about 3 %."""
    weights = dw.variance_weights(rec, 250.0, table3, FULL_BAND)
    lam = 1 - math.exp(-1.0)
    covered = 0
    for seed in range(SEEDS_SHAPED):
        got = el.effective_lambda(one_record([1.0] * 5, seed), table3, ideal_gain, weights, CAR_BAND)
        covered += got.lam_low <= lam <= got.lam_high
    print(f"lambda_eff at 250 km/h covers lambda {lam:.3f} in {covered}/{SEEDS_SHAPED} "
          f"(W_u {got.weight_unmeasured_short:.3f})")
    assert 180 <= covered <= 198


def test_the_widened_intervals_cover_a_common_lambda_when_the_octaves_scatter(rec):
    """Records whose octave scales are log-normal about a common scale 1 (σ = 0.3 in ln s, one draw per
    seed): the widened intervals of λ (whole band) and of λ_eff (250 km/h) cover the common λ in 180-198 of 200
    records (90-99 %, bounds as in the test above); the exact χ² interval of the whole band covers it far less
    often (printed, and asserted below 60 %)."""
    weights = dw.variance_weights(rec, 250.0, table3, FULL_BAND)
    lam = 1 - math.exp(-1.0)
    counts = {"exact": 0, "whole": 0, "eff": 0}
    for seed in range(SEEDS_SHAPED):
        scales = np.exp(0.3 * np.random.default_rng(10_000 + seed).standard_normal(5))
        pg = one_record(scales, seed)
        model_psd = lambda q: table3(q) * ideal_gain(q)  # noqa: E731
        whole = lf.estimate(pg, model_psd, CAR_BAND)
        bands = lf.octave_estimates(pg, model_psd, CAR_BAND)
        lo, hi, _, _ = el.widened_whole_band(pg.inflation, whole, bands, lf.shape_test(bands, pg.inflation))
        eff = el.effective_lambda(pg, table3, ideal_gain, weights, CAR_BAND)
        counts["exact"] += whole.lam_low <= lam <= whole.lam_high
        counts["whole"] += lo <= lam <= hi
        counts["eff"] += eff.lam_low <= lam <= eff.lam_high
    print(f"covered out of {SEEDS_SHAPED}: {counts}")
    assert 180 <= counts["whole"] <= 198 and 180 <= counts["eff"] <= 198
    assert counts["exact"] < 0.6 * SEEDS_SHAPED


# --- the commands ------------------------------------------------------------------------------------------

SMALL_SET = ["--set", "track.n_slabs=12", "--set", "solver.run_length_m=42.0", "--set", "solver.start_offset_m=22.0",
             "--set", "solver.rail_modes=108"]


@pytest.fixture(scope="module")
def two_level_record(tmp_path_factory):
    """A 2 km record every 0.25 m in CAR_BAND whose 1.5-3 m octave is rougher (scale 2.5) than the rest
    (scale 0.6), from the independent generator, as a CSV in mm."""
    import pandas as pd

    scales = [2.5, 0.6, 0.6, 0.6, 0.6]
    z = gaussian_record(lambda f: np.asarray(scales)[np.clip(octave_of(f), 0, None)] * table3(f), LENGTH_M, DX_M,
                        CAR_BAND, np.random.default_rng(5))
    path = tmp_path_factory.mktemp("two_level") / "two_level.csv"
    pd.DataFrame({"position_m": np.arange(z.size) * DX_M, "profile_mm": z * 1e3}).to_csv(path, index=False)
    return path


def _main(capsys, *argv):
    from vtdaf import cli

    code = cli.main([str(a) for a in argv])
    out, err = capsys.readouterr()
    return code, out, err


def test_profile_and_predict_give_lambda_for_the_daf_at_each_speed(two_level_record, capsys):
    """`vtdaf profile --speed` and `vtdaf predict --profile` on a record with rough short waves: λ at 250 and
    350 km/h is the library's λ_eff, above the whole band's λ (the DAF weighs the rough octave, and the short
    waves the record lacks take its level, more than the ordinates do); predict's φ is the design DAF at λ_eff,
    with the whole band's φ beside it."""
    from vtdaf.inspection.design import design_daf, load_coefficients
    from vtdaf.inspection.effective_lambda import record_effective_lambdas
    from vtdaf.inspection.line_profile import load_record

    args = ["--unit", "mm", "--band", *CAR_BAND, *SMALL_SET]
    code, out, err = _main(capsys, "profile", two_level_record, "--speed", 250, "--speed", 350, "--json", *args)
    assert code == 0, err
    d = json.loads(out)
    cfg = vc.load_config(overrides=SMALL)
    spec = load_record(two_level_record, cfg, CAR_BAND, unit="mm")
    lib = record_effective_lambdas(spec, cfg, [250.0, 350.0])
    assert [e["lam"] for e in d["effective"]] == [e.lam for e in lib]
    assert all(e["lam"] > d["lam"] for e in d["effective"])
    assert d["effective"][0]["weight_unmeasured_short"] > 0.3
    # the shape test rejects the two levels, so the whole band's interval is widened
    assert d["shape_test"]["p_value"] < 0.05 and d["lam_ci_method"].startswith("random effects")
    assert d["lam_ci_widened"][0] < d["lam_ci"][0] and d["lam_ci_widened"][1] > d["lam_ci"][1]
    code, out, err = _main(capsys, "predict", "--profile", two_level_record, "--speed", 250, "--p", 0.95,
                           "--coefficients", "paper", "--json", *args)
    assert code == 0, err
    p = json.loads(out)
    coef = load_coefficients("paper")
    assert p["lambda_reading"] == "effective" and p["lam"] == lib[0].lam
    assert p["phi"] == design_daf([250.0], 0.95, coef, lam=lib[0].lam).records[0]["phi"]
    assert p["phi_whole"] == design_daf([250.0], 0.95, coef, lam=p["lam_whole"]).records[0]["phi"]
    assert p["phi"] > p["phi_whole"] and p["phi_ci"][0] < p["phi"] < p["phi_ci"][1]


def test_a_bad_level_is_one_line(two_level_record, capsys):
    code, out, err = _main(capsys, "profile", two_level_record, "--speed", 250, "--level", "1.2", "--unit", "mm")
    assert code == 2 and out == "" and "--level" in err and "lambda in [0, 1)" in err
    assert len(err.strip().splitlines()) == 1
