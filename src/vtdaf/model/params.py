"""Model parameters: one declarative table, typed objects and their validation.

Every physical value of the paper's Tables 1-3 is declared once in :data:`SPEC` with its unit, its allowed
range, the value the paper prints and, where that differs, the default we use and why.  ``config.yaml`` (and
the JSON schema of the workflow, generated from the same table) hold the user's values; this module turns them
into frozen dataclasses and refuses anything it cannot make sense of with one line naming the key.  The
vehicle section's defaults are the paper's car, the ``crh380a_m2`` preset of :mod:`vtdaf.model.vehicles`;
``vehicle.preset`` names another (:func:`merge_overrides` says how it layers).

Sources for values the paper does not give are written beside each entry:

* [Zhai2020] W. Zhai, *Vehicle-Track Coupled Dynamics: Theory and Applications*, Springer 2020
  (the model of the paper, its refs. [29, 31]).
* [GB50010] GB 50010-2010, Code for design of concrete structures, Table 4.1.5 (elastic moduli of concrete).
* [TB3352] TB/T 3352-2014, PSD of ballastless track irregularities of high-speed railway (paper Table 3).
"""

from __future__ import annotations

import copy
import hashlib
import json
import math
from dataclasses import dataclass, fields
from types import SimpleNamespace
from typing import Any, Callable

from vtdaf import paper
from vtdaf.model.spectra import DEFAULT_SPECTRUM, spectrum_names
from vtdaf.model.vehicles import DEFAULT_VEHICLE, VEHICLE_KEYS, get_vehicle, vehicle_names

_T1, _T2 = paper.TABLE1_VEHICLE, paper.TABLE2_TRACK
# The vehicle section's defaults are the default preset's values (vtdaf.model.vehicles): one source.
_V = get_vehicle(DEFAULT_VEHICLE)

GRAVITY_M_S2 = 9.81
#: Longest irregularity period the generator is asked for [m]: 100 km at 0.025 m is 4 million samples.
MAX_GENERATION_LENGTH_M = 1.0e5


class ConfigError(ValueError):
    """A configuration value or key that vtdaf cannot use; the message names it and what is allowed."""


@dataclass(frozen=True)
class Param:
    """Declaration of one configuration value."""

    default: Any
    unit: str
    description: str
    minimum: float | None = None
    maximum: float | None = None
    exclusive_minimum: bool = False
    exclusive_maximum: bool = False
    choices: tuple | Callable[[], tuple] | None = None
    kind: type = float
    paper: Any = None  # the value printed in the paper, where it differs from the default
    # Keys added after the stored format, written by ModelConfig.to_dict only when they depart from the
    # default, so that older configs (and the Parquet metadata that holds them) keep their hash.
    omit_at_default: bool = False

    def allowed(self) -> tuple | None:
        """The allowed values: ``choices``, or what it returns when it is a function (a registry's names)."""
        return self.choices() if callable(self.choices) else self.choices


def _pos(default, unit, description, **kw):
    """A strictly positive real value."""
    return Param(default, unit, description, minimum=0.0, exclusive_minimum=True, **kw)


def _nonneg(default, unit, description, **kw):
    return Param(default, unit, description, minimum=0.0, **kw)


