"""The frequency diagnosis (vtdaf.model.frequency_response, sine_response, history_spectra and diagnosis): its
coupled frequency solve against a dense solve of the whole assembled system, static and one-DOF limits, the
moving-roughness transfer against time runs of the production kernel over single-wavelength profiles, and the
spectra and characteristic frequencies.

Default parameters (vtdaf.model.params).  The solver checks use a 12-slab track (68.04 m, 108 fasteners, 4 bases);
the time-run checks the paper's 306 m track with a 120 m run, so that the car runs over 6 bases.
"""

import numpy as np
import pandas as pd
import pytest

from vtdaf.model import diagnosis as dg
from vtdaf.model import frequency_response as fresp
from vtdaf.model import history_spectra as hs
from vtdaf.model import sine_response as sr
from vtdaf import io, tables
from vtdaf.model import params
from vtdaf import config as vc
from vtdaf.model.kernels.layout import VEH_G_HERTZ, VEH_MW
from vtdaf.model.simulate import build_model, run_dynamic
from vtdaf.model.system import rail_load_vector, static_solve, subgrade_stress_readout
from vtdaf.model.vehicle import hertz_stiffness, suspension_matrices, uncoupled_frequencies_hz


def _small_model(**solver):
    return build_model(vc.load_config(overrides={
        "track": {"n_slabs": 12}, "solver": {"start_offset_m": 22.0, "run_length_m": 24.0, **solver}}))


@pytest.fixture(scope="module")
def small():
    return _small_model()


@pytest.fixture(scope="module")
def paper():
    return build_model(vc.load_config())


# --------------------------------------------------------------------------- the frequency solve


def _dense_coupled(model, x_car, fastener, f_hz):
    """The obvious reference: the whole track (all modes) and the 10-DOF car in one complex system, the
    contact springs k_H (b.x - eta) with b = e_wheel - Phi, solved per unit irregularity under each wheel."""
    system, car, track = model.system, model.car, model.track
    n, nr = system.n_dof, system.n_rail
    k = np.zeros((n + 10, n + 10))
    c = np.zeros_like(k)
    m = np.eye(n + 10)
    k[:n, :n], c[:n, :n] = system.k, system.c
    kv, cv = suspension_matrices(car)
    k[n:, n:] += kv
    c[n:, n:] += cv
    m[n:, n:] = np.diag(car.masses)
    kh = hertz_stiffness(car.static_wheel_load, car.veh[VEH_G_HERTZ])
    b = np.zeros((4, n + 10))
    b[:, :nr] = -track.rail_shape(x_car + car.wheel_offsets)[:, :nr]
    b[np.arange(4), n + 6 + np.arange(4)] = 1.0
    k += kh * b.T @ b
    read = np.zeros(n + 10)
    read[nr + system.n_slab_dof:n] = system.base_at_fasteners[fastener]
    g_s, g_p = [], []
    for f in f_hz:
        w = 2 * np.pi * f
        x = np.linalg.solve(k - w * w * m + 1j * w * c, kh * b.T)       # columns: unit eta under wheel j
        g_s.append((track.k_sub + 1j * w * track.c_sub) / track.base_width_m * read @ x)
        g_p.append(kh * (b @ x - np.eye(4)))
    return np.array(g_s), np.array(g_p)


@pytest.mark.parametrize("rail_modes", [0, 60])
def test_coupled_solve_equals_the_dense_assembled_system(rail_modes):
    """Schur-condensed solve = dense solve of system.k, system.c + car + contact, to rounding, with every
    rail mode (108) and with 60 of them."""
    model = _small_model(rail_modes=rail_modes)
    f = np.array([0.7, 9.0, 43.0, 160.0])
    rec = fresp.receptances(model, f)
    g_s, g_p = _dense_coupled(model, rec.x_car_m, rec.fastener, f)
    assert np.max(np.abs(rec.stress_Pa_m - g_s) / np.abs(g_s).max(axis=1, keepdims=True)) < 1e-8
    assert np.max(np.abs(rec.force_N_m - g_p) / np.abs(g_p).max(axis=(1, 2), keepdims=True)) < 1e-8


def test_sine_transform_product_equals_the_matrix_product(small):
    """R^T y by the kernel's type-II sine transform (fasteners at (i + 1/2) l_s) = the explicit product."""
    td = fresp.TrackDynamics(small.track, small.system)
    assert td._dst
    loads = small.track.rail_shape(np.array([20.0, 30.5]))[:, :small.system.n_rail]
    fast = td.solve(2 * np.pi * 43.0, loads, np.array([40]))
    td._dst = False
    slow = td.solve(2 * np.pi * 43.0, loads, np.array([40]))
    for a, b in zip(fast, slow):
        assert np.allclose(a, b, rtol=1e-10, atol=0)


