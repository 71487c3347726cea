"""One scenario: the DAF-sample rule, the two references of Eq. 11, scenario names."""

import numpy as np
import pytest

from vtdaf.model.params import from_dict
from vtdaf.model.scenario import reference, scenario_id
from vtdaf.model.naming import check_scenario
from vtdaf.stats.scenario_fit import run_scenario
from vtdaf.model.simulate import build_model


def test_daf_sample_rule_on_the_paper_track():
    """Fasteners the leading wheelset has not reached at t = 0 and the trailing one has passed at the end:
    x in [43.09, 43.09 + 220 - 20] m, at (i + 1/2) 0.63 m: i = 68 ... 385, 318 fasteners, 636 samples
    (the paper: 317 and 634)."""
    model = build_model(from_dict())
    idx = model.daf_fasteners()
    assert idx.size == 318 and idx[0] == 68 and idx[-1] == 385
    x = model.track.fastener_x[idx]
    assert x[0] >= 43.09 and x[-1] <= 243.09 and x[0] - 0.63 < 43.09 and x[-1] + 0.63 > 243.09
    shrunk = build_model(from_dict({"daf": {"end_margin_m": 5.0}})).daf_fasteners()
    # 5 m off each end: 10 m / 0.63 m = 15.9 fasteners fewer
    assert idx.size - shrunk.size in (15, 16)


def test_reference_run_5kmh_matches_quasi_static_on_an_irregular_track():
    """The paper's sigma_5 (a 5 km/h run over the scenario's own lambda = 0.99 profile) and the exact
    quasi-static solve agree at every DAF fastener to 0.5 % (in the v -> 0 limit the wheel loads do not
    depend on the irregularity)."""
    short = {"track": {"n_slabs": 9}, "solver": {"start_offset_m": 22.0, "run_length_m": 24.0}}
    qs = reference(build_model(from_dict(short)))
    run5 = reference(build_model(from_dict({**short, "daf": {"reference": "run_5kmh"}})), lam=0.99, seed=3)
    idx = build_model(from_dict(short)).daf_fasteners()
    assert idx.size >= 6 and not qs.depends_on_lam and run5.depends_on_lam
    for a, b in ((qs.peak_front_Pa, run5.peak_front_Pa), (qs.peak_rear_Pa, run5.peak_rear_Pa)):
        assert np.max(np.abs(b[idx] / a[idx] - 1)) < 5e-3


def test_scenario_summary_is_consistent_with_its_daf_table():
    short = {"track": {"n_slabs": 12}, "solver": {"start_offset_m": 22.0, "run_length_m": 42.0}}
    res = run_scenario(build_model(from_dict(short)), 300, 0.632, 0)
    s = res.summary()
    assert s["n"] == len(res.daf) == 2 * res.daf["fastener"].nunique()
    assert s["mean"] == pytest.approx(res.daf["daf"].mean(), rel=1e-12)
    assert s["stress_max_kPa"] == pytest.approx(res.daf["sigma_d_Pa"].max() / 1e3, rel=1e-12)
    assert s["steps"] == round(42.0 / (300 / 3.6) / 1e-4)
    # a real dynamic amplification at 300 km/h on a mean-quality track, and a Gumbel fit that describes it
    assert 1.0 < s["mean"] < 1.5 and s["r2_gumbel"] > 0.9


@pytest.mark.parametrize("v, lam, seed, fragment", [
    (0, 0.5, 0, "speed must be > 0"), (400, 1.0, 0, "lam must be in [0, 1)"), (400, 0.5, -1, "seed"),
    ("x", 0.5, 0, "speed must be a number"),
])
def test_bad_scenarios(v, lam, seed, fragment):
    with pytest.raises(ValueError, match=fragment.replace("[", r"\[").replace(")", r"\)")):
        check_scenario(v, lam, seed)


def test_scenario_id_is_canonical():
    assert scenario_id(400, 0.632, 0) == scenario_id(400.0, 0.6320, 0) == "v400_lam0.632_s0"
    assert scenario_id(5, 0, 2) == "v5_lam0_s2"


def test_sigma0_for_the_line_is_the_mean_reference():
    """daf.sigma0 = line divides every peak by one sigma_0, the mean reference over the sample; the per-fastener
    reading divides by the reference under the same fastener and bogie."""
    from vtdaf.model.daf import daf_frame

    s0f, s0r = np.array([10.0, 20.0, 30.0, 99.0]), np.array([12.0, 22.0, 32.0, 99.0])
    sdf, sdr = 1.5 * s0f, 1.2 * s0r
    per = daf_frame([0, 1, 2], np.arange(4.0), sdf, sdr, s0f, s0r, 400, 0.632, 0)
    assert np.allclose(per["daf"], [1.5] * 3 + [1.2] * 3)
    line = daf_frame([0, 1, 2], np.arange(4.0), sdf, sdr, s0f, s0r, 400, 0.632, 0, sigma0="line")
    assert np.allclose(line["sigma_0_Pa"], 21.0) and np.allclose(line["daf"][:3], 1.5 * s0f[:3] / 21.0)


def test_open_band_reading_does_not_depend_on_its_cut():
    """The default reads Table 3's last segment as open (irregularity.wavelength_min_m = 0: down to 4 dx =
    0.1 m).  That is a reading, not a tuned number, only if the DAF does not depend on where the open band
    is cut: on the paper's track at 300 km/h, λ = 0.99, cutting at 0.25 m or 0.5 m instead moves the dynamic
    part μ - 1 and β by < 2 %; cutting at 2 m (the text's band for its Fig. 3) removes about 40 % of μ - 1."""
    def fit(wl):
        res = run_scenario(build_model(from_dict({"irregularity": {"wavelength_min_m": wl}})), 300, 0.99, 0)
        return res.fit.mu, res.fit.beta

    mu0, beta0 = fit(0.0)
    for wl in (0.25, 0.5):
        mu, beta = fit(wl)
        assert abs((mu - 1) / (mu0 - 1) - 1) < 0.02 and abs(beta / beta0 - 1) < 0.02, wl
    mu2, _ = fit(2.0)
    assert (mu2 - 1) / (mu0 - 1) < 0.7
