"""Vehicles by name (vtdaf.model.vehicles) and the train section: each preset against its source, the layers
a preset replaces, the default config's hash kept, and bad inputs refused by name (exit status 2)."""

import subprocess
import sys
from pathlib import Path

import pytest

from vtdaf.config import parse_set
from vtdaf.model import vehicles
from vtdaf.model.params import SPEC, ConfigError, defaults, from_dict, merge_overrides, train_track
from vtdaf.model.physical_checks import check_physical
from vtdaf.config import load_config

ROOT = Path(__file__).resolve().parents[1]

#: ``from_dict().config_hash()``: vehicle.preset, vehicle.car_length_m and train left it as it was before they
#: existed (758b29715ec83554, the default run's Parquet metadata unchanged); the low-speed defaults of
#: solver.low_speed_explicit_dt_s and solver.low_speed_mass_scaling_Hz (2.3e-4 s, 600 Hz) changed it to this.
DEFAULT_HASH = "d14be241447ddaf1"

# Each preset's values as its source prints them (the conversions, where one is needed, written out).
SOURCES = {
    "crh380a_m2": {  # the paper, Table 1 (CRH380A motor car M2, 85 passengers)
        "car_body_mass_kg": 34934.0 + 8000.0,  # "34,934+8,000": body and live load
        "car_body_pitch_inertia_kg_m2": 1.7118e6,
        "bogie_mass_kg": 3300.0,
        "bogie_pitch_inertia_kg_m2": 1807.0,
        "wheelset_mass_kg": 1780.0,
        "primary_stiffness_N_m": 1.176e6,  # printed 1.176e5: read as a lost digit (vtdaf.model.params)
        "primary_damping_N_s_m": 1.0e4,
        "secondary_stiffness_N_m": 2.4e5,
        "secondary_damping_N_s_m": 2.0e4,
        "bogie_half_distance_m": 8.75,
        "wheelset_half_distance_m": 1.25,
        "static_axle_load_N": 138.9e3,  # printed in kN
        "wheel_radius_m": 0.43,
        "car_length_m": 25.0,  # zh-Wikipedia, CRH380A: intermediate car 25.0 m, head car 26.5 m, 203 m train
    },
    "crh2": {  # Wu & Yang (2003), Eng. Struct. 25(2):251-265, Shinkansen 300 car
        "car_body_mass_kg": 41750.0,
        "car_body_pitch_inertia_kg_m2": 2.08e6,
        "bogie_mass_kg": 3040.0,
        "bogie_pitch_inertia_kg_m2": 3930.0,
        "wheelset_mass_kg": 1780.0,
        "primary_stiffness_N_m": 1180e3,
        "primary_damping_N_s_m": 39.2e3,
        "secondary_stiffness_N_m": 530e3,
        "secondary_damping_N_s_m": 90.2e3,
        "bogie_half_distance_m": 17.5 / 2,
        "wheelset_half_distance_m": 2.5 / 2,  # also zh-Wikipedia, CRH2: wheelbase 2500 mm
        "static_axle_load_N": (41750.0 + 2 * 3040.0 + 4 * 1780.0) * 9.81 / 4,  # from the masses
        "wheel_radius_m": 0.86 / 2,  # assumed: 860 mm wheels, as the paper's CRH380A
        "car_length_m": 25.0,  # zh-Wikipedia, CRH2: intermediate car 25,000 mm, head car 25,700 mm
    },
    "crh3": {  # Goicolea (2014), AVE S-103 (Velaro E), coaches 2, 3, 6, 7; per axle box and air spring
        "car_body_mass_kg": 47800.0,
        "car_body_pitch_inertia_kg_m2": 1957888.0,
        "bogie_mass_kg": 3500.0,
        "bogie_pitch_inertia_kg_m2": 1715.0,
        "wheelset_mass_kg": 1800.0,
        "primary_stiffness_N_m": 1200e3,
        "primary_damping_N_s_m": 10e3,
        "secondary_stiffness_N_m": 350e3,
        "secondary_damping_N_s_m": 20e3,
        "bogie_half_distance_m": 17.375 / 2,
        "wheelset_half_distance_m": 2.5 / 2,
        "static_axle_load_N": (47800.0 + 2 * 3500.0 + 4 * 1800.0) * 9.81 / 4,  # from the masses
        "wheel_radius_m": 0.92 / 2,  # assumed: 920 mm Velaro wheels
        "car_length_m": 17.375 + 7.4,  # bogie centres plus two 3.7 m overhangs
    },
}