# The paper's case. Section -> key -> declaration.  Key names carry their SI unit.
SPEC: dict[str, dict[str, Param]] = {
    "vehicle": {  # paper Table 1: CRH380A motor car M2 with 85 passengers (8 t); other cars by vehicle.preset
        "preset": Param(DEFAULT_VEHICLE, "-", "Vehicle by name (vtdaf.model.vehicles; crh380a_m2: paper Table 1); "
                        "sets every other key of this section, which a key of the same or a later layer overrides",
                        choices=vehicle_names, kind=str, omit_at_default=True),
        "car_body_mass_kg": _pos(_V.car_body_mass_kg, "kg", "Car body mass including 8 t live load (Table 1 M_c)"),
        "car_body_pitch_inertia_kg_m2": _pos(_V.car_body_pitch_inertia_kg_m2, "kg m2", "Car body pitch moment of inertia (Table 1 J_c)"),
        "bogie_mass_kg": _pos(_V.bogie_mass_kg, "kg", "Bogie frame mass (Table 1 M_t)"),
        "bogie_pitch_inertia_kg_m2": _pos(_V.bogie_pitch_inertia_kg_m2, "kg m2", "Bogie pitch moment of inertia (Table 1 J_t)"),
        "wheelset_mass_kg": _pos(_V.wheelset_mass_kg, "kg", "Wheelset mass (Table 1 M_w)"),
        # Table 1 prints 1.176e5 N/m. Under the 60.7 kN each axle box carries, that spring would sag 0.52 m,
        # where high-speed primary springs deflect a few centimetres; CRH380A-type bogies are modelled with
        # 1.176 MN/m per axle box in the Chinese literature (a lost digit). We default to 1.176e6 N/m
        # (static deflection 5.2 cm; the crh380a_m2 preset); 1.176e5 stays selectable and is flagged by
        # vtdaf.model.physical_checks.check_physical().
        "primary_stiffness_N_m": _pos(_V.primary_stiffness_N_m, "N/m", "Primary suspension stiffness per axle box (Table 1 K_pz)",
                                      paper=_T1["primary_stiffness_N_m"]),
        "primary_damping_N_s_m": _nonneg(_V.primary_damping_N_s_m, "N s/m", "Primary suspension damping per axle box (Table 1 C_pz)"),
        # Air spring per bogie side. Its static deflection (0.44 m) is not a fault: the air spring is levelled.
        "secondary_stiffness_N_m": _pos(_V.secondary_stiffness_N_m, "N/m", "Secondary suspension stiffness per air spring (Table 1 K_sz)"),
        "secondary_damping_N_s_m": _nonneg(_V.secondary_damping_N_s_m, "N s/m", "Secondary suspension damping per air spring (Table 1 C_sz)"),
        "bogie_half_distance_m": _pos(_V.bogie_half_distance_m, "m", "Half distance between bogie centres (Table 1 L_c)"),
        "wheelset_half_distance_m": _pos(_V.wheelset_half_distance_m, "m", "Half wheelbase of a bogie (Table 1 L_t)"),
        "static_axle_load_N": _pos(_V.static_axle_load_N, "N", "Static axle load (Table 1 P_0); checked against the masses"),
        "wheel_radius_m": _pos(_V.wheel_radius_m, "m", "Wheel rolling radius (Table 1 R)"),
        "car_length_m": _pos(_V.car_length_m, "m", "Car length over couplers: the pitch of the cars in a train",
                             omit_at_default=True),
    },
    "train": {
        "cars": Param(1, "-", "Cars in the train, each with its own body and bogies, coupled at car_length_m pitch; "
                      "1 is the paper's single car", minimum=1, kind=int, omit_at_default=True),
    },
    "rail": {  # paper Table 2, CHN60 rail
        "elastic_modulus_Pa": _pos(_T2["rail"]["elastic_modulus_Pa"], "Pa", "Rail Young's modulus (Table 2 E_r)"),
        "second_moment_m4": _pos(_T2["rail"]["second_moment_m4"], "m4", "Rail second moment of area (Table 2 I_r)"),
        "mass_per_length_kg_m": _pos(_T2["rail"]["mass_per_length_kg_m"], "kg/m", "Rail mass per unit length (Table 2 m_r)"),
    },
    "fastener": {  # per rail seat
        "stiffness_N_m": _pos(_T2["fastener"]["stiffness_N_m"], "N/m", "Fastener (rail pad) stiffness per rail seat (Table 2 K_p)"),
        "damping_N_s_m": _nonneg(_T2["fastener"]["damping_N_s_m"], "N s/m", "Fastener damping per rail seat (Table 2 C_p)"),
        "spacing_m": _pos(_T2["fastener"]["spacing_m"], "m", "Fastener spacing (Table 2 l_s)"),
    },
    "slab": {  # CRTS III precast slab
        "length_m": _pos(_T2["slab"]["length_m"], "m", "Track slab length (Table 2 L_s)"),
        "pitch_m": _pos(5.67, "m", "Slab-to-slab pitch: length plus joint gap (54 slabs over 306.18 m)"),
        "width_m": _pos(_T2["slab"]["width_m"], "m", "Track slab width (Table 2 B_s)"),
        "height_m": _pos(_T2["slab"]["height_m"], "m", "Track slab height (Table 2 H_s)"),
        "density_kg_m3": _pos(_T2["slab"]["density_kg_m3"], "kg/m3", "Track slab density (Table 2 rho_s)"),
        # Not in the paper. C60 precast slab: E_c = 3.60e4 MPa [GB50010]; the value of [Zhai2020] for CRTS slabs.
        "elastic_modulus_Pa": _pos(3.6e10, "Pa", "Track slab Young's modulus (not in the paper; C60, GB 50010)"),
    },
    "scc": {  # self-compacting concrete layer between slab and base, a continuous spring-damper
        "stiffness_N_m2": _pos(_T2["scc"]["stiffness_N_m2"], "N/m2", "SCC layer stiffness per metre of track (Table 2 k_f)"),
        "damping_N_s_m2": _nonneg(_T2["scc"]["damping_N_s_m2"], "N s/m2", "SCC layer damping per metre of track (Table 2 c_f)"),
    },
    "base": {  # cast-in-place concrete base plate
        "length_m": _pos(_T2["base"]["length_m"], "m", "Concrete base length (Table 2 L_b)"),
        "pitch_m": _pos(17.01, "m", "Base-to-base pitch: length plus joint gap (18 bases over 306.18 m)"),
        "width_m": _pos(_T2["base"]["width_m"], "m", "Concrete base width (Table 2 B_b)"),
        "height_m": _pos(_T2["base"]["height_m"], "m", "Concrete base height (Table 2 H_b)"),
        "density_kg_m3": _pos(_T2["base"]["density_kg_m3"], "kg/m3", "Concrete base density (Table 2 rho_b)"),
        # Not in the paper. C40 cast-in-place base: E_c = 3.25e4 MPa [GB50010].
        "elastic_modulus_Pa": _pos(3.25e10, "Pa", "Concrete base Young's modulus (not in the paper; C40, GB 50010)"),
    },
    "subgrade": {
        "stiffness_N_m2": _pos(_T2["subgrade"]["stiffness_N_m2"], "N/m2", "Subgrade (roadbed) stiffness per metre of track (Table 2 k_s)"),
        "damping_N_s_m2": _nonneg(_T2["subgrade"]["damping_N_s_m2"], "N s/m2", "Subgrade damping per metre of track (Table 2 c_s)"),
    },
    "track": {
        "n_slabs": Param(paper.N_SLABS, "-", "Number of track slabs (306.18 m of track)", minimum=3, kind=int),
        "slabs_per_base": Param(3, "-", "Slabs carried by one concrete base (3 x 5.67 m = 17.01 m)", minimum=1, kind=int),
        "fasteners_per_slab": Param(9, "-", "Fasteners on one slab (9 x 0.63 m = 5.67 m)", minimum=2, kind=int),
        # The planar model carries one rail with half the car [Zhai2020, ch. 2].  Table 2's SCC and subgrade
        # stiffness and damping "per unit length" are read as the values of that one-rail model, like the
        # rail and fastener values beside them (per_rail).  Read instead as whole-track values and halved,
        # the subgrade would be k_s / B_b = 55 MPa/m, a third of the K30 >= 190 MPa/m that Chinese
        # high-speed subgrade beds must reach (TB 10001); per rail it is 110 MPa/m.  docs/model-form.md
        # gives what each reading does to mu and beta (the sensitivity study).
        "layer_values": Param("per_rail", "-", "Whether Table 2's SCC/subgrade values are already per rail "
                              "(the one-rail model's values) or for the whole track (halved for one rail)",
                              choices=("per_rail", "whole_track"), kind=str),
        "base_continuity": Param("jointed", "-", "Concrete bases jointed at their gaps (the paper's 16.99 m "
                                 "bases) or one continuous base", choices=("jointed", "continuous"), kind=str),
        "slab_continuity": Param("jointed", "-", "Track slabs jointed (the paper's 5.6 m slabs) or one "
                                 "continuous slab (a test variant)", choices=("jointed", "continuous"), kind=str),
    },
    "contact": {
        # [Zhai2020] eq. (2.4): G = 4.57 R^-0.149 1e-8 for a conical tread, 3.86 R^-0.115 1e-8 for a worn (LM) one.
        "hertz_formula": Param("conical", "-", "Wheel profile used for the Hertz constant G (Zhai)",
                               choices=("conical", "worn", "value"), kind=str),
        "hertz_G_m_N23": _pos(5.0e-8, "m/N^(2/3)", "Hertz constant G, used only when hertz_formula is 'value'"),
    },
    "irregularity": {
        "spectrum": Param(DEFAULT_SPECTRUM, "-", "Mean irregularity spectrum by name (vtdaf.model.spectra; "
                          "table3: paper Table 3, TB/T 3352)", choices=spectrum_names, kind=str),
        "psd_sided": Param("one", "-", "Table 3 PSD read as one-sided (TB/T 3352 convention) or two-sided",
                           choices=("one", "two"), kind=str),
        "psd_unit": Param("mm2", "-", "Unit of Table 3's PSD values: mm^2/(1/m) (TB/T 3352) or m^2/(1/m)",
                          choices=("mm2", "m2"), kind=str),
        # Table 3's last segment has no upper frequency; the text gives 2-200 m for the samples of its
        # Fig. 3 (and TB/T 3352 is not fitted below 2 m).  Which band the simulations' samples carried is
        # not printed: 0 reads Table 3 as open, continued to the shortest wavelength the sampling carries
        # (4 dx_m = 0.1 m).  The DAFs do not change below about 0.5 m (docs/model-form.md, "The band"), so
        # the reading is open against 2 m, not a number picked.  overlays/band_2_200m.yaml is the 2 m one.
        "wavelength_min_m": _nonneg(0.0, "m", "Shortest irregularity wavelength; 0: Table 3's last segment "
                                    "open, down to the 4 samples per wavelength the sampling carries (0.1 m)",
                                    paper=paper.FIG3_WAVELENGTHS_M[0]),
        "wavelength_max_m": _pos(paper.FIG3_WAVELENGTHS_M[1], "m", "Longest irregularity wavelength (paper Sec. 2.2.2)"),
        "dx_m": _pos(0.025, "m", "Sampling step of the generated profile along the track"),
        # Table 3 is titled the mean spectrum (Eq. 8).  Liu, Li & Wang (2014, Civil-Comp Proc. 104, paper 97)
        # describe the Chinese HSR spectrum by its median: if Table 3 were one, the mean is Table 3 / ln 2.
        # The text contradicts that reading, so it is an overlay (overlays/median_spectrum.yaml), not a default.
        "spectrum_statistic": Param("mean", "-", "Which statistic of the periodograms Table 3 is: the mean "
                                    "(as the paper titles it) or the median (mean = Table 3 / ln 2)",
                                    choices=("mean", "median"), kind=str),
        "coefficients": Param("gaussian", "-", "Fourier coefficients of the generated profile: complex Gaussian "
                              "(periodogram scatters as chi2_2/2, paper Eq. 6) or the spectrum's own amplitude "
                              "with a random phase", choices=("gaussian", "random_phase"), kind=str),
        "generation_length_m": _nonneg(0.0, "m", "Least length of the profile generated as one period (rounded up "
                                       "to a power of two of samples), of which the track's length is used; 0: the "
                                       "track length"),
    },
    "solver": {
        "dt_s": _pos(1.0e-4, "s", "Time step of Zhai's explicit method"),
        "run_length_m": _pos(paper.RUN_LENGTH_M, "m", "Distance run by the leading wheelset (paper Sec. 2.1)"),
        "start_offset_m": _nonneg(43.09, "m", "Position of the leading wheelset at t = 0, from the track start; "
                                  "(306.18 - 220) / 2 centres the run"),
        "rail_modes": Param(0, "-", "Rail modes (sine modes of the simply supported rail); 0 means one per "
                            "fastener (486 on the paper's track), the most the fastener transform resolves",
                            minimum=0, kind=int),
        "slab_modes": Param(10, "-", "Free-free slab modes kept, the two rigid-body modes included",
                            minimum=2, kind=int),
        "base_modes": Param(18, "-", "Free-free base modes kept, the two rigid-body modes included",
                            minimum=2, kind=int),
        "fe_element_length_m": _pos(0.1, "m", "Element length of the beam FE mesh that yields slab and base modes"),
        # One continuous base (track.base_continuity = continuous) is one body over the whole track: sine
        # modes of a simply supported beam, like the rail, carry it on any length (vtdaf.model.track.SineModes);
        # free-free FE modes (solver.base_modes of them over the whole track) need hundreds of modes on the
        # paper's 306 m track and serve as the reference on short test tracks.
        "continuous_base_shapes": Param("sine", "-", "Mode shapes of a continuous base: sine modes of a beam "
                                        "simply supported at the track ends (any track length), or free-free FE "
                                        "modes (solver.base_modes of them; short tracks only)",
                                        choices=("sine", "free_free_fe"), kind=str),
        "continuous_base_modes": Param(0, "-", "Sine modes of a continuous base; 0 means down to the wavelength "
                                       "(4 EI_b / k_s)^(1/4) of the base on the subgrade (480 on the paper's track)",
                                       minimum=0, kind=int),
        "monitored_fasteners": Param([-1], "-", "Fasteners whose histories are stored; -1 means the one nearest "
                                     "mid-run, others are indices", kind=list),
        "max_history_samples": Param(20000, "-", "Upper bound on stored history samples (stride chosen from it)",
                                     minimum=100, kind=int),
        # Far from the car the substructure is at rest (static deflection decays within ~10 m of a bogie);
        # slabs and bases beyond this distance from the car centre keep their state instead of being
        # integrated.  0 integrates the whole track.  The test suite bounds the effect on the peaks.
        "active_window_m": _nonneg(40.0, "m", "Half length of the moving stretch of slabs and bases that is "
                                   "integrated (0: all of them)"),
        "ramp_length_m": _nonneg(0.0, "m", "Length over which the irregularity is faded in from the start "
                                 "(0: the car starts in static equilibrium on the irregular rail)"),
        # Numerical methods, not readings of the paper : the 5 km/h runs take 1.58 million steps each,
        # three quarters of the paper grid's steps.  benchmarks/bench_low_speed.py verifies both options below
        # against the explicit runs at solver.dt_s over the paper grid (results in docs/benchmarks.md).
        # quasi_static_track (vtdaf.model.low_speed) integrates the car alone on a track that answers
        # quasi-statically (damping and inertia to second order in the speed): 20 times faster and exact on
        # the smooth rail (|dDAF| 4e-7), but on an irregular one it leaves out the track's own 40-80 Hz
        # vibration, which the profile's 0.025 m linear interpolation excites at 5 km/h (55.6 Hz): |dDAF| up
        # to 5e-3 at lambda = 0.99.  So 'explicit' stays the default.
        "low_speed_method": Param("explicit", "-", "Method of the runs at or below solver.low_speed_max_kmh: the "
                                  "explicit coupled kernel, or the car on a quasi-static track (vtdaf.model."
                                  "low_speed; exact on a smooth rail, not on an irregular one at 5 km/h)",
                                  choices=("explicit", "quasi_static_track"), kind=str),
        "low_speed_max_kmh": _pos(5.0, "km/h", "Runs at or below this speed use solver.low_speed_method and "
                                  "solver.low_speed_explicit_dt_s (the paper's 5 km/h runs)"),
        # Zhai's method on the car alone is stable to 6.1e-3 s (the wheelsets on contact and track, 47 Hz); the
        # step is set by accuracy instead: on the smooth rail the DAF changes by < 1e-7 below it.
        "low_speed_dt_s": _pos(1.0e-3, "s", "Time step of the car on the quasi-static track "
                               "(solver.low_speed_method = quasi_static_track), chosen for accuracy"),
        # The explicit kernel's stable step (1.80e-4 s on the paper's track) is set by the rail's highest modes
        # and the wheel on its Hertz spring, not by the speed; solver.dt_s = 1e-4 s is for the high speeds'
        # short-wave excitation.  At 5 km/h 1.7e-4 s changes the DAF by <= 4e-6 against 1e-4 s over the paper
        # grid (docs/benchmarks.md) and saves 40 % of the grid's time steps; not in the paper, which gives no step.
        # With the track's modes above 600 Hz made heavier (the next key) the stable step is 2.62e-4 s on the
        # paper's track (2.44e-4 s with the worn Hertz constant, the lowest of the sensitivity readings and
        # vehicles), and 2.3e-4 s moves the 5 km/h DAF by <= 8.0e-6 against the reference (1e-4 s, no
        # scaling) over the paper's 12 lambda (docs/benchmarks.md).  Without the scaling the stable step is
        # 1.80e-4 s, and 1.7e-4 s was the default (<= 4.0e-6).
        "low_speed_explicit_dt_s": _nonneg(2.3e-4, "s", "Time step of the explicit runs at or below "
                                           "solver.low_speed_max_kmh; 0: solver.dt_s (the reference)"),
        # Selective mass scaling (vtdaf.model.mass_scaling; Olovsson, Simonsson & Unosson, IJNME 63 (2005)
        # 1436-1445): the track modes whose own frequency is above the cut-off made heavy enough to vibrate at
        # it, so that the low-speed step may be longer; nothing at 5 km/h excites them.  Not in the paper.
        "low_speed_mass_scaling_Hz": _nonneg(600.0, "Hz", "Track modes above this own frequency are made heavier "
                                             "to vibrate at it in the explicit runs at or below "
                                             "solver.low_speed_max_kmh (selective mass scaling, "
                                             "vtdaf.model.mass_scaling); 0: none (the reference)"),
    },
    "daf": {
        # Eq. 11: sigma_0 is the quasi-static stress (the v -> 0 limit, solved exactly) or a 5 km/h run.
        "reference": Param("quasi_static", "-", "How sigma_0 of Eq. 11 is obtained",
                           choices=("quasi_static", "run_5kmh"), kind=str),
        "reference_speed_kmh": _pos(5.0, "km/h", "Speed of the reference run when reference is run_5kmh"),
        # Eq. 11 does not say whether sigma_0 is the static stress under the same fastener (so the DAF
        # is free of the static variation along the jointed track) or one value for the line.
        "sigma0": Param("per_fastener", "-", "sigma_0 of Eq. 11 under each fastener and bogie, or one value for "
                        "the line (the mean over the DAF stretch)", choices=("per_fastener", "line"), kind=str),
        "end_margin_m": _nonneg(0.0, "m", "Extra margin inside the stretch fully passed by the car from which "
                                "DAF samples are taken"),
    },
    "inspection": {
        # Paper Sec. 4.1 / Table 7 (vtdaf.inspection.management): which statistic of generated samples is set equal to a
        # management value is not stated; these keys define ours, the same for every measure and row.
        "statistic": Param("mean_peak", "-", "Statistic of the samples' peak |measure| set equal to a management "
                           "value", choices=("mean_peak", "median_peak"), kind=str),
        "sample_length_m": _pos(1000.0, "m", "Track length over which the peak of a measure is taken (one "
                                "kilometre, the unit over which inspection exceedances are counted)"),
        "samples": Param(20, "-", "Irregularity samples whose peaks make the statistic", minimum=1, kind=int),
        "dx_m": _pos(0.25, "m", "Sampling step of the inspection samples (chords and point spacings of Table 7 "
                     "are multiples of it)"),
    },
}

