"""One run of the coupled model: prepare the arrays, check the time step, call the kernel, shape the outputs.

Also the exact quasi-static reference (the v -> 0 limit of the same model), which needs no time stepping.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field

import numpy as np

from vtdaf.model import kernels as dyn
from vtdaf.model import low_speed
from vtdaf.model.params import ModelConfig
from vtdaf.model.system import TrackSystem, assemble, rail_load_vector, stable_time_step, static_solve, stress_influence_lines
from vtdaf.model.track import TrackModel, build_track
from vtdaf.model.vehicle import HalfCar, half_car, static_state

KMH = 1.0 / 3.6


class SimulationError(RuntimeError):
    """A run that cannot be carried out or went wrong; the message names the scenario and what happened."""


@dataclass
class Model:
    """A configuration turned into kernel-ready arrays (built once, reused for every run)."""

    cfg: ModelConfig
    track: TrackModel
    system: TrackSystem
    car: HalfCar
    tp: np.ndarray = field(repr=False)
    _stability: dict = field(default_factory=dict, repr=False)
    _low_speed: dict = field(default_factory=dict, repr=False)

    @property
    def window_m(self) -> float:
        """Half width of the stretch around the car centre in which fastener stresses are tracked [m]."""
        return 0.5 * self.car.car_length_m + 10.0

    def x_centre0(self) -> float:
        """Car-centre position at t = 0 [m] (the leading wheelset stands at solver.start_offset_m)."""
        return self.cfg.solver.start_offset_m - self.car.wheel_offsets[0]

    def stability(self, track_mode: int = dyn.TRACK_FULL, with_car: bool = True):
        """Stable time step of the system the kernel integrates in this track and load mode."""
        key = (track_mode, with_car)
        if key not in self._stability:
            x_w = self.x_centre0() + self.car.wheel_offsets
            self._stability[key] = stable_time_step(self.track, self.system, self.car if with_car else None,
                                                    x_w, track_mode=track_mode)
        return self._stability[key]

    def run_method(self, v_kmh: float, track_mode: int = dyn.TRACK_FULL, load_mode: int = dyn.LOAD_VEHICLE) -> str:
        """The method :func:`run_dynamic` uses at ``v_kmh`` [km/h] by the config: ``solver.low_speed_method``
        at or below ``solver.low_speed_max_kmh`` for the whole track under the car (the only case the
        quasi-static track is made for), the explicit kernel otherwise."""
        s = self.cfg.solver
        if v_kmh <= s.low_speed_max_kmh and track_mode == dyn.TRACK_FULL and load_mode == dyn.LOAD_VEHICLE:
            return s.low_speed_method
        return "explicit"

    def slow_expansion(self) -> low_speed.SlowExpansion:
        """The quasi-static track's speed-independent coefficients (:func:`vtdaf.model.low_speed.slow_expansion`),
        built on first use."""
        if "expansion" not in self._low_speed:
            self._low_speed["expansion"] = low_speed.slow_expansion(self.track, self.system)
        return self._low_speed["expansion"]

    def daf_fasteners(self) -> np.ndarray:
        """Indices of the fasteners that give DAF samples.

        Rule: a fastener counts when the leading wheelset has not yet reached it at t = 0 and the trailing
        wheelset has passed it at the end of the run, so that both bogies pass over it completely while
        the car runs; ``daf.end_margin_m`` shrinks that stretch at both ends.  With the paper's 220 m run and
        a 20 m car this is the 200 m the whole car passes: 318 fasteners at 0.63 m (the paper reports 317).
        """
        s = self.cfg.solver
        lo = s.start_offset_m + self.cfg.daf.end_margin_m
        hi = s.start_offset_m + s.run_length_m - self.car.car_length_m - self.cfg.daf.end_margin_m
        x = self.track.fastener_x
        return np.flatnonzero((x >= lo) & (x <= hi))


def build_model(cfg: ModelConfig) -> Model:
    track = build_track(cfg)
    system = assemble(track)
    car = half_car(cfg)
    tp = np.zeros(dyn.N_TP)
    tp[dyn.TP_LENGTH] = track.length_m
    tp[dyn.TP_RAIL_SCALE] = track.rail_scale
    tp[dyn.TP_KP] = track.k_fastener
    tp[dyn.TP_CP] = track.c_fastener
    tp[dyn.TP_KF] = track.k_scc
    tp[dyn.TP_CF] = track.c_scc
    tp[dyn.TP_KS] = track.k_sub
    tp[dyn.TP_CS] = track.c_sub
    tp[dyn.TP_SPACING] = cfg.fastener.spacing_m
    tp[dyn.TP_SLAB_W] = track.slab_width_m
    tp[dyn.TP_BASE_W] = track.base_width_m
    return Model(cfg, track, system, car, tp)


@dataclass
class DynamicRun:
    """Outputs of one dynamic run (SI units)."""

    v_kmh: float
    dt_s: float
    n_steps: int
    wall_s: float
    fastener_x_m: np.ndarray
    peak_front_Pa: np.ndarray
    peak_rear_Pa: np.ndarray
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
    history: np.ndarray  # see kernels.HIST_*; rows = samples
    stability: object = None


def history_columns(monitored: np.ndarray) -> list[tuple[str, str]]:
    """(name, unit) of every history column; names end in their unit."""
    cols = [("t_s", "s"), ("x_car_m", "m")]
    cols += [(f"wheel{j + 1}_force_N", "N") for j in range(4)]
    cols += [(f"wheel{j + 1}_rail_disp_m", "m") for j in range(4)]
    for i in monitored:
        cols += [(f"f{i}_fastener_force_N", "N"), (f"f{i}_scc_stress_Pa", "Pa"),
                 (f"f{i}_subgrade_stress_Pa", "Pa"), (f"f{i}_base_disp_m", "m"), (f"f{i}_base_vel_m_s", "m/s"),
                 (f"f{i}_base_acc_m_s2", "m/s^2")]
    return cols


BLOWUP_M = 0.1  # a wheel or rail displacement beyond this ends a run [m]


def kernel_args(model: Model, speed_m_s: float, profile: np.ndarray, profile_dx: float, *,
                profile_x0: float = 0.0, ramp_m: float | None = None, track_mode: int = dyn.TRACK_FULL,
                load_mode: int = dyn.LOAD_VEHICLE, p_const: np.ndarray | None = None, x_c0: float | None = None,
                monitored=(), hist_stride: int = 1) -> tuple[dyn.Run, dyn.Track]:
    """The kernels' input groups ``(run, track)`` (:class:`vtdaf.model.kernels.Run`, ``Track``): the one
    place that fills them, for ``run_kernel(n_steps, dt, *kernel_args(...), state, outputs)`` and
    ``accelerations_once(t, state, *kernel_args(...))``.

    ``speed_m_s`` [m/s]; ``profile`` the irregularity [m] sampled every ``profile_dx`` [m] from
    ``profile_x0``; ``ramp_m`` [m] its fade-in length (default ``solver.ramp_length_m``); ``p_const`` the four
    wheel forces of ``LOAD_CONSTANT`` [N] (default 0); ``x_c0`` the car centre at t = 0 [m] (default
    :meth:`Model.x_centre0`); ``monitored`` the fasteners whose histories are kept, a row every
    ``hist_stride`` steps.  The active window, the stress window and the blow-up limit come from the model.
    Scalars are cast to float and int here so that every caller hits the same compiled kernel.
    """
    car, t, cfg = model.car, model.track, model.cfg
    run = dyn.Run(
        load_mode=int(load_mode), track_mode=int(track_mode),
        x_c0=float(model.x_centre0() if x_c0 is None else x_c0), speed=float(speed_m_s),
        wheel_off=car.wheel_offsets, veh=car.veh,
        p_const=np.zeros(dyn.N_WHEELS) if p_const is None else np.asarray(p_const, dtype=float),
        profile=np.ascontiguousarray(profile, dtype=float), prof_x0=float(profile_x0), prof_dx=float(profile_dx),
        ramp=float(cfg.solver.ramp_length_m if ramp_m is None else ramp_m),
        active_w=float(cfg.solver.active_window_m), window_m=float(model.window_m), blowup_m=BLOWUP_M,
        monitored=np.asarray(monitored, dtype=np.int64), hist_stride=int(hist_stride))
    # Fasteners are numbered along the track, so each slab's are a contiguous range starting here.
    slab_f_start = np.searchsorted(t.fastener_slab, np.arange(t.n_slabs + 1)).astype(np.int64)
    track = dyn.Track(
        tp=model.tp, rail_w2=t.rail_omega2, n_rm=int(t.n_rail_modes), psi_f=t.psi_f, chi_f=t.chi_f,
        f_slab=t.fastener_slab, f_base=t.fastener_base, slab_w2=t.slab_omega2, base_w2=t.base_omega2,
        slab_diag=t.slab_scc_diag, c_slab=t.couple_slab, c_base=t.couple_base, c_mat=t.couple_matrix,
        base_scc=t.base_scc, base_sub=t.base_sub_diag, slab_x0=t.slab_x0, slab_len=float(t.slab_modes.length_m),
        base_x0=t.base_x0, base_len=float(t.base_modes.length_m), slab_f_start=slab_f_start)
    return run, track


def _static_configuration(model: Model, x_c: float, profile_x: np.ndarray, profile: np.ndarray, ramp_m: float,
                          track_mode: int, loads: np.ndarray, with_car: bool):
    """Track (modal) and vehicle displacements in static equilibrium with the car centre at ``x_c``."""
    car, track, system = model.car, model.track, model.system
    x_w = x_c + car.wheel_offsets
    if track_mode == dyn.TRACK_RIGID_RAIL:
        q = np.zeros(system.n_dof)
    else:
        f = rail_load_vector(track, system, x_w, loads)
        if track_mode == dyn.TRACK_RIGID_SUBSTRUCTURE:
            nr = system.n_rail
            q = np.zeros(system.n_dof)
            q[:nr] = np.linalg.solve(system.k[:nr, :nr], f[:nr])
        else:
            q = static_solve(system, f)
    wr = track.rail_shape(x_w)[:, :system.n_rail] @ q[:system.n_rail]
    eta = np.zeros(4) if ramp_m > 0 else np.interp(x_w, profile_x, profile)
    zv = static_state(car, wr, eta) if with_car else np.zeros(dyn.N_VEH_DOF)
    return q, zv


def initial_state(model: Model, profile_x0: float, profile_dx: float, profile: np.ndarray, speed: float,
                  ramp_m: float, track_mode: int = dyn.TRACK_FULL, load_mode: int = dyn.LOAD_VEHICLE,
                  p_const: np.ndarray | None = None):
    """Static equilibrium of car and track at t = 0, moving with the car.

    Displacements are the static solution with the car at its start; velocities are those of that
    solution convected at the train speed, v d(state)/dx (central difference over 1 cm), so that the
    deflection bowl and the wheels following the profile start without a jolt.
    """
    loads = p_const if load_mode == dyn.LOAD_CONSTANT else np.full(4, model.car.static_wheel_load)
    with_car = load_mode == dyn.LOAD_VEHICLE
    px = profile_x0 + profile_dx * np.arange(profile.size)
    xc = model.x_centre0()
    q, zv = _static_configuration(model, xc, px, profile, ramp_m, track_mode, loads, with_car)
    h = 0.005
    q_a, z_a = _static_configuration(model, xc + h, px, profile, ramp_m, track_mode, loads, with_car)
    q_b, z_b = _static_configuration(model, xc - h, px, profile, ramp_m, track_mode, loads, with_car)
    dq = speed * (q_a - q_b) / (2 * h)
    vv = speed * (z_a - z_b) / (2 * h)
    system, track = model.system, model.track
    qr, qs, qb = system.split(q, track)
    vr, vs, vb = system.split(dq, track)
    return dyn.State(qr, vr, qs, vs, qb, vb, zv, vv)


METHODS = ("explicit", "quasi_static_track")


def run_dynamic(model: Model, v_kmh: float, profile: np.ndarray, profile_dx: float, *,
                profile_x0: float = 0.0, dt_s: float | None = None, run_length_m: float | None = None,
                track_mode: int = dyn.TRACK_FULL, load_mode: int = dyn.LOAD_VEHICLE,
                p_const: np.ndarray | None = None, monitored: list[int] | None = None,
                initial=None, label: str = "", method: str | None = None) -> DynamicRun:
    """Run the car over the track at ``v_kmh`` [km/h] with vertical irregularity ``profile`` [m].

    ``profile`` is sampled every ``profile_dx`` [m] from ``profile_x0`` along the track.  The time step is
    checked against the model's stability limit before any step is taken.

    ``method`` is ``explicit`` (the coupled kernel, :func:`vtdaf.model.kernels.run_kernel`, the reference) or
    ``quasi_static_track`` (the car dynamic on a quasi-static track, :mod:`vtdaf.model.low_speed`; the whole
    track under the car only, from its static state); None takes it from the config
    (:meth:`Model.run_method`: ``solver.low_speed_method`` at or below ``solver.low_speed_max_kmh``).
    ``dt_s`` defaults to ``solver.dt_s`` for the first (``solver.low_speed_explicit_dt_s`` at or below
    ``solver.low_speed_max_kmh`` when it is not 0) and ``solver.low_speed_dt_s`` for the second.
    """
    cfg = model.cfg
    label = label or f"v={v_kmh:g} km/h"
    if not np.isfinite(v_kmh) or v_kmh <= 0:
        raise SimulationError(f"{label}: speed must be > 0 km/h, got {v_kmh!r}")
    bad = np.flatnonzero(~np.isfinite(profile))
    if bad.size:
        raise SimulationError(f"{label}: the irregularity profile is not finite at x = {profile_x0 + bad[0] * profile_dx:g} m")
    if method is None:
        method = model.run_method(v_kmh, track_mode, load_mode) if initial is None else "explicit"
    if method not in METHODS:
        raise SimulationError(f"{label}: method must be one of {', '.join(METHODS)}, got {method!r}")
    if method == "quasi_static_track":
        if track_mode != dyn.TRACK_FULL or load_mode != dyn.LOAD_VEHICLE or initial is not None:
            raise SimulationError(f"{label}: the quasi-static track carries the car on the whole track from its "
                                  f"static state only (track_mode TRACK_FULL, load_mode LOAD_VEHICLE, no initial)")
        return run_quasi_static_track(model, v_kmh, profile, profile_dx, profile_x0=profile_x0, dt_s=dt_s,
                                      run_length_m=run_length_m, monitored=monitored, label=label)
    dt, key = cfg.solver.dt_s if dt_s is None else dt_s, "solver.dt_s"
    if dt_s is None and v_kmh <= cfg.solver.low_speed_max_kmh and cfg.solver.low_speed_explicit_dt_s > 0:
        dt, key = cfg.solver.low_speed_explicit_dt_s, "solver.low_speed_explicit_dt_s"
    lim = model.stability(track_mode, load_mode == dyn.LOAD_VEHICLE)
    if dt > lim.dt_max_s:
        raise SimulationError(
            f"{label}: {key} = {dt:g} s is unstable; the limit is {lim.dt_max_s:.4g} s (highest natural "
            f"frequency {lim.omega_max_rad_s / 2 / np.pi:.0f} Hz in the {lim.governing}, damping ratio "
            f"{lim.xi_at_max:.3f}, Zhai's method psi = phi = 0.5)")
    speed = v_kmh * KMH
    run = cfg.solver.run_length_m if run_length_m is None else run_length_m
    n_steps = int(round(run / (speed * dt)))
    ramp = cfg.solver.ramp_length_m
    if p_const is None:
        p_const = np.zeros(4)
    state = initial if initial is not None else initial_state(
        model, profile_x0, profile_dx, profile, speed, ramp, track_mode, load_mode, p_const)
    state = dyn.State(*(np.array(a, dtype=float, copy=True) for a in state))

    n_f = model.track.n_dst
    mon = _monitored(model, monitored, label)
    stride = _history_stride(model, n_steps)
    out = dyn.output_arrays(n_f, n_steps // stride, mon.size)
    args = kernel_args(model, speed, profile, profile_dx, profile_x0=profile_x0, ramp_m=ramp, track_mode=track_mode,
                       load_mode=load_mode, p_const=p_const, monitored=mon, hist_stride=stride)

    t0 = time.perf_counter()
    status, step = dyn.run_kernel(n_steps, dt, *args, state, out)
    wall = time.perf_counter() - t0
    if status != dyn.STATUS_OK:
        what = "a non-finite value (NaN or infinity)" if status == dyn.STATUS_NONFINITE else \
            f"a wheel or rail displacement beyond {BLOWUP_M:g} m (the solution blew up)"
        raise SimulationError(f"{label}: {what} at t = {step * dt:.5f} s (step {step} of {n_steps}); "
                              f"try a smaller solver.dt_s or check the parameters")
    return _dynamic_run(model, v_kmh, dt, n_steps, wall, out, mon, lim)


def _history_stride(model: Model, n_steps: int) -> int:
    """Steps between stored history samples: at most ``solver.max_history_samples`` of them."""
    return max(1, -(-n_steps // model.cfg.solver.max_history_samples))


def _dynamic_run(model: Model, v_kmh: float, dt: float, n_steps: int, wall: float, out: dyn.Outputs,
                 mon: np.ndarray, lim) -> DynamicRun:
    """The :class:`DynamicRun` of a kernel's outputs; ``out.extremes`` holds the wheel force maximum and minimum,
    the rail displacement, fastener force, SCC and subgrade stress maxima, in that order."""
    ext = out.extremes
    return DynamicRun(
        v_kmh=v_kmh, dt_s=dt, n_steps=n_steps, wall_s=wall, fastener_x_m=model.track.fastener_x.copy(),
        peak_front_Pa=out.peak_front, peak_rear_Pa=out.peak_rear, base_disp_max_m=out.max_disp,
        base_vel_max_m_s=out.max_vel, base_acc_max_m_s2=out.max_acc, wheel_force_max_N=ext[0],
        wheel_force_min_N=ext[1], rail_disp_max_m=ext[2], fastener_force_max_N=ext[3], scc_stress_max_Pa=ext[4],
        subgrade_stress_max_Pa=ext[5], monitored=mon, history=out.hist, stability=lim)


def _monitored(model: Model, monitored: list[int] | None, label: str) -> np.ndarray:
    """The monitored fasteners' indices (``solver.monitored_fasteners`` by default; -1: the one nearest mid-run)."""
    n_f = model.track.n_dst
    if monitored is None:
        monitored = list(model.cfg.solver.monitored_fasteners)
    daf_idx = model.daf_fasteners()
    mid = int(daf_idx[daf_idx.size // 2]) if daf_idx.size else n_f // 2
    mon = np.array([mid if i < 0 else i for i in monitored], dtype=np.int64)
    if np.any(mon >= n_f):
        raise SimulationError(f"{label}: solver.monitored_fasteners must be < {n_f}, got {monitored}")
    return mon


#: Newton tolerance of the quasi-static contact [N]: far below anything a stress peak resolves (1e-9 of a
#: static wheel load), far above the round-off of the 4 x 4 solve.
CONTACT_TOL_N = 1e-4
CONTACT_MAX_ITER = 30


def run_quasi_static_track(model: Model, v_kmh: float, profile: np.ndarray, profile_dx: float, *,
                           profile_x0: float = 0.0, dt_s: float | None = None, run_length_m: float | None = None,
                           monitored: list[int] | None = None, label: str = "",
                           order: int = low_speed.DEFAULT_ORDER) -> DynamicRun:
    """:func:`run_dynamic` by the car on the quasi-static track (:mod:`vtdaf.model.low_speed`), what
    ``run_dynamic(..., method="quasi_static_track")`` calls; ``order`` is that of the track's expansion
    (LS1) (0: the static track alone; the default 2), ``dt_s`` defaults to ``solver.low_speed_dt_s``.

    The car starts in the explicit run's initial state (:func:`initial_state`).  The outputs are those of
    the explicit run, with the base velocity and acceleration the finite differences in time of the
    quasi-static base displacement.  ``wall_s`` counts the tables (and the model's speed-independent
    coefficients when this run builds them) and the stepping.
    """
    label = label or f"v={v_kmh:g} km/h"
    dt_s = model.cfg.solver.low_speed_dt_s if dt_s is None else dt_s
    cfg, car, track = model.cfg, model.car, model.track
    t0 = time.perf_counter()
    speed = v_kmh * KMH
    run = cfg.solver.run_length_m if run_length_m is None else run_length_m
    n_steps = int(round(run / (speed * dt_s)))
    ramp = cfg.solver.ramp_length_m
    mon = _monitored(model, monitored, label)
    state = initial_state(model, profile_x0, profile_dx, profile, speed, ramp)
    zv, vv = state.zv.copy(), state.vv.copy()
    x_c0 = model.x_centre0()
    x_c1 = x_c0 + speed * dt_s * n_steps
    window = model.window_m
    reach = window + float(np.max(np.abs(car.wheel_offsets))) + 0.1
    x_f = track.fastener_x
    tracked = np.flatnonzero((x_f >= x_c0 - window - 1.0) & (x_f <= x_c1 + window + 1.0))
    tab = low_speed.tables(track, model.slow_expansion(), car.wheel_offsets, speed, (x_c0, x_c1),
                           np.union1d(tracked, mon), reach, order=order)
    # the least stable step over the run's car positions, every 20th of the table's (0.4 m)
    lim = low_speed.car_stability(car, tab.flex[::20])
    if dt_s > lim.dt_max_s:
        raise SimulationError(
            f"{label}: solver.low_speed_dt_s = {dt_s:g} s is unstable for the car on the quasi-static track; the "
            f"limit is {lim.dt_max_s:.4g} s (highest natural frequency {lim.omega_max_rad_s / 2 / np.pi:.0f} Hz, "
            f"{lim.governing}, damping ratio {lim.xi_at_max:.3f}, Zhai's method psi = phi = 0.5)")
    stride = _history_stride(model, n_steps)
    out = dyn.output_arrays(track.n_dst, n_steps // stride, mon.size)
    args = dyn.LowSpeedRun(
        x_c0=float(x_c0), speed=float(speed), wheel_off=car.wheel_offsets, veh=car.veh,
        profile=np.ascontiguousarray(profile, dtype=float), prof_x0=float(profile_x0), prof_dx=float(profile_dx),
        ramp=float(ramp), window_m=float(window), spacing=float(cfg.fastener.spacing_m), blowup_m=BLOWUP_M,
        p_tol=CONTACT_TOL_N, max_iter=CONTACT_MAX_ITER, monitored=mon, hist_stride=int(stride))
    status, step = dyn.run_low_speed_kernel(n_steps, float(dt_s), args, tab, zv, vv, out)
    wall = time.perf_counter() - t0
    if status != dyn.STATUS_OK:
        what = {dyn.STATUS_NONFINITE: "a non-finite value (NaN or infinity)",
                dyn.STATUS_BLOWUP: f"a wheel or rail displacement beyond {BLOWUP_M:g} m (the solution blew up)",
                dyn.STATUS_NO_CONVERGENCE: "contact forces that do not converge"}[status]
        raise SimulationError(f"{label}: {what} at t = {step * dt_s:.5f} s (step {step} of {n_steps}) on the "
                              f"quasi-static track; try a smaller solver.low_speed_dt_s or check the parameters")
    return _dynamic_run(model, v_kmh, dt_s, n_steps, wall, out, mon, lim)


@dataclass
class QuasiStatic:
    """Exact quasi-static (v -> 0) subgrade stress peaks under every fastener, front and rear bogie [Pa]."""

    fastener_x_m: np.ndarray
    peak_front_Pa: np.ndarray
    peak_rear_Pa: np.ndarray
    grid_dx_m: float
    wall_s: float


def quasi_static_reference(model: Model, grid_dx_m: float | None = None) -> QuasiStatic:
    """Peak static subgrade stress at every fastener as the car rolls over a smooth or irregular rail.

    In the limit v -> 0 the half car is statically determinate, so every wheel carries its static load
    whatever the irregularity (inertia vanishes); the stress is then a superposition of influence lines
    (:func:`vtdaf.model.system.stress_influence_lines`) for car positions every ``grid_dx_m`` along the run.  The
    same window and front/rear split as the dynamic kernel are applied, so the two compare one to one.
    """
    t0 = time.perf_counter()
    car, track, cfg = model.car, model.track, model.cfg
    dx = grid_dx_m or min(0.05, cfg.fastener.spacing_m / 8)
    off = np.round(car.wheel_offsets / dx).astype(int)
    if np.any(np.abs(off * dx - car.wheel_offsets) > 1e-9):
        dx = _common_step(car.wheel_offsets, dx)
        off = np.round(car.wheel_offsets / dx).astype(int)
    xc0 = model.x_centre0()
    n_pos = int(np.floor(cfg.solver.run_length_m / dx)) + 1
    xc = xc0 + dx * np.arange(n_pos)
    # Grid of rail load positions covering every wheel position of the run.
    lo = xc[0] + car.wheel_offsets.min()
    grid = lo + dx * np.arange(n_pos + off.max() - off.min())
    x_f = track.fastener_x
    shapes = track.rail_shape(grid)
    front = np.full(track.n_dst, -np.inf)
    rear = np.full(track.n_dst, -np.inf)
    # Fasteners in blocks keep the influence lines and the stress field small in memory.
    for start in range(0, track.n_dst, 64):
        blk = np.arange(start, min(start + 64, track.n_dst))
        g = stress_influence_lines(track, model.system, shapes, blk)  # (n_grid, n_blk)
        sigma = np.zeros((n_pos, blk.size))
        for o in off:
            sigma += g[o - off.min(): o - off.min() + n_pos]
        sigma *= car.static_wheel_load
        rel = x_f[None, blk] - xc[:, None]
        win = np.abs(rel) <= model.window_m
        front[blk] = np.where(win & (rel >= 0), sigma, -np.inf).max(axis=0)
        rear[blk] = np.where(win & (rel < 0), sigma, -np.inf).max(axis=0)
    return QuasiStatic(x_f.copy(), front, rear, dx, time.perf_counter() - t0)


def _common_step(offsets: np.ndarray, dx: float) -> float:
    """Largest step <= dx that divides every wheel offset (so wheels stand on the grid)."""
    for n in range(1, 10000):
        step = dx / n
        if np.all(np.abs(offsets / step - np.round(offsets / step)) < 1e-9):
            return step
    raise SimulationError("wheel offsets share no common grid step; set a grid_dx_m")


def static_passage_kPa(model: Model, fastener: int, x_car_m) -> np.ndarray:
    """Quasi-static subgrade stress [kPa] under ``fastener`` with the car centre at ``x_car_m`` [m]: the
    static wheel loads times the stress influence line (:func:`vtdaf.model.system.stress_influence_lines`),
    the same superposition as the quasi-static σ0 (the model's counterpart of paper Eq. 9)."""
    x = np.asarray(x_car_m, dtype=float)
    # one influence line (one static solve) evaluated at every wheel's positions
    wheels_x = (x[None, :] + model.car.wheel_offsets[:, None]).ravel()
    g = stress_influence_lines(model.track, model.system, model.track.rail_shape(wheels_x), np.array([fastener]))
    sigma = model.car.static_wheel_load * g[:, 0].reshape(model.car.wheel_offsets.size, x.size).sum(axis=0)
    return sigma / 1e3
