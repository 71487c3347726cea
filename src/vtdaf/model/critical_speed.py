"""Critical speed of the modelled track: the speed at which a moving load resonates with the track's waves.

An infinite Euler–Bernoulli beam (bending stiffness EI, mass m per metre) on a Winkler foundation (k per
metre) carries bending waves of phase velocity c(κ) = √((EI κ⁴ + k) / (m κ²)); its minimum,

    v_cr = (4 k EI / m²)^(1/4),                                                     (Kenney 1954)

is the speed at which the steady response of an undamped beam to a constant moving load grows without
bound [Kenney1954; Fryba1999, ch. 4].  The model's track has two such levels:

* ``rail``: the rail on the fastener layer (k = K_p / l_s), the slab held fixed;
* ``track``: rail, slab and base (the one-rail share) as one laminated beam on the subgrade, the
  fastener and SCC layers taken as rigid (the whole-track view of paper Eq. 9).

The lower of the two is the track's critical speed.  Both come from the model's own parameters; the
Winkler subgrade of the paper carries no shear waves, so on soft ground the critical speed set by the
soil's Rayleigh-wave speed can be far lower and must be checked separately (the model cannot show it).

Designers keep train speed below a fraction of the critical speed; 0.7 is the usual limit for the
Rayleigh-wave critical speed [TRR2476], and :data:`WARNING_FRACTION` uses it.

[Kenney1954] J. T. Kenney, Steady-state vibrations of beam on elastic foundation for moving load,
    J. Appl. Mech. 21 (1954) 359–364.

[Fryba1999] L. Frýba, Vibration of Solids and Structures under Moving Loads, 3rd ed., Thomas Telford 1999.

[TRR2476] Use of conventional site investigation parameters to calculate critical velocity of trains
    from Rayleigh waves, Transportation Research Record 2476 (2015) 32–36.
"""

from __future__ import annotations

from dataclasses import dataclass

from vtdaf.model.params import ModelConfig

#: Fraction of the critical speed above which a design speed is flagged [-] (see the module docstring).
WARNING_FRACTION = 0.7

KMH_PER_M_S = 3.6


def beam_on_winkler_critical_speed(k_N_m2: float, ei_N_m2: float, m_kg_m: float) -> float:
    """Critical speed v_cr = (4 k EI / m²)^(1/4) of an infinite beam on a Winkler foundation [m/s].

    Parameters
    ----------
    k_N_m2 : float
        Foundation stiffness per metre of beam [N/m²], > 0.
    ei_N_m2 : float
        Bending stiffness [N m²], > 0.
    m_kg_m : float
        Mass per metre [kg/m], > 0.
    """
    for name, value in (("k_N_m2", k_N_m2), ("ei_N_m2", ei_N_m2), ("m_kg_m", m_kg_m)):
        if not value > 0:
            raise ValueError(f"{name} must be > 0, got {value!r}")
    return (4.0 * k_N_m2 * ei_N_m2 / m_kg_m**2) ** 0.25


@dataclass(frozen=True)
class TrackCriticalSpeed:
    """Critical speeds of the two levels of the modelled track [km/h] and the governing one."""

    rail_kmh: float
    track_kmh: float

    @property
    def governing(self) -> str:
        return "rail" if self.rail_kmh < self.track_kmh else "track"

    @property
    def kmh(self) -> float:
        return min(self.rail_kmh, self.track_kmh)


def track_critical_speed(cfg: ModelConfig) -> TrackCriticalSpeed:
    """Critical speeds of the configured track (per rail, as the model carries it)."""
    from vtdaf.model.track import per_rail_beams

    beams = per_rail_beams(cfg)
    r = cfg.rail
    ei_rail = r.elastic_modulus_Pa * r.second_moment_m4
    v_rail = beam_on_winkler_critical_speed(cfg.fastener.stiffness_N_m / cfg.fastener.spacing_m, ei_rail,
                                            r.mass_per_length_kg_m)
    # Laminated beam without composite action: the bending stiffnesses add (as paper Eq. 9 does).
    v_track = beam_on_winkler_critical_speed(
        cfg.subgrade.stiffness_N_m2 * beams.layer_factor,
        ei_rail + beams.slab_ei_N_m2 + beams.base_ei_N_m2,
        r.mass_per_length_kg_m + beams.slab_mass_kg_m + beams.base_mass_kg_m,
    )
    return TrackCriticalSpeed(rail_kmh=v_rail * KMH_PER_M_S, track_kmh=v_track * KMH_PER_M_S)
