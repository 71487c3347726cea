"""Vehicles by name: a registry of the cars a study may run, so that another train is one config value
(``vehicle.preset``) instead of thirteen.

A preset holds a value for every key of the config section ``vehicle`` (:data:`vtdaf.model.params.SPEC`) and
``car_length_m``, the source of each value, what was assumed where a value is not published, and the
train's composition.  The conventions are the model's: the car body mass is the whole body (the one-rail
model carries half of it), primary stiffness and damping are per axle box, secondary ones per air spring
(one per bogie side), and ``static_axle_load_N`` is the masses' weight over four axles, as
:func:`vtdaf.model.physical_checks.check_physical` checks.

Setting ``vehicle.preset`` in a config layer replaces the vehicle section of the layers before it with the
preset's values; single ``vehicle`` keys of the same or a later layer override the preset
(:func:`vtdaf.model.params.merge_overrides`).

To add one::

    @register_vehicle("my_car")
    def my_car() -> VehiclePreset:
        \"\"\"The motor car of my train.\"\"\"
        return VehiclePreset(name="my_car", car_body_mass_kg=..., ..., citations={...}, source="...",
                             notes="...", composition=Composition(...))

and set ``vehicle.preset: my_car`` in config.yaml.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Callable

from vtdaf import paper

__all__ = ["VEHICLE_KEYS", "Composition", "VehiclePreset", "VEHICLES", "DEFAULT_VEHICLE", "register_vehicle",
           "get_vehicle", "vehicle_names"]

GRAVITY_M_S2 = 9.81  # as vtdaf.model.params, which imports this module

#: The values a preset sets: the keys of config section ``vehicle`` but ``preset`` itself.
VEHICLE_KEYS = ("car_body_mass_kg", "car_body_pitch_inertia_kg_m2", "bogie_mass_kg", "bogie_pitch_inertia_kg_m2",
                "wheelset_mass_kg", "primary_stiffness_N_m", "primary_damping_N_s_m", "secondary_stiffness_N_m",
                "secondary_damping_N_s_m", "bogie_half_distance_m", "wheelset_half_distance_m",
                "static_axle_load_N", "wheel_radius_m", "car_length_m")


@dataclass(frozen=True)
class Composition:
    """The train a car runs in.

    Attributes
    ----------
    cars : tuple of str
        Car kinds from the leading end, e.g. ``("Tc", "M", "M", "Tp", "T", "Mp", "M", "Tc")``.
    letters : str
        What the letters mean.
    head_car_length_m : float
        Length of an end car over its coupler [m].
    intermediate_car_length_m : float
        Length of an intermediate car over couplers [m].
    source : str
        Where the composition and lengths come from.
    """

    cars: tuple[str, ...]
    letters: str
    head_car_length_m: float
    intermediate_car_length_m: float
    source: str = ""

    @property
    def train_length_m(self) -> float:
        """Length of the train over its end couplers [m]."""
        return 2 * self.head_car_length_m + (len(self.cars) - 2) * self.intermediate_car_length_m


#: The letters of the Chinese EMU compositions below.
_LETTERS = "T trailer, M motor car; c with a driving cab, p carrying a pantograph"


@dataclass(frozen=True)
class VehiclePreset:
    """One car's values for config section ``vehicle`` (units in the key names, as there), with the source
    of each (``citations``: key -> short source), the preset's ``source``, ``notes`` on what was assumed and
    why this source among others, and the train's ``composition``."""

    name: str
    car_body_mass_kg: float
    car_body_pitch_inertia_kg_m2: float
    bogie_mass_kg: float
    bogie_pitch_inertia_kg_m2: float
    wheelset_mass_kg: float
    primary_stiffness_N_m: float
    primary_damping_N_s_m: float
    secondary_stiffness_N_m: float
    secondary_damping_N_s_m: float
    bogie_half_distance_m: float
    wheelset_half_distance_m: float
    static_axle_load_N: float
    wheel_radius_m: float
    car_length_m: float
    citations: dict = field(compare=False)
    source: str = ""
    notes: str = ""
    composition: Composition | None = None

    def __post_init__(self):
        missing = [k for k in VEHICLE_KEYS if k not in self.citations]
        if missing:
            raise ValueError(f"vehicle preset {self.name!r} cites no source for {', '.join(missing)}")

    def values(self) -> dict[str, float]:
        """The preset's config values, key -> value (:data:`VEHICLE_KEYS`)."""
        return {k: getattr(self, k) for k in VEHICLE_KEYS}


def axle_load_from_masses_N(car_body_mass_kg: float, bogie_mass_kg: float, wheelset_mass_kg: float) -> float:
    """The car's weight over its four axles [N], what :func:`vtdaf.model.physical_checks.check_physical` compares
    ``static_axle_load_N`` with."""
    return (car_body_mass_kg + 2 * bogie_mass_kg + 4 * wheelset_mass_kg) * GRAVITY_M_S2 / 4.0


#: Registered vehicles: name -> function returning the :class:`VehiclePreset`.
VEHICLES: dict[str, Callable[[], VehiclePreset]] = {}