# The sections that describe the model; the workflow adds its own (grid, realisations) beside them.
MODEL_SECTIONS = tuple(SPEC)
if set(SPEC["vehicle"]) - {"preset"} != set(VEHICLE_KEYS):
    raise ImportError("vtdaf.model.vehicles.VEHICLE_KEYS must be the keys of SPEC['vehicle'] but 'preset'")


def defaults() -> dict[str, dict[str, Any]]:
    """The default configuration as a nested dict (a deep copy)."""
    return {sec: {k: copy.deepcopy(p.default) for k, p in keys.items()} for sec, keys in SPEC.items()}


def _check_value(section: str, key: str, p: Param, value: Any) -> Any:
    name = f"{section}.{key}"
    if p.kind is str:
        choices = p.allowed()
        if not isinstance(value, str) or (choices and value not in choices):
            raise ConfigError(f"{name}: got {value!r}; allowed: {', '.join(map(str, choices))}")
        return value
    if p.kind is list:
        if not isinstance(value, (list, tuple)) or not all(isinstance(v, int) and not isinstance(v, bool)
                                                           for v in value):
            raise ConfigError(f"{name}: got {value!r}; expected a list of integers")
        return list(value)
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise ConfigError(f"{name}: got {value!r}; expected a number [{p.unit}]")
    if p.kind is int:
        if float(value) != int(value):
            raise ConfigError(f"{name}: got {value!r}; expected a whole number")
        value = int(value)
    else:
        value = float(value)
    if not math.isfinite(value):
        raise ConfigError(f"{name}: got {value!r}; expected a finite number [{p.unit}]")
    if p.minimum is not None and (value < p.minimum or (p.exclusive_minimum and value == p.minimum)):
        rel = ">" if p.exclusive_minimum else ">="
        raise ConfigError(f"{name}: got {value!r}; allowed: {rel} {p.minimum:g} [{p.unit}]")
    if p.maximum is not None and (value > p.maximum or (p.exclusive_maximum and value == p.maximum)):
        rel = "<" if p.exclusive_maximum else "<="
        raise ConfigError(f"{name}: got {value!r}; allowed: {rel} {p.maximum:g} [{p.unit}]")
    return value


