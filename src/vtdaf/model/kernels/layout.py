"""The kernels' layout: the indices and counts of their arrays, their argument groups, their status codes.

Pure Python (no compiled code, no numba): a caller builds the arguments and reads the outputs of
:func:`vtdaf.model.kernels.explicit.run_kernel` and
:func:`vtdaf.model.kernels.quasi_static_track.run_low_speed_kernel` from this module alone.  numba compiles
the module-level ints below into the kernels as constants; the kernels' on-disk cache is keyed on every
file of the package (:mod:`vtdaf.model.kernels.cache`), so that an edit here recompiles them.

Sign convention: vertical displacements positive downward (as in [Zhai2020]), forces positive in
compression, gravity positive.  A body's point a distance ``d`` ahead of its centre moves by ``Z + d * beta``.

Vehicle DOFs (half car on one rail), the indices of ``zv``, ``vv`` and the accelerations: ``Z_CAR``,
``PHI_CAR`` car bounce [m] and pitch [rad]; ``Z_BOGIE1``, ``PHI_BOGIE1`` and ``Z_BOGIE2``, ``PHI_BOGIE2``
front and rear bogie; ``Z_WHEEL + j`` wheel j = 0-3 (wheel 1 leads); a train's car c (0 leads) has its ten at
``N_VEH_DOF c`` plus these, its wheels at 4 c + j of the wheel arrays.  Vehicle parameter vector ``veh``,
indices ``VEH_*``: ``[m_c, J_c, m_t, J_t, m_w, K_pz, C_pz, K_sz, C_sz, L_c, L_t, G, g]`` (half-car masses
[kg] and pitch inertias [kg m^2], one spring [N/m] and damper [N s/m] per axle box and per bogie side, half
distances between bogie centres and between wheelsets [m], Hertz constant [m N^(-2/3)], gravity [m/s^2]).

Arguments come in groups (numba-typed named tuples, fields read by name so that no call site repeats
their order).  The explicit kernel's: :class:`Run` (the load, the irregularity, which parts move, what is
recorded), :class:`Track` (the modal track, built once per model), :class:`State` (displacements and
velocities, updated in place), :class:`Outputs` (peaks and histories, preallocated by the caller, see
:func:`output_arrays`) and :class:`Work` (one evaluation's accelerations, forces and scratch, see
:func:`vtdaf.model.kernels.explicit.work_arrays`).  The low-speed kernel's: :class:`LowSpeedRun` (the car,
the irregularity, what is recorded), :class:`LowSpeedTables` (the quasi-static track, tabulated) and the
same :class:`Outputs`.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

# Indices into the scalar track parameter vector ``tp``.
TP_LENGTH, TP_RAIL_SCALE, TP_KP, TP_CP, TP_KF, TP_CF, TP_KS, TP_CS, TP_SPACING, TP_SLAB_W, TP_BASE_W = range(11)
N_TP = 11

# Indices of the vehicle DOFs in zv, vv and the vehicle accelerations.  Bogie b (0 front, 1 rear) is at
# Z_BOGIE1 + BOGIE_STRIDE * b, its wheels at Z_WHEEL + 2 * b and Z_WHEEL + 2 * b + 1.
Z_CAR, PHI_CAR, Z_BOGIE1, PHI_BOGIE1, Z_BOGIE2, PHI_BOGIE2, Z_WHEEL = 0, 1, 2, 3, 4, 5, 6
BOGIE_STRIDE = Z_BOGIE2 - Z_BOGIE1
N_WHEELS = 4
N_VEH_DOF = Z_WHEEL + N_WHEELS

# Indices into the vehicle parameter vector ``veh`` (units in the module docstring).
(VEH_MC, VEH_JC, VEH_MT, VEH_JT, VEH_MW, VEH_KPZ, VEH_CPZ, VEH_KSZ, VEH_CSZ, VEH_LC, VEH_LT, VEH_G_HERTZ,
 VEH_GRAVITY) = range(13)
N_VEH = 13

# Track modes: the full track, a rigid substructure (slabs and bases held), or a rigid rail.
TRACK_FULL, TRACK_RIGID_SUBSTRUCTURE, TRACK_RIGID_RAIL = 0, 1, 2
# Load modes: the car with Hertz contact, or constant forces moving with the wheel positions.
LOAD_VEHICLE, LOAD_CONSTANT = 0, 1

# Status codes returned by the kernels (STATUS_NO_CONVERGENCE by the low-speed kernel alone, when the
# contact equations do not converge).
STATUS_OK, STATUS_NONFINITE, STATUS_BLOWUP, STATUS_NO_CONVERGENCE = 0, 1, 2, 3

# Columns of the history array: time, lead car position, then per wheel of the lead car P and rail
# displacement, then per monitored fastener six columns.
HIST_WHEEL_COLS = 2 + 2 * N_WHEELS
HIST_PER_FASTENER = 6

# Readouts of the quasi-static track's influence lines (LowSpeedTables.lines[..., RD_*]): subgrade-surface
# stress [Pa/N], base displacement [m/N], fastener force [N/N], SCC stress [Pa/N] under a fastener.
RD_SUBGRADE, RD_BASE, RD_FASTENER, RD_SCC = range(4)
N_READ = 4

# Reassociation lets LLVM vectorise the many short modal sums; no-NaN/no-Inf flags are deliberately left
# out so that the kernels' NaN guards still see a NaN.
FASTMATH = {"reassoc", "contract", "nsz", "arcp"}

# Modal coordinates below are those of unit-modal-mass modes: mode values in kg^(-1/2) (per rail), modal
# displacements in m kg^(1/2), modal velocities in m kg^(1/2)/s.  n_f fasteners (= sine-transform size),
# n_s slabs with n_sm modes each, n_b bases with n_bm modes each, n_p slab-base overlaps.


class Run(NamedTuple):
    """One run: the load, the irregularity, which parts of the model move, and what is recorded."""

    load_mode: int            # LOAD_VEHICLE (the car, Hertz contact) or LOAD_CONSTANT (p_const)
    track_mode: int           # TRACK_FULL, TRACK_RIGID_SUBSTRUCTURE or TRACK_RIGID_RAIL
    x_c0: float               # car-centre position at t = 0 [m]
    speed: float              # [m/s]
    wheel_off: np.ndarray     # (4 n_cars,) wheel positions ahead of the lead car's centre [m], car by car,
                              # wheel 1 first
    car_off: np.ndarray       # (n_cars,) car-centre positions ahead of the lead car's centre [m]: 0, -L, -2L ...
    veh: np.ndarray           # (N_VEH,) vehicle parameters, indices VEH_* (every car the same)
    p_const: np.ndarray       # (4 n_cars,) wheel forces of LOAD_CONSTANT [N]
    profile: np.ndarray       # vertical irregularity [m] at prof_x0 + k prof_dx (paper Eqs. 2-3: eta)
    prof_x0: float            # [m]
    prof_dx: float            # [m]
    ramp: float               # the irregularity fades in over each wheel's first ``ramp`` metres [m] (0: none)
    active_w: float           # slabs and bases within this of a car centre are integrated [m] (<= 0: all)
    window_m: float           # fastener stresses are tracked within this of a car centre [m]
    blowup_m: float           # a wheel or rail displacement beyond this ends the run [m]
    monitored: np.ndarray     # (n_mon,) int64 fasteners whose histories are recorded
    hist_stride: int          # a history row every hist_stride steps
    inv_mass_rail: np.ndarray  # (n_f,) 1 / the modal mass of each rail mode under selective mass scaling
                               # (1 where unscaled); (0,) for none, the unscaled model
    inv_mass_slab: np.ndarray  # (n_s, n_sm) the same for the slab modes; (0, 0) for none
    inv_mass_base: np.ndarray  # (n_b, n_bm) the same for the base modes; (0, 0) for none


class Track(NamedTuple):
    """The modal track (:class:`vtdaf.model.track.TrackModel` per rail), built once per model."""

    tp: np.ndarray            # (N_TP,) scalars, indices TP_*: length [m], rail mode scale [kg^-1/2],
                              # fastener k_p [N/m], c_p [N s/m], SCC k_f [N/m^2], c_f [N s/m^2], subgrade
                              # k_s [N/m^2], c_s [N s/m^2], fastener spacing [m], slab and base width [m]
    rail_w2: np.ndarray       # (n_f,) squared rail modal frequencies [rad^2/s^2]; zero past n_rm
    n_rm: int                 # active rail modes (the first n_rm sine modes)
    psi_f: np.ndarray         # (n_f, n_sm) slab mode values at the fasteners
    chi_f: np.ndarray         # (n_f, n_bm) base mode values under the fasteners
    f_slab: np.ndarray        # (n_f,) int64 slab of each fastener
    f_base: np.ndarray        # (n_f,) int64 base under each fastener
    slab_w2: np.ndarray       # (n_sm,) squared slab bending frequencies [rad^2/s^2]
    base_w2: np.ndarray       # (n_bm,) squared base bending frequencies [rad^2/s^2]
    slab_diag: np.ndarray     # (n_sm,) int_slab psi_m^2 dx [m/kg]: the SCC layer's self term on a slab
    c_slab: np.ndarray        # (n_p,) int64 slab of each slab-base overlap
    c_base: np.ndarray        # (n_p,) int64 base of each overlap
    c_mat: np.ndarray         # (n_p, n_sm, n_bm) int_overlap psi_m chi_n dx [m/kg]
    base_scc: np.ndarray      # (n_b, n_bm, n_bm) int_{slab-covered part} chi_m chi_n dx [m/kg]
    base_sub: np.ndarray      # (n_bm,) int_base chi_m^2 dx [m/kg]: the subgrade's self term
    slab_x0: np.ndarray       # (n_s,) slab start positions [m], sorted
    slab_len: float           # slab length [m]
    base_x0: np.ndarray       # (n_b,) base start positions [m], sorted
    base_len: float           # base length [m]
    slab_f_start: np.ndarray  # (n_s + 1,) int64 first fastener of each slab (fasteners sorted by slab)


class State(NamedTuple):
    """Displacements and velocities of every DOF (in on entry, out on return; updated in place)."""

    qr: np.ndarray            # (n_f,) rail modal displacements (modes past n_rm stay 0)
    vr: np.ndarray            # (n_f,) rail modal velocities
    qs: np.ndarray            # (n_s, n_sm) slab modal displacements
    vs: np.ndarray
    qb: np.ndarray            # (n_b, n_bm) base modal displacements
    vb: np.ndarray
    zv: np.ndarray            # (N_VEH_DOF n_cars,) vehicle displacements [m, rad]; car c's at
                              # N_VEH_DOF c + Z_*, PHI_*
    vv: np.ndarray            # (N_VEH_DOF n_cars,) vehicle velocities [m/s, rad/s]


class Outputs(NamedTuple):
    """What the kernels record, preallocated by the caller (:func:`output_arrays`; the fields are described
    in :func:`vtdaf.model.kernels.explicit.run_kernel`)."""

    peaks: np.ndarray         # (2 n_cars, n_f) [Pa] per bogie: 2 c the front, 2 c + 1 the rear bogie of car c
                              # (car 0 leads); -inf on entry
    max_disp: np.ndarray      # (n_f,) [m], 0 on entry
    max_vel: np.ndarray       # (n_f,) [m/s], 0 on entry
    max_acc: np.ndarray       # (n_f,) [m/s^2], 0 on entry
    extremes: np.ndarray      # (6,)
    hist: np.ndarray          # (n_rows, HIST_WHEEL_COLS + HIST_PER_FASTENER * n_mon)


class Work(NamedTuple):
    """What one evaluation of the explicit kernel's right-hand side writes (and reads: ``act``,
    ``frozen_scc``)."""

    ar: np.ndarray            # (n_f,) rail modal accelerations
    as_: np.ndarray           # (n_s, n_sm) slab modal accelerations
    ab: np.ndarray            # (n_b, n_bm) base modal accelerations
    av: np.ndarray            # (N_VEH_DOF n_cars,) vehicle accelerations [m/s^2, rad/s^2]
    f_fast: np.ndarray        # (n_f,) fastener forces [N]
    p_out: np.ndarray         # (4 n_cars,) wheel/rail forces [N]
    wr_out: np.ndarray        # (4 n_cars,) rail displacement under each wheel [m]
    act: np.ndarray           # (6,) int64 active slabs [act0, act1), bases [act2, act3), fasteners [act4, act5)
    frozen_scc: np.ndarray    # (n_bm,) SCC forces of the held slabs on one continuous base (see _frozen_scc)
    phi_w: np.ndarray         # (4 n_cars, n_f) scratch: rail mode values at the wheels
    work_n: np.ndarray        # (n_f,) scratch: the rail's side of the sine transform
    work_n2: np.ndarray       # (max(n_f, 4 n_cars),) scratch: wheel positions (first 4 n_cars)
    us: np.ndarray            # (n_s, n_sm) scratch: k_p q_s + c_p v_s (the slabs' side of the fasteners)
    ub: np.ndarray            # (n_b, n_bm) scratch: k_f q_b + c_f v_b (the bases' side of the SCC layer)


class LowSpeedRun(NamedTuple):
    """One run of the low-speed kernel (the car on the quasi-static track): the car, the irregularity, what
    is recorded."""

    x_c0: float               # car-centre position at t = 0 [m]
    speed: float              # [m/s]
    wheel_off: np.ndarray     # (4,) wheel positions ahead of the car centre [m], wheel 1 first
    veh: np.ndarray           # (N_VEH,) vehicle parameters, indices VEH_*
    profile: np.ndarray       # vertical irregularity [m] at prof_x0 + k prof_dx
    prof_x0: float            # [m]
    prof_dx: float            # [m]
    ramp: float               # fade-in length of the irregularity [m] (0: none), as in :class:`Run`
    window_m: float           # fastener readouts are tracked within this of the car centre [m]
    spacing: float            # fastener spacing [m]; fastener i stands at (i + 1/2) spacing
    blowup_m: float           # a wheel or rail displacement beyond this ends the run [m]
    p_tol: float              # the contact forces are converged when no Newton update exceeds this [N]
    max_iter: int             # Newton iterations allowed per step
    monitored: np.ndarray     # (n_mon,) int64 fasteners whose histories are recorded
    hist_stride: int          # a history row every hist_stride steps


class LowSpeedTables(NamedTuple):
    """The quasi-static track's answer to the wheel loads, tabulated (see :mod:`vtdaf.model.low_speed`) on
    uniform grids and read by cubic (four-point) Lagrange interpolation."""

    flex: np.ndarray          # (n_c, 4, 4) rail displacement under wheel j per newton at wheel k [m/N],
                              # car centre at flex_x0 + n flex_dx
    flex_x0: float            # [m]
    flex_dx: float            # [m]
    lines: np.ndarray         # (n_f, n_loc, N_READ) readouts under fastener i per newton on the rail at
                              # (line_start[i] + m) line_dx from the track start, indices RD_*
    line_start: np.ndarray    # (n_f,) int64 grid index of each fastener's first tabulated load position
    line_dx: float            # [m]


def output_arrays(n_f, n_rows, n_monitored, n_cars=1):
    """:class:`Outputs` for ``n_f`` fasteners, ``n_rows`` history rows of ``n_monitored`` fasteners and
    ``n_cars`` cars, in the state the kernels expect on entry (peaks -inf, maxima 0, unfilled history rows
    NaN)."""
    return Outputs(peaks=np.full((2 * n_cars, n_f), -np.inf), max_disp=np.zeros(n_f),
                   max_vel=np.zeros(n_f), max_acc=np.zeros(n_f), extremes=np.zeros(6),
                   hist=np.full((n_rows, HIST_WHEEL_COLS + HIST_PER_FASTENER * n_monitored), np.nan))
