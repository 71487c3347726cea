"""Plausibility checks of a parameter set before any run: the masses against the stated axle load, the
springs' static deflections, the bogie geometry, the fastener spacing and the concrete's modulus.

The checks report, they do not refuse (a user may study an unusual vehicle on purpose); every command that
builds a model prints them, and :func:`vtdaf.model.params.from_dict` refuses only what cannot make sense.
"""

from __future__ import annotations

from dataclasses import dataclass

from vtdaf.model.params import GRAVITY_M_S2, ModelConfig

__all__ = ["PhysicalCheck", "static_wheel_load_N", "check_physical"]


@dataclass(frozen=True)
class PhysicalCheck:
    """One finding of :func:`check_physical`: ``level`` is 'warning' or 'note'."""

    level: str
    key: str
    message: str


def static_wheel_load_N(v) -> float:
    """Static load of one wheel of the car [N]: its whole weight shared over eight wheels."""
    total = v.car_body_mass_kg + 2 * v.bogie_mass_kg + 4 * v.wheelset_mass_kg
    return total * GRAVITY_M_S2 / 8.0


def check_physical(cfg: ModelConfig) -> list[PhysicalCheck]:
    """Plausibility checks of a parameter set, before any run.

    The checks report, they do not refuse: a user may study an unusual vehicle on purpose.
    """
    v = cfg.vehicle
    out: list[PhysicalCheck] = []
    p_wheel = static_wheel_load_N(v)
    axle = 2 * p_wheel
    if abs(axle - v.static_axle_load_N) > 0.01 * v.static_axle_load_N:
        out.append(PhysicalCheck("warning", "vehicle.static_axle_load_N",
                                 f"the masses give an axle load of {axle / 1e3:.1f} kN, the config states "
                                 f"{v.static_axle_load_N / 1e3:.1f} kN"))
    # Primary springs carry body and bogie frame, per axle box: (M_c + 2 M_t) g / 8.
    f_prim = (v.car_body_mass_kg + 2 * v.bogie_mass_kg) * GRAVITY_M_S2 / 8.0
    d_prim = f_prim / v.primary_stiffness_N_m
    if d_prim > 0.10:
        out.append(PhysicalCheck("warning", "vehicle.primary_stiffness_N_m",
                                 f"static primary deflection {d_prim * 100:.0f} cm under {f_prim / 1e3:.1f} kN per "
                                 f"axle box; high-speed primary springs deflect a few cm (the paper's printed "
                                 f"1.176e5 N/m looks a digit short; vtdaf's default is 1.176e6 N/m)"))
    f_sec = v.car_body_mass_kg * GRAVITY_M_S2 / 4.0
    d_sec = f_sec / v.secondary_stiffness_N_m
    out.append(PhysicalCheck("note", "vehicle.secondary_stiffness_N_m",
                             f"static secondary deflection {d_sec * 100:.0f} cm: air springs are height-levelled, "
                             f"so this is not a fault"))
    if v.wheelset_half_distance_m >= v.bogie_half_distance_m:
        out.append(PhysicalCheck("warning", "vehicle.wheelset_half_distance_m",
                                 "the wheelsets of the two bogies overlap"))
    fs = cfg.fastener
    if fs.spacing_m > 1.0 or fs.spacing_m < 0.3:
        out.append(PhysicalCheck("warning", "fastener.spacing_m", f"{fs.spacing_m} m is outside 0.3-1.0 m"))
    for sec in ("slab", "base"):
        e = getattr(cfg, sec).elastic_modulus_Pa
        if not 1.0e10 <= e <= 6.0e10:
            out.append(PhysicalCheck("warning", f"{sec}.elastic_modulus_Pa",
                                     f"{e:.3g} Pa is outside the 10-60 GPa of structural concrete"))
    return out
