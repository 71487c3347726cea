"""Static and modal checks of the vehicle-track engine against results known independently of the code.

Default parameters (paper Tables 1-2 as read by vtdaf.model.params) unless a test says otherwise:
rail EI_r = 2.059e11 x 3.217e-5 = 6.624e6 N m^2, m_r = 60.64 kg/m, fasteners K_p = 3.75e7 N/m every
0.63 m; per rail (one rail takes half the slab and base): slab EI = 3.6e10 x 2.5 x 0.3^3/12 / 2
= 1.0125e8 N m^2, base EI = 3.25e10 x 3.1 x 0.3^3/12 / 2 = 1.1334e8 N m^2; SCC and subgrade per rail as
Table 2 gives them (layer_values = 'per_rail'; with 'whole_track' they are halved, see layer_share):
k_f = 1.25e9, k_s = 1.7e8 N/m^2; subgrade stress width b = B_b/2 = 1.55 m.  Tracks are shortened to 9 slabs (51.03 m,
81 fasteners, all 81 rail modes) unless stated.
"""

import numpy as np
import pytest
from scipy.integrate import quad
from scipy.optimize import brentq

from vtdaf.model import simulate as sim
from vtdaf.model import system as sy
from vtdaf.model import track as trk
from vtdaf.model.kernels.explicit import _accelerations, _frozen_scc, _update_active, accelerations_once, work_arrays
from vtdaf.model.kernels.layout import (HIST_WHEEL_COLS, LOAD_CONSTANT, N_VEH_DOF, PHI_BOGIE1, PHI_BOGIE2, PHI_CAR,
                                        TRACK_RIGID_RAIL, VEH_G_HERTZ, Z_BOGIE1, Z_BOGIE2, Z_CAR, Z_WHEEL, State)

G = 9.81



def layer_share(cfg):
    """Share of Table 2's SCC and subgrade values that one rail carries under the config's reading."""
    return 0.5 if cfg.track.layer_values == "whole_track" else 1.0

def wheel_load_from_masses(cfg):
    """(M_c + 2 M_t + 4 M_w) g / 8: the car's weight shared by its eight wheels [N]."""
    v = cfg.vehicle
    return (v.car_body_mass_kg + 2 * v.bogie_mass_kg + 4 * v.wheelset_mass_kg) * G / 8.0


def per_rail_bending_stiffness(cfg):
    """Slab and base EI per rail, from Table 2 and the E moduli, by the rectangle formula B H^3 / 12."""
    s, b = cfg.slab, cfg.base
    return (0.5 * s.elastic_modulus_Pa * s.width_m * s.height_m**3 / 12.0,
            0.5 * b.elastic_modulus_Pa * b.width_m * b.height_m**3 / 12.0)


def relative_rail_slab(system, q):
    """Rail minus slab displacement at every fastener for the track DOF vector q (readout blocks)."""
    nr, ns = system.n_rail, system.n_slab_dof
    return system.rail_at_fasteners @ q[:nr] - system.slab_at_fasteners @ q[nr:nr + ns]


# --------------------------------------------------------------------------- gravity equilibrium


