"""A model prepared once per config for its explicit runs, and one run on it.

Everything an explicit run of the car over the whole track needs that depends neither on the speed nor on
the profile: the kernel's :class:`vtdaf.model.kernels.layout.Track` arrays, the car, the stretch of fasteners that
gives DAF samples, the stable time step of the coupled system and the track's static states with the car at
its start.  :meth:`vtdaf.model.simulate.Model.prepared` builds it (the eigen-solution of the stable step and
three static solves need scipy); :func:`save` writes it as one ``.npz`` file and :func:`load` reads it back
with numpy alone, so that a job that runs one scenario imports neither scipy nor pandas and repeats none of
that work (the workflow's ``model`` stage writes ``results/model/prepared.npz`` once per config and every
``dynamics`` job reads it).

:func:`run` is the explicit run itself, the one that :func:`vtdaf.model.simulate.run_dynamic` makes too:
the time step chosen and checked, the state at t = 0 convected from the static states, the kernel called,
its outputs shaped into a :class:`DynamicRun`.  The arrays are stored as they were computed, so a run on a
loaded model gives the same bytes as a run on the model built in the same process.
"""

from __future__ import annotations

import io as _io
import json
import math
import time
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np

from vtdaf import tables
from vtdaf.model.kernels.explicit import run_kernel
from vtdaf.model.kernels.layout import (LOAD_VEHICLE, N_VEH_DOF, STATUS_NONFINITE, STATUS_OK, TRACK_FULL, Outputs, Run,
                                        State, Track, output_arrays)
from vtdaf.model.params import ModelConfig, from_dict, lead_run_m
from vtdaf.model.vehicle import HalfCar, Train, train_of

KMH = 1.0 / 3.6
BLOWUP_M = 0.1  # a wheel or rail displacement beyond this ends a run [m]
#: Half the distance over which the static start is differenced to give the start velocities [m].
START_HALF_STEP_M = 0.005
#: Version of the .npz layout written by :func:`save`.
FORMAT_VERSION = 2


class SimulationError(RuntimeError):
    """A run that cannot be carried out or went wrong; the message names the scenario and what happened."""


class StabilityLimit(NamedTuple):
    """Stable time step of Zhai's method for one system (:func:`vtdaf.model.system.stable_time_step`)."""

    dt_max_s: float          # largest stable time step [s]
    omega_max_rad_s: float   # highest natural frequency of the linearised coupled system [rad/s]
    xi_at_max: float         # its damping ratio [-]
    governing: str           # which subsystem the mode lives in


class BogiePeaks:
    """The lead car's two rows of a ``bogie_peaks_Pa`` array (2 n_cars, n_f) [Pa], by name: what a run, its
    reference passage and its sigma_0 reference share (one car: the paper's front and rear bogie)."""

    bogie_peaks_Pa: np.ndarray

    @property
    def peak_front_Pa(self) -> np.ndarray:
        """Peak stress under the lead car's front bogie [Pa] (row 0 of ``bogie_peaks_Pa``)."""
        return self.bogie_peaks_Pa[0]

    @property
    def peak_rear_Pa(self) -> np.ndarray:
        """Peak stress under the lead car's rear bogie [Pa] (row 1 of ``bogie_peaks_Pa``)."""
        return self.bogie_peaks_Pa[1]


@dataclass
class DynamicRun(BogiePeaks):
    """Outputs of one dynamic run (SI units)."""

    v_kmh: float
    dt_s: float
    n_steps: int
    wall_s: float
    fastener_x_m: np.ndarray
    #: (2 n_cars, n_f) peak stress per bogie [Pa] (kernels.layout.Outputs.peaks: 2 c front, 2 c + 1 rear of car c)
    bogie_peaks_Pa: np.ndarray
    base_disp_max_m: np.ndarray
    base_vel_max_m_s: np.ndarray
    base_acc_max_m_s2: np.ndarray
    wheel_force_max_N: float
    wheel_force_min_N: float
    rail_disp_max_m: float
    fastener_force_max_N: float
    scc_stress_max_Pa: float
    subgrade_stress_max_Pa: float
    monitored: np.ndarray
    history: np.ndarray  # see kernels.layout.HIST_*; rows = samples
    stability: object = None


