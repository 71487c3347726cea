"""The half car of the engine in free vibration on a rigid rail, against its eigen-solution and hand formulas.

Default vehicle (paper Table 1 with vtdaf's primary stiffness 1.176e6 N/m per axle box): half car
m_c = 21467 kg, J_c = 8.559e5 kg m^2, m_t = 1650 kg, J_t = 903.5 kg m^2, m_w = 890 kg; one primary spring
per wheel, one secondary spring per bogie, K_sz = 2.4e5 N/m; Hertz G = 4.57e-8 R^-0.149 (R = 0.43 m),
linearised at the static wheel load 69.47 kN: k_H = 1.5 P^(1/3) / G = 1.19e9 N/m.  Smooth rigid rail
(TRACK_RIGID_RAIL), dt = 1e-4 s.  The history holds the wheel forces; on a rigid smooth rail they give the
wheel displacements exactly (z_w = G P^(2/3)), and ``kernel_run`` also gives the final state.
"""

import numpy as np
import pytest
import scipy.linalg as sl
from scipy.optimize import least_squares

from vtdaf.model import simulate as sim
from vtdaf.model import vehicle as vh
from vtdaf.model.kernels.layout import TRACK_RIGID_RAIL, VEH_G_HERTZ, VEH_MW, Z_CAR, Z_WHEEL, State

UNDAMPED = {"vehicle": {"primary_damping_N_s_m": 0.0, "secondary_damping_N_s_m": 0.0}}


def linearised(car):
    """Stiffness (suspension + linearised contact on the wheels), damping and mass of the 10-DOF half car."""
    k, c = vh.suspension_matrices(car)
    k = k.copy()
    k[Z_WHEEL:, Z_WHEEL:] += vh.hertz_stiffness(car.static_wheel_load, car.veh[VEH_G_HERTZ]) * np.eye(4)
    return k, c, np.diag(car.masses)


def fit_frequency(t, y, f_guess, damped=False):
    """Least-squares fit of A e^(-s t) cos(2 pi f t) + B e^(-s t) sin(2 pi f t) + D: returns (f, s, rms/amp)."""
    y = np.asarray(y) - np.mean(y)

    def model(p):
        f, s, a, b, d = p if damped else (*p[:1], 0.0, *p[1:])
        e = np.exp(-s * t)
        return e * (a * np.cos(2 * np.pi * f * t) + b * np.sin(2 * np.pi * f * t)) + d

    amp = np.max(np.abs(y))
    p0 = [f_guess, 0.5, amp, 0.0, 0.0] if damped else [f_guess, amp, 0.0, 0.0]
    best = None
    for a0, b0 in ((amp, 0.0), (0.0, amp), (-amp, 0.0), (0.0, -amp)):
        p = list(p0)
        p[-3], p[-2] = a0, b0
        r = least_squares(lambda q: model(q) - y, p, x_scale="jac")
        if best is None or r.cost < best.cost:
            best = r
    res = model(best.x) - y
    f = best.x[0]
    s = best.x[1] if damped else 0.0
    return f, s, np.sqrt(np.mean(res**2)) / amp


def test_hand_formulas_agree_with_eigen_solution(engine_cfg):
    """vehicle.uncoupled_frequencies_hz (series springs for the body, primary springs for the bogies) vs the
    10-DOF eigen-solution of vehicle.suspension_matrices + k_H, masses HalfCar.masses: within 2 %.
    The values themselves: body bounce 0.72 Hz, pitch 0.99 Hz, bogie bounce 6.3 Hz, pitch 10.1 Hz."""
    cfg = engine_cfg(**UNDAMPED)
    car = sim.build_model(cfg).car
    k, _, m = linearised(car)
    f = np.sqrt(sl.eigh(k, m, eigvals_only=True)) / (2 * np.pi)
    hand = vh.uncoupled_frequencies_hz(cfg)
    eig = {"car_bounce": f[0], "car_pitch": f[1], "bogie_bounce": f[2], "bogie_pitch": f[4]}
    for name, value in eig.items():
        assert value == pytest.approx(hand[name], rel=0.02), name
    # Independent numbers: the body on 2 x (secondary in series with 2 primary) springs per half car.
    v = cfg.vehicle
    k_series = 1 / (1 / v.secondary_stiffness_N_m + 1 / (2 * v.primary_stiffness_N_m))
    assert f[0] == pytest.approx(np.sqrt(2 * k_series / (v.car_body_mass_kg / 2)) / (2 * np.pi), rel=0.02)
    assert 0.6 < f[0] < 0.8 and 0.9 < f[1] < 1.1 and 6.0 < f[2] < 6.6 and 9.8 < f[4] < 10.5
    assert f[6] == pytest.approx(np.sqrt((vh.hertz_stiffness(car.static_wheel_load, car.veh[VEH_G_HERTZ])
                                          + v.primary_stiffness_N_m) / car.veh[VEH_MW]) / (2 * np.pi), rel=1e-3)


MODES = ["car_bounce", "car_pitch", "bogie_bounce_in_phase", "bogie_bounce_anti_phase", "bogie_pitch_a",
         "bogie_pitch_b"]