def preset_values(name: Any) -> dict:
    """The vehicle section that ``vehicle.preset: name`` stands for: the preset's name and values."""
    name = _check_value("vehicle", "preset", SPEC["vehicle"]["preset"], name)
    return {"preset": name, **get_vehicle(name).values()}


def merge_overrides(base: dict, overrides: dict | None, extra_sections: tuple = ()) -> dict:
    """Deep-merge ``overrides`` into a copy of ``base``, refusing any key that is not declared.

    A ``vehicle.preset`` in ``overrides`` first replaces the vehicle section of ``base`` with the preset's
    values (:func:`preset_values`); the other vehicle keys of ``overrides`` then override the preset.
    """
    out = copy.deepcopy(base)
    for sec, vals in (overrides or {}).items():
        if sec in extra_sections:
            out[sec] = copy.deepcopy(vals)
            continue
        if sec not in SPEC:
            raise ConfigError(f"unknown config section {sec!r}; allowed: {', '.join(SPEC)}")
        if not isinstance(vals, dict):
            raise ConfigError(f"config section {sec!r} must be a mapping of keys to values")
        if sec == "vehicle" and "preset" in vals:
            out[sec] = preset_values(vals["preset"])
        for key, value in vals.items():
            if key not in SPEC[sec]:
                raise ConfigError(f"unknown config key {sec}.{key}; allowed in {sec}: {', '.join(SPEC[sec])}")
            out.setdefault(sec, {})[key] = value
    return out