def test_reference_position_puts_the_front_bogie_over_a_base_middle(small):
    x_car, i = fresp.reference_position(small)
    t = small.track
    mid = t.base_x0[t.fastener_base[i]] + 0.5 * t.base_modes.length_m
    assert abs(t.fastener_x[i] - mid) < 1e-9                     # 27 fasteners: the 14th is the middle
    assert x_car + 0.5 * (small.car.wheel_offsets[0] + small.car.wheel_offsets[1]) == pytest.approx(t.fastener_x[i])
    with pytest.raises(ValueError, match="off the"):
        fresp.receptances(small, [10.0], x_car_m=2.0)


def test_static_limits_against_the_static_solver(small):
    """f -> 0: (a) the stress per rail point force is the static influence of system.static_solve; (b) with
    the wheels held the wheel forces are the contact springs in series with the static track,
    G_P = -(I/k_H + Phi K^-1 Phi^T)^-1; (c) the free car is statically determinate, so its wheel forces
    (and the stress) vanish as f^2 (the premise of the quasi-static sigma_0)."""
    m, t = small, small.track
    x_car, i = fresp.reference_position(m)
    f0 = np.array([1e-3])
    rec = fresp.receptances(m, f0)
    q = static_solve(m.system, rail_load_vector(t, m.system, np.array([t.fastener_x[i]]), np.array([1.0])))
    static_stress = subgrade_stress_readout(t, m.system)[i] @ q
    assert rec.point_stress_Pa_N[0].real == pytest.approx(static_stress, rel=1e-6)

    held = fresp.receptances(m, f0, wheels_held=True)
    x_w = x_car + m.car.wheel_offsets
    flex = np.column_stack([t.rail_shape(x_w)[:, :m.system.n_rail] @ static_solve(
        m.system, rail_load_vector(t, m.system, x_w[j:j + 1], np.array([1.0])))[:m.system.n_rail]
        for j in range(4)])
    g_static = -np.linalg.inv(np.eye(4) / held.contact_stiffness_N_m + flex)
    assert np.max(np.abs(held.force_N_m[0] - g_static)) / np.abs(g_static).max() < 1e-5

    low = fresp.receptances(m, [0.01, 0.02])
    ratio = np.abs(low.force_N_m[0]) / np.abs(low.force_N_m[1])
    assert np.all(np.abs(ratio[np.abs(low.force_N_m[1]) > 1e-3 * np.abs(low.force_N_m[1]).max()] - 0.25) < 0.01)
    assert np.abs(low.force_N_m[0]).max() < 1e-6 * held.contact_stiffness_N_m


def test_contact_forces_one_dof_closed_form():
    """A wheel of mass m on the contact spring k_H over a rigid rail: m z'' = -P, P = k_H (z - eta), so
    P / eta = k_H m w^2 / (k_H - m w^2), through the resonance sqrt(k_H / m)."""
    mass, kh = 890.0, 1.19e9
    for f in (10.0, 150.0, 184.0, 400.0):
        w = 2 * np.pi * f
        g = fresp.contact_forces(np.zeros((1, 1)), np.array([[-1.0 / (mass * w * w)]]), kh)
        assert g[0, 0] == pytest.approx(kh * mass * w * w / (kh - mass * w * w), rel=1e-12)


def test_vehicle_receptance_limits(small):
    """Far above the suspension modes a wheel is its mass alone (R = -1/(m_w w^2)), decoupled from the
    others; near 0 the free car moves as a rigid body, so the receptances grow as 1/w^2 together."""
    car = small.car
    w = 2 * np.pi * 2000.0
    r = fresp.vehicle_receptance(car, w)
    assert np.allclose(np.diag(r), -1.0 / (car.veh[VEH_MW] * w * w), rtol=2e-3)
    assert np.abs(r - np.diag(np.diag(r))).max() < 1e-3 * np.abs(np.diag(r)).max()
    assert np.allclose(r, r.T, rtol=1e-10, atol=0)


# --------------------------------------------------------------------------- against time runs

RUN_M = 120.0


