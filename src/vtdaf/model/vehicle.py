"""The car: half of a four-axle vehicle on one rail (paper Table 1), its contact law and static state.

Ten degrees of freedom (paper Sec. 2.1): car body and two bogies in bounce and pitch, four wheelsets in
bounce.  The planar model carries one rail with half the car [Zhai2020, ch. 2]: masses and pitch
inertias are halved, and each wheel has one primary spring (per axle box) and each bogie one secondary
spring (per side), with Table 1's stiffness and damping per spring.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from vtdaf.model.kernels.layout import (BOGIE_STRIDE, N_VEH, N_VEH_DOF, PHI_BOGIE1, PHI_BOGIE2, PHI_CAR, VEH_CPZ,
                                         VEH_CSZ, VEH_G_HERTZ, VEH_GRAVITY, VEH_JC, VEH_JT, VEH_KPZ, VEH_KSZ, VEH_LC,
                                         VEH_LT, VEH_MC, VEH_MT, VEH_MW, Z_BOGIE1, Z_BOGIE2, Z_CAR, Z_WHEEL)
from vtdaf.model.kernels.layout import N_WHEELS as N_WHEELS_PER_CAR
from vtdaf.model.params import GRAVITY_M_S2, ModelConfig

# Names of the vehicle DOFs in the kernels' order (indices Z_*, PHI_* of vtdaf.model.kernels.layout).
DOF_NAMES = ("car_bounce", "car_pitch", "bogie1_bounce", "bogie1_pitch", "bogie2_bounce", "bogie2_pitch",
             "wheel1", "wheel2", "wheel3", "wheel4")


def hertz_constant(cfg: ModelConfig) -> float:
    """Hertz contact constant G of paper Eq. 2 [m N^(-2/3)].

    [Zhai2020] eq. (2.4): G = 4.57 R^(-0.149) x 1e-8 for a conical tread, G = 3.86 R^(-0.115) x 1e-8 for a
    worn (LM) tread, with the wheel radius R in metres.
    """
    c = cfg.contact
    r = cfg.vehicle.wheel_radius_m
    if c.hertz_formula == "conical":
        return 4.57e-8 * r ** -0.149
    if c.hertz_formula == "worn":
        return 3.86e-8 * r ** -0.115
    return c.hertz_G_m_N23


def hertz_force(dz: np.ndarray, g: float) -> np.ndarray:
    """Wheel/rail force [N] of paper Eq. 2 for a compression dz [m] (zero when the wheel lifts off)."""
    dz = np.asarray(dz, dtype=float)
    return np.where(dz > 0.0, (np.maximum(dz, 0.0) / g) ** 1.5, 0.0)


def hertz_stiffness(p_n: float, g: float) -> float:
    """Linearised contact stiffness dP/d(dz) = 1.5 P^(1/3) / G [N/m] at load P."""
    return 1.5 * p_n ** (1.0 / 3.0) / g


@dataclass(frozen=True)
class HalfCar:
    """Kernel-ready parameters of the half car."""

    veh: np.ndarray          # [m_c, J_c, m_t, J_t, m_w, K_pz, C_pz, K_sz, C_sz, L_c, L_t, G, g], indices VEH_*
    wheel_offsets: np.ndarray  # positions of wheels 1-4 ahead of the car centre [m]
    static_wheel_load: float   # [N]

    @property
    def masses(self) -> np.ndarray:
        """Mass [kg] or pitch inertia [kg m^2] of each vehicle DOF, in the kernels' order."""
        veh = self.veh
        m = np.empty(N_VEH_DOF)
        m[Z_CAR], m[PHI_CAR] = veh[VEH_MC], veh[VEH_JC]
        m[Z_BOGIE1] = m[Z_BOGIE2] = veh[VEH_MT]
        m[PHI_BOGIE1] = m[PHI_BOGIE2] = veh[VEH_JT]
        m[Z_WHEEL:] = veh[VEH_MW]
        return m

    @property
    def front_bogie_offset_m(self) -> float:
        """Position of the front bogie centre ahead of the car centre [m] (midway between wheels 1 and 2)."""
        return float(0.5 * (self.wheel_offsets[0] + self.wheel_offsets[1]))

    @property
    def car_length_m(self) -> float:
        """Distance from the leading to the trailing wheelset [m]."""
        return float(self.wheel_offsets[0] - self.wheel_offsets[-1])