def history_columns(monitored: np.ndarray) -> list[tuple[str, str]]:
    """(name, unit) of every history column (the units of :data:`vtdaf.tables.HISTORY`); names end in their
    unit."""
    names = ["t_s", "x_car_m", *(f"wheel{j + 1}_force_N" for j in range(4)),
             *(f"wheel{j + 1}_rail_disp_m" for j in range(4))]
    for i in monitored:
        names += [f"f{i}_fastener_force_N", f"f{i}_scc_stress_Pa", f"f{i}_subgrade_stress_Pa", f"f{i}_base_disp_m",
                  f"f{i}_base_vel_m_s", f"f{i}_base_acc_m_s2"]
    return list(tables.HISTORY.units_for(names).items())


class Sizes(NamedTuple):
    """How a track DOF vector splits into the kernel's arrays: rail DOFs, slab and base DOFs, slabs, bases
    and fasteners (the sine transforms' size)."""

    n_rail: int
    n_slab_dof: int
    n_slabs: int
    n_bases: int
    n_dst: int


def split_dofs(q: np.ndarray, sizes: Sizes):
    """Split a track DOF vector into (rail (n_dst,), slabs (n_s, n_sm), bases (n_b, n_bm)) kernel arrays."""
    nr, ns = sizes.n_rail, sizes.n_slab_dof
    qr = np.zeros(sizes.n_dst)
    qr[:nr] = q[:nr]
    qs = q[nr:nr + ns].reshape(sizes.n_slabs, -1).copy()
    qb = q[nr + ns:].reshape(sizes.n_bases, -1).copy()
    return qr, qs, qb


@dataclass
class Prepared:
    """A model's speed- and profile-independent parts of an explicit run (see the module docstring).

    ``stability`` is the stable step of the whole track with the car; ``start_q`` (3, n_dof) and ``start_wr``
    (3, 4) the track's static modal displacements and the rail displacement under each wheel [m] with the
    static wheel loads on it and the car centre at ``x_c0`` and ``x_c0 ± START_HALF_STEP_M`` (the run's
    start; they do not depend on the profile).  Both are None where only the kernel arrays were asked for.
    With ``solver.low_speed_mass_scaling_Hz`` > 0, ``low_speed_inv_mass`` holds the kernel's inverse modal
    masses of the low-speed runs (rail, slabs, bases: :mod:`vtdaf.model.mass_scaling`) and
    ``low_speed_stability`` the stable step of that scaled system (None beside the kernel arrays alone);
    without, both are None.
    """

    cfg: ModelConfig
    car: HalfCar
    train: Train
    track_args: Track
    sizes: Sizes
    fastener_x: np.ndarray
    daf_fasteners: np.ndarray
    x_c0: float
    window_m: float
    stability: StabilityLimit | None = None
    start_q: np.ndarray | None = None
    start_wr: np.ndarray | None = None
    low_speed_inv_mass: tuple | None = None
    low_speed_stability: StabilityLimit | None = None


# --- one run ------------------------------------------------------------------------------------------

def run_method(cfg: ModelConfig, v_kmh: float, track_mode: int = TRACK_FULL,
               load_mode: int = LOAD_VEHICLE) -> str:
    """The method a run at ``v_kmh`` [km/h] uses by the config: ``solver.low_speed_method`` at or below
    ``solver.low_speed_max_kmh`` for the whole track under the car (the only case the quasi-static track is
    made for), ``explicit`` otherwise (the only method :func:`run` makes)."""
    s = cfg.solver
    if v_kmh <= s.low_speed_max_kmh and track_mode == TRACK_FULL and load_mode == LOAD_VEHICLE:
        return s.low_speed_method
    return "explicit"