def test_gravity_equilibrium_rigid_rail(engine_cfg, kernel_run):
    """The car dropped onto a rigid, smooth rail from a non-equilibrium state settles to the static wheel load.

    Default vehicle (Table 1, primary 1.176e6 N/m and secondary 2.4e5 N/m per spring, dampers 1e4 and 2e4
    N s/m), Hertz G = 4.57e-8 R^-0.149 (Zhai, conical).  Start: every spring unstretched (body and bogies at
    zero), the body and the front bogie pitched by 5 mrad, the wheels at the Hertz compression of 69.47 kN.
    Body bounce 0.72 Hz with ~20 % damping: 15 s decays the start by > 10^4.
    """
    cfg = engine_cfg()
    model = sim.build_model(cfg)
    car = model.car
    p0 = wheel_load_from_masses(cfg)
    assert p0 == pytest.approx(138.9e3 / 2, rel=1e-3)  # paper Table 1: P_0 = 138.9 kN per axle
    state = State(*(np.zeros_like(a) for a in sim.initial_state(model, 0.0, 1.0, np.zeros(4), 1.0, 0.0,
                                                                track_mode=TRACK_RIGID_RAIL)))
    g_h = car.veh[VEH_G_HERTZ]
    state.zv[Z_WHEEL:] = g_h * p0 ** (2.0 / 3.0)
    state.zv[PHI_CAR] = state.zv[PHI_BOGIE1] = 5e-3
    hist, _, _ = kernel_run(model, 1.0, 15.0, state, track_mode=TRACK_RIGID_RAIL)
    p_end = hist[-200:, 2:6]
    np.testing.assert_allclose(p_end, p0, rtol=1e-3)
    # Body and bogie positions: Hertz compression + primary + secondary static deflections, by hand.
    v = cfg.vehicle
    z_bogie = g_h * p0 ** (2 / 3) + (p0 - v.wheelset_mass_kg / 2 * G) / v.primary_stiffness_N_m
    z_body = z_bogie + v.car_body_mass_kg / 4 * G / v.secondary_stiffness_N_m
    zv = state.zv
    np.testing.assert_allclose(zv[[Z_CAR, Z_BOGIE1, Z_BOGIE2]], [z_body, z_bogie, z_bogie], rtol=1e-4)
    np.testing.assert_allclose(zv[[PHI_CAR, PHI_BOGIE1, PHI_BOGIE2]], 0.0, atol=1e-7)