@dataclass(frozen=True)
class Section:
    """Base of the typed sections: attribute access to validated values."""

    @classmethod
    def from_dict(cls, section: str, values: dict):
        kwargs = {}
        for f in fields(cls):
            p = SPEC[section][f.name]
            kwargs[f.name] = _check_value(section, f.name, p, values.get(f.name, p.default))
            if isinstance(kwargs[f.name], list):
                kwargs[f.name] = tuple(kwargs[f.name])
        return cls(**kwargs)


def _section_class(section: str) -> type:
    ns = {"__annotations__": {k: (p.kind if p.kind is not list else tuple) for k, p in SPEC[section].items()}}
    return dataclass(frozen=True)(type(section.capitalize() + "Params", (Section,), ns))


# One frozen dataclass per section (VehicleParams, RailParams, ...), its fields the section's keys.
_CLASSES = {sec: _section_class(sec) for sec in SPEC}


@dataclass(frozen=True)
class ModelConfig:
    """All model parameters of one study, validated. Build with :func:`load_config` or :func:`from_dict`."""

    vehicle: Any
    train: Any
    rail: Any
    fastener: Any
    slab: Any
    scc: Any
    base: Any
    subgrade: Any
    track: Any
    contact: Any
    irregularity: Any
    solver: Any
    daf: Any
    inspection: Any

    def to_dict(self) -> dict:
        """The values as a nested dict, the form :func:`from_dict` reads back.  Keys declared with
        ``omit_at_default`` are left out at their default (in the vehicle section only while the preset is
        the default one), and a section of such keys only is left out whole."""
        out = {}
        for sec in MODEL_SECTIONS:
            obj, spec = getattr(self, sec), SPEC[sec]
            preset_default = "preset" not in spec or obj.preset == spec["preset"].default
            vals = {}
            for f in fields(obj):
                v = getattr(obj, f.name)
                if spec[f.name].omit_at_default and preset_default and v == spec[f.name].default:
                    continue
                vals[f.name] = list(v) if isinstance(v, tuple) else v
            if vals or not all(p.omit_at_default for p in spec.values()):
                out[sec] = vals
        return out

    def config_hash(self) -> str:
        """SHA-256 (first 16 hex digits) of the canonical JSON of the model parameters."""
        text = json.dumps(self.to_dict(), sort_keys=True, separators=(",", ":"))
        return hashlib.sha256(text.encode()).hexdigest()[:16]

    @property
    def track_length_m(self) -> float:
        return self.track.n_slabs * self.slab.pitch_m