def mass_scaled(cfg: ModelConfig, v_kmh: float, track_mode: int = TRACK_FULL, load_mode: int = LOAD_VEHICLE) -> bool:
    """Whether an explicit run at ``v_kmh`` [km/h] is made on the mass-scaled track
    (:mod:`vtdaf.model.mass_scaling`): with ``solver.low_speed_mass_scaling_Hz`` > 0, at or below
    ``solver.low_speed_max_kmh``, the car on the whole track (the runs the low-speed step is for)."""
    s = cfg.solver
    return (s.low_speed_mass_scaling_Hz > 0 and v_kmh <= s.low_speed_max_kmh and track_mode == TRACK_FULL
            and load_mode == LOAD_VEHICLE)


def time_step(cfg: ModelConfig, v_kmh: float, dt_s: float | None, lim: StabilityLimit, label: str) -> float:
    """The explicit run's time step [s]: ``dt_s``, or ``solver.dt_s`` (``solver.low_speed_explicit_dt_s``
    at or below ``solver.low_speed_max_kmh`` when it is not 0); refused, naming the key, above the stable
    step ``lim``."""
    dt, key = cfg.solver.dt_s if dt_s is None else dt_s, "solver.dt_s"
    if dt_s is None and v_kmh <= cfg.solver.low_speed_max_kmh and cfg.solver.low_speed_explicit_dt_s > 0:
        dt, key = cfg.solver.low_speed_explicit_dt_s, "solver.low_speed_explicit_dt_s"
    if dt > lim.dt_max_s:
        raise SimulationError(
            f"{label}: {key} = {dt:g} s is unstable; the limit is {lim.dt_max_s:.4g} s (highest natural "
            f"frequency {lim.omega_max_rad_s / 2 / np.pi:.0f} Hz in the {lim.governing}, damping ratio "
            f"{lim.xi_at_max:.3f}, Zhai's method psi = phi = 0.5)")
    return dt


def check_time_steps(cfg: ModelConfig, lim: StabilityLimit, low_lim: StabilityLimit | None = None) -> None:
    """Refuse, before any run, a ``solver.dt_s`` or (where the explicit method runs the low speeds)
    ``solver.low_speed_explicit_dt_s`` above the stable step ``lim`` of the whole track with the car, or
    ``low_lim`` of the mass-scaled one where the low speeds run on it (:func:`mass_scaled`)."""
    time_step(cfg, math.inf, None, lim, "config")
    if cfg.solver.low_speed_method == "explicit":
        v = cfg.solver.low_speed_max_kmh
        scaled = mass_scaled(cfg, v)
        if scaled and low_lim is None:
            raise ValueError("check_time_steps: the low-speed runs are mass-scaled; give their stable step")
        time_step(cfg, v, None, low_lim if scaled else lim, "config")


def check_inputs(v_kmh: float, profile: np.ndarray, profile_x0: float, profile_dx: float, label: str) -> None:
    """Refuse a speed that is not > 0 and a profile [m] that is not finite, naming the place."""
    if not np.isfinite(v_kmh) or v_kmh <= 0:
        raise SimulationError(f"{label}: speed must be > 0 km/h, got {v_kmh!r}")
    bad = np.flatnonzero(~np.isfinite(profile))
    if bad.size:
        raise SimulationError(f"{label}: the irregularity profile is not finite at x = {profile_x0 + bad[0] * profile_dx:g} m")


def convected_start(train: Train, q3: np.ndarray, wr3: np.ndarray, x_c: float, profile_x: np.ndarray,
                    profile: np.ndarray, ramp_m: float, speed: float, with_car: bool, sizes: Sizes) -> State:
    """The state at t = 0 from the static states with the lead car's centre at x_c, x_c + h and x_c - h
    (rows of ``q3``, ``wr3``; h = START_HALF_STEP_M): displacements of the first, velocities those of the
    static solution convected at the train speed ``speed`` [m/s], v d(state)/dx by the central difference,
    so that the deflection bowl and the wheels following the profile start without a jolt."""
    h = START_HALF_STEP_M
    zv3 = []
    offsets = train.wheel_offsets
    for x, wr in zip((x_c, x_c + h, x_c - h), wr3, strict=True):
        x_w = x + offsets
        eta = np.zeros(offsets.size) if ramp_m > 0 else np.interp(x_w, profile_x, profile)
        zv3.append(train.static_state(wr, eta) if with_car else np.zeros(N_VEH_DOF * train.n_cars))
    q, q_a, q_b = q3
    dq = speed * (q_a - q_b) / (2 * h)
    vv = speed * (zv3[1] - zv3[2]) / (2 * h)
    qr, qs, qb = split_dofs(q, sizes)
    vr, vs, vb = split_dofs(dq, sizes)
    return State(qr, vr, qs, vs, qb, vb, zv3[0], vv)