def register_vehicle(name: str):
    """Decorator: register a function returning a :class:`VehiclePreset` under ``name``."""
    def wrap(fn):
        if name in VEHICLES:
            raise ValueError(f"a vehicle named {name!r} is registered already")
        VEHICLES[name] = fn
        return fn
    return wrap


def vehicle_names() -> tuple[str, ...]:
    """The names ``vehicle.preset`` accepts."""
    return tuple(VEHICLES)


def get_vehicle(name: str) -> VehiclePreset:
    """The vehicle registered as ``name``; ValueError naming the registered ones otherwise."""
    if name not in VEHICLES:
        raise ValueError(f"unknown vehicle {name!r}; registered: {', '.join(VEHICLES)}")
    return VEHICLES[name]()


_T1 = paper.TABLE1_VEHICLE
_WIKI_380A = "zh-Wikipedia, 和谐号CRH380A型电力动车组 (technical data)"
_WIKI_CRH2 = "zh-Wikipedia, 和谐号CRH2型电力动车组 (infobox)"
_WIKI_CRH3 = "zh-Wikipedia, 和谐号CRH3型电力动车组 (composition)"


@register_vehicle("crh380a_m2")
def crh380a_m2() -> VehiclePreset:
    """CRH380A motor car M2 with 85 passengers: the paper's Table 1 (the defaults of config section vehicle)."""
    table1 = {k: "the paper, Table 1" for k in VEHICLE_KEYS}
    table1["car_body_mass_kg"] = "the paper, Table 1: 34 934 kg body + 8 000 kg live load"
    table1["primary_stiffness_N_m"] = ("the paper, Table 1 prints 1.176e5; read as 1.176e6 "
                                       "(vtdaf.model.params, a lost digit)")
    table1["car_length_m"] = f"{_WIKI_380A}: intermediate car 25.0 m (2 x 26.5 + 6 x 25.0 = 203 m)"
    return VehiclePreset(
        name="crh380a_m2",
        car_body_mass_kg=_T1["car_body_mass_kg"] + _T1["live_load_kg"],
        car_body_pitch_inertia_kg_m2=_T1["car_body_pitch_inertia_kg_m2"],
        bogie_mass_kg=_T1["bogie_mass_kg"],
        bogie_pitch_inertia_kg_m2=_T1["bogie_pitch_inertia_kg_m2"],
        wheelset_mass_kg=_T1["wheelset_mass_kg"],
        # Table 1's 1.176e5 N/m would sag 0.52 m under an axle box's load: a lost digit (see the key's
        # declaration in vtdaf.model.params, where the printed value stays as SPEC's ``paper``).
        primary_stiffness_N_m=1.176e6,
        primary_damping_N_s_m=_T1["primary_damping_N_s_m"],
        secondary_stiffness_N_m=_T1["secondary_stiffness_N_m"],
        secondary_damping_N_s_m=_T1["secondary_damping_N_s_m"],
        bogie_half_distance_m=_T1["bogie_half_distance_m"],
        wheelset_half_distance_m=_T1["wheelset_half_distance_m"],
        static_axle_load_N=_T1["static_axle_load_N"],
        wheel_radius_m=_T1["wheel_radius_m"],
        car_length_m=25.0,
        citations=table1,
        source="the paper, Table 1 (CRH380A motor car M2, 85 passengers)",
        notes="The paper's car; its primary stiffness read as 1.176e6 N/m per axle box, not the printed "
              "1.176e5 (a 0.52 m static deflection).  M2 is an intermediate car: 25.0 m over couplers.",
        composition=Composition(cars=("Tc", "M", "M", "Mp", "M", "Mp", "M", "Tc"), letters=_LETTERS,
                                head_car_length_m=26.5, intermediate_car_length_m=25.0, source=_WIKI_380A),
    )


# Neither CRH2 nor CRH3 has a vertical-model parameter table under its own name in a source we could read;
# each preset takes the published set of the car it was built from, with the Chinese train's geometry.
_WU_YANG = "Wu & Yang (2003), Eng. Struct. 25(2):251-265, Shinkansen 300 car"
_GOICOLEA = "Goicolea (2014), AVE S-103 (Velaro E) simplified description, UPM, coaches 2, 3, 6, 7"


