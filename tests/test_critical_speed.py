"""Critical speed of a beam on a Winkler foundation, checked against the dispersion relation."""

import numpy as np
import pytest

from vtdaf.model import critical_speed as cs
from vtdaf.model.params import from_dict


def _min_phase_velocity(k, ei, m):
    # Bending waves exp(i(κx − ωt)) on the beam: m ω² = EI κ⁴ + k, phase velocity ω/κ; minimum over κ.
    kappa = np.logspace(-4, 3, 200001)
    c = np.sqrt((ei * kappa**4 + k) / (m * kappa**2))
    return c.min()


@pytest.mark.parametrize("k, ei, m", [(6.0e7, 6.6e6, 60.6), (1.7e8, 2.2e8, 2200.0), (1.0e6, 1.0e5, 10.0)])
def test_closed_form_is_the_minimum_phase_velocity(k, ei, m):
    assert cs.beam_on_winkler_critical_speed(k, ei, m) == pytest.approx(_min_phase_velocity(k, ei, m), rel=1e-6)


def test_track_levels_and_governing():
    cfg = from_dict()
    got = cs.track_critical_speed(cfg)
    r, f = cfg.rail, cfg.fastener
    rail = (4 * f.stiffness_N_m / f.spacing_m * r.elastic_modulus_Pa * r.second_moment_m4
            / r.mass_per_length_kg_m**2) ** 0.25 * 3.6
    assert got.rail_kmh == pytest.approx(rail, rel=1e-12)
    assert got.kmh == min(got.rail_kmh, got.track_kmh) and got.governing == "track"
    # Halving the subgrade (whole-track reading) lowers the track level by 2^(1/4).
    whole = cs.track_critical_speed(from_dict({"track": {"layer_values": "whole_track"}}))
    assert got.track_kmh / whole.track_kmh == pytest.approx(2 ** 0.25, rel=1e-12)


def test_bad_values():
    with pytest.raises(ValueError, match="k_N_m2 must be > 0"):
        cs.beam_on_winkler_critical_speed(0.0, 1.0, 1.0)