def run_args(prep: Prepared, speed_m_s: float, profile: np.ndarray, profile_dx: float, *, profile_x0: float = 0.0,
             ramp_m: float | None = None, track_mode: int = TRACK_FULL, load_mode: int = LOAD_VEHICLE,
             p_const: np.ndarray | None = None, x_c0: float | None = None, monitored=(),
             hist_stride: int = 1, inv_mass: tuple | None = None) -> Run:
    """The kernels' :class:`vtdaf.model.kernels.layout.Run` group (see :func:`vtdaf.model.simulate.kernel_args`).
    Scalars are cast to float and int here so that every caller hits the same compiled kernel."""
    train, cfg = prep.train, prep.cfg
    return Run(
        load_mode=int(load_mode), track_mode=int(track_mode),
        x_c0=float(prep.x_c0 if x_c0 is None else x_c0), speed=float(speed_m_s),
        wheel_off=train.wheel_offsets, car_off=train.car_offsets, veh=train.car.veh,
        p_const=np.zeros(train.wheel_offsets.size) if p_const is None else np.asarray(p_const, dtype=float),
        profile=np.ascontiguousarray(profile, dtype=float), prof_x0=float(profile_x0), prof_dx=float(profile_dx),
        ramp=float(cfg.solver.ramp_length_m if ramp_m is None else ramp_m),
        active_w=float(cfg.solver.active_window_m), window_m=float(prep.window_m), blowup_m=BLOWUP_M,
        monitored=np.asarray(monitored, dtype=np.int64), hist_stride=int(hist_stride),
        **_inv_mass_fields(inv_mass))


def _inv_mass_fields(inv_mass: tuple | None) -> dict:
    """The Run's inverse modal masses: ``inv_mass`` (rail, slabs, bases: :attr:`Prepared.low_speed_inv_mass`),
    or the empty arrays of the unscaled model."""
    if inv_mass is None:
        return dict(inv_mass_rail=np.zeros(0), inv_mass_slab=np.zeros((0, 0)), inv_mass_base=np.zeros((0, 0)))
    r, s, b = (np.ascontiguousarray(a, dtype=float) for a in inv_mass)
    return dict(inv_mass_rail=r, inv_mass_slab=s, inv_mass_base=b)