def from_dict(values: dict | None = None, extra_sections: tuple = ()) -> ModelConfig:
    """Validate a nested dict of model values (missing keys take their defaults)."""
    merged = merge_overrides(defaults(), values or {}, extra_sections)
    cfg = ModelConfig(**{sec: _CLASSES[sec].from_dict(sec, merged.get(sec, {})) for sec in MODEL_SECTIONS})
    _check_consistency(cfg)
    return cfg


# Sections of config.yaml that are not model parameters (the workflow's own); load_config ignores them.
def _check_consistency(cfg: ModelConfig) -> None:
    """Relations between values that no single range can express."""
    s, b, f, t = cfg.slab, cfg.base, cfg.fastener, cfg.track
    if s.length_m > s.pitch_m:
        raise ConfigError(f"slab.length_m = {s.length_m} exceeds slab.pitch_m = {s.pitch_m}")
    if b.length_m > b.pitch_m:
        raise ConfigError(f"base.length_m = {b.length_m} exceeds base.pitch_m = {b.pitch_m}")
    if not math.isclose(t.fasteners_per_slab * f.spacing_m, s.pitch_m, rel_tol=1e-9):
        raise ConfigError(f"track.fasteners_per_slab x fastener.spacing_m = {t.fasteners_per_slab * f.spacing_m:g} m "
                          f"must equal slab.pitch_m = {s.pitch_m:g} m (fasteners repeat with the slabs)")
    if not math.isclose(t.slabs_per_base * s.pitch_m, b.pitch_m, rel_tol=1e-9):
        raise ConfigError(f"track.slabs_per_base x slab.pitch_m = {t.slabs_per_base * s.pitch_m:g} m "
                          f"must equal base.pitch_m = {b.pitch_m:g} m (bases repeat every few slabs)")
    if t.n_slabs % t.slabs_per_base:
        raise ConfigError(f"track.n_slabs = {t.n_slabs} must be a multiple of track.slabs_per_base = {t.slabs_per_base}")
    span = (t.fasteners_per_slab - 1) * f.spacing_m
    if span > s.length_m:
        raise ConfigError(f"the {t.fasteners_per_slab} fasteners of a slab span {span:g} m, more than "
                          f"slab.length_m = {s.length_m:g} m")
    n_fast = t.n_slabs * t.fasteners_per_slab
    if cfg.solver.rail_modes > n_fast:
        raise ConfigError(f"solver.rail_modes = {cfg.solver.rail_modes}; allowed: <= the number of fasteners ({n_fast})")
    ir = cfg.irregularity
    if ir.wavelength_min_m >= ir.wavelength_max_m:
        raise ConfigError("irregularity.wavelength_min_m must be smaller than irregularity.wavelength_max_m")
    if ir.wavelength_min_m > 0 and ir.dx_m > ir.wavelength_min_m / 4.0:
        raise ConfigError(f"irregularity.dx_m = {ir.dx_m:g} m; allowed: <= irregularity.wavelength_min_m / 4 = "
                          f"{ir.wavelength_min_m / 4.0:g} m (4 samples on the shortest wavelength)")
    if ir.wavelength_min_m == 0 and 4.0 * ir.dx_m >= ir.wavelength_max_m:
        raise ConfigError(f"irregularity.dx_m = {ir.dx_m:g} m; allowed with the open band (wavelength_min_m = 0): "
                          f"< irregularity.wavelength_max_m / 4 = {ir.wavelength_max_m / 4.0:g} m")
    length = t.n_slabs * s.pitch_m
    if 0 < ir.generation_length_m < length or ir.generation_length_m > MAX_GENERATION_LENGTH_M:
        raise ConfigError(f"irregularity.generation_length_m = {ir.generation_length_m:g} m; allowed: 0 (the track "
                          f"length) or from the track length {length:g} m to {MAX_GENERATION_LENGTH_M:g} m")
    v, n = cfg.vehicle, cfg.train.cars
    car = wheelbase_m(v)
    if n > 1 and v.car_length_m < car:
        raise ConfigError(f"vehicle.car_length_m = {v.car_length_m:g} m; allowed with train.cars = {n}: >= the car's "
                          f"wheelbase 2 (bogie_half_distance_m + wheelset_half_distance_m) = {car:g} m")
    rear, front = train_extent_m(cfg)
    if rear < 0.0 or front > length:
        what = "the car (train.cars = 1)" if n == 1 else f"the train of train.cars = {n} at {v.car_length_m:g} m"
        need, start = train_track(cfg, n)
        raise ConfigError(f"the run [{rear:g}, {front:g}] m of {what} (from its last wheelset at t = 0 to the "
                          f"lead wheelset's end; solver.start_offset_m = {cfg.solver.start_offset_m:g} m, "
                          f"solver.run_length_m = {cfg.solver.run_length_m:g} m) must lie on the {length:g} m "
                          f"track of track.n_slabs = {t.n_slabs}; the least track that holds it with the single "
                          f"car's end margins is track.n_slabs = {need} ({need * s.pitch_m:g} m), with "
                          f"solver.start_offset_m = {start:g} m centring the run")