@dataclass(frozen=True)
class Train:
    """Identical half cars one behind the other on the same rail, each with its own body and bogies; the cars
    are not coupled to one another (a vertical model: the couplers carry no vertical load).

    Car 0 leads.  Car c's centre stands ``car_offsets[c]`` = -c x ``car_pitch_m`` ahead of the lead car's, so
    that the car-end bogies of neighbouring cars are ``car_pitch_m - 2 L_c`` apart (7.5 m for the paper's car
    at the 25 m pitch).  One car is the paper's model.
    """

    car: HalfCar
    n_cars: int
    car_pitch_m: float  # [m] car length over couplers (vehicle.car_length_m)

    @property
    def car_offsets(self) -> np.ndarray:
        """Car-centre positions ahead of the lead car's centre [m], lead car first (0, -L, -2L, ...)."""
        return -self.car_pitch_m * np.arange(self.n_cars, dtype=float) + 0.0  # + 0.0: the lead car at +0, not -0

    @property
    def wheel_offsets(self) -> np.ndarray:
        """Every wheel's position ahead of the lead car's centre [m], car by car, each car's wheel 1 first."""
        if self.n_cars == 1:
            return self.car.wheel_offsets
        return (self.car_offsets[:, None] + self.car.wheel_offsets[None, :]).ravel()

    def static_state(self, rail_under_wheels: np.ndarray, eta_under_wheels: np.ndarray) -> np.ndarray:
        """Every car's :func:`static_state`, car by car ((N_VEH_DOF n_cars,) [m, rad])."""
        n = N_WHEELS_PER_CAR
        return np.concatenate([static_state(self.car, rail_under_wheels[n * c:n * (c + 1)],
                                            eta_under_wheels[n * c:n * (c + 1)]) for c in range(self.n_cars)])


def train_of(cfg: ModelConfig, car: HalfCar | None = None) -> Train:
    """The train of the config: ``train.cars`` cars of the vehicle at the ``vehicle.car_length_m`` pitch."""
    return Train(car if car is not None else half_car(cfg), int(cfg.train.cars), float(cfg.vehicle.car_length_m))


def half_car(cfg: ModelConfig) -> HalfCar:
    v = cfg.vehicle
    lc, lt = v.bogie_half_distance_m, v.wheelset_half_distance_m
    veh = np.empty(N_VEH)
    veh[VEH_MC], veh[VEH_JC] = v.car_body_mass_kg / 2, v.car_body_pitch_inertia_kg_m2 / 2
    veh[VEH_MT], veh[VEH_JT] = v.bogie_mass_kg / 2, v.bogie_pitch_inertia_kg_m2 / 2
    veh[VEH_MW] = v.wheelset_mass_kg / 2
    veh[VEH_KPZ], veh[VEH_CPZ] = v.primary_stiffness_N_m, v.primary_damping_N_s_m
    veh[VEH_KSZ], veh[VEH_CSZ] = v.secondary_stiffness_N_m, v.secondary_damping_N_s_m
    veh[VEH_LC], veh[VEH_LT] = lc, lt
    veh[VEH_G_HERTZ], veh[VEH_GRAVITY] = hertz_constant(cfg), GRAVITY_M_S2
    offsets = np.array([lc + lt, lc - lt, -lc + lt, -lc - lt])
    p0 = (veh[VEH_MC] + 2 * veh[VEH_MT] + 4 * veh[VEH_MW]) * GRAVITY_M_S2 / 4.0
    return HalfCar(veh, offsets, p0)