def test_registry():
    assert vehicles.vehicle_names() == ("crh380a_m2", "crh2", "crh3")
    assert vehicles.DEFAULT_VEHICLE == SPEC["vehicle"]["preset"].default == "crh380a_m2"
    assert set(vehicles.VEHICLE_KEYS) == set(SPEC["vehicle"]) - {"preset"}
    with pytest.raises(ValueError, match="unknown vehicle 'nope'; registered: crh380a_m2, crh2, crh3"):
        vehicles.get_vehicle("nope")


@pytest.mark.parametrize("name", sorted(SOURCES))
def test_preset_values_are_their_sources(name):
    preset = vehicles.get_vehicle(name)
    assert preset.name == name and preset.source and preset.notes
    assert set(preset.citations) == set(vehicles.VEHICLE_KEYS)
    for key, value in SOURCES[name].items():
        assert getattr(preset, key) == pytest.approx(value, rel=1e-12), key
    comp = preset.composition
    assert len(comp.cars) == 8 and comp.cars[0] == comp.cars[-1]
    assert comp.intermediate_car_length_m == pytest.approx(preset.car_length_m, abs=0.06)
    # Each is an intermediate car; the preset passes the physical checks without a warning.
    cfg = from_dict({"vehicle": {"preset": name}})
    assert not [c for c in check_physical(cfg) if c.level == "warning"]


def test_train_lengths_of_the_compositions():
    # zh-Wikipedia: CRH2A 201.4 m, CRH380A 203 m.
    assert vehicles.get_vehicle("crh2").composition.train_length_m == pytest.approx(201.4)
    assert vehicles.get_vehicle("crh380a_m2").composition.train_length_m == pytest.approx(203.0)


def test_default_preset_is_spec_defaults_bit_for_bit():
    preset = vehicles.get_vehicle("crh380a_m2").values()
    spec = {k: p.default for k, p in SPEC["vehicle"].items() if k != "preset"}
    assert preset == spec
    assert all(type(preset[k]) is type(spec[k]) for k in spec)


def test_default_hash_unchanged():
    cfg = from_dict()
    assert cfg.config_hash() == DEFAULT_HASH
    assert load_config(ROOT / "config.yaml").config_hash() == DEFAULT_HASH
    d = cfg.to_dict()
    assert "train" not in d and "preset" not in d["vehicle"] and "car_length_m" not in d["vehicle"]
    # Naming the default preset changes nothing.
    assert from_dict({"vehicle": {"preset": "crh380a_m2"}}).config_hash() == DEFAULT_HASH


def test_preset_layers():
    crh2 = vehicles.get_vehicle("crh2")
    cfg = load_config(ROOT / "config.yaml", overrides={"vehicle": {"preset": "crh2"}})
    assert cfg.vehicle.preset == "crh2"
    assert {k: getattr(cfg.vehicle, k) for k in vehicles.VEHICLE_KEYS} == crh2.values()
    # A single key beside the preset in the same layer, in either order, overrides it.
    for layer in ({"preset": "crh2", "wheel_radius_m": 0.44}, {"wheel_radius_m": 0.44, "preset": "crh2"}):
        cfg = load_config(ROOT / "config.yaml", overrides={"vehicle": layer})
        assert cfg.vehicle.wheel_radius_m == 0.44 and cfg.vehicle.bogie_mass_kg == crh2.bogie_mass_kg
    # A preset replaces an earlier layer's single keys; a later layer's keys override the preset.
    earlier = merge_overrides(defaults(), {"vehicle": {"bogie_mass_kg": 9999.0}})
    assert merge_overrides(earlier, {"vehicle": {"preset": "crh3"}})["vehicle"]["bogie_mass_kg"] == 3500.0
    later = merge_overrides(merge_overrides(defaults(), {"vehicle": {"preset": "crh3"}}),
                            {"vehicle": {"bogie_mass_kg": 9999.0}})
    assert from_dict(later).vehicle.bogie_mass_kg == 9999.0 and from_dict(later).vehicle.preset == "crh3"
    # from_dict and --set name it the same way.
    assert from_dict({"vehicle": {"preset": "crh2"}}).vehicle.car_body_mass_kg == crh2.car_body_mass_kg
    cfg = load_config(ROOT / "config.yaml", overrides=parse_set(["vehicle.preset=crh2"]))
    assert cfg.vehicle.secondary_stiffness_N_m == crh2.secondary_stiffness_N_m


def test_overlay_file_names_a_preset(tmp_path):
    # An overlay as snakemake --configfile would merge it: config.yaml sets no single vehicle key actively.
    overlay = tmp_path / "crh3.yaml"
    overlay.write_text("vehicle:\n  preset: crh3\n")
    cfg = load_config(ROOT / "config.yaml", overlays=[overlay])
    assert cfg.vehicle.car_body_mass_kg == 47800.0