@register_vehicle("crh2")
def crh2() -> VehiclePreset:
    """CRH2A intermediate car (E2-1000 Shinkansen family): the Shinkansen car set of Wu & Yang (2003)."""
    masses = dict(car_body_mass_kg=41750.0, bogie_mass_kg=3040.0, wheelset_mass_kg=1780.0)
    cite = {k: _WU_YANG for k in VEHICLE_KEYS}
    cite.update(
        bogie_half_distance_m=f"{_WU_YANG}: 17.5 m between bogie centres, the E2/CRH2 value",
        wheelset_half_distance_m=f"{_WIKI_CRH2}: wheelbase 2500 mm; {_WU_YANG}: 2.5 m",
        static_axle_load_N="from the masses, (M_c + 2 M_t + 4 M_w) g / 4 = 13.7 t; CRH2A axle load <= 14 t",
        wheel_radius_m="assumed: 860 mm new wheel of the CRH2 family, as the paper's CRH380A (0.43 m)",
        car_length_m=f"{_WIKI_CRH2}: intermediate car 25 000 mm",
    )
    return VehiclePreset(
        name="crh2", **masses,
        car_body_pitch_inertia_kg_m2=2.08e6, bogie_pitch_inertia_kg_m2=3930.0,
        primary_stiffness_N_m=1.18e6, primary_damping_N_s_m=3.92e4,
        secondary_stiffness_N_m=5.3e5, secondary_damping_N_s_m=9.02e4,
        bogie_half_distance_m=8.75, wheelset_half_distance_m=1.25,
        static_axle_load_N=axle_load_from_masses_N(**masses),
        wheel_radius_m=0.43, car_length_m=25.0,
        citations=cite,
        source=f"{_WU_YANG} (the CRH2's Shinkansen family); geometry from {_WIKI_CRH2}",
        notes="No CRH2 table was found; CRH2 is built from the E2-1000 Shinkansen, and Wu & Yang's "
              "Shinkansen car has its 17.5 m / 25 m geometry.  Their planar model does not say whether a "
              "suspension value is per axle box or per wheelset; they are read per axle box and per air "
              "spring: per wheelset, halved, the primary spring would deflect 9.9 cm, where the family's "
              "CRH380A has 1.176 MN/m per axle box (5 cm).  Loaded or tare is not stated; the axle load "
              "follows from the masses (13.7 t, within the CRH2A's 14 t).  Wheel radius assumed 0.43 m.",
        composition=Composition(cars=("Tc", "M", "M", "Tp", "T", "Mp", "M", "Tc"), letters=_LETTERS,
                                head_car_length_m=25.7, intermediate_car_length_m=25.0,
                                source=f"{_WIKI_CRH2} (CRH2A, 4M4T, 201.4 m)"),
    )


@register_vehicle("crh3")
def crh3() -> VehiclePreset:
    """CRH3C intermediate car (Siemens Velaro CN): the Velaro E intermediate coach of Goicolea (2014)."""
    masses = dict(car_body_mass_kg=47800.0, bogie_mass_kg=3500.0, wheelset_mass_kg=1800.0)
    cite = {k: f"{_GOICOLEA} (per axle box / air spring, the 3D model's values)" for k in VEHICLE_KEYS}
    cite.update({k: _GOICOLEA for k in ("car_body_mass_kg", "car_body_pitch_inertia_kg_m2", "bogie_mass_kg",
                                        "bogie_pitch_inertia_kg_m2", "wheelset_mass_kg")})
    cite.update(
        bogie_half_distance_m=f"{_GOICOLEA}: 17.375 m between bogie centres",
        wheelset_half_distance_m=f"{_GOICOLEA}: bogie wheelbase 2.5 m",
        static_axle_load_N="from the masses, (M_c + 2 M_t + 4 M_w) g / 4 = 15.5 t; CRH3C axle load <= 17 t",
        wheel_radius_m="assumed: 920 mm new wheel of the Velaro (0.46 m); not in the source",
        car_length_m=f"{_GOICOLEA}: 17.375 m + 2 x 3.7 m overhangs = 24.775 m",
    )
    return VehiclePreset(
        name="crh3", **masses,
        car_body_pitch_inertia_kg_m2=1.957888e6, bogie_pitch_inertia_kg_m2=1715.0,
        primary_stiffness_N_m=1.2e6, primary_damping_N_s_m=1.0e4,
        secondary_stiffness_N_m=3.5e5, secondary_damping_N_s_m=2.0e4,
        bogie_half_distance_m=8.6875, wheelset_half_distance_m=1.25,
        static_axle_load_N=axle_load_from_masses_N(**masses),
        wheel_radius_m=0.46, car_length_m=24.775,
        citations=cite,
        source=f"{_GOICOLEA} (the Velaro, of which CRH3C is the Chinese version); composition from {_WIKI_CRH3}",
        notes="No CRH3 table was found; CRH3C is the Velaro CN, and Goicolea's Velaro E set is the published "
              "one of that platform, per axle box and per air spring as this model wants (the 'CRH3-geometry' "
              "tables of the Chinese literature do not say per what, and one prints 9 MN/m).  The CRH3C body "
              "is 0.3 m wider than the Velaro E's, so its mass may differ; loaded or tare is not stated; the "
              "axle load follows from the masses (15.5 t, within the CRH3C's 17 t).  Wheel radius assumed "
              "0.46 m (920 mm wheels).  Car lengths are the Velaro E's (CRH3C's differ by about 5 cm).",
        composition=Composition(cars=("Mc", "Tp", "M", "T", "T", "M", "Tp", "Mc"), letters=_LETTERS,
                                head_car_length_m=25.835, intermediate_car_length_m=24.775,
                                source=f"{_WIKI_CRH3} (CRH3C, 4M4T); lengths: {_GOICOLEA}"),
    )


#: The paper's car, the default of ``vehicle.preset``.
DEFAULT_VEHICLE = "crh380a_m2"
