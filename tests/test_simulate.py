"""Moving-load checks of the engine: Fryba's closed form, time-step convergence, the time-step and blow-up guards.

Default rail (EI_r = 2.059e11 x 3.217e-5 = 6.624e6 N m^2, m_r = 60.64 kg/m) on the default fasteners
(K_p = 3.75e7 N/m, C_p = 3.625e4 N s/m every l_s = 0.63 m), so k = K_p / l_s = 5.952e7 N/m^2,
c = C_p / l_s = 5.754e4 N s/m^2; critical speed (4 k EI / m^2)^(1/4) = 809 m/s.  Tracks are shortened
to 9 slabs (51.03 m, 81 fasteners).
"""

import re

import numpy as np
import pytest
from scipy.integrate import quad

from vtdaf.model import irregularity as irr
from vtdaf.model import simulate as sim
from vtdaf.model.prepared import SimulationError
from vtdaf.model import system as sy
from vtdaf.model.kernels.explicit import accelerations_once
from vtdaf.model.kernels.layout import (HIST_WHEEL_COLS, LOAD_CONSTANT, STATUS_NONFINITE, STATUS_OK, TRACK_FULL,
                                        TRACK_RIGID_SUBSTRUCTURE)

P = 70.0e3  # the moving load [N]


# --------------------------------------------------------------------------- closed form (Fryba)


class SteadyBeam:
    """Steady state of an infinite Euler-Bernoulli beam on a Kelvin foundation under a moving load P.

    Moving frame s = x - v t: EI w'''' + m v^2 w'' - c v w' + k w = P delta(s).  With w(s) = (1/2 pi)
    int W(kappa) e^(i kappa s) dkappa, W = P / p(kappa), p = EI kappa^4 - m v^2 kappa^2 - i c v kappa + k.
    Closing the contour above for s > 0 and below for s < 0:
    w(s) = i sum_{Im kappa_j > 0} P e^(i kappa_j s) / p'(kappa_j)  (s >= 0),
    w(s) = -i sum_{Im kappa_j < 0} P e^(i kappa_j s) / p'(kappa_j)  (s < 0).
    ``kappa_max`` (optional) instead truncates the Fourier integral at |kappa| <= kappa_max, which is what a
    finite set of sine modes represents.
    """

    def __init__(self, ei, m, k, c, v):
        self.ei, self.m, self.k, self.c, self.v = ei, m, k, c, v
        self.roots = np.roots([ei, 0.0, -m * v * v, -1j * c * v, k])

    def _dp(self, z):
        return 4 * self.ei * z**3 - 2 * self.m * self.v**2 * z - 1j * self.c * self.v

    def w(self, s, deriv=0):
        s = np.atleast_1d(np.asarray(s, dtype=float))
        out = np.zeros(s.shape)
        for z in self.roots:
            term = P * (1j * z) ** deriv * np.exp(1j * z * s) / self._dp(z)
            if z.imag > 0:
                out += np.where(s >= 0, (1j * term).real, 0.0)
            else:
                out += np.where(s < 0, (-1j * term).real, 0.0)
        return out

    def w_fourier(self, s, kappa_max, deriv=0):
        def f(kap):
            return (P * (1j * kap) ** deriv * np.exp(1j * kap * s)
                    / (self.ei * kap**4 - self.m * self.v**2 * kap**2 - 1j * self.c * self.v * kap + self.k)).real
        scale = self.k / P
        return quad(lambda kap: scale * f(kap), -kappa_max, kappa_max, limit=2000, epsabs=0.0,
                    epsrel=1e-9)[0] / (2 * np.pi * scale)


def _foundation(cfg):
    ei = cfg.rail.elastic_modulus_Pa * cfg.rail.second_moment_m4
    return ei, cfg.rail.mass_per_length_kg_m, cfg.fastener.stiffness_N_m / cfg.fastener.spacing_m, \
        cfg.fastener.damping_N_s_m / cfg.fastener.spacing_m