def test_round_trip_with_a_preset_and_a_train():
    n_slabs, start = train_track({"vehicle": {"preset": "crh2"}}, 3)
    cfg = from_dict({"vehicle": {"preset": "crh2", "car_length_m": 25.0}, "train": {"cars": 3},
                     "track": {"n_slabs": n_slabs}, "solver": {"start_offset_m": start}})
    d = cfg.to_dict()
    assert d["train"] == {"cars": 3} and d["vehicle"]["preset"] == "crh2" and d["vehicle"]["car_length_m"] == 25.0
    assert from_dict(d) == cfg and from_dict(d).config_hash() == cfg.config_hash()
    # A car length at the default value beside another preset is written, so that it reads back.
    cfg = from_dict({"vehicle": {"preset": "crh3", "car_length_m": 25.0}})
    assert from_dict(cfg.to_dict()).vehicle.car_length_m == 25.0


@pytest.mark.parametrize("override, fragment", [
    ({"vehicle": {"preset": "nope"}}, "vehicle.preset: got 'nope'; allowed: crh380a_m2, crh2, crh3"),
    ({"train": {"cars": 0}}, "train.cars: got 0; allowed: >= 1"),
    ({"train": {"cars": 1.5}}, "train.cars: got 1.5; expected a whole number"),
    ({"train": {"cars": 8}}, "train.cars = 8"),
    ({"train": {"cars": 2}, "track": {"n_slabs": 117}, "solver": {"start_offset_m": 221.695},
      "vehicle": {"car_length_m": 15.0}}, "vehicle.car_length_m = 15 m; allowed with train.cars = 2"),
])
def test_bad_inputs_name_the_key(override, fragment):
    with pytest.raises(ConfigError) as err:
        from_dict(override)
    assert fragment in str(err.value)


def test_a_train_the_track_cannot_hold_says_what_would():
    with pytest.raises(ConfigError) as err:
        from_dict({"vehicle": {"preset": "crh2"}, "train": {"cars": 8}})
    msg = str(err.value)
    for part in ("train.cars = 8", "track.n_slabs = 54", "solver.start_offset_m = 43.09 m",
                 "track.n_slabs = 117", "solver.start_offset_m = 221.695 m centring the run"):
        assert part in msg, msg


def test_train_track_for_eight_crh2_cars():
    values = {"vehicle": {"preset": "crh2"}}
    n_slabs, start = train_track(values, 8)
    length = n_slabs * SPEC["slab"]["pitch_m"].default
    assert 640.0 <= length <= 700.0 and n_slabs % SPEC["track"]["slabs_per_base"].default == 0
    train = {**values, "train": {"cars": 8}}
    cfg = from_dict({**train, "track": {"n_slabs": n_slabs}, "solver": {"start_offset_m": start}})
    assert cfg.track_length_m == pytest.approx(length)
    # The run is centred and keeps the single car's margins: 23.09 m behind the last wheelset, 43.09 m ahead.
    behind = 7 * 25.0
    assert start - behind - 20.0 >= 23.09 - 1e-9 and length - start - 220.0 - behind >= 43.09 - 1e-9
    assert start == pytest.approx((length - 220.0) / 2)
    with pytest.raises(ConfigError):  # one slab fewer
        from_dict({**train, "track": {"n_slabs": n_slabs - 1}, "solver": {"start_offset_m": start}})
    # The single car: the paper's track and start.
    assert train_track(None, 1) == (54, pytest.approx(43.09))


@pytest.mark.parametrize("setting, fragment", [
    ("vehicle.preset=nope", "vehicle.preset"),
    ("train.cars=0", "train.cars"),
    ("train.cars=1.5", "train.cars"),
    ("train.cars=8", "train.cars = 8"),
])
def test_cli_refuses_with_exit_2(tmp_path, setting, fragment):
    r = subprocess.run([sys.executable, "-m", "vtdaf", "scenario", "--speed", "300", "--lam", "0.632",
                        "--set", setting, "--out", "out"], capture_output=True, text=True, cwd=tmp_path)
    assert r.returncode == 2
    errors = [line for line in r.stderr.splitlines() if "error" in line]
    assert len(errors) == 1 and fragment in errors[0], r.stderr
    assert "Traceback" not in r.stderr and not (tmp_path / "out").exists()


def test_the_reading_names_another_preset_not_its_keys():
    """A run's reading line names the vehicle preset, not its values as readings of Table 1."""
    from vtdaf.config import reading_summary

    assert reading_summary(from_dict()).endswith("; default reading")
    line = reading_summary(from_dict({"vehicle": {"preset": "crh2"}}))
    assert "vehicle crh2" in line and "primary_stiffness" not in line
    # a single key read otherwise on the paper's car is still named
    assert "vehicle.primary_stiffness_N_m=117600.0" in reading_summary(from_dict({"vehicle": {"primary_stiffness_N_m": 1.176e5}}))