def test_gravity_equilibrium_full_track(engine_cfg, kernel_run):
    """Car in equilibrium on a rigid rail, released onto the undeflected full track at 5 km/h, smooth rail.

    The track sags by ~1 mm and the car follows; after 3 s every wheel carries (M_c + 2 M_t + 4 M_w) g / 8
    to 0.1 %, and the subgrade reaction integrated over the bases (k_s int w_b dx) carries the four wheel
    loads to 0.1 % (track weight is not modelled: displacements are measured from the unloaded track).
    """
    cfg = engine_cfg(start_offset_m=33.0, run_length_m=10.0)  # wheels >= 13 m from the rail's supported ends
    model = sim.build_model(cfg)
    p0 = wheel_load_from_masses(cfg)
    state = sim.initial_state(model, 0.0, 1.0, np.zeros(4), 1.0, 0.0, track_mode=TRACK_RIGID_RAIL)
    assert not np.any(state.qr) and not np.any(state.qb)
    hist, _, _ = kernel_run(model, 5.0, 3.0, state)
    early = hist[:len(hist) // 30, 2:6]
    assert np.max(np.abs(early / p0 - 1)) > 0.1  # the start was far from equilibrium
    np.testing.assert_allclose(hist[-len(hist) // 6:, 2:6], p0, rtol=1e-3)
    tr = model.track
    x = np.linspace(0.0, tr.base_modes.length_m, 20001)
    w = np.diff(x)
    shape = tr.base_modes.shape(x)
    int_chi = (0.5 * (shape[1:] + shape[:-1]) * w[:, None]).sum(axis=0)
    reaction = tr.k_sub * float(np.sum(state.qb @ int_chi))
    assert reaction == pytest.approx(4 * p0, rel=1e-3)
    # initial_state is an equilibrium of the kernel: started from it, the wheel forces stay at P0 throughout.
    state = sim.initial_state(model, 0.0, 1.0, np.zeros(4), 5.0 / 3.6, 0.0)
    hist, _, _ = kernel_run(model, 5.0, 0.5, state)
    np.testing.assert_allclose(hist[:, 2:6], p0, rtol=1e-3)


# --------------------------------------------------------------------------- kernel vs dense matrices


def _random_track_state(system, seed):
    """Random track displacements [m-ish modal] and velocities, the rail modes scaled like a physical state
    (higher modes smaller) so that no block dominates."""
    rng = np.random.default_rng(seed)
    n = system.n_dof
    scale = np.ones(n)
    scale[:system.n_rail] = 1.0 / (1.0 + np.arange(system.n_rail)) ** 2
    return rng.standard_normal(n) * scale * 1e-3, rng.standard_normal(n) * scale * 1e-2


@pytest.mark.parametrize("variant", ["all_rail_modes", "fewer_rail_modes", "continuous", "continuous_sine_base"])
def test_kernel_forces_equal_assembled_matrices(engine_cfg, variant):
    """kernels.explicit.accelerations_once at a random track state equals -(K q + C v) + F of system.assemble.

    9 slabs (81 fasteners): all 81 rail modes (the last, k = N, enters the sine transforms at double
    weight), 70 rail modes, continuous slab and base (20 free-free FE modes each), or jointed slabs on one
    continuous base of sine modes (80, the derived count: the kernel's one-base branch).  No car:
    LOAD_CONSTANT with p_const = 0, then with four wheel forces, whose generalised forces are phi_k(x_w) P.
    Unit modal mass.  Also checks the fastener forces k_p (w_r - w_s) + c_p (v_r - v_s) at every fastener.
    """
    over = {"all_rail_modes": {}, "fewer_rail_modes": {"solver": {"rail_modes": 70}},
            "continuous": {"track": {"base_continuity": "continuous", "slab_continuity": "continuous"},
                           "solver": {"slab_modes": 20, "base_modes": 20, "continuous_base_shapes": "free_free_fe"}},
            "continuous_sine_base": {"track": {"base_continuity": "continuous"}}}[variant]
    model = sim.build_model(engine_cfg(**over))
    tr, system = model.track, model.system
    q, v = _random_track_state(system, 7)
    qr, qs, qb = system.split(q, tr)
    vr, vs, vb = system.split(v, tr)
    state = State(qr, vr, qs, vs, qb, vb, np.zeros(N_VEH_DOF), np.zeros(N_VEH_DOF))
    x_c0 = 0.5 * tr.length_m + 0.123
    for p_const in (np.zeros(4), np.array([7.0e4, 6.5e4, 7.2e4, 6.9e4])):
        w = accelerations_once(0.0, state, *sim.kernel_args(
            model, 10.0, np.zeros(4), 1.0, ramp_m=0.0, load_mode=LOAD_CONSTANT, p_const=p_const, x_c0=x_c0))
        ar, as_, ab, f_fast, wr_out = w.ar, w.as_, w.ab, w.f_fast, w.wr_out
        x_w = x_c0 + model.car.wheel_offsets
        f = sy.rail_load_vector(tr, system, x_w, p_const)
        expected = -(system.k @ q + system.c @ v) + f
        got = np.concatenate([ar[:system.n_rail], as_.ravel(), ab.ravel()])
        assert not np.any(ar[system.n_rail:])  # inactive rail modes stay at rest
        # Tolerance relative to the size of the individual terms of each row.
        size = np.abs(system.k) @ np.abs(q) + np.abs(system.c) @ np.abs(v) + np.abs(f)
        assert np.max(np.abs(got - expected) / size) < 1e-9
        f_expected = tr.k_fastener * relative_rail_slab(system, q) + tr.c_fastener * relative_rail_slab(system, v)
        np.testing.assert_allclose(f_fast, f_expected, rtol=0, atol=1e-9 * np.max(np.abs(f_expected)))
        np.testing.assert_allclose(wr_out, tr.rail_shape(x_w)[:, :system.n_rail] @ q[:system.n_rail], rtol=1e-12)


def test_kernel_frozen_slabs_on_one_base_equal_assembled_matrices(engine_cfg):
    """With only some slabs active, the kernel's base accelerations (all base modes: the base is one body)
    and the active slabs' accelerations equal -(K q + C v) of system.assemble, the held slabs' SCC forces
    entering through kernels.explicit._frozen_scc.  18 slabs, one sine base (160 modes), a random state; slabs 5-10
    active.  Along the run the active set always holds the one base (act[2:4] = 0, 1)."""
    model = sim.build_model(engine_cfg(n_slabs=18, start_offset_m=45.0, run_length_m=26.0,
                                       track={"base_continuity": "continuous"}))
    tr, system = model.track, model.system
    q, v = _random_track_state(system, 11)
    qr, qs, qb = system.split(q, tr)
    vr, vs, vb = system.split(v, tr)
    state = State(qr, vr, qs, vs, qb, vb, np.zeros(N_VEH_DOF), np.zeros(N_VEH_DOF))
    run, trk = sim.kernel_args(model, 10.0, np.zeros(4), 1.0, ramp_m=0.0, load_mode=LOAD_CONSTANT, x_c0=50.0)
    start = trk.slab_f_start
    w = work_arrays(state, run, trk)
    act = w.act
    act[:] = [5, 11, 0, 1, start[5], start[11]]
    _frozen_scc(qs, vs, tr.k_scc, tr.c_scc, tr.couple_slab, tr.couple_matrix, act, w.frozen_scc)
    _accelerations(0.0, state, run, trk, w)
    as_, ab = w.as_, w.ab
    expected = -(system.k @ q + system.c @ v)
    size = np.abs(system.k) @ np.abs(q) + np.abs(system.c) @ np.abs(v)
    _, es, eb = system.split(expected, tr)
    _, ss, sb = system.split(size, tr)
    assert np.max(np.abs(ab - eb) / sb) < 1e-9
    assert np.max(np.abs(as_[5:11] - es[5:11]) / ss[5:11]) < 1e-9
    assert not np.any(as_[:5]) and not np.any(as_[11:])  # held slabs get no accelerations
    # the one base stays active wherever the car is, with the default 40 m window
    for x_c in (20.0, 51.0, 80.0):
        _update_active(x_c, 0.0, 40.0, trk.slab_x0, trk.slab_len, trk.base_x0, trk.base_len, start, act)
        assert (act[2], act[3]) == (0, 1) and act[1] - act[0] < tr.n_slabs


def test_static_force_balance(engine_cfg):
    """A static wheel load at mid-track is carried in full by the fasteners, the SCC layer and the subgrade.

    9 slabs, default layers, all 81 rail modes, load 69.45 kN at x = 25.3 m.  The supported rail ends take
    e^(-xi_r 25 m) ~ 1e-13 of it; but the truncated sine series of the rail cannot represent a rigid
    translation, so the fasteners' sum misses P by the interpolation error of the constant 1 between
    fasteners: measured 5.8e-5 here (up to 1.2e-4 with the load on a fastener, 4.7e-4 with 60 rail modes);
    tolerance 3e-4.  Slabs and bases carry their rigid-body modes, so the SCC and the subgrade pass the
    fasteners' sum on exactly (to the quadrature error, 1e-6).
    """
    cfg = engine_cfg()
    model = sim.build_model(cfg)
    tr, system = model.track, model.system
    p = 69.45e3
    q = sy.static_solve(system, sy.rail_load_vector(tr, system, np.array([25.3]), np.array([p])))
    fastener = tr.k_fastener * relative_rail_slab(system, q)
    assert fastener.sum() == pytest.approx(p, rel=3e-4)
    assert np.all(fastener > -0.02 * p)  # a small uplift far from the load is allowed; no large tension
    x = np.linspace(0.0, tr.slab_modes.length_m, 4001)
    xb = np.linspace(0.0, tr.base_modes.length_m, 12001)
    nr, ns = system.n_rail, system.n_slab_dof
    qs = q[nr:nr + ns].reshape(tr.n_slabs, -1)
    qb = q[nr + ns:].reshape(tr.n_bases, -1)
    ws = tr.slab_modes.shape(x) @ qs.T        # (nx, n_slabs) slab deflection
    wb_slab = np.stack([tr.base_modes.shape(x0 + x - tr.base_x0[tr.fastener_base[9 * j]]) @ qb[tr.fastener_base[9 * j]]
                        for j, x0 in enumerate(tr.slab_x0)], axis=1)
    scc = tr.k_scc * np.trapezoid(ws - wb_slab, x, axis=0).sum()
    sub = tr.k_sub * np.trapezoid(tr.base_modes.shape(xb) @ qb.T, xb, axis=0).sum()
    assert scc == pytest.approx(fastener.sum(), rel=1e-6)
    assert sub == pytest.approx(fastener.sum(), rel=1e-6)


# --------------------------------------------------------------------------- quasi-static vs 5 km/h


def test_quasi_static_reference_matches_5kmh_run(engine_cfg):
    """quasi_static_reference (exact v -> 0 peaks) vs a 5 km/h run on a smooth rail: 0.5 % at every DAF fastener.

    9 slabs, start 22 m, 24 m run (6 DAF fasteners), dt = 1e-4 s, default parameters.
    """
    model = sim.build_model(engine_cfg())
    daf = model.daf_fasteners()
    assert daf.size >= 5
    qs = sim.quasi_static_reference(model)
    run = sim.run_dynamic(model, 5.0, np.zeros(3000), 0.025)
    for got, ref in ((run.peak_front_Pa, qs.peak_front_Pa), (run.peak_rear_Pa, qs.peak_rear_Pa)):
        assert np.all(np.isfinite(ref[daf])) and np.all(ref[daf] > 5e3)
        np.testing.assert_allclose(got[daf], ref[daf], rtol=5e-3)
    # The quasi-static stress under a fastener is a few tens of kPa (paper Fig. 5: ~15-20 kPa).
    assert 1e4 < qs.peak_front_Pa[daf].mean() < 3e4


def test_static_passage_block_by_block_is_the_one_product_bit_for_bit(engine_cfg):
    """static_passage_kPa (Fig. 5's quasi-static curve) takes the car positions a block at a time, so that a
    history's 17600 positions no longer make one 274 MB array on the paper's track.  With blocks of 7 and
    128 of 320 positions (neither divides them) and with one block, its numbers are those of the influence
    line evaluated at every wheel position in one product, as it computed them before, exactly; its peak is
    the fastener's quasi-static σ0 (on another grid of car positions: within 0.5 %)."""
    model = sim.build_model(engine_cfg())
    car, track, system = model.car, model.track, model.system
    i = int(model.daf_fasteners()[2])
    x = model.x_centre0() + np.linspace(0.0, 24.0, 320)
    wheels_x = (x[None, :] + car.wheel_offsets[:, None]).ravel()
    g = sy.stress_influence_lines(track, system, track.rail_shape(wheels_x), np.array([i]))
    direct = car.static_wheel_load * g[:, 0].reshape(car.wheel_offsets.size, x.size).sum(axis=0) / 1e3
    # 320, 128 and the last block's 64 positions are multiples of 16 x 4 rows: OpenBLAS splits a product's
    # rows between its threads, and a row's dot product is the same in every split that leaves each thread
    # whole groups of four rows (any split with one thread); 7 positions make a product it does not split.
    for block in (7, 128, x.size, 1000):
        got = sim.static_passage_kPa(model, i, x, block=block)
        assert got.shape == x.shape and np.array_equal(got, direct), block
    qs = sim.quasi_static_reference(model)
    assert got.max() == pytest.approx(max(qs.peak_front_Pa[i], qs.peak_rear_Pa[i]) / 1e3, rel=5e-3)
    assert 10.0 < got.max() < 30.0 and got.min() > -1.0  # kPa, a few tens under the bogies (paper Fig. 5)
    with pytest.raises(ValueError, match="block"):
        sim.static_passage_kPa(model, i, x, block=0)


# --------------------------------------------------------------------------- beam on elastic foundation


def _bogie_stress_fourier(cfg, w_load, x, layers):
    """Exact static subgrade stress at x under loads w_load at x = +-1.25 m on an infinite layered track.

    Rail (EI_r, on k_p / l_s), slab (EI_s), SCC (k_f), base (EI_b), subgrade (k_s), all per rail.  Per
    wavenumber the deflections solve a 3x3 system; w_b(x) = (1/pi) int_0^inf W_b(kappa) cos(kappa x) dkappa.
    ``layers`` = (k_pad, ei_r, ei_s, k_f, ei_b, k_s) or a single beam (ei, k) when the rail is omitted.
    """
    if len(layers) == 2:
        ei, k = layers
        wb = lambda kap: 1.0 / (ei * kap**4 + k)
    else:
        kp, eir, eis, kf, eib, k = layers

        def wb(kap):
            a = np.array([[eir * kap**4 + kp, -kp, 0.0], [-kp, eis * kap**4 + kp + kf, -kf],
                          [0.0, -kf, eib * kap**4 + kf + k]])
            return np.linalg.solve(a, [1.0, 0.0, 0.0])[2]
    out = 0.0
    for xa in (-1.25, 1.25):  # k W_b is dimensionless and O(1): relative tolerance only
        out += quad(lambda kap: k * wb(kap), 0.0, 60.0, weight="cos", wvar=abs(x - xa), limit=400,
                    epsabs=0.0, epsrel=1e-10)[0] / np.pi
    return out * w_load / (0.5 * cfg.base.width_m)


def _engine_bogie_stress(model, w_load, offset=0.0):
    """Engine static subgrade stress under the middle of two axles +-1.25 m about mid-track (+offset)."""
    tr, system = model.track, model.system
    xc = tr.fastener_x[tr.n_dst // 2] + offset
    q = sy.static_solve(system, sy.rail_load_vector(tr, system, xc + np.array([-1.25, 1.25]), [w_load, w_load]))
    nr, ns = system.n_rail, system.n_slab_dof
    ib = int(np.searchsorted(tr.base_x0, xc) - 1)
    wb = tr.base_modes.shape(np.array([xc - tr.base_x0[ib]])) @ q[nr + ns:].reshape(tr.n_bases, -1)[ib]
    return tr.k_sub * float(wb[0]) / tr.base_width_m


# One continuous base as free-free FE modes over the track (80, converged: 120 change < 0.01 %) or as sine
# modes of a simply supported beam (the derived count, 80 on 9 slabs, against 120).
BASE_SHAPES = {"free_free_fe": ({"continuous_base_shapes": "free_free_fe", "base_modes": 80},
                                {"continuous_base_shapes": "free_free_fe", "base_modes": 120}),
               "sine": ({"continuous_base_shapes": "sine"},
                        {"continuous_base_shapes": "sine", "continuous_base_modes": 120})}


@pytest.mark.parametrize("base_shapes", list(BASE_SHAPES))
def test_beam_on_elastic_foundation_bogie(engine_cfg, base_shapes):
    """Continuous slab and base, very stiff SCC (k_f = 1e12 N/m^2): slab + base are one laminated beam with
    EI = EI_s + EI_b = 2.146e8 N m^2 per rail on k = k_s / 2 = 8.5e7 N/m^2, b = B_b / 2 = 1.55 m.

    Paper Eq. 9-10 summed over two axles 2.5 m apart, each W = P_0 / 2 = 69.45 kN per rail, at the
    bogie centre: sigma = 2 W xi / (2 b) e^(-xi 1.25) (cos + sin)(xi 1.25), xi = (k / 4 EI)^(1/4) = 0.667 /m
    (k = k_s = 1.7e8 N/m^2 per rail).
    9 slabs (51.03 m), 81 rail modes, 80 slab and 80 base modes (converged: 120 modes change < 0.01 %),
    the base as free-free FE modes or as sine modes (solver.continuous_base_shapes).
    The point-load formula ignores the rail's own spreading through the pads (k_p / l_s = 5.95e7 N/m^2,
    softer than the subgrade); that effect is +2.9 % here (+1.0 % with the whole-track reading, k = k_s / 2), and the exact static solution of the infinite
    layered system (Fourier transform) agrees with the engine to 0.01 %.
    """
    w = 138.9e3 / 2
    over = dict(track={"base_continuity": "continuous", "slab_continuity": "continuous"},
                scc={"stiffness_N_m2": 1e12})
    few, many = BASE_SHAPES[base_shapes]
    cfg = engine_cfg(solver={"slab_modes": 80, **few}, **over)
    model = sim.build_model(cfg)
    assert model.track.chi_f.shape[1] == 80
    eng = _engine_bogie_stress(model, w)
    eng_120 = _engine_bogie_stress(sim.build_model(engine_cfg(solver={"slab_modes": 120, **many}, **over)), w)
    assert eng_120 == pytest.approx(eng, rel=1e-4)

    ei_s, ei_b = per_rail_bending_stiffness(cfg)
    assert ei_s + ei_b == pytest.approx(2.146e8, rel=1e-3)
    k = layer_share(cfg) * cfg.subgrade.stiffness_N_m2
    b = 0.5 * cfg.base.width_m
    xi = (k / (4 * (ei_s + ei_b))) ** 0.25
    s1 = lambda x: w * xi / (2 * b) * np.exp(-xi * abs(x)) * (np.cos(xi * abs(x)) + np.sin(xi * abs(x)))
    boef = s1(1.25) + s1(-1.25)
    # Whole-track reading (k_s, B_b, both rails' load, both rails' EI) gives the same stress.
    xi_w = (2 * k / (4 * 2 * (ei_s + ei_b))) ** 0.25
    boef_whole = 2 * (2 * w) * xi_w / (2 * cfg.base.width_m) * np.exp(-xi_w * 1.25) * (
        np.cos(xi_w * 1.25) + np.sin(xi_w * 1.25))
    assert boef_whole == pytest.approx(boef, rel=1e-12)
    # The Fourier machinery reproduces Eq. 9 for a load put straight on the laminated beam.
    assert _bogie_stress_fourier(cfg, w, 0.0, (ei_s + ei_b, k)) == pytest.approx(boef, rel=1e-6)

    assert eng == pytest.approx(boef, rel=0.03)
    spread = eng / boef - 1
    assert 0.0 < spread < 0.03  # the rail spreads each axle load towards the bogie centre

    kp = cfg.fastener.stiffness_N_m / cfg.fastener.spacing_m
    ei_r = cfg.rail.elastic_modulus_Pa * cfg.rail.second_moment_m4
    layered = _bogie_stress_fourier(cfg, w, 0.0, (kp, ei_r, ei_s, layer_share(cfg) * 1e12, ei_b, k))
    assert eng == pytest.approx(layered, rel=1e-3)
    # Discrete fasteners: the result does not depend on where the bogie stands relative to them.
    for off in (0.16, 0.315):
        assert _engine_bogie_stress(model, w, off) == pytest.approx(eng, rel=1e-3)

    # The exact quasi-static reference (full car rolling) peaks under the bogie centre at the same value.
    qs = sim.quasi_static_reference(model)
    i = model.track.n_dst // 2
    assert qs.peak_front_Pa[i] * w / model.car.static_wheel_load == pytest.approx(eng, rel=2e-3)


@pytest.mark.parametrize("base_shapes", list(BASE_SHAPES))
def test_layered_track_default_scc_matches_fourier(engine_cfg, base_shapes):
    """Continuous slab and base with the default SCC (k_f = 1.25e9 N/m^2 per rail): the engine's static bogie
    stress equals the exact Fourier solution of the infinite layered system to 0.2 %.  9 slabs, 80 modes,
    the base as free-free FE or sine modes."""
    cfg = engine_cfg(track={"base_continuity": "continuous", "slab_continuity": "continuous"},
                     solver={"slab_modes": 80, **BASE_SHAPES[base_shapes][0]})
    model = sim.build_model(cfg)
    w = 69.45e3
    ei_s, ei_b = per_rail_bending_stiffness(cfg)
    layers = (cfg.fastener.stiffness_N_m / cfg.fastener.spacing_m,
              cfg.rail.elastic_modulus_Pa * cfg.rail.second_moment_m4, ei_s, layer_share(cfg) * cfg.scc.stiffness_N_m2, ei_b,
              layer_share(cfg) * cfg.subgrade.stiffness_N_m2)
    assert _engine_bogie_stress(model, w) == pytest.approx(_bogie_stress_fourier(cfg, w, 0.0, layers), rel=2e-3)


# --------------------------------------------------------------------------- free-free slab and base modes


def _my_free_free_roots(n):
    """The first n roots of cos(x) cosh(x) = 1 above zero, bracketed by a sign scan (independent of vtdaf)."""
    f = lambda x: np.cos(x) * np.cosh(x) - 1.0
    xs = np.linspace(0.5, (n + 1.5) * np.pi, 20000)
    fx = np.cos(xs) - 1.0 / np.cosh(xs)  # same roots as f, no overflow
    idx = np.flatnonzero(np.sign(fx[1:]) != np.sign(fx[:-1]))[:n]
    return np.array([brentq(f, xs[i], xs[i + 1], xtol=1e-14) for i in idx])


def test_free_free_closed_form():
    """track.free_free_frequency_hz uses the roots 4.7300, 7.8532, 10.9956 of cos(bL) cosh(bL) = 1."""
    roots = _my_free_free_roots(4)
    np.testing.assert_allclose(roots[:3], [4.730040745, 7.853204624, 10.995607838], rtol=1e-9)
    length, m, ei = 5.6, 975.0, 1.0125e8
    for n, r in enumerate(roots, start=1):
        expected = r**2 / length**2 * np.sqrt(ei / m) / (2 * np.pi)
        assert trk.free_free_frequency_hz(n, length, m, ei) == pytest.approx(expected, rel=1e-9)


def test_slab_and_base_fe_modes_match_closed_form(engine_cfg):
    """FE modes of track.build_track: two rigid-body modes, then the first 3 bending frequencies within 1 %.

    Per rail: slab 5.6 m, m = 2600 x 2.5 x 0.3 / 2 = 975 kg/m, EI = 1.0125e8 N m^2; base 16.99 m,
    m = 2500 x 3.1 x 0.3 / 2 = 1162.5 kg/m, EI = 1.1334e8 N m^2 (the ratio EI/m is what matters).
    """
    cfg = engine_cfg()
    tr = trk.build_track(cfg)
    ei_s, ei_b = per_rail_bending_stiffness(cfg)
    roots = _my_free_free_roots(3)
    for modes, length, m, ei in ((tr.slab_modes, 5.6, 975.0, ei_s), (tr.base_modes, 16.99, 1162.5, ei_b)):
        f = modes.frequencies_hz
        assert np.all(f[:2] == 0.0)
        closed = roots**2 / length**2 * np.sqrt(ei / m) / (2 * np.pi)
        np.testing.assert_allclose(f[2:5], closed, rtol=1e-2)
        np.testing.assert_allclose(f[2:5], closed, rtol=1e-3)  # measured: 1e-6 with 0.1 m elements
        np.testing.assert_allclose(modes.mass_per_length_kg_m, m, rtol=1e-12)


def _zero_crossing_frequency(t, y):
    y = y - 0.5 * (y.max() + y.min())
    i = np.flatnonzero(np.sign(y[1:]) != np.sign(y[:-1]))
    tc = t[i] - y[i] * (t[i + 1] - t[i]) / (y[i + 1] - y[i])
    return 0.5 * (tc.size - 1) / (tc[-1] - tc[0])


@pytest.mark.parametrize("body,mode", [("slab", 2), ("slab", 3), ("slab", 4), ("base", 2), ("base", 3), ("base", 4)])
def test_free_slab_and_base_vibrate_at_closed_form_frequency(engine_cfg, kernel_run, body, mode):
    """Free vibration of one slab or base in the time-stepping kernel, started in one bending mode.

    6 slabs (2 bases), fastener stiffness 1e-6 N/m, SCC 1 N/m^2 and subgrade 1 N/m^2 (per rail: the bodies are
    free; the extra omega^2 <= 1e-3 s^-2 is negligible), all dampings zero, no load.  The frequency measured
    from zero crossings of the history (SCC stress ~ slab deflection, base displacement at fastener 0)
    equals the closed-form free-free frequency to 1 % and the engine's own FE frequency to 0.2 %.
    """
    cfg = engine_cfg(n_slabs=6, start_offset_m=20.5, run_length_m=10.0,
                     fastener={"stiffness_N_m": 1e-6, "damping_N_s_m": 0.0},
                     scc={"stiffness_N_m2": 1.0, "damping_N_s_m2": 0.0},
                     subgrade={"stiffness_N_m2": 1.0, "damping_N_s_m2": 0.0})
    model = sim.build_model(cfg)
    tr = model.track
    state = State(*(np.zeros_like(a) for a in sim.initial_state(model, 0.0, 1.0, np.zeros(4), 1.0, 0.0,
                                                                load_mode=LOAD_CONSTANT, p_const=np.zeros(4))))
    modes = tr.slab_modes if body == "slab" else tr.base_modes
    (state.qs if body == "slab" else state.qb)[0, mode] = 1e-3
    f_fe = modes.frequencies_hz[mode]
    dt = 2e-5
    duration = 12.0 / f_fe
    hist, _, _ = kernel_run(model, 1.0, duration, state, dt=dt, load_mode=LOAD_CONSTANT, monitored=(0,))
    col = HIST_WHEEL_COLS + (1 if body == "slab" else 3)
    f_meas = _zero_crossing_frequency(hist[:, 0], hist[:, col])
    ei = per_rail_bending_stiffness(cfg)[0 if body == "slab" else 1]
    length = 5.6 if body == "slab" else 16.99
    m = modes.mass_per_length_kg_m
    closed = trk.free_free_frequency_hz(mode - 1, length, m, ei)
    assert closed == pytest.approx(_my_free_free_roots(3)[mode - 2] ** 2 / length**2 * np.sqrt(ei / m) / (2 * np.pi),
                                   rel=1e-9)
    assert f_meas == pytest.approx(closed, rel=1e-2)
    assert f_meas == pytest.approx(f_fe, rel=2e-3)
