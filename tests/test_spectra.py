"""Spectra by name: the paper's is the default, a new one is one registered function and one config value,
and it reaches every generated profile (variance of the samples against the closed-form band integral)."""

import numpy as np
import pytest

from vtdaf import paper
from vtdaf.model import irregularity as irr
from vtdaf.model import spectra
from vtdaf.model.params import ConfigError, from_dict
from vtdaf.config import reading_summary
from vtdaf.model.scenario import irregularity


@pytest.fixture
def toy():
    """A one-segment spectrum S = A / f^2 (A in mm^2 (1/m)), registered for the test and removed after."""
    name = "toy_f2"

    @spectra.register_spectrum(name)
    def toy_f2():
        return spectra.PowerLawSpectrum(segments=((2.0e-3, 2.0),), breakpoints_per_m=(), source="a test")

    yield name
    del spectra.SPECTRA[name]


def test_the_default_is_table3():
    s = spectra.get_spectrum(spectra.DEFAULT_SPECTRUM)
    assert s.segments == paper.TABLE3_SEGMENTS and s.breakpoints_per_m == paper.TABLE3_BREAKPOINTS_PER_M
    assert from_dict().irregularity.spectrum == "table3"
    opts = irr.spectrum_options(from_dict().irregularity)
    assert opts["segments"] == paper.TABLE3_SEGMENTS


def test_an_unknown_spectrum_is_one_clear_error():
    with pytest.raises(ConfigError, match=r"irregularity.spectrum: got 'nope'; allowed: table3"):
        from_dict({"irregularity": {"spectrum": "nope"}})
    with pytest.raises(ValueError, match="registered: table3"):
        spectra.get_spectrum("nope")


def test_a_name_registers_once(toy):
    with pytest.raises(ValueError, match="registered already"):
        spectra.register_spectrum(toy)(lambda: None)


def test_a_registered_spectrum_is_one_config_value_away(toy):
    cfg = from_dict({"irregularity": {"spectrum": toy, "wavelength_min_m": 2.0}})
    assert "irregularity.spectrum='toy_f2' (default 'table3')" in reading_summary(cfg)
    opts = irr.spectrum_options(cfg.irregularity)
    # closed form of the band variance of A / f^2 over [1/200, 1/2] 1/m, mm^2 -> m^2, λ = 1 - 1/e (the mean)
    lam_mean = 1.0 - np.exp(-1.0)
    exact = 2.0e-3 * 1e-6 * (200.0 - 2.0)
    got = irr.band_variance(lam_mean, **{k: v for k, v in opts.items() if k != "coefficients"})
    assert got == pytest.approx(exact, rel=1e-12)
    # the generated profiles carry it: the mean variance of 40 samples of 409.6 m within 5 % of the band's
    var = [np.var(irr.generate_profile(409.6, cfg.irregularity.dx_m, lam_mean, s, **opts)[1]) for s in range(40)]
    assert np.mean(var) == pytest.approx(exact, rel=0.05)
    # and a scenario's profile is that spectrum's, not Table 3's
    x, eta = irregularity(cfg, 306.18, lam_mean, 0)
    _, eta_t3 = irregularity(from_dict({"irregularity": {"wavelength_min_m": 2.0}}), 306.18, lam_mean, 0)
    assert not np.allclose(eta, eta_t3)
    target = irr.target_psd(np.array([0.01, 0.1]), lam_mean, opts)
    np.testing.assert_allclose(target, 2.0e-3 * 1e-6 / np.array([0.01, 0.1]) ** 2, rtol=1e-12)