def suspension_matrices(car: HalfCar) -> tuple[np.ndarray, np.ndarray]:
    """Stiffness and damping matrices (10 x 10) of the suspension alone (wheels free, no contact).

    Assembled from the spring connectivity, independently of the kernel's force loop, so that tests can
    compare the kernel's free vibration with this eigen-problem.
    """
    veh = car.veh
    kpz, cpz, ksz, csz = veh[VEH_KPZ], veh[VEH_CPZ], veh[VEH_KSZ], veh[VEH_CSZ]
    lc, lt = veh[VEH_LC], veh[VEH_LT]
    k = np.zeros((N_VEH_DOF, N_VEH_DOF))
    c = np.zeros((N_VEH_DOF, N_VEH_DOF))

    def spring(a: np.ndarray, kk: float, cc: float):
        k[:] += kk * np.outer(a, a)
        c[:] += cc * np.outer(a, a)

    for b, db in enumerate((lc, -lc)):
        iz, ip = Z_BOGIE1 + BOGIE_STRIDE * b, PHI_BOGIE1 + BOGIE_STRIDE * b
        a = np.zeros(N_VEH_DOF)
        a[Z_CAR], a[PHI_CAR], a[iz] = 1.0, db, -1.0  # elongation of a secondary spring
        spring(a, ksz, csz)
        for w, dw in enumerate((lt, -lt)):
            a = np.zeros(N_VEH_DOF)
            a[iz], a[ip], a[Z_WHEEL + 2 * b + w] = 1.0, dw, -1.0  # elongation of a primary spring
            spring(a, kpz, cpz)
    return k, c


def static_state(car: HalfCar, rail_under_wheels: np.ndarray, eta_under_wheels: np.ndarray) -> np.ndarray:
    """Vehicle displacements in static equilibrium on a rail deflected by ``rail_under_wheels`` [m]
    with irregularity ``eta_under_wheels`` [m] (both at wheels 1-4).

    The half car is statically determinate (each bogie on two springs, the body on two bogies), so every
    wheel carries the same static load whatever the rail does.
    """
    veh = car.veh
    m_c, m_w, kpz, ksz = veh[VEH_MC], veh[VEH_MW], veh[VEH_KPZ], veh[VEH_KSZ]
    lc, lt, g_h, g = veh[VEH_LC], veh[VEH_LT], veh[VEH_G_HERTZ], veh[VEH_GRAVITY]
    p0 = car.static_wheel_load
    z = np.zeros(N_VEH_DOF)
    z[Z_WHEEL:] = rail_under_wheels + eta_under_wheels + g_h * p0 ** (2.0 / 3.0)
    fp0 = p0 - m_w * g
    fs0 = m_c * g / 2.0
    for b in range(2):
        lead, trail = z[Z_WHEEL + 2 * b], z[Z_WHEEL + 2 * b + 1]
        z[Z_BOGIE1 + BOGIE_STRIDE * b] = 0.5 * (lead + trail) + fp0 / kpz
        z[PHI_BOGIE1 + BOGIE_STRIDE * b] = (lead - trail) / (2 * lt)
    z[Z_CAR] = 0.5 * (z[Z_BOGIE1] + z[Z_BOGIE2]) + fs0 / ksz
    z[PHI_CAR] = (z[Z_BOGIE1] - z[Z_BOGIE2]) / (2 * lc)
    return z


def uncoupled_frequencies_hz(cfg: ModelConfig) -> dict[str, float]:
    """Hand formulas for the vehicle's uncoupled modes on a rigid track [Hz].

    Body modes see the secondary springs in series with the primary springs under them; bogie modes see
    the primary springs (wheels held by the much stiffer contact) and, in bounce, the secondary spring
    against a body that barely moves.  Whole-car values: n_s = 4 air springs, 8 axle boxes.
    """
    v = cfg.vehicle
    ksz, kpz = v.secondary_stiffness_N_m, v.primary_stiffness_N_m
    k_body = 1.0 / (1.0 / (4 * ksz) + 1.0 / (8 * kpz))
    k_body_pitch = 1.0 / (1.0 / (4 * ksz) + 1.0 / (8 * kpz)) * v.bogie_half_distance_m ** 2
    two_pi = 2 * np.pi
    return {
        "car_bounce": np.sqrt(k_body / v.car_body_mass_kg) / two_pi,
        "car_pitch": np.sqrt(k_body_pitch / v.car_body_pitch_inertia_kg_m2) / two_pi,
        "bogie_bounce": np.sqrt((4 * kpz + 2 * ksz) / v.bogie_mass_kg) / two_pi,
        "bogie_pitch": np.sqrt(4 * kpz * v.wheelset_half_distance_m ** 2 / v.bogie_pitch_inertia_kg_m2) / two_pi,
    }