def wheelbase_m(v) -> float:
    """Distance from a car's leading to its trailing wheelset, 2 (L_c + L_t) [m]."""
    return 2.0 * (v.bogie_half_distance_m + v.wheelset_half_distance_m)


def lead_run_m(cfg: ModelConfig) -> float:
    """How far the lead car's leading wheelset runs [m]: ``solver.run_length_m`` and the train behind it,
    (``train.cars`` - 1) x ``vehicle.car_length_m``, so that every car passes the single car's run."""
    return cfg.solver.run_length_m + (cfg.train.cars - 1) * cfg.vehicle.car_length_m


def train_extent_m(cfg: ModelConfig) -> tuple[float, float]:
    """Where the train is on the track [m]: its last car's trailing wheelset at t = 0 and its lead car's
    leading wheelset at the run's end.  The lead wheelset starts at ``solver.start_offset_m``, the cars follow
    at ``vehicle.car_length_m`` pitch, and the lead car runs ``solver.run_length_m`` plus the train behind it,
    so that every car passes the stretch the single car's run covers."""
    start = cfg.solver.start_offset_m
    behind = lead_run_m(cfg) - cfg.solver.run_length_m
    return start - behind - wheelbase_m(cfg.vehicle), start + lead_run_m(cfg)


def _margins_m() -> tuple[float, float]:
    """The default single car's end margins [m]: from the track start to its trailing wheelset at t = 0
    (23.09 m), and from its leading wheelset's end of run to the track end (43.09 m)."""
    d = defaults()
    start, run = d["solver"]["start_offset_m"], d["solver"]["run_length_m"]
    length = d["track"]["n_slabs"] * d["slab"]["pitch_m"]
    return start - wheelbase_m(SimpleNamespace(**d["vehicle"])), length - start - run