def test_closed_form_limits(engine_cfg):
    """The residue formula: static limit = P xi / (2k) e^(-xi|s|)(cos + sin); at 300 m/s it equals the
    numerical Fourier integral; with damping the deflection peak lags behind the load."""
    ei, m, k, c = _foundation(engine_cfg())
    xi = (k / (4 * ei)) ** 0.25
    s = np.array([-3.0, -1.0, -0.2, 0.0, 0.2, 1.0, 3.0])
    static = P * xi / (2 * k) * np.exp(-xi * np.abs(s)) * (np.cos(xi * np.abs(s)) + np.sin(xi * np.abs(s)))
    np.testing.assert_allclose(SteadyBeam(ei, m, k, c, 1e-6).w(s), static, rtol=1e-9, atol=1e-9 * static.max())
    beam = SteadyBeam(ei, m, k, c, 300.0)
    for si in s:
        assert beam.w(si)[0] == pytest.approx(beam.w_fourier(si, 400.0), rel=1e-6, abs=1e-12)
        assert beam.w(si, 1)[0] == pytest.approx(beam.w_fourier(si, 400.0, 1), rel=1e-4, abs=1e-9)
    grid = np.linspace(-3, 3, 6001)
    assert grid[np.argmax(beam.w(grid))] < -0.05
    assert (4 * k * ei / m**2) ** 0.25 == pytest.approx(809.3, rel=1e-3)


def test_discrete_fasteners_equal_winkler_in_modal_space(engine_cfg):
    """Rigid slabs: the rail's modal stiffness and damping from N discrete fasteners are diagonal,
    omega_k^2 + (K_p / l_s) / m_r and (C_p / l_s) / m_r, for every mode k < N (discrete orthogonality of the
    sine transform) -- a continuous Winkler foundation k = K_p / l_s, c = C_p / l_s.  Mode k = N sees the
    fasteners twice (sin^2 = 1 at every fastener), so the equivalence needs rail_modes < N.  The kernel's
    rail accelerations at a random rail state follow the same diagonal law.  9 slabs, N = 81."""
    cfg = engine_cfg()
    ei, m, k, c = _foundation(cfg)
    for n_modes in (80, 81):
        model = sim.build_model(engine_cfg(solver={"rail_modes": n_modes}))
        tr, system = model.track, model.system
        n_f = tr.n_dst
        nr = system.n_rail
        assert (n_f, nr) == (81, n_modes)
        kappa = np.arange(1, nr + 1) * np.pi / tr.length_m
        k_diag = ei * kappa**4 / m + k / m
        c_diag = np.full(nr, c / m)
        k_diag[n_f - 1:] += k / m  # the k = N mode
        c_diag[n_f - 1:] += c / m
        np.testing.assert_allclose(system.k[:nr, :nr], np.diag(k_diag), rtol=1e-12, atol=1e-9 * k / m)
        np.testing.assert_allclose(system.c[:nr, :nr], np.diag(c_diag), rtol=1e-12, atol=1e-9 * c / m)

        rng = np.random.default_rng(3)
        qr, vr = np.zeros(n_f), np.zeros(n_f)
        qr[:nr] = rng.standard_normal(nr) * 1e-4
        vr[:nr] = rng.standard_normal(nr) * 1e-2
        state = sim.initial_state(model, 0.0, 1.0, np.zeros(4), 1.0, 0.0, track_mode=TRACK_RIGID_SUBSTRUCTURE,
                                  load_mode=LOAD_CONSTANT, p_const=np.zeros(4))._replace(qr=qr, vr=vr)
        ar = accelerations_once(0.0, state, *sim.kernel_args(
            model, 10.0, np.zeros(4), 1.0, ramp_m=0.0, track_mode=TRACK_RIGID_SUBSTRUCTURE,
            load_mode=LOAD_CONSTANT, x_c0=30.0)).ar
        expected = -(k_diag * qr[:nr] + c_diag * vr[:nr])
        np.testing.assert_allclose(ar[:nr], expected, rtol=1e-9, atol=1e-9 * np.abs(expected).max())