@pytest.mark.parametrize("index", range(6), ids=MODES)
def test_free_vibration_frequencies(engine_cfg, kernel_run, index):
    """Start from vehicle.static_state plus a small displacement along one linearised mode (1 mm at the
    largest body DOF), no damping; the wheel forces of the kernel's history, projected on the mode's wheel
    pattern, oscillate at the eigenfrequency to 0.5 % (and at the hand formula to 2 %) and are a single
    sinusoid (fit residual < 2 %): the kernel's force loop has the eigen-problem's stiffness and lever arms.
    Duration: 12 periods."""
    cfg = engine_cfg(**UNDAMPED)
    model = sim.build_model(cfg)
    car = model.car
    k, _, m = linearised(car)
    w2, vecs = sl.eigh(k, m)
    f_eig = np.sqrt(w2[index]) / (2 * np.pi)
    mode = vecs[:, index] / np.max(np.abs(vecs[:Z_WHEEL, index])) * 1e-3  # 1 mm or 1 mrad on the bodies
    state = State(*(np.zeros_like(a) for a in sim.initial_state(model, 0.0, 1.0, np.zeros(4), 1.0, 0.0,
                                                                track_mode=TRACK_RIGID_RAIL)))
    z_static = vh.static_state(car, np.zeros(4), np.zeros(4))
    state.zv[:] = z_static + mode
    duration = 12.0 / f_eig
    hist, _, _ = kernel_run(model, 1.0, duration, state, track_mode=TRACK_RIGID_RAIL)
    t, p = hist[:, 0], hist[:, 2:6]
    z_w = car.veh[VEH_G_HERTZ] * p ** (2.0 / 3.0)
    pattern = mode[Z_WHEEL:] / np.linalg.norm(mode[Z_WHEEL:])
    signal = (z_w - z_w.mean(axis=0)) @ pattern
    f_meas, _, resid = fit_frequency(t, signal, f_eig)
    assert f_meas == pytest.approx(f_eig, rel=5e-3)
    assert resid < 0.02
    hand = vh.uncoupled_frequencies_hz(cfg)
    name = {0: "car_bounce", 1: "car_pitch", 2: "bogie_bounce", 3: "bogie_bounce", 4: "bogie_pitch",
            5: "bogie_pitch"}[index]
    assert f_meas == pytest.approx(hand[name], rel=0.02)
    # Undamped: the amplitude neither grows nor decays (energy conserved by the explicit scheme).
    n = signal.size // 4
    assert np.ptp(signal[-n:]) == pytest.approx(np.ptp(signal[:n]), rel=0.02)


def test_body_bounce_damping(engine_cfg, kernel_run):
    """Default dampers (C_pz = 1e4, C_sz = 2e4 N s/m): the body-bounce oscillation decays at the rate and
    frequency of the complex eigenvalue of the damped 10-DOF system (state-space (M, C, K)), to 2 %.
    Checked on the body displacement sampled from the kernel's state every 0.02 s over 6 s (start: 1 mm
    along the undamped body-bounce mode)."""
    cfg = engine_cfg()
    model = sim.build_model(cfg)
    car = model.car
    k, c, m = linearised(car)
    a = np.block([[np.zeros((10, 10)), np.eye(10)], [-np.linalg.solve(m, k), -np.linalg.solve(m, c)]])
    lam = np.linalg.eigvals(a)
    lam = lam[(lam.imag > 0)]
    body = lam[np.argmin(np.abs(lam.imag - 2 * np.pi * 0.72))]
    sigma_eig, f_eig = -body.real, body.imag / (2 * np.pi)
    zeta = sigma_eig / abs(body)
    assert 0.1 < zeta < 0.3  # a well-damped air-spring bounce
    _, vecs = sl.eigh(k, m)
    state = State(*(np.zeros_like(x) for x in sim.initial_state(model, 0.0, 1.0, np.zeros(4), 1.0, 0.0,
                                                                track_mode=TRACK_RIGID_RAIL)))
    z_static = vh.static_state(car, np.zeros(4), np.zeros(4))
    state.zv[:] = z_static + vecs[:, 0] / np.abs(vecs[Z_CAR, 0]) * 1e-3
    dt_sample = 0.02
    t, z = [], []
    x_c = model.x_centre0()
    for i in range(300):
        kernel_run(model, 1.0, dt_sample, state, track_mode=TRACK_RIGID_RAIL, x_c0=x_c)
        t.append((i + 1) * dt_sample)
        z.append(state.zv[Z_CAR] - z_static[Z_CAR])
    t, z = np.array(t), np.array(z)
    f_meas, s_meas, resid = fit_frequency(t, z, f_eig, damped=True)
    assert f_meas == pytest.approx(f_eig, rel=0.02)
    assert s_meas == pytest.approx(sigma_eig, rel=0.02)
    assert resid < 0.02
    # Sign check: the amplitude after 6 s is far below the start.
    assert np.max(np.abs(z[-25:])) < 0.05 * np.max(np.abs(z[:25]))