@pytest.fixture(scope="module")
def time_check(paper):
    """H of Eq. (D5) at each (v, L) and the time runs' response (sr.sine_response, 0.01 mm), one smooth run
    per speed; (200, 1.25) also at 0.02 mm for linearity."""
    td = fresp.TrackDynamics(paper.track, paper.system)
    mon = sr.check_fasteners(paper, RUN_M)
    zero = np.zeros(int(paper.track.length_m / paper.cfg.irregularity.dx_m) + 2)
    smooth, out = {}, {}
    for v, wl in CASES:
        if v not in smooth:
            smooth[v] = run_dynamic(paper, v, zero, paper.cfg.irregularity.dx_m, monitored=list(mon),
                                    run_length_m=RUN_M)
        rec = fresp.receptances(paper, [v / 3.6 / wl], track_dynamics=td)
        h = fresp.profile_transfer(rec, v)[0][0]
        scale = np.abs(rec.stress_Pa_m[0]).sum()
        run = sr.sine_response(paper, v, wl, 1e-5, smooth=smooth[v], run_length_m=RUN_M)
        out[v, wl] = (h, scale, run)
    out["linear"] = sr.sine_response(paper, 200.0, 1.25, 2e-5, smooth=smooth[200.0], run_length_m=RUN_M)
    return out


# (v [km/h], wavelength [m]) -> bound on |H_time - H| / sum_j |G_sigma_j|.  The frozen car of the
# linearisation leaves out the motion of the loads; measured: 0.002, 0.023, 0.052 at 100-200 km/h, 0.10 and
# 0.12 off resonance at 400 km/h, 0.25 at the foundation resonance at 300 km/h.  The scale sum_j |G_sigma_j|
# (the wheels adding in phase) keeps the bound meaningful where the two wheels of the bogie cancel.
CASES = {
    (100.0, 2.5): 0.01,    # 11 Hz: quasi-static track, bogie modes
    (200.0, 2.5): 0.05,    # 22 Hz
    (200.0, 1.25): 0.08,   # 44 Hz: the foundation resonance, wheels in phase
    (400.0, 10.0): 0.15,   # 11 Hz at 400 km/h: the bogie pitch, front wheels nearly cancel
    (400.0, 1.5): 0.15,    # 74 Hz: above the wheelset-on-track resonance
    (300.0, 2.0): 0.30,    # 42 Hz at 300 km/h: the resonance, where the moving load matters most
}
NODES = ((200.0, 1.0), (200.0, 5.0))  # a wheelbase 2 L_t = (k + 1/2) wavelengths: the bogie's wheels cancel
CASES.update({c: None for c in NODES})


@pytest.mark.parametrize("case", [c for c, tol in CASES.items() if tol is not None])
def test_transfer_against_time_runs(time_check, case):
    h, scale, run = time_check[case]
    assert abs(run.transfer_Pa_m - h) / scale < CASES[case]
    assert run.fastener_x_m.size >= 30


def test_moving_load_lowers_the_resonance_at_300_kmh(time_check):
    """The frozen car overestimates the foundation resonance at speed: the moving car's response is 15-25 %
    lower at 300 km/h (the track's response spread over w +- k v), while at 200 km/h it is within 6 %."""
    h, _, run = time_check[300.0, 2.0]
    assert 0.7 < abs(run.transfer_Pa_m) / abs(h) < 0.9
    h, _, run = time_check[200.0, 1.25]
    assert abs(abs(run.transfer_Pa_m) / abs(h) - 1) < 0.06


@pytest.mark.parametrize("case", NODES)
def test_wheelbase_nodes(time_check, case):
    """At a wheelbase of (k + 1/2) wavelengths the two wheels of the front bogie cancel under its centre: |H|
    is below 2 % of the single-wheel scale; the moving car fills the node a little (< 20 %)."""
    h, scale, run = time_check[case]
    assert abs(h) < 0.02 * scale
    assert abs(run.transfer_Pa_m) < 0.2 * scale


def test_time_response_is_linear_in_the_amplitude(time_check):
    _, _, run = time_check[200.0, 1.25]
    assert abs(time_check["linear"].transfer_Pa_m / run.transfer_Pa_m - 1) < 1e-3


# --------------------------------------------------------------------------- spectra, frequencies, tables


def test_spectra_of_a_sinusoid_on_a_trend():
    t = np.arange(0, 4.0, 2e-4)
    y = 3.0 + 5.0 * t + 2.5 * np.sin(2 * np.pi * 40.0 * t)
    f, a = hs.amplitude_spectrum(t, y)
    assert f[np.argmax(a)] == pytest.approx(40.0) and a.max() == pytest.approx(2.5, rel=1e-3)
    f, a = hs.welch_amplitude(t, y)
    assert f[np.argmax(a)] == pytest.approx(40.0) and a.max() == pytest.approx(2.5, rel=1e-2)