@pytest.mark.parametrize("v_m_s", [100.0, 300.0])
def test_fryba_moving_load(engine_cfg, kernel_run, v_m_s):
    """Constant load P = 70 kN on wheel 1 (the others unloaded), rigid substructure, 80 rail modes (< N = 81:
    exact Winkler equivalence, see above), dt = 2.5e-5 s, from static equilibrium at x = 20.5 m for 20 m.

    After the start transient (> 4.5 m travelled) the rail deflection under the load, the whole deflected
    shape around the load (final state, |s| <= 5 m) and its peak match the infinite-beam closed form to 3 %;
    the 80 sine modes resolve |kappa| <= (N - 1/2) pi / L = 4.96 /m, and the closed form truncated there
    matches to 0.05 % (the full one is 1.3 % higher: modal truncation of the point load).  The fastener
    force history k_p w + c_p dw/dt at a fastener is the support reaction profile l_s (k w - c v w').
    """
    cfg = engine_cfg(start_offset_m=20.5, run_length_m=20.0, solver={"rail_modes": 80})
    model = sim.build_model(cfg)
    tr = model.track
    ei, m, k, c = _foundation(cfg)
    beam = SteadyBeam(ei, m, k, c, v_m_s)
    kappa_c = (tr.n_rail_modes + 0.5) * np.pi / tr.length_m
    p_const = np.array([P, 0.0, 0.0, 0.0])
    i_mon = 52  # fastener at 33.08 m
    run = sim.run_dynamic(model, v_m_s * 3.6, np.zeros(4), 100.0, dt_s=2.5e-5,
                          track_mode=TRACK_RIGID_SUBSTRUCTURE, load_mode=LOAD_CONSTANT,
                          p_const=p_const, monitored=[i_mon])
    h = run.history
    # History columns (prepared.history_columns): 1 car position, 6 wheel 1 rail displacement, then per
    # monitored fastener from HIST_WHEEL_COLS: fastener force first.
    x_load = h[:, 1] + model.car.wheel_offsets[0]
    steady = (x_load > 25.0) & (x_load < 40.0)
    w_under = h[steady, 6]
    w0 = beam.w(0.0)[0]
    w0_trunc = beam.w_fourier(0.0, kappa_c)
    assert np.ptp(w_under) < 2e-3 * w0  # steady: the load sees a uniform foundation
    assert np.mean(w_under) == pytest.approx(w0, rel=0.03)
    assert np.mean(w_under) == pytest.approx(w0_trunc, rel=5e-4)
    # The run starts from the static deflection (truncated static closed form), not the steady state.
    static = SteadyBeam(ei, m, k, c, 1e-6).w_fourier(0.0, kappa_c)
    assert h[0, 6] == pytest.approx(static, rel=2e-3)
    # Fastener force history: support reaction profile.
    s = tr.fastener_x[i_mon] - x_load
    near = np.abs(s) < 5.0
    f_eng = h[near, HIST_WHEEL_COLS]
    f_trunc = np.array([cfg.fastener.spacing_m * (k * beam.w_fourier(si, kappa_c) - c * v_m_s *
                                                  beam.w_fourier(si, kappa_c, 1)) for si in s[near][::8]])
    np.testing.assert_allclose(f_eng[::8], f_trunc, rtol=0, atol=3e-3 * f_trunc.max())
    f_full = cfg.fastener.spacing_m * (k * beam.w(s[near]) - c * v_m_s * beam.w(s[near], 1))
    assert f_eng.max() == pytest.approx(f_full.max(), rel=0.03)

    # Final deflected shape: the same run again, 15 m, through the kernel integrating our state in place.
    state = sim.initial_state(model, 0.0, 1.0, np.zeros(4), v_m_s, 0.0, track_mode=TRACK_RIGID_SUBSTRUCTURE,
                              load_mode=LOAD_CONSTANT, p_const=p_const)
    kernel_run(model, v_m_s * 3.6, 15.0 / v_m_s, state, dt=2.5e-5, track_mode=TRACK_RIGID_SUBSTRUCTURE,
               load_mode=LOAD_CONSTANT, p_const=p_const)
    x_end = cfg.solver.start_offset_m + 15.0
    s_grid = np.linspace(-5.0, 5.0, 401)
    w_eng = tr.rail_shape(x_end + s_grid) @ state.qr
    w_full = beam.w(s_grid)
    assert w_eng.max() == pytest.approx(w_full.max(), rel=0.03)
    assert s_grid[np.argmax(w_eng)] == pytest.approx(s_grid[np.argmax(w_full)], abs=0.05)
    np.testing.assert_allclose(w_eng, w_full, rtol=0, atol=0.03 * w_full.max())
    w_trunc = np.array([beam.w_fourier(si, kappa_c) for si in s_grid[::10]])
    np.testing.assert_allclose(w_eng[::10], w_trunc, rtol=0, atol=1e-3 * w_full.max())


# --------------------------------------------------------------------------- time step