def train_track(cfg_or_values: ModelConfig | dict | None, cars: int) -> tuple[int, float]:
    """The shortest track that holds a train of ``cars`` cars, and the start offset that centres its run.

    The track keeps the default single car's end margins (:func:`_margins_m`) behind the last car's
    trailing wheelset and beyond the lead car's end of run, is a whole number of bases, and the run (the
    stretch every car passes, ``solver.run_length_m`` from the lead wheelset's start) is centred on it.

    Parameters
    ----------
    cfg_or_values : ModelConfig or dict or None
        The config (or a nested dict of values over the defaults, not yet consistent) whose vehicle, run
        length, slab pitch and slabs per base are used; its ``track.n_slabs``, ``solver.start_offset_m`` and
        ``train.cars`` are not read.
    cars : int
        Cars in the train (>= 1).

    Returns
    -------
    n_slabs : int
        ``track.n_slabs``, a multiple of ``track.slabs_per_base`` [-].
    start_offset_m : float
        ``solver.start_offset_m`` that centres the run [m].
    """
    if isinstance(cfg_or_values, ModelConfig):
        sections = {sec: getattr(cfg_or_values, sec) for sec in MODEL_SECTIONS}
    else:
        merged = merge_overrides(defaults(), cfg_or_values or {})
        sections = {sec: SimpleNamespace(**merged[sec]) for sec in MODEL_SECTIONS}

    def get(sec, key):
        return getattr(sections[sec], key)

    cars = _check_value("train", "cars", SPEC["train"]["cars"], cars)
    rear_margin, front_margin = _margins_m()
    behind = (cars - 1) * get("vehicle", "car_length_m")
    run = get("solver", "run_length_m")
    wheelbase = wheelbase_m(sections["vehicle"])
    # Centred, the run leaves as much track before its start as after its end: each side the larger need.
    side = behind + max(rear_margin + wheelbase, front_margin)
    per_base = get("track", "slabs_per_base")
    base_m = per_base * get("slab", "pitch_m")
    bases = math.ceil((run + 2.0 * side) / base_m - 1e-9)
    n_slabs = max(bases * per_base, SPEC["track"]["n_slabs"].minimum)
    n_slabs = per_base * math.ceil(n_slabs / per_base)
    return int(n_slabs), (n_slabs * get("slab", "pitch_m") - run) / 2.0


def config_key(key: str, label: str = "") -> tuple[str, str]:
    """``"section.key"`` split into its section and name, checked against :data:`vtdaf.model.params.SPEC`:
    ConfigError (prefixed with ``label``) naming the keys of the section, or the sections, otherwise."""
    sec, _, name = key.partition(".")
    if sec not in SPEC or name not in SPEC[sec]:
        known = f"; allowed in {sec}: {', '.join(SPEC[sec])}" if sec in SPEC else f"; sections: {', '.join(SPEC)}"
        raise ConfigError(f"{label}{key}: no such config key{known}")
    return sec, name


def nested(values: dict) -> dict:
    """``{"sec.key": v}`` as ``{"sec": {"key": v}}`` (the form of config overrides)."""
    out: dict = {}
    for k, v in values.items():
        sec, name = k.split(".", 1)
        out.setdefault(sec, {})[name] = v
    return out
