"""Parameters: defaults follow the paper, bad values are refused by name, physical checks report."""

from pathlib import Path

import pytest

from vtdaf.model.params import ConfigError, from_dict
from vtdaf.model.physical_checks import check_physical, static_wheel_load_N
from vtdaf.config import load_config

ROOT = Path(__file__).resolve().parents[1]


def test_config_yaml_equals_declared_defaults():
    # config.yaml is generated from params.SPEC; the two must never drift apart.
    assert load_config(ROOT / "config.yaml").to_dict() == from_dict().to_dict()


def test_static_wheel_load_matches_table1_axle_load():
    cfg = from_dict()
    p = static_wheel_load_N(cfg.vehicle)
    # (42934 + 2 x 3300 + 4 x 1780) kg x 9.81 / 8 = 69.47 kN; Table 1's axle load 138.9 kN / 2 = 69.45 kN.
    assert p == pytest.approx(56654 * 9.81 / 8, rel=1e-12)
    assert 2 * p == pytest.approx(138.9e3, rel=1e-3)


def test_track_layout_defaults():
    cfg = from_dict()
    assert cfg.track_length_m == pytest.approx(306.18)
    assert cfg.track.n_slabs * cfg.track.fasteners_per_slab == 486


@pytest.mark.parametrize("override, fragment", [
    ({"rail": {"mass_per_lenght_kg_m": 60}}, "unknown config key rail.mass_per_lenght_kg_m"),
    ({"railz": {}}, "unknown config section 'railz'"),
    ({"fastener": {"stiffness_N_m": -1.0}}, "fastener.stiffness_N_m: got -1.0; allowed: > 0"),
    ({"subgrade": {"stiffness_N_m2": "soft"}}, "subgrade.stiffness_N_m2: got 'soft'; expected a number"),
    ({"daf": {"reference": "5kmh"}}, "daf.reference: got '5kmh'; allowed: quasi_static, run_5kmh"),
    ({"solver": {"rail_modes": 600}}, "solver.rail_modes = 600; allowed: <= the number of fasteners (486)"),
    ({"slab": {"length_m": 6.0}}, "slab.length_m = 6.0 exceeds slab.pitch_m"),
    ({"fastener": {"spacing_m": 0.6}}, "must equal slab.pitch_m"),
    ({"solver": {"dt_s": float("nan")}}, "solver.dt_s: got nan; expected a finite number"),
])
def test_bad_values_name_the_key(override, fragment):
    with pytest.raises(ConfigError) as err:
        from_dict(override)
    assert fragment in str(err.value)


def test_printed_primary_stiffness_is_flagged():
    cfg = from_dict({"vehicle": {"primary_stiffness_N_m": 1.176e5}})
    found = [c for c in check_physical(cfg) if c.key == "vehicle.primary_stiffness_N_m"]
    assert len(found) == 1 and found[0].level == "warning"
    # (42934 + 6600) kg x 9.81 / 8 per axle box over 1.176e5 N/m: 0.52 m
    assert "52 cm" in found[0].message
    assert not [c for c in check_physical(from_dict()) if c.level == "warning"]


def test_config_hash_changes_with_a_value():
    a = from_dict().config_hash()
    b = from_dict({"subgrade": {"stiffness_N_m2": 1.8e8}}).config_hash()
    assert a != b and len(a) == 16 and a == from_dict().config_hash()


def test_active_window_changes_peaks_negligibly():
    """Integrating only the slabs and bases within solver.active_window_m of the car leaves the peak subgrade
    stresses as they are with the whole substructure integrated (to 1e-4; measured 3e-5 at 40 m)."""
    import numpy as np

    from vtdaf.model.scenario import irregularity
    from vtdaf.model.simulate import build_model, run_dynamic

    peaks = {}
    for w in (0.0, 40.0):
        cfg = from_dict({"track": {"n_slabs": 18}, "solver": {"active_window_m": w, "run_length_m": 60.0,
                                                              "start_offset_m": 25.0}})
        m = build_model(cfg)
        _, eta = irregularity(cfg, m.track.length_m, 0.99, 0)
        r = run_dynamic(m, 400, eta, cfg.irregularity.dx_m)
        idx = m.daf_fasteners()
        peaks[w] = np.concatenate([r.peak_front_Pa[idx], r.peak_rear_Pa[idx]])
    assert peaks[0.0].size > 50
    assert np.max(np.abs(peaks[40.0] / peaks[0.0] - 1)) < 1e-4