def test_time_step_convergence_400kmh(engine_cfg):
    """400 km/h on a lambda = 0.632 profile (seed 11), full track, car: dt = 1e-4 s and 5e-5 s give the same
    peak subgrade stresses at the DAF fasteners to 0.5 %.  9 slabs, start 22 m, 24 m run."""
    model = sim.build_model(engine_cfg())
    dx = 0.025
    _, eta = irr.generate_profile(256.0, dx, 0.632, 11)
    profile = eta[: int(52.0 / dx)]
    assert np.std(profile) > 1e-4  # a real excitation (sub-millimetre irregularity)
    daf = model.daf_fasteners()
    runs = [sim.run_dynamic(model, 400.0, profile, dx, dt_s=dt) for dt in (1e-4, 5e-5)]
    for attr in ("peak_front_Pa", "peak_rear_Pa"):
        a, b = (getattr(r, attr)[daf] for r in runs)
        assert np.all(np.isfinite(a)) and np.all(a > 0)
        assert np.max(np.abs(a / b - 1)) < 5e-3
    # the excitation matters: the wheel forces leave the static load by several percent
    assert runs[1].wheel_force_max_N > 1.03 * model.car.static_wheel_load


def test_unstable_time_step_is_refused(engine_cfg):
    """dt = 3e-4 s exceeds the stability limit of Zhai's method (highest rail mode, ~1.96e-4 s on the
    default track); run_dynamic refuses it before any step, naming solver.dt_s and the limit."""
    model = sim.build_model(engine_cfg())
    lim = model.stability(TRACK_FULL)
    assert 1.0e-4 < lim.dt_max_s < 3.0e-4
    with pytest.raises(SimulationError) as err:
        sim.run_dynamic(model, 300.0, np.zeros(4), 100.0, dt_s=3e-4)
    msg = str(err.value)
    assert "solver.dt_s = 0.0003 s" in msg
    assert f"limit is {lim.dt_max_s:.4g} s" in msg


def test_stability_limit_is_where_the_kernel_goes_unstable(engine_cfg, kernel_run):
    """The limit run_dynamic enforces is close to the real one: the kernel run directly at 1.1 x the limit
    blows up within 0.1 s, at 0.9 x the limit it stays bounded.  Constant loads on the full track (no car;
    the governing mode is the highest rail mode k = N, omega ~ 8340-8380 rad/s); 9 slabs.  (How close:
    see test_every_accepted_time_step_is_stable.)"""
    model = sim.build_model(engine_cfg())
    lim = model.stability(TRACK_FULL)
    assert lim.governing == "rail"
    p_const = np.full(4, model.car.static_wheel_load)
    for factor, ok in ((0.9, True), (1.1, False)):
        state = [np.array(a, dtype=float) for a in sim.initial_state(
            model, 0.0, 1.0, np.zeros(4), 30.0, 0.0, load_mode=LOAD_CONSTANT, p_const=p_const)]
        hist, status, step = kernel_run(model, 100.0, 0.1, state, dt=factor * lim.dt_max_s,
                                        load_mode=LOAD_CONSTANT, p_const=p_const, expect_ok=False)
        if ok:
            assert status == STATUS_OK
            assert np.nanmax(np.abs(hist[:, 6:10])) < 2e-3
        else:
            assert status != STATUS_OK or np.nanmax(np.abs(hist[:, 6:10])) > 1.0


def _zhai_spectral_radius(k, c, dt):
    """Spectral radius of Zhai's method (psi = phi = 1/2) for x'' + C x' + K x = 0 (unit mass), whole system:
    state (X_n, V_n, A_n, A_n-1), X+ = X + dt V + dt^2 A - dt^2/2 A-, V+ = V + 1.5 dt A - 0.5 dt A-,
    A+ = -K X+ - C V+."""
    n = k.shape[0]
    i, z = np.eye(n), np.zeros((n, n))
    x = np.hstack([i, dt * i, dt * dt * i, -0.5 * dt * dt * i])
    v = np.hstack([z, i, 1.5 * dt * i, -0.5 * dt * i])
    t = np.vstack([x, v, -k @ x - c @ v, np.hstack([z, z, i, z])])
    return np.max(np.abs(np.linalg.eigvals(t)))


def test_zhai_spectral_radius_single_dof():
    """The whole-system amplification matrix used below, on one DOF: undamped, Zhai's method (psi = phi = 1/2)
    is stable up to w dt = 2; damped, its limit is system.critical_omega_dt (the engine's 1-DOF bound)."""
    one = lambda w, xi, dt: _zhai_spectral_radius(np.array([[w * w]]), np.array([[2 * xi * w]]), dt)
    assert one(1000.0, 0.0, 1.999e-3) <= 1.0 + 1e-9 < one(1000.0, 0.0, 2.001e-3)
    for xi in (0.05, 0.1, 0.2):
        lim = sy.critical_omega_dt(xi) / 1000.0
        assert one(1000.0, xi, 0.999 * lim) <= 1.0 + 1e-9 < one(1000.0, xi, 1.001 * lim)


