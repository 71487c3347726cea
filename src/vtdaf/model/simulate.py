"""One run of the coupled model: prepare the arrays, check the time step, call the kernel, shape the outputs.

Also the exact quasi-static reference (the v -> 0 limit of the same model), which needs no time stepping.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field

import numpy as np

from vtdaf.model import low_speed, mass_scaling
from vtdaf.model import prepared as prep_mod
from vtdaf.model.kernels.layout import (LOAD_CONSTANT, LOAD_VEHICLE, N_TP, STATUS_BLOWUP, STATUS_NONFINITE,
                                        STATUS_NO_CONVERGENCE, STATUS_OK, TP_BASE_W, TP_CF, TP_CP, TP_CS, TP_KF, TP_KP,
                                        TP_KS, TP_LENGTH, TP_RAIL_SCALE, TP_SLAB_W, TP_SPACING, TRACK_FULL,
                                        TRACK_RIGID_RAIL, TRACK_RIGID_SUBSTRUCTURE, LowSpeedRun, Run, Track,
                                        output_arrays)
from vtdaf.model.kernels.quasi_static_track import run_low_speed_kernel
from vtdaf.model.params import ModelConfig, lead_run_m
# The run's outputs and errors live with the prepared model's run (light: no scipy).
from vtdaf.model.prepared import (BLOWUP_M, KMH, START_HALF_STEP_M, BogiePeaks, DynamicRun, Prepared, SimulationError,
                                  Sizes, StabilityLimit)
from vtdaf.model.system import (TrackSystem, assemble, rail_load_vector, stable_time_step, static_solve,
                                stress_influence_lines, stress_influence_modes, verified_time_step)
from vtdaf.model.track import TrackModel, build_track
from vtdaf.model.vehicle import HalfCar, Train, half_car, train_of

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
    # not an __init__ field, so that dataclasses.replace(model, cfg=...) starts a new one: a Prepared holds
    # the config it was made from (its active window, its time steps)
    _prepared: dict = field(default_factory=dict, repr=False, init=False)

    @property
    def train(self) -> Train:
        """The cars that run (``train.cars`` of them; one, the paper's, by default)."""
        return train_of(self.cfg, self.car)

    @property
    def window_m(self) -> float:
        """Half width of the stretch around a car centre in which fastener stresses are tracked [m]."""
        return 0.5 * self.car.car_length_m + 10.0

    def x_centre0(self) -> float:
        """Car-centre position at t = 0 [m] (the leading wheelset stands at solver.start_offset_m)."""
        return self.cfg.solver.start_offset_m - self.car.wheel_offsets[0]

    def stability(self, track_mode: int = TRACK_FULL, with_car: bool = True, scaled: bool = False):
        """Stable time step of the system the kernel integrates in this track and load mode; with ``scaled``,
        of the track mass-scaled for the low-speed runs (:meth:`low_speed_inv_mass`).

        With the lead car alone for a train: the cars are not coupled, and the highest modes (a wheelset on
        its contact spring over the rail) are local to each wheel, so that the other cars do not move them."""
        key = (track_mode, with_car, self.cfg.solver.low_speed_mass_scaling_Hz) if scaled else (track_mode, with_car)
        if key not in self._stability:
            x_w = self.x_centre0() + self.car.wheel_offsets
            self._stability[key] = stable_time_step(self.track, self.system, self.car if with_car else None,
                                                    x_w, track_mode=track_mode,
                                                    inv_mass=self.low_speed_inv_mass() if scaled else None)
        return self._stability[key]

    def low_speed_inv_mass(self) -> np.ndarray:
        """1 / the modal mass of every track DOF in the low-speed runs (:mod:`vtdaf.model.mass_scaling`, cut-off
        ``solver.low_speed_mass_scaling_Hz``, which must be > 0)."""
        return mass_scaling.inverse_modal_masses(self.system, self.cfg.solver.low_speed_mass_scaling_Hz)

    def verify_time_steps(self) -> StabilityLimit:
        """Check the config's explicit time steps (``solver.dt_s`` and, where it applies on the track as it is,
        ``solver.low_speed_explicit_dt_s``) against the stability criterion of :meth:`stability` with one
        spectral radius instead of its bisection (:func:`vtdaf.model.system.verified_time_step`), and keep the
        larger step as this model's limit of the whole track with the car (a lower bound of the limit
        :meth:`stability` would find).  SimulationError naming the key when it is unstable.  A calibration
        calls this on each of its many models, where the bisection would cost more than the runs."""
        s = self.cfg.solver
        steps = [("solver.dt_s", s.dt_s)]
        # a low-speed step on the mass-scaled track is checked on that track when a low-speed run asks for its
        # stable step (:meth:`stability` with ``scaled``): a calibration that runs none pays no second solve
        if (s.low_speed_method == "explicit" and s.low_speed_explicit_dt_s > 0
                and not prep_mod.mass_scaled(self.cfg, s.low_speed_max_kmh)):
            steps.append(("solver.low_speed_explicit_dt_s", s.low_speed_explicit_dt_s))
        key, dt = max(steps, key=lambda kv: kv[1])
        key_stab = (TRACK_FULL, True)
        if key_stab not in self._stability:
            x_w = self.x_centre0() + self.car.wheel_offsets
            lim = verified_time_step(self.track, self.system, self.car, x_w, dt, track_mode=TRACK_FULL)
            if lim is None:
                raise SimulationError(f"{key} = {dt:g} s is unstable for this model (Zhai's method psi = phi = "
                                      f"0.5, the criterion of Model.stability)")
            self._stability[key_stab] = lim
        return self._stability[key_stab]

    def run_method(self, v_kmh: float, track_mode: int = TRACK_FULL, load_mode: int = LOAD_VEHICLE) -> str:
        """The method :func:`run_dynamic` uses at ``v_kmh`` [km/h] by the config
        (:func:`vtdaf.model.prepared.run_method`)."""
        return prep_mod.run_method(self.cfg, v_kmh, track_mode, load_mode)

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
        A train's lead car runs (cars - 1) pitches further, so its last car's trailing wheelset ends where the
        single car's does: the stretch every bogie of the train passes is the same.
        """
        s = self.cfg.solver
        lo = s.start_offset_m + self.cfg.daf.end_margin_m
        hi = s.start_offset_m + s.run_length_m - self.car.car_length_m - self.cfg.daf.end_margin_m
        x = self.track.fastener_x
        return np.flatnonzero((x >= lo) & (x <= hi))

    def prepared(self, full: bool = True) -> Prepared:
        """The speed- and profile-independent parts of this model's explicit runs
        (:class:`vtdaf.model.prepared.Prepared`), built on first use: the kernel's track arrays, and with
        ``full`` the stable step of the whole track with the car and the static start too (what the
        workflow's model stage saves for its dynamics jobs)."""
        key = "prepared_full" if full else "prepared"
        if key not in self._prepared:
            if full:
                base = self.prepared(False)
                xc, h = self.x_centre0(), START_HALF_STEP_M
                loads = np.full(self.train.wheel_offsets.size, self.car.static_wheel_load)
                q3, wr3 = zip(*(_static_track(self, x, TRACK_FULL, loads) for x in (xc, xc + h, xc - h)))
                low = self.stability(scaled=True) if base.low_speed_inv_mass is not None else None
                prep_mod.check_time_steps(self.cfg, self.stability(), low)
                self._prepared[key] = Prepared(**{**base.__dict__, "stability": self.stability(),
                                                   "start_q": np.array(q3), "start_wr": np.array(wr3),
                                                   "low_speed_stability": low})
            else:
                t, system = self.track, self.system
                # Fasteners are numbered along the track, so each slab's are a contiguous range starting here.
                slab_f_start = np.searchsorted(t.fastener_slab, np.arange(t.n_slabs + 1)).astype(np.int64)
                track = Track(
                    tp=self.tp, rail_w2=t.rail_omega2, n_rm=int(t.n_rail_modes), psi_f=t.psi_f, chi_f=t.chi_f,
                    f_slab=t.fastener_slab, f_base=t.fastener_base, slab_w2=t.slab_omega2, base_w2=t.base_omega2,
                    slab_diag=t.slab_scc_diag, c_slab=t.couple_slab, c_base=t.couple_base, c_mat=t.couple_matrix,
                    base_scc=t.base_scc, base_sub=t.base_sub_diag, slab_x0=t.slab_x0,
                    slab_len=float(t.slab_modes.length_m), base_x0=t.base_x0,
                    base_len=float(t.base_modes.length_m), slab_f_start=slab_f_start)
                sizes = Sizes(system.n_rail, system.n_slab_dof, t.n_slabs, t.n_bases, t.n_dst)
                inv = None
                if self.cfg.solver.low_speed_mass_scaling_Hz > 0:
                    inv = mass_scaling.kernel_arrays(self.low_speed_inv_mass(), sizes)
                self._prepared[key] = Prepared(
                    cfg=self.cfg, car=self.car, train=self.train, track_args=track, sizes=sizes, fastener_x=t.fastener_x,
                    daf_fasteners=self.daf_fasteners(), x_c0=self.x_centre0(), window_m=self.window_m,
                    low_speed_inv_mass=inv)
        return self._prepared[key]


def build_model(cfg: ModelConfig) -> Model:
    track = build_track(cfg)
    system = assemble(track)
    car = half_car(cfg)
    tp = np.zeros(N_TP)
    tp[TP_LENGTH] = track.length_m
    tp[TP_RAIL_SCALE] = track.rail_scale
    tp[TP_KP] = track.k_fastener
    tp[TP_CP] = track.c_fastener
    tp[TP_KF] = track.k_scc
    tp[TP_CF] = track.c_scc
    tp[TP_KS] = track.k_sub
    tp[TP_CS] = track.c_sub
    tp[TP_SPACING] = cfg.fastener.spacing_m
    tp[TP_SLAB_W] = track.slab_width_m
    tp[TP_BASE_W] = track.base_width_m
    return Model(cfg, track, system, car, tp)


def kernel_args(model: Model, speed_m_s: float, profile: np.ndarray, profile_dx: float, *,
                profile_x0: float = 0.0, ramp_m: float | None = None, track_mode: int = TRACK_FULL,
                load_mode: int = LOAD_VEHICLE, p_const: np.ndarray | None = None, x_c0: float | None = None,
                monitored=(), hist_stride: int = 1) -> tuple[Run, Track]:
    """The kernels' input groups ``(run, track)`` (:class:`vtdaf.model.kernels.layout.Run`, ``Track``): the one
    place that fills them, for ``run_kernel(n_steps, dt, *kernel_args(...), state, outputs)`` and
    ``accelerations_once(t, state, *kernel_args(...))``.

    ``speed_m_s`` [m/s]; ``profile`` the irregularity [m] sampled every ``profile_dx`` [m] from
    ``profile_x0``; ``ramp_m`` [m] its fade-in length (default ``solver.ramp_length_m``); ``p_const`` the
    wheel forces of ``LOAD_CONSTANT`` [N], four per car (default 0); ``x_c0`` the lead car's centre at t = 0 [m] (default
    :meth:`Model.x_centre0`); ``monitored`` the fasteners whose histories are kept, a row every
    ``hist_stride`` steps.  The active window, the stress window and the blow-up limit come from the model.
    Scalars are cast to float and int here so that every caller hits the same compiled kernel.
    """
    prep = model.prepared(full=False)
    run = prep_mod.run_args(prep, speed_m_s, profile, profile_dx, profile_x0=profile_x0, ramp_m=ramp_m,
                            track_mode=track_mode, load_mode=load_mode, p_const=p_const, x_c0=x_c0,
                            monitored=monitored, hist_stride=hist_stride)
    return run, prep.track_args


def _static_track(model: Model, x_c: float, track_mode: int, loads: np.ndarray):
    """Track modal displacements in static equilibrium under wheel loads ``loads`` [N] (every wheel of the
    train) with the lead car's centre at ``x_c`` [m], and the rail displacement under each wheel [m]."""
    track, system = model.track, model.system
    x_w = x_c + model.train.wheel_offsets
    if track_mode == TRACK_RIGID_RAIL:
        q = np.zeros(system.n_dof)
    else:
        f = rail_load_vector(track, system, x_w, loads)
        if track_mode == TRACK_RIGID_SUBSTRUCTURE:
            nr = system.n_rail
            q = np.zeros(system.n_dof)
            q[:nr] = np.linalg.solve(system.k[:nr, :nr], f[:nr])
        else:
            q = static_solve(system, f)
    wr = track.rail_shape(x_w)[:, :system.n_rail] @ q[:system.n_rail]
    return q, wr


def initial_state(model: Model, profile_x0: float, profile_dx: float, profile: np.ndarray, speed: float,
                  ramp_m: float, track_mode: int = TRACK_FULL, load_mode: int = LOAD_VEHICLE,
                  p_const: np.ndarray | None = None):
    """Static equilibrium of car and track at t = 0, moving with the car.

    Displacements are the static solution with the car at its start; velocities are those of that
    solution convected at the train speed, v d(state)/dx (central difference over 1 cm,
    :func:`vtdaf.model.prepared.convected_start`), so that the deflection bowl and the wheels following the
    profile start without a jolt.
    """
    train = model.train
    loads = p_const if load_mode == LOAD_CONSTANT else np.full(train.wheel_offsets.size, model.car.static_wheel_load)
    with_car = load_mode == LOAD_VEHICLE
    px = profile_x0 + profile_dx * np.arange(profile.size)
    xc, h = model.x_centre0(), START_HALF_STEP_M
    q3, wr3 = zip(*(_static_track(model, x, track_mode, loads) for x in (xc, xc + h, xc - h)))
    return prep_mod.convected_start(train, q3, wr3, xc, px, profile, ramp_m, speed, with_car,
                                    model.prepared(full=False).sizes)


METHODS = ("explicit", "quasi_static_track")


def run_dynamic(model: Model, v_kmh: float, profile: np.ndarray, profile_dx: float, *,
                profile_x0: float = 0.0, dt_s: float | None = None, run_length_m: float | None = None,
                track_mode: int = TRACK_FULL, load_mode: int = LOAD_VEHICLE,
                p_const: np.ndarray | None = None, monitored: list[int] | None = None,
                initial=None, label: str = "", method: str | None = None) -> DynamicRun:
    """Run the car over the track at ``v_kmh`` [km/h] with vertical irregularity ``profile`` [m].

    ``profile`` is sampled every ``profile_dx`` [m] from ``profile_x0`` along the track.  The time step is
    checked against the model's stability limit before any step is taken.

    ``method`` is ``explicit`` (the coupled kernel, :func:`vtdaf.model.kernels.explicit.run_kernel`, the reference) or
    ``quasi_static_track`` (the car dynamic on a quasi-static track, :mod:`vtdaf.model.low_speed`; the whole
    track under the car only, from its static state); None takes it from the config
    (:meth:`Model.run_method`: ``solver.low_speed_method`` at or below ``solver.low_speed_max_kmh``).
    ``dt_s`` defaults to ``solver.dt_s`` for the first (``solver.low_speed_explicit_dt_s`` at or below
    ``solver.low_speed_max_kmh`` when it is not 0) and ``solver.low_speed_dt_s`` for the second.
    """
    label = label or f"v={v_kmh:g} km/h"
    prep_mod.check_inputs(v_kmh, profile, profile_x0, profile_dx, label)
    if method is None:
        method = model.run_method(v_kmh, track_mode, load_mode) if initial is None else "explicit"
    if method not in METHODS:
        raise SimulationError(f"{label}: method must be one of {', '.join(METHODS)}, got {method!r}")
    if method == "quasi_static_track":
        if model.train.n_cars > 1:
            raise SimulationError(f"{label}: the quasi-static track carries one car; set solver.low_speed_method "
                                  f"= explicit for a train of {model.train.n_cars} cars (train.cars)")
        if track_mode != TRACK_FULL or load_mode != LOAD_VEHICLE or initial is not None:
            raise SimulationError(f"{label}: the quasi-static track carries the car on the whole track from its "
                                  f"static state only (track_mode TRACK_FULL, load_mode LOAD_VEHICLE, no initial)")
        return run_quasi_static_track(model, v_kmh, profile, profile_dx, profile_x0=profile_x0, dt_s=dt_s,
                                      run_length_m=run_length_m, monitored=monitored, label=label)
    cfg = model.cfg
    scaled = prep_mod.mass_scaled(cfg, v_kmh, track_mode, load_mode)
    lim = model.stability(track_mode, load_mode == LOAD_VEHICLE, scaled=scaled)
    dt = prep_mod.time_step(cfg, v_kmh, dt_s, lim, label)
    n_steps = prep_mod.n_steps_of(cfg, v_kmh, dt, run_length_m)
    ramp = cfg.solver.ramp_length_m
    if p_const is None:
        p_const = np.zeros(model.train.wheel_offsets.size)
    state = initial if initial is not None else initial_state(
        model, profile_x0, profile_dx, profile, v_kmh * KMH, ramp, track_mode, load_mode, p_const)
    return prep_mod.integrate(model.prepared(full=False), v_kmh, dt, n_steps, state, profile, profile_dx,
                              profile_x0=profile_x0, ramp_m=ramp, track_mode=track_mode, load_mode=load_mode,
                              p_const=p_const, monitored=monitored, lim=lim, label=label,
                              inv_mass=model.prepared(full=False).low_speed_inv_mass if scaled else None)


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
    n_steps = prep_mod.n_steps_of(cfg, v_kmh, dt_s, run_length_m)
    ramp = cfg.solver.ramp_length_m
    mon = prep_mod.monitored_fasteners(model.prepared(full=False), monitored, label)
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
    stride = prep_mod.history_stride(cfg, n_steps)
    out = output_arrays(track.n_dst, n_steps // stride, mon.size)
    args = LowSpeedRun(
        x_c0=float(x_c0), speed=float(speed), wheel_off=car.wheel_offsets, veh=car.veh,
        profile=np.ascontiguousarray(profile, dtype=float), prof_x0=float(profile_x0), prof_dx=float(profile_dx),
        ramp=float(ramp), window_m=float(window), spacing=float(cfg.fastener.spacing_m), blowup_m=BLOWUP_M,
        p_tol=CONTACT_TOL_N, max_iter=CONTACT_MAX_ITER, monitored=mon, hist_stride=int(stride))
    status, step = run_low_speed_kernel(n_steps, float(dt_s), args, tab, zv, vv, out)
    wall = time.perf_counter() - t0
    if status != STATUS_OK:
        what = {STATUS_NONFINITE: "a non-finite value (NaN or infinity)",
                STATUS_BLOWUP: f"a wheel or rail displacement beyond {BLOWUP_M:g} m (the solution blew up)",
                STATUS_NO_CONVERGENCE: "contact forces that do not converge"}[status]
        raise SimulationError(f"{label}: {what} at t = {step * dt_s:.5f} s (step {step} of {n_steps}) on the "
                              f"quasi-static track; try a smaller solver.low_speed_dt_s or check the parameters")
    return prep_mod.dynamic_run(model.prepared(full=False), v_kmh, dt_s, n_steps, wall, out, mon, lim)


@dataclass
class ReferencePassage(BogiePeaks):
    """The sigma_0 reference of Eq. 11 (``daf.reference = quasi_static``): the car passing the smooth track at
    v -> 0.  Not to be confused with ``solver.low_speed_method = quasi_static_track``, a dynamic car on a track
    held in its quasi-static shape (:func:`run_quasi_static_track`).

    Exact quasi-static (v -> 0) subgrade stress peaks under every fastener, front and rear bogie [Pa]
    (the lead car's), and every bogie's of a train (``bogie_peaks_Pa`` (2 n_cars, n_f), rows as
    :attr:`vtdaf.model.kernels.layout.Outputs.peaks`)."""

    fastener_x_m: np.ndarray
    bogie_peaks_Pa: np.ndarray
    grid_dx_m: float
    wall_s: float


def quasi_static_reference(model: Model, grid_dx_m: float | None = None) -> ReferencePassage:
    """Peak static subgrade stress at every fastener as the car rolls over a smooth or irregular rail.

    In the limit v -> 0 the half car is statically determinate, so every wheel carries its static load
    whatever the irregularity (inertia vanishes); the stress is then a superposition of influence lines
    (:func:`vtdaf.model.system.stress_influence_lines`) for car positions every ``grid_dx_m`` along the run.  The
    same window and bogie split as the dynamic kernel are applied (:func:`vtdaf.model.kernels.explicit.run_kernel`), so
    the two compare one to one; a train's wheels all carry their static loads, and its run is the lead car's.
    """
    t0 = time.perf_counter()
    car, track, cfg, train = model.car, model.track, model.cfg, model.train
    offsets = train.wheel_offsets
    dx = grid_dx_m or min(0.05, cfg.fastener.spacing_m / 8)
    off = np.round(offsets / dx).astype(int)
    if np.any(np.abs(off * dx - offsets) > 1e-9):
        dx = _common_step(offsets, dx)
        off = np.round(offsets / dx).astype(int)
    xc0 = model.x_centre0()
    n_pos = int(np.floor(lead_run_m(cfg) / dx)) + 1
    xc = xc0 + dx * np.arange(n_pos)
    # Grid of rail load positions covering every wheel position of the run.
    lo = xc[0] + offsets.min()
    grid = lo + dx * np.arange(n_pos + off.max() - off.min())
    x_f = track.fastener_x
    shapes = track.rail_shape(grid)
    bogies = np.full((2 * train.n_cars, track.n_dst), -np.inf)
    pitch, car_off = train.car_pitch_m, train.car_offsets
    # Fasteners in blocks keep the influence lines and the stress field small in memory.
    for start in range(0, track.n_dst, 64):
        blk = np.arange(start, min(start + 64, track.n_dst))
        g = stress_influence_lines(track, model.system, shapes, blk)  # (n_grid, n_blk)
        sigma = np.zeros((n_pos, blk.size))
        for o in off:
            sigma += g[o - off.min(): o - off.min() + n_pos]
        sigma *= car.static_wheel_load
        rel = x_f[None, blk] - xc[:, None]
        # the kernel's rule: the car whose territory (half a pitch about its centre) holds the fastener,
        # its front bogie ahead of its centre, its rear bogie behind; within the window of some car centre
        # (one car: the window about its centre, split at the centre)
        win = (rel <= model.window_m) & (rel >= car_off[-1] - model.window_m)
        c = np.clip(np.floor((0.5 * pitch - rel) / pitch).astype(int), 0, train.n_cars - 1)
        bg = 2 * c + (rel < car_off[c])
        for b in range(2 * train.n_cars):
            bogies[b, blk] = np.where(win & (bg == b), sigma, -np.inf).max(axis=0)
    return ReferencePassage(x_f.copy(), bogies, dx, time.perf_counter() - t0)


def _common_step(offsets: np.ndarray, dx: float) -> float:
    """Largest step <= dx that divides every wheel offset (so wheels stand on the grid)."""
    for n in range(1, 10000):
        step = dx / n
        if np.all(np.abs(offsets / step - np.round(offsets / step)) < 1e-9):
            return step
    raise SimulationError("wheel offsets share no common grid step; set a grid_dx_m")


#: Car positions per block of :func:`static_passage_kPa`: a block's rail mode values at the four wheels take
#: 4 x 256 x n_f x 8 B (4 MB with the paper's 486 rail modes), where the whole passage at once took
#: 70400 x 486 x 8 B = 274 MB for the 17600 samples of a history.  Even: OpenBLAS takes the rows of the
#: product in groups of four, and with two threads an even block (4 x 256 rows) hands each thread whole
#: groups, so the block by block values are those of one product bit for bit with two threads too (with
#: one thread they are for any block).
PASSAGE_BLOCK = 256


def static_passage_kPa(model: Model, fastener: int, x_car_m, block: int = PASSAGE_BLOCK) -> np.ndarray:
    """Quasi-static subgrade stress [kPa] under ``fastener`` with the car centre at ``x_car_m`` [m]: the
    static wheel loads times the stress influence line (:func:`vtdaf.model.system.stress_influence_modes`),
    the same superposition as the quasi-static σ0 (the model's counterpart of paper Eq. 9).

    The positions are taken ``block`` at a time into a preallocated result; each position's value is the
    same sum of the same dot products whatever the block (checked in tests/test_system.py).
    """
    x = np.asarray(x_car_m, dtype=float)
    car, track, system = model.car, model.track, model.system
    offsets = model.train.wheel_offsets
    if block < 1:
        raise ValueError(f"static_passage_kPa: block must be >= 1, got {block!r}")
    # one influence line (one static solve), evaluated at every wheel's positions block by block
    y = stress_influence_modes(track, system, np.array([fastener]))
    n_w = offsets.size
    sigma = np.empty(x.size)
    for start in range(0, x.size, block):
        xb = x[start:start + block]
        wheels_x = (xb[None, :] + offsets[:, None]).ravel()  # wheel by wheel, as one block of rows
        g = track.rail_shape(wheels_x)[:, :system.n_rail] @ y
        sigma[start:start + xb.size] = car.static_wheel_load * g[:, 0].reshape(n_w, xb.size).sum(axis=0)
    return sigma / 1e3