def test_irregularity_band_maps_an_open_band_to_four_samples():
    ir = vc.load_config(overrides={"irregularity": {"wavelength_min_m": 2.0}}).irregularity
    assert dg.irregularity_band_m(ir) == (2.0, 200.0)
    try:
        ir = vc.load_config(overrides={"irregularity": {"wavelength_min_m": 0.0, "dx_m": 0.025}}).irregularity
    except params.ConfigError:
        pytest.skip("this config does not take wavelength_min_m = 0")
    assert dg.irregularity_band_m(ir) == (pytest.approx(0.1), 200.0)


def test_characteristic_frequencies(small):
    rec = fresp.receptances(small, fresp.frequency_grid(5.0, 300.0, 40))
    fr = dg.characteristic_frequencies(small, rec, [200.0, 400.0], (2.0, 200.0))
    by = {(r.name, r.v_kmh if np.isfinite(r.v_kmh) else None): r.f_Hz for r in fr.itertuples()}
    for name, f in uncoupled_frequencies_hz(small.cfg).items():
        assert by[name, None] == f
    assert 35.0 < by["foundation", None] < 50.0               # ~2200 kg/m of track on k_s = 1.7e8 N/m^2: 44 Hz
    assert 50.0 < by["wheelset_on_track", None] < 80.0
    assert by["fastener_passing", 400.0] == pytest.approx(400 / 3.6 / 0.63)
    assert by["base_passing", 200.0] == pytest.approx(200 / 3.6 / 17.01)
    assert (by["band_low", 400.0], by["band_high", 400.0]) == pytest.approx((400 / 3.6 / 200, 400 / 3.6 / 2.0))


def test_diagnosis_tables_write_with_units(small, tmp_path):
    eta = np.zeros(int(small.track.length_m / small.cfg.irregularity.dx_m) + 2)
    run = run_dynamic(small, 300.0, eta, small.cfg.irregularity.dx_m)
    from vtdaf.model.scenario import history_table

    hist, _ = history_table(run, 300.0, 0.632, 0)
    transfer, spectra, freqs, info = dg.diagnosis_tables(small, [hist], speeds_kmh=[200.0, 300.0],
                                                   f_hz=fresp.frequency_grid(1.0, 100.0, 8))
    assert len(transfer) == 16 and transfer["stress_transfer_kPa_mm"].notna().all()
    assert info["fastener"] == fresp.reference_position(small)[1]
    assert set(spectra["signal"]) == {"subgrade_stress", "wheel1_force"}
    assert (spectra["fastener"] == run.monitored[0]).all()
    # the workflow's two jobs (rules diagnosis and diagnosis_spectra): the same tables, the histories read
    # one at a time by a generator
    parts = dg.frequency_tables(small, speeds_kmh=[200.0, 300.0], f_hz=fresp.frequency_grid(1.0, 100.0, 8))
    pd.testing.assert_frame_equal(parts[0], transfer, check_exact=True)
    pd.testing.assert_frame_equal(parts[1], freqs, check_exact=True)
    assert parts[2] == info
    pd.testing.assert_frame_equal(hs.spectra_table(h for h in [hist]), spectra, check_exact=True)
    for df, table in ((transfer, tables.DIAGNOSIS_TRANSFER), (spectra, tables.DIAGNOSIS_SPECTRA),
                      (freqs, tables.DIAGNOSIS_FREQUENCIES)):
        assert list(df.columns) == list(table.columns)  # the declared columns, in order
        p = io.write_table(df, tmp_path / f"{table.kind}.parquet", table)
        back = io.read_table(p, table)
        pd.testing.assert_frame_equal(back, df.reset_index(drop=True), check_dtype=False)
        assert io.read_units(p) == table.units
    from vtdaf.figures.common import is_blank
    from vtdaf.figures.diagnosis import fig_diagnosis

    assert not is_blank(fig_diagnosis(transfer, spectra, freqs, tmp_path / "diagnosis.png"))
    # with no history the spectra panels say so; the transfer is drawn all the same
    empty = dg.diagnosis_tables(small, [], speeds_kmh=[300.0], f_hz=fresp.frequency_grid(1.0, 100.0, 8))
    assert empty[1].empty and not is_blank(fig_diagnosis(*empty[:3], tmp_path / "empty.png"))