def test_every_accepted_time_step_is_stable(engine_cfg, kernel_run):
    """Every dt that run_dynamic accepts must be stable.  9 slabs, default track.  Checked three ways at
    0.99 x the enforced limit: the exact spectral radius of Zhai's method on the assembled track (K, C),
    the kernel with constant loads (0.1 s), and a 400 km/h run with the car on a smooth rail (20 m)."""
    model = sim.build_model(engine_cfg())
    lim = model.stability(TRACK_FULL, with_car=False)
    dt = 0.99 * lim.dt_max_s
    radius = float(_zhai_spectral_radius(model.system.k, model.system.c, dt))
    p_const = np.full(4, model.car.static_wheel_load)
    state = [np.array(a, dtype=float) for a in sim.initial_state(
        model, 0.0, 1.0, np.zeros(4), 30.0, 0.0, load_mode=LOAD_CONSTANT, p_const=p_const)]
    hist, status, _ = kernel_run(model, 100.0, 0.1, state, dt=dt, load_mode=LOAD_CONSTANT,
                                 p_const=p_const, expect_ok=False)
    w_max = float(np.nanmax(np.abs(hist[:, 6:10])))
    try:
        run = sim.run_dynamic(model, 400.0, np.zeros(4), 100.0, dt_s=dt, run_length_m=20.0)
        car = f"max wheel force {run.wheel_force_max_N / model.car.static_wheel_load:.3f} P0"
        car_ok = run.wheel_force_max_N < 1.2 * model.car.static_wheel_load
    except SimulationError as exc:
        car, car_ok = str(exc), False
    summary = (f"dt = {dt:.4g} s: spectral radius {radius:.4f}, constant-load kernel status {status} "
               f"max rail disp {w_max:.3g} m, car run: {car}")
    assert radius <= 1.0 + 1e-9 and status == STATUS_OK and w_max < 2e-3 and car_ok, summary


# --------------------------------------------------------------------------- guards


def _reported_time(msg):
    m = re.search(r"t = ([0-9.]+) s", msg)
    assert m, msg
    return float(m.group(1))


def test_blowup_guard_names_the_time(engine_cfg):
    """A 0.3 m step up in the rail at x = 30 m (eta = -0.3 m beyond it) throws the leading wheel up by more
    than 0.1 m: SimulationError naming the time, just after the leading wheel reaches the step at
    t = (30 - 22) m / v."""
    model = sim.build_model(engine_cfg())
    dx = 0.025
    profile = np.zeros(int(52 / dx))
    profile[int(30.0 / dx):] = -0.3
    v = 200.0 / 3.6
    with pytest.raises(SimulationError, match="blew up") as err:
        sim.run_dynamic(model, 200.0, profile, dx)
    t = _reported_time(str(err.value))
    t_arrive = (30.0 - dx - 22.0) / v
    assert t_arrive < t < t_arrive + 0.05


def test_nonfinite_profile_is_refused_naming_x(engine_cfg):
    """A profile with NaN or infinity is refused before any step, naming where along the track it is."""
    model = sim.build_model(engine_cfg())
    dx = 0.025
    for bad in (np.nan, -np.inf):
        profile = np.zeros(int(52 / dx))
        profile[int(round(30.0 / dx))] = bad
        with pytest.raises(SimulationError, match=r"not finite at x = 30 m"):
            sim.run_dynamic(model, 200.0, profile, dx)


@pytest.mark.parametrize("bad", [np.nan, -np.inf])
def test_kernel_nonfinite_guard_stops_at_the_right_step(engine_cfg, kernel_run, bad):
    """Inside the kernel a NaN or infinite contact force (here from a poisoned profile sample at x = 30 m,
    which run_dynamic would refuse up front) stops the run with STATUS_NONFINITE when the leading wheel
    enters the sample interval before it, at t = (30 - dx - 22) m / v; a NaN must not pass as loss of
    contact."""
    model = sim.build_model(engine_cfg())
    dx = 0.025
    profile = np.zeros(int(52 / dx))
    profile[int(round(30.0 / dx))] = bad
    v = 200.0 / 3.6
    state = [np.array(a, dtype=float) for a in sim.initial_state(model, 0.0, dx, np.zeros_like(profile), v, 0.0)]
    _, status, step = kernel_run(model, 200.0, 0.3, state, profile=profile, profile_dx=dx, expect_ok=False)
    assert status == STATUS_NONFINITE
    assert step * 1e-4 == pytest.approx((30.0 - dx - 22.0) / v, abs=2e-4)