def monitored_fasteners(prep: Prepared, monitored: list[int] | None, label: str) -> np.ndarray:
    """The monitored fasteners' indices (``solver.monitored_fasteners`` by default; -1: the one nearest mid-run)."""
    n_f = prep.sizes.n_dst
    if monitored is None:
        monitored = list(prep.cfg.solver.monitored_fasteners)
    daf_idx = prep.daf_fasteners
    mid = int(daf_idx[daf_idx.size // 2]) if daf_idx.size else n_f // 2
    mon = np.array([mid if i < 0 else i for i in monitored], dtype=np.int64)
    if np.any(mon >= n_f):
        raise SimulationError(f"{label}: solver.monitored_fasteners must be < {n_f}, got {monitored}")
    return mon


def history_stride(cfg: ModelConfig, n_steps: int) -> int:
    """Steps between stored history samples: at most ``solver.max_history_samples`` of them."""
    return max(1, -(-n_steps // cfg.solver.max_history_samples))


def dynamic_run(prep: Prepared, v_kmh: float, dt: float, n_steps: int, wall: float, out: Outputs,
                mon: np.ndarray, lim) -> DynamicRun:
    """The :class:`DynamicRun` of a kernel's outputs; ``out.extremes`` holds the wheel force maximum and minimum,
    the rail displacement, fastener force, SCC and subgrade stress maxima, in that order."""
    ext = out.extremes
    return DynamicRun(
        v_kmh=v_kmh, dt_s=dt, n_steps=n_steps, wall_s=wall, fastener_x_m=prep.fastener_x.copy(),
        bogie_peaks_Pa=out.peaks, base_disp_max_m=out.max_disp,
        base_vel_max_m_s=out.max_vel, base_acc_max_m_s2=out.max_acc, wheel_force_max_N=ext[0],
        wheel_force_min_N=ext[1], rail_disp_max_m=ext[2], fastener_force_max_N=ext[3], scc_stress_max_Pa=ext[4],
        subgrade_stress_max_Pa=ext[5], monitored=mon, history=out.hist, stability=lim)


def integrate(prep: Prepared, v_kmh: float, dt: float, n_steps: int, state: State, profile: np.ndarray,
              profile_dx: float, *, profile_x0: float, ramp_m: float, track_mode: int, load_mode: int,
              p_const: np.ndarray, monitored: list[int] | None, lim, label: str,
              inv_mass: tuple | None = None) -> DynamicRun:
    """Call the explicit kernel for ``n_steps`` steps of ``dt`` [s] from ``state`` (copied) and shape its
    outputs; a non-finite value or a runaway is raised as :class:`SimulationError` with the time it happened.
    ``inv_mass``: the mass-scaled track's inverse modal masses (:attr:`Prepared.low_speed_inv_mass`), or
    None for the track as it is."""
    state = State(*(np.array(a, dtype=float, copy=True) for a in state))
    mon = monitored_fasteners(prep, monitored, label)
    stride = history_stride(prep.cfg, n_steps)
    out = output_arrays(prep.sizes.n_dst, n_steps // stride, mon.size, prep.train.n_cars)
    run = run_args(prep, v_kmh * KMH, profile, profile_dx, profile_x0=profile_x0, ramp_m=ramp_m,
                   track_mode=track_mode, load_mode=load_mode, p_const=p_const, monitored=mon, hist_stride=stride,
                   inv_mass=inv_mass)
    t0 = time.perf_counter()
    status, step = run_kernel(n_steps, dt, run, prep.track_args, state, out)
    wall = time.perf_counter() - t0
    if status != STATUS_OK:
        what = "a non-finite value (NaN or infinity)" if status == STATUS_NONFINITE else \
            f"a wheel or rail displacement beyond {BLOWUP_M:g} m (the solution blew up)"
        raise SimulationError(f"{label}: {what} at t = {step * dt:.5f} s (step {step} of {n_steps}); "
                              f"try a smaller solver.dt_s or check the parameters")
    return dynamic_run(prep, v_kmh, dt, n_steps, wall, out, mon, lim)


def n_steps_of(cfg: ModelConfig, v_kmh: float, dt: float, run_length_m: float | None = None) -> int:
    """Steps of ``dt`` [s] over the run length at ``v_kmh`` [km/h]: by default ``solver.run_length_m``, and
    for a train (``train.cars`` > 1) that plus (cars - 1) car pitches, so that its last car runs the single
    car's run (:func:`vtdaf.model.params.lead_run_m`)."""
    run = lead_run_m(cfg) if run_length_m is None else run_length_m
    return int(round(run / (v_kmh * KMH * dt)))


def run(prep: Prepared, v_kmh: float, profile: np.ndarray, profile_dx: float, *, profile_x0: float = 0.0,
        monitored: list[int] | None = None, label: str = "") -> DynamicRun:
    """The explicit run of the car over the whole track at ``v_kmh`` [km/h] on ``profile`` [m] (sampled every
    ``profile_dx`` [m] from ``profile_x0``), from its static start, as
    :func:`vtdaf.model.simulate.run_dynamic` makes it with the config's explicit method (bit for bit)."""
    if prep.stability is None or prep.start_q is None:
        raise ValueError("this prepared model holds the kernel arrays only (no stable step, no static start)")
    label = label or f"v={v_kmh:g} km/h"
    check_inputs(v_kmh, profile, profile_x0, profile_dx, label)
    cfg = prep.cfg
    scaled = mass_scaled(cfg, v_kmh)
    lim = prep.low_speed_stability if scaled else prep.stability
    dt = time_step(cfg, v_kmh, None, lim, label)
    n_steps = n_steps_of(cfg, v_kmh, dt)
    ramp = cfg.solver.ramp_length_m
    px = profile_x0 + profile_dx * np.arange(profile.size)
    state = convected_start(prep.train, prep.start_q, prep.start_wr, prep.x_c0, px, profile, ramp, v_kmh * KMH,
                            True, prep.sizes)
    return integrate(prep, v_kmh, dt, n_steps, state, profile, profile_dx, profile_x0=profile_x0, ramp_m=ramp,
                     track_mode=TRACK_FULL, load_mode=LOAD_VEHICLE,
                     p_const=np.zeros(prep.train.wheel_offsets.size), monitored=monitored, lim=lim,
                     label=label, inv_mass=prep.low_speed_inv_mass if scaled else None)


def warm_up(prep: Prepared) -> float:
    """One step of :func:`run`'s kernel on a flat rail: compiles the kernel for exactly the argument types of
    :func:`run` into numba's on-disk cache (or loads it from there), so that the runs that follow, in this
    process or in the workflow's dynamics jobs, find it compiled.  Returns the wall time [s]."""
    t0 = time.perf_counter()
    flat = np.zeros(8)
    px = np.arange(flat.size) * 1e3
    state = convected_start(prep.train, prep.start_q, prep.start_wr, prep.x_c0, px, flat, 0.0, 1.0, True,
                            prep.sizes)
    integrate(prep, 3.6, prep.cfg.solver.dt_s, 1, state, flat, 1e3, profile_x0=0.0, ramp_m=0.0,
              track_mode=TRACK_FULL, load_mode=LOAD_VEHICLE,
              p_const=np.zeros(prep.train.wheel_offsets.size), monitored=None,
              lim=prep.stability, label="warm-up")
    return time.perf_counter() - t0


def time_step_columns(prep: Prepared, speeds_kmh) -> dict:
    """How the runs at ``speeds_kmh`` [km/h] are integrated by the config: the method, the time step [s] and
    the number of steps of the explicit runs (NaN and 0 for another method), the mass-scaling cut-off of the
    track they run on (0: none; :mod:`vtdaf.model.mass_scaling`), beside the stable step of that track with
    the car and its governing mode; units :data:`vtdaf.tables.TIME_STEPS`."""
    cfg = prep.cfg
    v = np.array([float(x) for x in speeds_kmh])
    methods = [run_method(cfg, x) for x in v]
    scaled = [m == "explicit" and mass_scaled(cfg, x) for x, m in zip(v, methods)]
    lims = [prep.low_speed_stability if sc else prep.stability for sc in scaled]
    dt = np.array([time_step(cfg, x, None, lim, "config") if m == "explicit" else np.nan
                   for x, m, lim in zip(v, methods, lims)])
    steps = np.array([n_steps_of(cfg, x, d) if m == "explicit" else 0 for x, d, m in zip(v, dt, methods)],
                     dtype=np.int64)
    return {"v_kmh": v, "method": np.array(methods, dtype=object), "dt_s": dt, "n_steps": steps,
            "mass_scaling_Hz": np.array([cfg.solver.low_speed_mass_scaling_Hz if sc else 0.0 for sc in scaled]),
            "stable_dt_s": np.array([lim.dt_max_s for lim in lims]),
            "highest_frequency_Hz": np.array([lim.omega_max_rad_s / (2 * np.pi) for lim in lims]),
            "damping_ratio": np.array([lim.xi_at_max for lim in lims]),
            "governing": np.array([lim.governing for lim in lims], dtype=object)}


# --- the run's tables, as columns (pandas-free; vtdaf.model.scenario makes DataFrames of them) -------------


def scenario_keys(n: int, v_kmh: float, lam: float, seed: int) -> dict[str, np.ndarray]:
    """The key columns ``v_kmh`` [km/h], ``lam`` [-], ``seed`` [-] of a scenario's table of ``n`` rows."""
    return {"v_kmh": np.full(n, float(v_kmh)), "lam": np.full(n, float(lam)),
            "seed": np.full(n, int(seed), dtype=np.int64)}


def peaks_columns(run: DynamicRun, daf_fasteners: np.ndarray, v_kmh: float, lam: float, seed: int) -> dict:
    """Per-fastener peaks of a run (every fastener; -inf where the car never came near), units
    :data:`vtdaf.tables.PEAKS`; ``in_daf_stretch`` marks ``daf_fasteners``.  A
    train's further cars add ``peak_car<c>_front_Pa`` and ``peak_car<c>_rear_Pa`` (c = 2, 3, ...; the
    ``peak_front_Pa`` and ``peak_rear_Pa`` columns are the lead car's)."""
    n = run.fastener_x_m.size
    cols = {**scenario_keys(n, v_kmh, lam, seed), "fastener": np.arange(n, dtype=np.int64),
            "x_m": run.fastener_x_m, "in_daf_stretch": np.isin(np.arange(n), daf_fasteners),
            "peak_front_Pa": run.peak_front_Pa, "peak_rear_Pa": run.peak_rear_Pa,
            "base_disp_max_m": run.base_disp_max_m, "base_vel_max_m_s": run.base_vel_max_m_s,
            "base_acc_max_m_s2": run.base_acc_max_m_s2}
    bogies = run.bogie_peaks_Pa
    for c in range(1, bogies.shape[0] // 2):
        cols[f"peak_car{c + 1}_front_Pa"], cols[f"peak_car{c + 1}_rear_Pa"] = bogies[2 * c], bogies[2 * c + 1]
    return cols


def history_table_columns(run: DynamicRun, v_kmh: float, lam: float, seed: int) -> tuple[dict, dict]:
    """Monitored time histories of a run, one row per stored time (:func:`history_columns`), with the
    scenario's keys first; returns (columns, units)."""
    cols = history_columns(run.monitored)
    hist = run.history[~np.isnan(run.history[:, 0])]
    columns = {**scenario_keys(hist.shape[0], v_kmh, lam, seed),
               **{name: hist[:, k] for k, (name, _) in enumerate(cols)}}
    units = tables.HISTORY.units_for(columns)
    return columns, units


# --- the file ------------------------------------------------------------------------------------------

def save(prep: Prepared, path) -> None:
    """Write ``prep`` (with its stable step and static start) as one ``.npz`` file at ``path`` (atomically:
    :func:`vtdaf.io.atomic_write`).  The config goes in as JSON with its hash, so :func:`load` can refuse a
    file made for another config."""
    if prep.stability is None or prep.start_q is None:
        raise ValueError("save: the prepared model needs its stable step and static start")
    meta = {"format_version": FORMAT_VERSION, "config": prep.cfg.to_dict(), "config_hash": prep.cfg.config_hash(),
            "x_c0": prep.x_c0, "window_m": prep.window_m, "sizes": list(prep.sizes),
            "static_wheel_load": prep.car.static_wheel_load, "stability": list(prep.stability),
            "low_speed_stability": None if prep.low_speed_stability is None else list(prep.low_speed_stability)}
    arrays = {f"track_{k}": np.asarray(v) for k, v in prep.track_args._asdict().items()}
    arrays.update(car_veh=prep.car.veh, car_wheel_offsets=prep.car.wheel_offsets, fastener_x=prep.fastener_x,
                  daf_fasteners=prep.daf_fasteners, start_q=prep.start_q, start_wr=prep.start_wr,
                  meta=np.frombuffer(json.dumps(meta, sort_keys=True).encode(), dtype=np.uint8))
    if prep.low_speed_inv_mass is not None:
        arrays.update({f"low_speed_inv_mass_{part}": a
                       for part, a in zip(INV_MASS_PARTS, prep.low_speed_inv_mass, strict=True)})
    save_arrays(path, arrays)


#: The parts of :attr:`Prepared.low_speed_inv_mass`, in order (the file's ``low_speed_inv_mass_*`` arrays).
INV_MASS_PARTS = ("rail", "slab", "base")


def save_arrays(path, arrays: dict) -> None:
    """Write ``arrays`` ({name: array}) as one ``.npz`` file at ``path``, atomically
    (:func:`vtdaf.io.atomic_write`), readable by ``np.load``: the same arrays give the same bytes."""
    import zipfile

    from vtdaf.io import atomic_write  # (pyarrow, which the writer has loaded anyway; the loader needs numpy only)

    def write(tmp):
        # np.savez's layout (one .npy per array in a zip), written here with a fixed member date: np.savez
        # stamps the time of writing, and the same config should give the same bytes
        with zipfile.ZipFile(tmp, "w", compression=zipfile.ZIP_STORED) as zf:
            for key, value in arrays.items():
                buf = _io.BytesIO()
                np.lib.format.write_array(buf, np.asanyarray(value), allow_pickle=False)
                zf.writestr(zipfile.ZipInfo(f"{key}.npy", date_time=(1980, 1, 1, 0, 0, 0)), buf.getvalue())

    atomic_write(path, write)


def load(path, cfg: ModelConfig | None = None) -> Prepared:
    """Read a prepared model written by :func:`save`.  With ``cfg``, the file must have been made for it
    (same config hash), else :class:`SimulationError` names both hashes."""
    with np.load(path, allow_pickle=False) as z:
        meta = json.loads(z["meta"].tobytes())
        if meta.get("format_version") != FORMAT_VERSION:
            raise SimulationError(f"{path}: prepared-model format {meta.get('format_version')!r}, this vtdaf "
                                  f"reads {FORMAT_VERSION}; rebuild it (the workflow's model stage)")
        if cfg is not None and meta["config_hash"] != cfg.config_hash():
            raise SimulationError(f"{path} was prepared for config {meta['config_hash']}, not for this config "
                                  f"({cfg.config_hash()}); rebuild it (the workflow's model stage)")
        fields = {}
        # np.load hands out read-only views of the archive's buffer; numba compiles read-only arrays as a type
        # of their own, so every array is copied into the writable arrays the other callers pass.
        def arr(key):
            return np.array(z[key])

        for name in Track._fields:
            a = arr(f"track_{name}")
            if a.ndim == 0:  # the scalars, saved as 0-d arrays: back to the Python int or float the kernel is compiled for
                a = int(a) if np.issubdtype(a.dtype, np.integer) else float(a)
            fields[name] = a
        car = HalfCar(veh=arr("car_veh"), wheel_offsets=arr("car_wheel_offsets"),
                      static_wheel_load=float(meta["static_wheel_load"]))
        st = meta["stability"]
        low = meta["low_speed_stability"]
        inv = None
        if "low_speed_inv_mass_rail" in z:
            inv = tuple(arr(f"low_speed_inv_mass_{p}") for p in INV_MASS_PARTS)
        cfg = cfg if cfg is not None else from_dict(meta["config"])
        return Prepared(cfg=cfg, car=car, train=train_of(cfg, car),
                        track_args=Track(**fields), sizes=Sizes(*meta["sizes"]), fastener_x=arr("fastener_x"),
                        daf_fasteners=arr("daf_fasteners"), x_c0=float(meta["x_c0"]), window_m=float(meta["window_m"]),
                        stability=_limit(st),
                        start_q=arr("start_q"), start_wr=arr("start_wr"), low_speed_inv_mass=inv,
                        low_speed_stability=None if low is None else _limit(low))


def _limit(values) -> StabilityLimit:
    """A :class:`StabilityLimit` from its JSON list."""
    return StabilityLimit(float(values[0]), float(values[1]), float(values[2]), str(values[3]))
